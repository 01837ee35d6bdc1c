# SPDX-License-Identifier: Apache-2.0
"""Quantization-aware fine-tuning (optional; use it when PTQ loses too much).

The float graph (:func:`graph.float_trace`) is run with every activation fake-quantized
at the PTQ-calibrated scale/zero point and every weight fake-quantized per output
channel (straight-through gradients), so training sees the int8 rounding and clamping.
Ranges stay fixed at their calibrated values during fine-tuning; the model is
re-calibrated afterwards by the normal PTQ path.
"""

from __future__ import annotations

from collections.abc import Callable

import torch

from tfg.nn import graph
from tfg.nn.model import ForceNet
from tfg.nn.quantize import SOFTMAX_SCALE, SOFTMAX_ZP, act_qparams, calibrate
from tfg.nn.train import Tensors, make_data, to_tensors


def fake_quant(x: torch.Tensor, scale: float, zp: int) -> torch.Tensor:
    """int8 round trip of ``x`` at (scale, zp), identity gradient inside the range."""
    q = torch.clamp(torch.round(x / scale) + zp, -128, 127)
    return x + ((q - zp) * scale - x).detach()


def fake_quant_weight(w: torch.Tensor) -> torch.Tensor:
    """Per-output-channel symmetric int8 round trip (zero point 0, [-127, 127])."""
    flat = w.reshape(w.shape[0], -1)
    scale = (flat.detach().abs().amax(dim=1).clamp_min(1e-12) / 127.0)
    shape = (-1,) + (1,) * (w.dim() - 1)
    q = torch.clamp(torch.round(w / scale.reshape(shape)), -127, 127)
    return w + (q * scale.reshape(shape) - w).detach()


def qat_finetune(model: ForceNet, data: Tensors, epochs: int = 3, lr: float = 5e-4,
                 batch_size: int = 128, seed: int = 0,
                 log: Callable[[str], None] | None = None) -> list[float]:
    """Fine-tune ``model`` in place with fake quantization; returns loss per epoch."""
    if epochs < 1:
        raise ValueError(f"QAT epochs must be >= 1 (got {epochs})")
    ranges = calibrate(model, data)
    qp = {name: act_qparams(*r) for name, r in ranges.items()}
    qp["attn"] = (SOFTMAX_SCALE, SOFTMAX_ZP)

    def act(name: str, x: torch.Tensor) -> torch.Tensor:
        return fake_quant(x, *qp[name])

    def weight(_name: str, w: torch.Tensor) -> torch.Tensor:
        return fake_quant_weight(w)

    norm = model.cfg.norm
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    gen = torch.Generator().manual_seed(seed)
    losses = []
    for epoch in range(epochs):
        model.train()
        order = torch.randperm(len(data), generator=gen)
        total = 0.0
        for i in range(0, len(data), batch_size):
            b = data.rows(order[i:i + batch_size])
            # Visual tokens are quantized by the host before streaming: fake-quantize them too.
            tr = graph.float_trace(model, b.tactile, model.visual(b.image), b.proprio, act=act,
                                   weight=weight)
            loss = torch.mean(((tr["force"][:, 0] - b.force_N) / norm.force_std_N) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(b)
        losses.append(total / len(data))
        if log:
            log(f"QAT epoch {epoch + 1}/{epochs}: loss {losses[-1]:.4f}")
    model.eval()
    return losses


def qat_data(samples: int, seed: int, data_kind: str = "synthetic") -> Tensors:
    """Fine-tuning data: the training draw of ``seed`` from data set ``data_kind`` (the one
    tfg train used: config.json's training["data_kind"])."""
    return to_tensors(make_data(data_kind, samples, seed))
