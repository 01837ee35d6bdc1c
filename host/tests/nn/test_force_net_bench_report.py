# SPDX-License-Identifier: Apache-2.0
"""`tfg bench nn --model` reads the force network image's lines and its linker map."""

from __future__ import annotations

from pathlib import Path

import pytest

from tfg.cli import bench_force_net, bench_nn

SAMPLE = """bench: calibration loop expected=200000 measured=200000
bench: model hash=d5c5b8eb83bfa14886fc8b8fe73d6fd0 verify=ok err=0 verify_instr=489167 \
flipped-hash copy refused: yes
bench: force_net layers=2 macs=1100 arena_bytes=1604 arena_static_bytes=1604
bench: inference run=0 path=c input_instr=700 net_instr=9000 total_instr=9700 force_mN=-12 err=0
bench: inference run=0 path=simd input_instr=700 net_instr=3000 total_instr=3700 force_mN=-12 err=0
bench: inference run=0 paths bit-exact: yes c_mN=-12 simd_mN=-12
bench: inference run=1 path=c input_instr=700 net_instr=9100 total_instr=9800 force_mN=40 err=0
bench: inference run=1 path=simd input_instr=700 net_instr=3100 total_instr=3800 force_mN=40 err=0
bench: inference run=1 paths bit-exact: yes c_mN=40 simd_mN=40
bench: layer index=0 op=conv2d macs=1000 c_instr=8000 simd_instr=2500
bench: layer index=1 op=fully_connected macs=100 c_instr=900 simd_instr=400
bench: layers macs_sum=1100 err=0 paths bit-exact: yes
bench: PASS
"""

MAP = """Discarded input sections
 .rodata.k_unused
                0x00000000       0x40 ../../models/libtfg_force_net.a(force_net_model.c.obj)

Linker script and memory map
 .text.nn_conv2d
                0x08001aa4      0x648 ../../core/libtfg_core.a(nn_conv.c.obj)
                0x08001aa4                nn_conv2d
 .rodata.k_conv1_weights
                0x08005544      0x120 ../../models/libtfg_force_net.a(force_net_model.c.obj)
 .rodata.k_net  0x08003ea0       0x20 ../../models/libtfg_force_net.a(force_net_model.c.obj)
 .bss.g_arena   0x20003870      0x644 CMakeFiles/x.dir/bench_force_net_main.c.obj
 .bss.g_arena_c
                0x2000322c      0x644 CMakeFiles/x.dir/bench_force_net_main.c.obj
 .debug_info    0x000001a0     0x5000 ../../core/libtfg_core.a(nn_conv.c.obj)
"""


def test_force_net_lines_are_parsed_per_path_and_layer() -> None:
    r = bench_force_net.parse(SAMPLE)
    assert r["verified"] and r["bit_exact"] and r["pass"]
    assert (r["macs"], r["arena_bytes"]) == (1100, 1604)
    assert [x["force_mN"] for x in r["inferences"]] == [-12, -12, 40, 40]
    assert r["layers"][1] == {"index": 1, "op": "fully_connected", "macs": 100, "c_instr": 900,
                              "simd_instr": 400}


def test_a_path_mismatch_is_not_bit_exact() -> None:
    r = bench_force_net.parse(SAMPLE.replace("run=1 paths bit-exact: yes",
                                             "run=1 paths bit-exact: NO"))
    assert not r["bit_exact"]


def test_footprint_counts_only_linked_model_kernel_and_arena_sections() -> None:
    fp = bench_force_net.map_footprint(MAP)
    assert fp == {"model_rodata": 0x140, "model_other": 0, "kernel_code": 0x648,
                  "arena": 0x644}


def test_cycle_estimate_adds_one_flash_line_fill_per_16_weight_bytes() -> None:
    base = bench_force_net.estimate_cycles(27_000, 0)
    assert base == 34_000
    assert bench_force_net.estimate_cycles(27_000, 32) == base + 2 * 5


def test_whole_run_reports_worst_input_and_verdicts(monkeypatch, tmp_path: Path,
                                                    tiny_arm_elf: bytes) -> None:
    elf = tmp_path / "tfg_force_net_bench.elf"
    elf.write_bytes(tiny_arm_elf)
    elf.with_suffix(".map").write_text(MAP)

    class Done:
        stdout, stderr, returncode = SAMPLE, "", 0

    monkeypatch.setattr(bench_nn.shutil, "which", lambda name: "/usr/bin/" + name)
    monkeypatch.setattr(bench_nn.subprocess, "run", lambda *a, **k: Done())
    r = bench_force_net.run_model_bench(elf)
    simd = r["paths"][1]
    assert (simd["path"], simd["instr"], simd["instr_min"]) == ("simd", 3800, 3700)
    assert simd["forces_mN"] == [-12, 40]
    text = bench_force_net.render(r)
    assert "meets the target" in text and "arena: 1,604 B" in text


def test_missing_model_image_says_how_to_build_it(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError, match="make build"):
        bench_force_net.run_model_bench(tmp_path / "missing.elf")


def _fake_run(monkeypatch, tmp_path: Path, tiny_arm_elf: bytes) -> dict:
    elf = tmp_path / "tfg_force_net_bench.elf"
    elf.write_bytes(tiny_arm_elf)
    elf.with_suffix(".map").write_text(MAP)

    class Done:
        stdout, stderr, returncode = SAMPLE, "", 0

    monkeypatch.setattr(bench_nn.shutil, "which", lambda name: "/usr/bin/" + name)
    monkeypatch.setattr(bench_nn.subprocess, "run", lambda *a, **k: Done())
    return bench_force_net.run_model_bench(elf)


def test_a_passing_run_of_the_exported_model_is_recorded_for_the_card(
        monkeypatch, tmp_path: Path, tiny_arm_elf: bytes) -> None:
    import json

    r = _fake_run(monkeypatch, tmp_path, tiny_arm_elf)
    model = tmp_path / "force_net"
    model.mkdir()
    (model / "force_net_model.h").write_text(
        '#define FORCE_NET_MODEL_HASH_HEX "d5c5b8eb83bfa14886fc8b8fe73d6fd0"\n')
    note = bench_force_net.write_record(r, model, "tfg bench nn --model")
    assert note.startswith("recorded in")
    rec = json.loads((model / "mcu_bench.json").read_text())
    assert rec["model_hash"] == "d5c5b8eb83bfa14886fc8b8fe73d6fd0"
    assert (rec["simd"]["instr"], rec["c"]["instr"], rec["macs"]) == (3800, 9800, 1100)
    assert rec["command"] == "tfg bench nn --model" and rec["date"]


def test_a_run_of_another_model_or_a_failing_run_is_not_recorded(
        monkeypatch, tmp_path: Path, tiny_arm_elf: bytes) -> None:
    r = _fake_run(monkeypatch, tmp_path, tiny_arm_elf)
    model = tmp_path / "force_net"
    model.mkdir()
    (model / "force_net_model.h").write_text('#define FORCE_NET_MODEL_HASH_HEX "00ff"\n')
    assert "rebuild the bench image" in bench_force_net.write_record(r, model, "tfg bench")
    r = r | {"pass": False}
    assert "did not pass" in bench_force_net.write_record(r, model, "tfg bench")
    assert not (model / "mcu_bench.json").exists()
