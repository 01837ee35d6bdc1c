# SPDX-License-Identifier: Apache-2.0
"""int8 post-training quantization, the integer forward pass and QAT."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from tfg.nn import int8_ref, qat, quantize, synthetic
from tfg.nn.train import (
    VALIDATION_SEED_OFFSET,
    load_checkpoint,
    load_config,
    make_data,
    train,
)

MODEL_DIR = Path(__file__).resolve().parents[3] / "models" / "force_net"
INT8_VS_FLOAT_BOUND_N = 0.45  # 1 % of the 45 N full scale, RMS


@pytest.fixture(scope="module")
def shipped() -> tuple[torch.nn.Module, quantize.QModel]:
    return load_checkpoint(MODEL_DIR), quantize.QModel.load(MODEL_DIR)


@pytest.fixture(scope="module")
def tiny() -> tuple[torch.nn.Module, quantize.QModel]:
    model = train(samples=64, epochs=1, seed=9, batch_size=32, val_samples=8).model
    return model, quantize.quantize_checkpoint(model, None, calib_samples=64, seed=9)


def test_activation_range_always_contains_an_exact_zero() -> None:
    for lo, hi in ((0.0, 6.0), (-1.0, 3.0), (0.5, 2.0), (-4.0, -1.0)):
        scale, zp = quantize.act_qparams(lo, hi)
        assert -128 <= zp <= 127
        # Rounding the zero point to an integer may cost half a step at one end.
        assert (-128 - zp) * scale <= min(lo, 0.0) + scale / 2
        assert (127 - zp) * scale >= max(hi, 0.0) - scale / 2


def test_weights_are_symmetric_per_output_channel() -> None:
    w = np.array([[0.5, -1.0, 0.25], [0.01, 0.02, -0.03]])
    q, scale = quantize.weight_qparams(w)
    assert q.min() >= -127 and q.max() <= 127
    assert np.abs(q).max(axis=1).tolist() == [127, 127]
    np.testing.assert_allclose(q * scale[:, None], w, atol=scale.max() / 2)


def test_shipped_model_int8_error_is_within_the_bound(shipped) -> None:
    model, qmodel = shipped
    # Held out from the data set it was trained and calibrated on (config.json says which).
    kind = load_config(MODEL_DIR)[1]["training"].get("data_kind", "synthetic")
    held_out = make_data(kind, 150, seed=VALIDATION_SEED_OFFSET + 77)
    report = quantize.evaluate(qmodel, model, held_out)
    assert max(report.per_task_int8_vs_float_rmse_N.values()) <= INT8_VS_FLOAT_BOUND_N
    assert report.int8_vs_float_rmse_N <= INT8_VS_FLOAT_BOUND_N
    # Inputs beyond the calibrated range are clamped (and counted): allow a rare one.
    assert report.input_clamped <= 1e-4 * len(held_out) * (4 * 256 + 3)


def test_shipped_quantized_model_came_from_the_shipped_weights(shipped) -> None:
    _, qmodel = shipped
    assert qmodel.doc["meta"]["weights_sha256"] == quantize.file_sha256(
        MODEL_DIR / "weights.safetensors")


def test_int8_forward_is_composed_of_int8_ref_ops_only(tiny, monkeypatch) -> None:
    model, qmodel = tiny
    calls: dict[str, int] = {}
    for name in ("conv2d", "fully_connected", "batch_matmul", "softmax", "add", "requantize"):
        real = getattr(int8_ref, name)

        def counted(*args, _real=real, _name=name, **kwargs):
            calls[_name] = calls.get(_name, 0) + 1
            return _real(*args, **kwargs)

        monkeypatch.setattr(int8_ref, name, counted)
    batch = synthetic.generate(1, seed=1)
    quantize.int8_forward(qmodel, quantize.sample_inputs(qmodel, model, batch, 0))
    ops = [layer["op"] for layer in qmodel.layers]
    for op in ("conv2d", "fully_connected", "batch_matmul", "softmax", "add"):
        assert calls.get(op, 0) == ops.count(op), op
    assert calls["requantize"] >= 1  # input quantization and the mN output


def test_int8_forward_follows_the_float_model(tiny) -> None:
    model, qmodel = tiny
    batch = synthetic.generate(40, seed=21)
    report = quantize.evaluate(qmodel, model, batch)
    assert report.int8_vs_float_rmse_N < 0.5


def test_inputs_beyond_int8_are_clamped_and_counted(tiny) -> None:
    model, qmodel = tiny
    batch = synthetic.generate(1, seed=3)
    inputs = quantize.sample_inputs(qmodel, model, batch, 0)
    inputs["tactile_now"] = np.full((2, 16, 16), 65535)
    inputs["tactile_prev"] = np.zeros((2, 16, 16), np.int64)
    inputs["proprio"] = np.array([2**31 - 1, -(2**31), 2**31 - 1])
    result = quantize.int8_forward(qmodel, inputs)
    assert result.input_clamped > 0
    assert -128 <= result.force_q <= 127


def test_quantized_model_round_trips_through_json(tiny, tmp_path: Path) -> None:
    _, qmodel = tiny
    qmodel.save(tmp_path)
    assert quantize.QModel.load(tmp_path).to_json() == qmodel.to_json()


def test_quantized_model_of_other_format_is_refused(tmp_path: Path) -> None:
    (tmp_path / quantize.QMODEL_FILE).write_text('{"format": "something/9"}')
    with pytest.raises(ValueError, match="format"):
        quantize.QModel.load(tmp_path)


def test_fake_quant_is_the_int8_round_trip() -> None:
    x = torch.linspace(-3.0, 5.0, 101)
    scale, zp = quantize.act_qparams(-2.0, 4.0)
    q = np.clip(np.rint(x.numpy() / scale) + zp, -128, 127)
    np.testing.assert_allclose(qat.fake_quant(x, scale, zp).numpy(), (q - zp) * scale,
                               rtol=0, atol=1e-6)


def test_qat_fine_tuning_trains_through_the_fake_quantizers(tiny) -> None:
    model, _ = tiny
    before = {k: v.clone() for k, v in model.state_dict().items()}
    losses = qat.qat_finetune(model, qat.qat_data(64, seed=9), epochs=2, batch_size=32)
    assert all(np.isfinite(losses))
    changed = [k for k, v in model.state_dict().items() if not torch.equal(v, before[k])]
    assert any("tokenizer" in k for k in changed)
