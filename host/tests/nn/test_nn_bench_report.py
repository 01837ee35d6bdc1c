# SPDX-License-Identifier: Apache-2.0
"""`tfg bench nn` reads the benchmark image's lines (the run itself needs QEMU: not a test)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tfg.cli import bench_nn

SAMPLE = """bench: int8 kernels, instructions = SysTick ticks / 0.168 (QEMU -icount shift=0)
bench: calibration loop expected=200000 measured=200000 instr
bench: fc_256x196 path=c macs=50176 instr=321077 per=6.40
bench: fc_256x196 path=simd macs=50176 instr=104542 per=2.08
bench: fc_256x196 paths bit-exact: yes
bench: PASS
"""


def test_benchmark_lines_are_parsed_and_rendered(monkeypatch, tmp_path: Path,
                                                 tiny_arm_elf: bytes) -> None:
    elf = tmp_path / "tfg_nn_bench.elf"
    elf.write_bytes(tiny_arm_elf)

    class Done:
        stdout, stderr, returncode = SAMPLE, "", 0

    monkeypatch.setattr(bench_nn.shutil, "which", lambda name: "/usr/bin/" + name)
    monkeypatch.setattr(bench_nn.subprocess, "run", lambda *a, **k: Done())
    result = bench_nn.run_bench(elf)
    assert result["bit_exact"]
    assert result["calibration"] == {"expected_instr": 200000, "measured_instr": 200000}
    simd = result["kernels"][1]
    assert (simd["path"], simd["work"], simd["instr"]) == ("simd", 50176, 104542)
    assert "fc_256x196" in bench_nn.render(result)


def test_missing_image_says_how_to_build_it(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError, match="make build"):
        bench_nn.run_bench(tmp_path / "missing.elf")
