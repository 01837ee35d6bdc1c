# SPDX-License-Identifier: Apache-2.0
"""Training of the force network (MSE on the demonstrated force), checkpoints as a
safetensors file of the state_dict plus a JSON config that carries the normalisation
statistics (tensors and text only: nothing in a checkpoint runs when it is loaded).

CPU only, small: the shipped model trains in seconds on two cores.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch

from tfg.fileio import read_text_bounded, write_atomic
from tfg.nn import synthetic
from tfg.nn.model import ForceNet, ForceNetConfig, Normalisation, tactile_input

CONFIG_FILE = "config.json"
WEIGHTS_FILE = "weights.safetensors"
CHECKPOINT_FORMAT = "tfg-force-net/1"
VALIDATION_SEED_OFFSET = 1_000_003
"""Held-out data uses seed + this, so it never overlaps the training draw."""


@dataclass(frozen=True)
class Tensors:
    """A data set as model inputs: tactile [n][4][16][16], image, proprio [n][3], force [n]."""

    tactile: torch.Tensor
    image: torch.Tensor
    proprio: torch.Tensor
    force_N: torch.Tensor

    def __len__(self) -> int:
        return int(self.force_N.shape[0])

    def rows(self, index: torch.Tensor | slice) -> Tensors:
        """The samples at ``index``."""
        return Tensors(self.tactile[index], self.image[index], self.proprio[index],
                       self.force_N[index])


DATA_KINDS = {
    "synthetic": "synthetic stand-in (tfg.nn.synthetic)",
    "sim": "hil_sim demonstrations (hil_sim.datasets.force_demos)",
}
"""Training data sets by ``--data`` name, with the description recorded in config.json."""


def make_data(kind: str, n: int, seed: int, workers: int = 1,
              on_samples: Callable[[int], None] | None = None) -> synthetic.SyntheticBatch:
    """``n`` samples of data set ``kind`` (see DATA_KINDS); both give the same arrays.

    "sim" runs scripted grasps in the plant + tactile pad model (about 10 ms of CPU per
    sample; ``workers`` processes share the trials, same result for any count);
    on_samples(count) is told how many samples are ready as they come (a progress display)."""
    if kind == "synthetic":
        batch = synthetic.generate(n, seed)
        if on_samples is not None:
            on_samples(n)
        return batch
    if kind == "sim":
        from tfg._sim import require_hil_sim

        force_demos = require_hil_sim("hil_sim.datasets.force_demos")
        demos = force_demos.generate(n, seed, workers=workers, on_samples=on_samples)
        return synthetic.SyntheticBatch(task=demos.task, tactile_now=demos.tactile_now,
                                        tactile_prev=demos.tactile_prev, image=demos.image,
                                        proprio=demos.proprio, force_N=demos.force_N,
                                        slip=demos.slip)
    raise ValueError(f"unknown data set {kind!r} (choose from {', '.join(DATA_KINDS)})")


def per_task_rmse_N(model: ForceNet, batch: synthetic.SyntheticBatch) -> dict[str, float]:
    """Float RMS force error [N] of ``model`` per task of ``batch`` (tasks present only)."""
    data = to_tensors(batch)
    model.eval()
    with torch.no_grad():
        err = (model(data.tactile, data.image, data.proprio) - data.force_N).double().numpy()
    return {name: float(np.sqrt(np.mean(err[batch.task == k] ** 2)))
            for k, name in enumerate(synthetic.TASKS) if np.any(batch.task == k)}


def to_tensors(batch: synthetic.SyntheticBatch) -> Tensors:
    """Float tensors of a generated batch (raw units kept: the model normalises)."""
    return Tensors(
        tactile=tactile_input(torch.from_numpy(batch.tactile_now.astype(np.int32)),
                              torch.from_numpy(batch.tactile_prev.astype(np.int32))),
        image=torch.from_numpy(batch.image),
        proprio=torch.from_numpy(batch.proprio.astype(np.float32)),
        force_N=torch.from_numpy(batch.force_N))


def compute_normalisation(data: Tensors) -> Normalisation:
    """Statistics of the training set: integer offsets, std floors so none is 0."""
    tac = data.tactile.transpose(0, 1).reshape(data.tactile.shape[1], -1)
    tac_mean = tac.mean(1)
    tac_std = tac.std(1).clamp_min(1.0)
    pro_mean = data.proprio.mean(0)
    pro_std = data.proprio.std(0).clamp_min(1.0)
    # The change channels are signed and centred on zero by construction: keep offset 0.
    pads = data.tactile.shape[1] // 2
    tac_offset = [round(float(v)) if c < pads else 0 for c, v in enumerate(tac_mean)]
    return Normalisation(
        tactile_offset=tuple(tac_offset),
        tactile_std=tuple(round(float(v), 3) for v in tac_std),
        proprio_offset=tuple(round(float(v)) for v in pro_mean),
        proprio_std=tuple(round(float(v), 3) for v in pro_std),
        force_mean_N=round(float(data.force_N.mean()), 4),
        force_std_N=round(float(data.force_N.std().clamp_min(1e-3)), 4))


@dataclass
class TrainResult:
    """A trained model and how it got there."""

    model: ForceNet
    train_loss: list[float]  # mean normalised MSE per epoch
    val_rmse_N: float
    val_per_task_rmse_N: dict[str, float]
    seconds: float
    samples: int
    epochs: int
    seed: int


def rmse_N(model: ForceNet, data: Tensors) -> float:
    """Float RMS force error [N] of ``model`` on ``data``."""
    model.eval()
    with torch.no_grad():
        pred = model(data.tactile, data.image, data.proprio)
    return float(torch.sqrt(torch.mean((pred - data.force_N) ** 2)))


def train(cfg: ForceNetConfig | None = None, samples: int = 4000, epochs: int = 30,
          seed: int = 0, batch_size: int = 128, lr: float = 5e-3, val_samples: int = 1000,
          log: Callable[[str], None] | None = None, data_kind: str = "synthetic",
          workers: int = 1,
          on_samples: Callable[[int], None] | None = None) -> TrainResult:
    """Train on ``samples`` instants of ``data_kind``; RMSE on a held-out draw of it.

    on_samples(count) is told how many of the samples + val_samples are generated so far."""
    if samples < 2 or epochs < 1 or batch_size < 1:
        raise ValueError("need samples >= 2, epochs >= 1 and batch size >= 1")
    start = time.perf_counter()
    torch.manual_seed(seed)

    def counted_from(offset: int) -> Callable[[int], None] | None:
        return None if on_samples is None else (lambda done: on_samples(offset + done))

    data = to_tensors(make_data(data_kind, samples, seed, workers, counted_from(0)))
    val_batch = make_data(data_kind, val_samples, seed + VALIDATION_SEED_OFFSET, workers,
                          counted_from(samples))
    val = to_tensors(val_batch)
    cfg = replace(cfg or ForceNetConfig(), norm=compute_normalisation(data))
    model = ForceNet(cfg)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    steps = epochs * max(1, (len(data) + batch_size - 1) // batch_size)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=lr, total_steps=steps)
    target = (data.force_N - cfg.norm.force_mean_N) / cfg.norm.force_std_N
    gen = torch.Generator().manual_seed(seed)
    losses = []
    for epoch in range(epochs):
        model.train()
        order = torch.randperm(len(data), generator=gen)
        total = 0.0
        for i in range(0, len(data), batch_size):
            idx = order[i:i + batch_size]
            b = data.rows(idx)
            z = model.mcu_forward(b.tactile, model.visual(b.image), b.proprio)
            loss = torch.mean((z - target[idx]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            total += float(loss.detach()) * len(idx)
        losses.append(total / len(data))
        if log:
            log(f"epoch {epoch + 1}/{epochs}: loss {losses[-1]:.4f}")
    return TrainResult(model=model, train_loss=losses, val_rmse_N=rmse_N(model, val),
                       val_per_task_rmse_N=per_task_rmse_N(model, val_batch),
                       seconds=time.perf_counter() - start, samples=samples, epochs=epochs,
                       seed=seed)


def save_checkpoint(model: ForceNet, out_dir: Path, training: dict | None = None) -> None:
    """Write ``weights.safetensors`` (the state_dict: tensors only, nothing that runs when
    loaded) and ``config.json`` (config + statistics)."""
    from safetensors.torch import save_file

    out_dir.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().clone().contiguous() for k, v in model.state_dict().items()}
    write_atomic(out_dir / WEIGHTS_FILE, lambda tmp: save_file(state, str(tmp)))
    doc = {"format": CHECKPOINT_FORMAT, "model": model.cfg.to_dict(),
           "training": training or {}}
    write_atomic(out_dir / CONFIG_FILE, json.dumps(doc, indent=2, sort_keys=True) + "\n")


def load_config(model_dir: Path) -> tuple[ForceNetConfig, dict]:
    """The model config and the whole JSON document of a checkpoint directory."""
    path = model_dir / CONFIG_FILE
    try:
        doc = json.loads(read_text_bounded(path))
    except FileNotFoundError:
        raise ValueError(f"{path}: no such checkpoint config (train one with "
                         f"`tfg train force-net --out {model_dir}`)") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    if doc.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"{path}: format {doc.get('format')!r}, expected "
                         f"{CHECKPOINT_FORMAT!r}")
    return ForceNetConfig.from_dict(doc["model"]), doc


def load_checkpoint(model_dir: Path) -> ForceNet:
    """Rebuild a :class:`ForceNet` from ``config.json`` + ``weights.safetensors``."""
    from safetensors import SafetensorError
    from safetensors.torch import load_file

    cfg, _ = load_config(model_dir)
    path = model_dir / WEIGHTS_FILE
    if not path.exists():
        raise ValueError(f"{path}: no such weights file")
    try:
        state = load_file(str(path), device="cpu")
    except SafetensorError as exc:
        raise ValueError(f"{path}: not a safetensors file ({exc})") from None
    model = ForceNet(cfg)
    model.load_state_dict(state)
    model.eval()
    return model
