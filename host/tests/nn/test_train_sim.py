# SPDX-License-Identifier: Apache-2.0
"""`tfg train force-net --data sim`: training and quantizing on hil_sim demonstrations."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("torch")

from tfg.nn.synthetic import TASKS  # noqa: E402
from tfg.nn.train import DATA_KINDS, VALIDATION_SEED_OFFSET, make_data, train  # noqa: E402


def test_sim_data_has_the_synthetic_batch_layout():
    sim, syn = make_data("sim", 12, seed=0), make_data("synthetic", 12, seed=0)
    for name in ("tactile_now", "tactile_prev", "image", "proprio"):
        assert getattr(sim, name).shape == getattr(syn, name).shape, name
    assert np.isfinite(sim.force_N).all() and len(sim) == 12


def test_unknown_data_set_is_refused_in_one_line():
    with pytest.raises(ValueError, match="unknown data set 'teleop'"):
        make_data("teleop", 4, seed=0)


def test_training_on_sim_learns_beyond_a_constant_and_reports_error_per_task():
    result = train(samples=200, epochs=6, seed=1, batch_size=16, val_samples=96,
                   data_kind="sim")
    held_out = make_data("sim", 96, seed=1 + VALIDATION_SEED_OFFSET)
    # The trivial baseline: the training set's mean force, on the same held-out draw.
    constant = make_data("sim", 200, seed=1).force_N.mean()
    baseline_rmse = float(np.sqrt(np.mean((held_out.force_N - constant) ** 2)))
    assert result.val_rmse_N < 0.5 * baseline_rmse  # measured: 0.37 N against 1.13 N
    assert set(result.val_per_task_rmse_N) == {TASKS[k] for k in set(held_out.task.tolist())}
    assert len(result.val_per_task_rmse_N) >= 2


def test_cli_trains_and_quantizes_on_sim_by_default_and_records_the_data(tmp_path: Path):
    out = tmp_path / "m"
    cmd = [sys.executable, "-m", "tfg.cli.main"]
    r = subprocess.run(cmd + ["train", "force-net", "--samples", "40",  # --data sim: default
                              "--epochs", "1", "--val-samples", "12", "--out", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "tfg: sim demonstrations: 52/52" in r.stderr.splitlines()  # piped: plain lines
    training = json.loads((out / "config.json").read_text())["training"]
    assert training["data"] == DATA_KINDS["sim"] and "--data sim" in training["command"]
    r = subprocess.run(cmd + ["quantize", "--model", str(out), "--calib-samples", "24",
                              "--eval-samples", "12", "--qat-epochs", "1", "--json"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    q = json.loads((out / "quantized.json").read_text())["meta"]
    assert q["calibration"]["data"] == DATA_KINDS["sim"]
    assert q["evaluation_data"] == DATA_KINDS["sim"]
    assert set(q["evaluation"]["per_task_float_rmse_N"]) == set(
        q["evaluation"]["per_task_int8_vs_float_rmse_N"])
    training = json.loads((out / "config.json").read_text())["training"]
    assert training["qat"]["data"] == DATA_KINDS["sim"]  # fine-tuned on what it trained on
    r = subprocess.run(cmd + ["export", "--model", str(out)], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr
    card = (out / "MODEL_CARD.md").read_text()
    assert "hil_sim demonstrations" in card and "Synthetic stand-in" not in card
    assert "| **all** |" in card and "--data sim" in card
    assert "simulated, not real recordings" in (out / "force_net_model.h").read_text()


def test_qat_fine_tunes_on_the_training_draw_of_the_models_data_set():
    from tfg.nn.qat import qat_data
    from tfg.nn.train import to_tensors

    sim = qat_data(6, seed=2, data_kind="sim")
    assert np.array_equal(sim.force_N.numpy(), to_tensors(make_data("sim", 6, 2)).force_N.numpy())
    syn = qat_data(6, seed=2, data_kind="synthetic")
    assert not np.array_equal(sim.force_N.numpy(), syn.force_N.numpy())


def test_quiet_training_says_nothing_while_it_generates(tmp_path: Path, capsys):
    from tfg.cli.main import main

    args = ["train", "force-net", "--samples", "20", "--epochs", "1", "--val-samples", "5"]
    assert main(["-q", *args, "--out", str(tmp_path / "q")]) == 0
    assert capsys.readouterr().err == ""
    assert main([*args, "--out", str(tmp_path / "shown")]) == 0
    lines = capsys.readouterr().err.splitlines()
    done = [int(t.split(": ")[2].split("/")[0]) for t in lines if "sim demonstrations" in t]
    assert done == sorted(done) and done[-1] == 25  # a line per trial here (15 samples each)
    assert lines[len(done)].startswith("epoch 1/1: loss ")  # the epochs come after the data
