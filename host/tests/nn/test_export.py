# SPDX-License-Identifier: Apache-2.0
"""Export of the C weight header/source: determinism, staleness check, arena layout,
schema version, and the CLI path train -> quantize -> export."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tfg.cli.main import main
from tfg.nn import export, quantize

ROOT = Path(__file__).resolve().parents[3]
MODEL_DIR = ROOT / "models" / "force_net"


def run_tfg(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "tfg.cli.main", *argv], capture_output=True,
                          text=True, timeout=120)


@pytest.fixture()
def model_copy(tmp_path: Path) -> Path:
    dst = tmp_path / "force_net"
    shutil.copytree(MODEL_DIR, dst)
    return dst


def test_shipped_generated_files_are_up_to_date() -> None:
    assert export.check(MODEL_DIR, MODEL_DIR) == []


def test_export_is_deterministic(tmp_path: Path) -> None:
    first = export.render(MODEL_DIR)
    export.export(MODEL_DIR, tmp_path)
    assert export.render(MODEL_DIR) == first
    for name, text in first.items():
        assert (tmp_path / name).read_text() == text


def test_check_names_a_stale_source_and_exits_1(model_copy: Path) -> None:
    src = model_copy / export.SOURCE
    src.write_text(src.read_text().replace("-128", "-127", 1))
    assert export.check(model_copy, model_copy) == [str(src)]
    result = run_tfg("export", "--model", str(model_copy), "--check")
    assert result.returncode == 1
    assert export.SOURCE in result.stderr and "Traceback" not in result.stderr


def test_check_catches_a_quantized_model_of_other_weights(model_copy: Path) -> None:
    weights = model_copy / "weights.safetensors"
    weights.write_bytes(weights.read_bytes() + b"\0")
    stale = export.check(model_copy, model_copy)
    assert stale and "quantized.json" in stale[0]


def test_check_reports_a_missing_header(model_copy: Path) -> None:
    (model_copy / export.HEADER).unlink()
    assert export.check(model_copy, model_copy) == [str(model_copy / export.HEADER)]


def test_exporter_targets_the_firmware_schema_versions() -> None:
    net_h = (ROOT / "firmware/core/nn/nn_net.h").read_text()
    model_h = (ROOT / "firmware/core/nn/nn_model.h").read_text()
    assert re.search(rf"#define NN_NET_SCHEMA_VERSION {export.TFG_NN_SCHEMA_VERSION}u\b", net_h)
    assert re.search(rf"#define NN_MODEL_SCHEMA_VERSION {export.TFG_NN_MODEL_SCHEMA_VERSION}u\b",
                     model_h)
    header = export.render(MODEL_DIR)[export.HEADER]
    assert f"#define TFG_NN_SCHEMA_VERSION {export.TFG_NN_SCHEMA_VERSION}u" in header
    assert "#error" in header


def test_arena_never_overlaps_tensors_alive_together() -> None:
    qmodel = quantize.QModel.load(MODEL_DIR)
    offsets, arena = export.plan_arena(qmodel)
    t = qmodel.tensors
    alive = {name: set() for name in t}
    inputs = {qmodel.doc["inputs"][k]["tensor"] for k in export.INPUT_ORDER}
    for i, layer in enumerate(qmodel.layers):
        for ref in [*layer["inputs"], layer["output"]]:
            alive[ref["tensor"]].add(i)
    n = len(qmodel.layers)
    span = {k: range(-1 if k in inputs else min(v), n + 1 if k == "force" else max(v) + 1)
            for k, v in alive.items()}
    for a in t:
        assert offsets[a] + t[a]["size"] <= arena
        for b in t:
            if a < b and set(span[a]) & set(span[b]):
                apart = (offsets[a] + t[a]["size"] <= offsets[b]
                         or offsets[b] + t[b]["size"] <= offsets[a])
                assert apart, (a, b)
    order = [offsets[qmodel.doc["inputs"][k]["tensor"]] for k in export.INPUT_ORDER]
    assert order == sorted(order) and order[0] == 0


def test_hash_changes_with_any_weight() -> None:
    qmodel = quantize.QModel.load(MODEL_DIR)
    before = export.model_hash(export.build_cmodel(qmodel))
    w = np.asarray(qmodel.layers[-1]["weights"])
    w[0, 0] = -w[0, 0] if w[0, 0] else 1
    qmodel.layers[-1]["weights"] = w.tolist()
    assert export.model_hash(export.build_cmodel(qmodel)) != before


def test_train_quantize_export_from_the_command_line(tmp_path: Path, capsys) -> None:
    out = tmp_path / "net"
    assert main(["train", "force-net", "--out", str(out), "--samples", "48", "--epochs", "1",
                 "--seed", "3", "--batch-size", "16", "--data", "synthetic"]) == 0
    assert main(["quantize", "--model", str(out), "--calib-samples", "32",
                 "--eval-samples", "8"]) == 0
    assert "int8 vs float" in capsys.readouterr().out
    assert main(["export", "--model", str(out)]) == 0
    assert main(["export", "--model", str(out), "--check"]) == 0
    card = (out / export.CARD).read_text()
    assert "Synthetic stand-in" in card and "tfg train force-net" in card
    assert "expert_force_N" not in card  # not the sim data set's labelling rule
    assert "Not measured for this model (none recorded)" in card  # no bench run of it


def _bench_record(model_dir: Path, model_hash: str) -> dict:
    simd = {"runs": 3, "instr": 89000, "instr_min": 88000, "est_cycles": 118000,
            "est_ms": 0.7024, "floor_ms": 0.53}
    return {"format": "tfg-mcu-bench/1", "model_hash": model_hash, "date": "2026-12-13",
            "command": "tfg bench nn --model", "machine": "QEMU netduinoplus2",
            "cycle_model": "estimated", "macs": 18688, "arena_static_bytes": 1604,
            "model_flash_bytes": 5000, "kernel_code_bytes": 7000, "bit_exact": True,
            "c": dict(simd, instr=150000, est_ms=1.2), "simd": simd}


def test_card_quotes_mcu_figures_only_of_its_own_model_hash(model_copy: Path) -> None:
    import json

    digest = export.model_hash(export.build_cmodel(quantize.QModel.load(model_copy)))
    path = model_copy / export.MCU_BENCH_FILE
    path.write_text(json.dumps(_bench_record(model_copy, digest.hex())))
    card = export.render(model_copy)[export.CARD]
    assert "89,000 instructions" in card and "~0.702 ms" in card and "2026-12-13" in card
    path.write_text(json.dumps(_bench_record(model_copy, "00" * 16)))
    card = export.render(model_copy)[export.CARD]
    assert "89,000" not in card and "Not measured for this model" in card


def test_shipped_card_describes_the_data_it_was_trained_on() -> None:
    import json

    training = json.loads((MODEL_DIR / "config.json").read_text())["training"]
    card = (MODEL_DIR / export.CARD).read_text()
    assert f"`{training['command']}`" in card
    if training["data_kind"] == "sim":
        assert "hil_sim demonstrations" in card and "expert_force_N" in card
        assert "Synthetic stand-in" not in card


def test_quantize_without_a_checkpoint_is_a_one_line_error(tmp_path: Path) -> None:
    result = run_tfg("quantize", "--model", str(tmp_path / "nothing"))
    assert result.returncode == 2
    assert "tfg train force-net" in result.stderr.strip().splitlines()[-1]
