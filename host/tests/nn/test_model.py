# SPDX-License-Identifier: Apache-2.0
"""Force network: MAC budget, shapes, the graph used for quantization, synthetic data,
training and checkpoints."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from tfg.nn import graph, synthetic
from tfg.nn.model import (
    ForceNet,
    ForceNetConfig,
    action_to_force,
    force_to_action,
    mac_count,
    total_macs,
)
from tfg.nn.train import load_checkpoint, load_config, save_checkpoint, to_tensors, train

MODEL_DIR = Path(__file__).resolve().parents[3] / "models" / "force_net"
MCU_MAC_BUDGET = 100_000


def test_shipped_network_fits_the_mcu_mac_budget() -> None:
    cfg, _ = load_config(MODEL_DIR)
    assert total_macs(cfg) <= MCU_MAC_BUDGET
    assert total_macs(ForceNetConfig()) <= MCU_MAC_BUDGET


def test_single_query_attention_is_much_cheaper_than_full_attention() -> None:
    query = total_macs(ForceNetConfig(attention="query"))
    full = total_macs(ForceNetConfig(attention="full"))
    attn = {c.name: c.macs for c in mac_count(ForceNetConfig()) if "score" in c.name
            or "pool" in c.name}
    assert sum(attn.values()) < 2000
    assert full - query > 30_000


def test_mac_count_agrees_with_the_torch_layers() -> None:
    cfg = ForceNetConfig()
    model = ForceNet(cfg)
    seen: dict[str, int] = {}

    def hook(name: str):
        def count(module, _inp, out) -> None:
            per_out = module.weight[0].numel()
            seen[name] = out[0].numel() * per_out
        return count

    model.tokenizer.conv1.register_forward_hook(hook("conv1"))
    model.tokenizer.conv2.register_forward_hook(hook("conv2"))
    model.hidden.register_forward_hook(hook("hidden"))
    with torch.no_grad():
        model(torch.zeros(1, 4, 16, 16), torch.zeros(1, 3, 32, 32), torch.zeros(1, 3))
    counted = {c.name: c.macs for c in mac_count(cfg)}
    for name, macs in seen.items():
        assert counted[name] == macs, name


def test_float_trace_reproduces_the_model_forward() -> None:
    torch.manual_seed(3)
    model = ForceNet(ForceNetConfig()).eval()
    data = to_tensors(synthetic.generate(16, seed=5))
    with torch.no_grad():
        tokens = model.visual(data.image)
        trace = graph.float_trace(model, data.tactile, tokens, data.proprio)
        want = model(data.tactile, data.image, data.proprio)
    assert list(trace) == list(graph.ACTIVATIONS)
    torch.testing.assert_close(trace["force"][:, 0], want, rtol=1e-5, atol=1e-5)


def test_full_attention_variant_has_no_int8_graph() -> None:
    model = ForceNet(ForceNetConfig(attention="full"))
    with pytest.raises(ValueError, match="single-query"):
        graph.weights(model)


def test_config_round_trips_through_json_and_rejects_unknown_keys() -> None:
    cfg = ForceNetConfig(hidden=24)
    assert ForceNetConfig.from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg
    with pytest.raises(ValueError, match="unknown model config keys"):
        ForceNetConfig.from_dict({**cfg.to_dict(), "layernorm": True})


def test_synthetic_data_is_seeded_and_labels_stay_in_the_task_windows() -> None:
    a, b = synthetic.generate(200, seed=11), synthetic.generate(200, seed=11)
    assert np.array_equal(a.tactile_now, b.tactile_now) and np.array_equal(a.image, b.image)
    assert not np.array_equal(a.tactile_now, synthetic.generate(200, seed=12).tactile_now)
    for k, task in enumerate(synthetic.TASKS):
        lo, hi = synthetic.FORCE_WINDOW_N[task]
        f = a.force_N[a.task == k]
        assert f.size and f.min() >= lo - 1e-6 and f.max() <= hi + 1e-6, task


def _centroid_shift(batch: synthetic.SyntheticBatch) -> np.ndarray:
    grid = np.mgrid[0:16, 0:16].reshape(2, 1, 1, 256).astype(np.float64)

    def centroid(frames: np.ndarray) -> np.ndarray:
        w = frames.reshape(len(batch), 2, 1, 256).astype(np.float64).transpose(2, 0, 1, 3)
        return (w * grid).sum(-1) / np.maximum(w.sum(-1), 1.0)

    return np.linalg.norm(centroid(batch.tactile_now) - centroid(batch.tactile_prev), axis=0)


def test_slip_shows_as_a_blob_moving_between_the_history_frames() -> None:
    batch = synthetic.generate(300, seed=2)
    shift = _centroid_shift(batch).mean(axis=1)
    assert shift[batch.slip].mean() > 3 * shift[~batch.slip].mean()


def test_training_reduces_the_loss_on_a_tiny_set() -> None:
    result = train(samples=96, epochs=4, seed=1, batch_size=32, val_samples=32)
    assert result.train_loss[-1] < result.train_loss[0]
    assert np.isfinite(result.val_rmse_N)


def test_checkpoint_is_a_plain_state_dict_and_json_config(tmp_path: Path) -> None:
    result = train(samples=32, epochs=1, seed=2, batch_size=16, val_samples=8)
    save_checkpoint(result.model, tmp_path, {"seed": 2})
    from safetensors.torch import load_file

    state = load_file(str(tmp_path / "weights.safetensors"))
    assert all(isinstance(v, torch.Tensor) for v in state.values())
    doc = json.loads((tmp_path / "config.json").read_text())
    assert doc["model"]["norm"]["force_std_N"] == result.model.norm.force_std_N
    loaded = load_checkpoint(tmp_path)
    data = to_tensors(synthetic.generate(8, seed=3))
    result.model.eval()
    with torch.no_grad():
        torch.testing.assert_close(loaded(data.tactile, data.image, data.proprio),
                                   result.model(data.tactile, data.image, data.proprio))


def test_missing_checkpoint_names_the_command_to_make_one(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="tfg train force-net"):
        load_checkpoint(tmp_path)


def test_config_normalisation_travels_with_the_checkpoint() -> None:
    cfg, _ = load_config(MODEL_DIR)
    assert cfg.norm != replace(cfg, norm=ForceNetConfig().norm).norm


def test_paper_action_encoding_maps_open_to_zero_force() -> None:
    f = torch.tensor([0.0, 4.5, 45.0, 60.0])
    assert force_to_action(f).tolist() == pytest.approx([0.0, 0.1, 1.0, 1.0])
    assert action_to_force(torch.tensor([-1.0, 0.1, 1.0])).tolist() == pytest.approx(
        [0.0, 4.5, 45.0])
