# SPDX-License-Identifier: Apache-2.0
"""Post-training int8 quantization of the force network and its integer forward pass.

Scheme (the firmware's kernels, firmware/core/nn/nn_fixed.h): weights int8 per output
channel, zero point 0, [-127, 127];
activations int8 per tensor with scale/zero point from the calibrated range (always
containing 0, so real 0 is exact); bias int32 at s_in * s_w[c]; every rescale a
(multiplier, shift) from ``int8_ref.quantize_multiplier``; ReLU folded into act_min;
softmax from ``int8_ref.softmax_params`` with output scale 1/256, zero point -128.

Raw inputs are integers in firmware units and are quantized on the MCU with the same
requantize: q = clamp(requantize(raw - offset[c], m[c], shift[c]) + zp), per input
channel (tactile: pad0 now, pad1 now, pad0 change, pad1 change; proprio: width_um,
force_mN, velocity_um_s). Visual tokens arrive already int8: the host quantizes them
(:func:`quantize_tokens`). The force comes out as int8 and is turned into millinewtons
by one more requantize.

The quantized model (:class:`QModel`) is a plain JSON document of integers and a few
floats kept for reading: tensors (flat buffers; layers address slices of them, as the
C executor addresses the arena) and layers in execution order. :func:`int8_forward`
runs it with the ``int8_ref`` ops only.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from tfg.fileio import read_text_bounded, write_atomic
from tfg.nn import graph, int8_ref, synthetic
from tfg.nn.model import ForceNet, ForceNetConfig
from tfg.nn.train import WEIGHTS_FILE, Tensors, to_tensors

QMODEL_FILE = "quantized.json"
QMODEL_FORMAT = "tfg-force-net-int8/1"
CALIBRATION_SEED_OFFSET = 2_000_003
SOFTMAX_SCALE = 1.0 / 256.0
SOFTMAX_ZP = -128


@dataclass
class QModel:
    """A quantized network: see the module docstring; ``doc`` is the JSON document."""

    doc: dict = field(repr=False)

    @property
    def tensors(self) -> dict[str, dict]:
        """name -> {"shape", "size", "scale", "zero_point"}."""
        return self.doc["tensors"]

    @property
    def layers(self) -> list[dict]:
        """Layers in execution order."""
        return self.doc["layers"]

    @property
    def config(self) -> ForceNetConfig:
        """The float model's config."""
        return ForceNetConfig.from_dict(self.doc["config"])

    def to_json(self) -> str:
        """Canonical text (sorted keys, fixed indentation): export hashes this content."""
        return json.dumps(self.doc, indent=1, sort_keys=True) + "\n"

    def save(self, model_dir: Path) -> Path:
        """Write ``quantized.json`` into ``model_dir``."""
        path = model_dir / QMODEL_FILE
        return write_atomic(path, self.to_json())

    @classmethod
    def load(cls, model_dir: Path) -> QModel:
        """Read ``quantized.json`` (run ``tfg quantize`` first)."""
        path = model_dir / QMODEL_FILE
        try:
            doc = json.loads(read_text_bounded(path))
        except FileNotFoundError:
            raise ValueError(f"{path}: no quantized model (run `tfg quantize --model "
                             f"{model_dir}`)") from None
        except json.JSONDecodeError as exc:
            raise ValueError(f"{path}: not JSON ({exc})") from None
        if not isinstance(doc, dict):
            raise ValueError(f"{path}: a JSON {type(doc).__name__}, not a quantized model")
        if doc.get("format") != QMODEL_FORMAT:
            raise ValueError(f"{path}: format {doc.get('format')!r}, expected {QMODEL_FORMAT!r}")
        return cls(doc)


def file_sha256(path: Path) -> str:
    """Hex SHA-256 of a file (ties a quantized model to the checkpoint it came from)."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


# ---- ranges -> parameters ----

def act_qparams(lo: float, hi: float) -> tuple[float, int]:
    """(scale, zero point) of an int8 tensor covering [lo, hi] and 0."""
    lo, hi = min(float(lo), 0.0), max(float(hi), 0.0)
    if hi - lo < 1e-8:
        hi = lo + 1e-8
    scale = (hi - lo) / 255.0
    zp = int(np.clip(round(-128.0 - lo / scale), -128, 127))
    return scale, zp


def weight_qparams(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-output-channel symmetric int8: (int8 weights, scales [out])."""
    flat = w.reshape(w.shape[0], -1)
    scale = np.maximum(np.abs(flat).max(axis=1), 1e-12) / 127.0
    q = np.clip(np.rint(flat / scale[:, None]), -127, 127).astype(np.int64)
    return q.reshape(w.shape), scale


def _multipliers(real: np.ndarray) -> tuple[list[int], list[int]]:
    pairs = [int8_ref.quantize_multiplier(float(r)) for r in np.atleast_1d(real)]
    return [p[0] for p in pairs], [p[1] for p in pairs]


def calibrate(model: ForceNet, data: Tensors, batch: int = 256) -> dict[str, tuple[float, float]]:
    """(min, max) of every activation of :data:`graph.ACTIVATIONS` over ``data``."""
    ranges: dict[str, list[float]] = {}

    def observe(name: str, x: torch.Tensor) -> torch.Tensor:
        lo, hi = float(x.min()), float(x.max())
        old = ranges.get(name)
        ranges[name] = [lo, hi] if old is None else [min(old[0], lo), max(old[1], hi)]
        return x

    model.eval()
    with torch.no_grad():
        for i in range(0, len(data), batch):
            b = data.rows(slice(i, i + batch))
            graph.float_trace(model, b.tactile, model.visual(b.image), b.proprio, act=observe)
    return {k: (v[0], v[1]) for k, v in ranges.items()}


# ---- building the quantized graph ----

def _ref(tensor: str, shape: list[int], offset: int = 0) -> dict:
    return {"tensor": tensor, "offset": offset, "shape": shape}


def _input_params(offsets: tuple[int, ...], stds: tuple[float, ...], scale: float) -> dict:
    m, s = _multipliers(np.array([1.0 / (std * scale) for std in stds]))
    return {"offset": [int(o) for o in offsets], "multiplier": m, "shift": s}


def build_qmodel(model: ForceNet, ranges: dict[str, tuple[float, float]],
                 meta: dict | None = None) -> QModel:
    """The int8 graph of ``model`` for calibrated activation ``ranges``."""
    cfg = model.cfg
    w = {k: (wt.detach().double().numpy(), None if b is None else b.detach().double().numpy())
         for k, (wt, b) in graph.weights(model).items()}
    s1, s2 = cfg.tactile_grid
    n_t, n_v, d, h = cfg.tactile_tokens, cfg.visual_tokens, cfg.token_dim, cfg.hidden
    n = n_t + n_v
    shapes = {"tactile_in": [cfg.tactile_channels, cfg.taxels, cfg.taxels],
              "conv1": [cfg.conv1_channels, s1, s1], "tac_tokens": [d, n_t],
              "vis_tokens": [d, n_v], "scores": [n], "attn": [n], "pool_tactile": [d],
              "pool_visual": [d], "pooled": [d], "attn_out": [h], "proprio_in": [3],
              "proprio_emb": [h], "merge": [h], "hidden": [h], "force": [1]}
    tensors: dict[str, dict] = {}
    for name, shape in shapes.items():
        if name == "attn":
            scale, zp = SOFTMAX_SCALE, SOFTMAX_ZP
        else:
            scale, zp = act_qparams(*ranges[name])
        tensors[name] = {"shape": shape, "size": int(np.prod(shape)), "scale": scale,
                         "zero_point": zp}

    def sc(name: str) -> float:
        return tensors[name]["scale"]

    def zp(name: str) -> int:
        return tensors[name]["zero_point"]

    def act_min(name: str) -> int:
        return zp(name) if name in graph.RELU_OUTPUTS else -128

    layers: list[dict] = []

    def mac_layer(op: str, wname: str, src: dict, dst: dict, **extra: object) -> None:
        wt, b = w[wname]
        q, s_w = weight_qparams(wt)
        s_in, s_out = sc(src["tensor"]), sc(dst["tensor"])
        bias = np.zeros(wt.shape[0]) if b is None else b
        mult, shift = _multipliers(s_in * s_w / s_out)
        layers.append({"name": wname, "op": op, "inputs": [src], "output": dst,
                       "weights": q.tolist(), "weight_scale": s_w.tolist(),
                       "bias": [int(v) for v in np.rint(bias / (s_in * s_w))],
                       "multiplier": mult, "shift": shift, "input_zp": zp(src["tensor"]),
                       "output_zp": zp(dst["tensor"]), "act_min": act_min(dst["tensor"]),
                       "act_max": 127, **extra})

    conv = {"stride": [cfg.stride, cfg.stride], "padding": [cfg.padding, cfg.padding]}
    one = {"stride": [1, 1], "padding": [0, 0]}
    mac_layer("conv2d", "conv1", _ref("tactile_in", shapes["tactile_in"]),
              _ref("conv1", shapes["conv1"]), **conv)
    mac_layer("conv2d", "conv2", _ref("conv1", shapes["conv1"]),
              _ref("tac_tokens", [d, s2, s2]), **conv)
    mac_layer("conv2d", "score_tactile", _ref("tac_tokens", [d, 1, n_t]),
              _ref("scores", [1, 1, n_t]), **one)
    mac_layer("conv2d", "score_visual", _ref("vis_tokens", [d, 1, n_v]),
              _ref("scores", [1, 1, n_v], n_t), **one)
    sm_m, sm_s, diff_min = int8_ref.softmax_params(1.0, sc("scores"))
    layers.append({"name": "softmax", "op": "softmax", "inputs": [_ref("scores", [1, n])],
                   "output": _ref("attn", [1, n]), "input_multiplier": sm_m,
                   "input_left_shift": sm_s, "diff_min": diff_min})
    for name, tok, off, cnt in (("pool_tactile", "tac_tokens", 0, n_t),
                                ("pool_visual", "vis_tokens", n_t, n_v)):
        mult, shift = int8_ref.quantize_multiplier(sc("attn") * sc(tok) / sc(name))
        layers.append({"name": name, "op": "batch_matmul",
                       "inputs": [_ref("attn", [1, 1, cnt], off), _ref(tok, [1, d, cnt])],
                       "output": _ref(name, [1, 1, d]), "lhs_zp": zp("attn"),
                       "rhs_zp": zp(tok), "output_zp": zp(name), "multiplier": mult,
                       "shift": shift, "act_min": -128, "act_max": 127})

    def add_layer(name: str, a: str, b: str, size: int) -> None:
        p = int8_ref.add_params(sc(a), sc(b), sc(name))
        layers.append({"name": name, "op": "add",
                       "inputs": [_ref(a, [size]), _ref(b, [size])], "output": _ref(name, [size]),
                       "a_zp": zp(a), "b_zp": zp(b), "output_zp": zp(name), **p,
                       "act_min": act_min(name), "act_max": 127})

    add_layer("pooled", "pool_tactile", "pool_visual", d)
    mac_layer("fully_connected", "attn_out", _ref("pooled", [1, d]), _ref("attn_out", [1, h]))
    mac_layer("fully_connected", "proprio", _ref("proprio_in", [1, 3]),
              _ref("proprio_emb", [1, h]))
    add_layer("merge", "attn_out", "proprio_emb", h)
    mac_layer("fully_connected", "hidden", _ref("merge", [1, h]), _ref("hidden", [1, h]))
    mac_layer("fully_connected", "head", _ref("hidden", [1, h]), _ref("force", [1, 1]))

    norm = cfg.norm
    mn_m, mn_s = int8_ref.quantize_multiplier(sc("force") * 1000.0)
    doc = {
        "format": QMODEL_FORMAT,
        "config": cfg.to_dict(),
        "tensors": tensors,
        "inputs": {
            "tactile": {"tensor": "tactile_in",
                        **_input_params(norm.tactile_offset, norm.tactile_std,
                                        sc("tactile_in"))},
            "proprio": {"tensor": "proprio_in",
                        **_input_params(norm.proprio_offset, norm.proprio_std,
                                        sc("proprio_in"))},
            "visual": {"tensor": "vis_tokens"},
        },
        "layers": layers,
        "output": {"tensor": "force", "mN_multiplier": mn_m, "mN_shift": mn_s},
        "ranges": {k: [float(v[0]), float(v[1])] for k, v in sorted(ranges.items())},
        "meta": meta or {},
    }
    return QModel(doc)


# ---- integer forward pass ----

def quantize_tokens(qmodel: QModel, tokens: np.ndarray) -> np.ndarray:
    """Host side: float visual tokens [..][D][K] -> int8 with the model's scale/zero point."""
    t = qmodel.tensors[qmodel.doc["inputs"]["visual"]["tensor"]]
    q = np.rint(np.asarray(tokens, np.float64) / t["scale"]) + t["zero_point"]
    return np.clip(q, -128, 127).astype(np.int8)


def _quantize_input(raw: np.ndarray, spec: dict, zp: int) -> tuple[np.ndarray, int]:
    """MCU input quantization of raw integers [C][...] with per-channel constants."""
    raw = np.asarray(raw, np.int64)
    lead = (slice(None),) + (None,) * (raw.ndim - 1)
    acc = raw - np.asarray(spec["offset"], np.int64)[lead]
    acc = np.clip(acc, int8_ref.INT32_MIN, int8_ref.INT32_MAX)
    y = np.stack([int8_ref.requantize(acc[c], spec["multiplier"][c], spec["shift"][c])
                  for c in range(raw.shape[0])])
    q, count = int8_ref.clamp_count(y + zp, -128, 127)
    return q.astype(np.int8), count


def tactile_raw(now: np.ndarray, prev: np.ndarray) -> np.ndarray:
    """Raw tactile channels [4][16][16] int32: both pads now, then now - prev."""
    now = np.asarray(now, np.int32)
    return np.concatenate([now, now - np.asarray(prev, np.int32)], 0)


@dataclass
class Int8Result:
    """One integer inference: the int8 force, the force in mN, all buffers, clamp counts."""

    force_q: int
    force_mN: int
    buffers: dict[str, np.ndarray]
    input_clamped: int
    saturated: dict[str, int]


def _view(buffers: dict[str, np.ndarray], ref: dict) -> np.ndarray:
    size = int(np.prod(ref["shape"]))
    flat = buffers[ref["tensor"]]
    return flat[ref["offset"]: ref["offset"] + size].reshape(ref["shape"])


def _store(buffers: dict[str, np.ndarray], ref: dict, value: np.ndarray) -> None:
    size = int(np.prod(ref["shape"]))
    flat = value.astype(np.int8).reshape(-1)
    if flat.size != size:
        raise AssertionError(f"layer output {ref['tensor']}: {flat.size} values for {size}")
    buffers[ref["tensor"]][ref["offset"]: ref["offset"] + size] = flat


def run_layer(layer: dict, buffers: dict[str, np.ndarray], stats: dict | None = None) -> None:
    """Execute one layer of the graph on ``buffers`` with the int8_ref op it names."""
    op, src = layer["op"], [_view(buffers, r) for r in layer["inputs"]]
    if op in ("conv2d", "fully_connected"):
        args = (src[0], layer["input_zp"], np.asarray(layer["weights"]), layer["bias"],
                layer["output_zp"], layer["multiplier"], layer["shift"])
        if op == "conv2d":
            y = int8_ref.conv2d(*args, stride=layer["stride"], padding=layer["padding"],
                                act_min=layer["act_min"], act_max=layer["act_max"], stats=stats)
        else:
            y = int8_ref.fully_connected(*args, layer["act_min"], layer["act_max"], stats=stats)
    elif op == "softmax":
        y = int8_ref.softmax(src[0], layer["input_multiplier"], layer["input_left_shift"],
                             layer["diff_min"])
    elif op == "batch_matmul":
        y = int8_ref.batch_matmul(src[0], src[1], layer["lhs_zp"], layer["rhs_zp"],
                                  layer["output_zp"], layer["multiplier"], layer["shift"],
                                  layer["act_min"], layer["act_max"], stats=stats)
    elif op == "add":
        y = int8_ref.add(src[0], layer["a_zp"], src[1], layer["b_zp"], layer["a_multiplier"],
                         layer["a_shift"], layer["b_multiplier"], layer["b_shift"],
                         layer["output_zp"], layer["out_multiplier"], layer["out_shift"],
                         layer["left_shift"], layer["act_min"], layer["act_max"], stats=stats)
    else:
        raise ValueError(f"layer {layer['name']!r}: unknown op {op!r}")
    _store(buffers, layer["output"], y)


def int8_forward(qmodel: QModel, inputs: dict) -> Int8Result:
    """Integer inference of one sample, composed only of ``int8_ref`` ops.

    inputs: ``tactile_now``/``tactile_prev`` [2][16][16] counts, ``vis_tokens`` int8 [D][K]
    (from :func:`quantize_tokens`), ``proprio`` [3] (width_um, force_mN, velocity_um_s).
    """
    t, spec = qmodel.tensors, qmodel.doc["inputs"]
    buffers = {name: np.zeros(v["size"], np.int8) for name, v in t.items()}
    tac_name, pro_name = spec["tactile"]["tensor"], spec["proprio"]["tensor"]
    tac_q, c1 = _quantize_input(tactile_raw(inputs["tactile_now"], inputs["tactile_prev"]),
                                spec["tactile"], t[tac_name]["zero_point"])
    pro_q, c2 = _quantize_input(np.asarray(inputs["proprio"]), spec["proprio"],
                                t[pro_name]["zero_point"])
    buffers[tac_name][:] = tac_q.reshape(-1)
    buffers[pro_name][:] = pro_q.reshape(-1)
    vis = np.asarray(inputs["vis_tokens"])
    if not np.issubdtype(vis.dtype, np.integer) or vis.size != t[spec["visual"]["tensor"]]["size"]:
        raise ValueError(f"vis_tokens: expected {t[spec['visual']['tensor']]['size']} int8 "
                         f"values (got {vis.size} of {vis.dtype})")
    vis_q, c3 = int8_ref.clamp_count(vis.reshape(-1), -128, 127)
    buffers[spec["visual"]["tensor"]][:] = vis_q
    saturated: dict[str, int] = {}
    for layer in qmodel.layers:
        stats: dict[str, int] = {}
        run_layer(layer, buffers, stats)
        saturated[layer["name"]] = stats.get("sat_hi", 0)
    out = qmodel.doc["output"]
    force_t = t[out["tensor"]]
    q = int(buffers[out["tensor"]][0])
    mN = int(int8_ref.requantize(q - force_t["zero_point"], out["mN_multiplier"],
                                 out["mN_shift"]))
    return Int8Result(force_q=q, force_mN=mN, buffers=buffers, input_clamped=c1 + c2 + c3,
                      saturated=saturated)


def sample_inputs(qmodel: QModel, model: ForceNet, batch: synthetic.SyntheticBatch,
                  i: int) -> dict:
    """int8_forward inputs of sample ``i`` (visual tokens computed and quantized on the host)."""
    with torch.no_grad():
        tokens = model.visual(torch.from_numpy(batch.image[i:i + 1]))[0].numpy()
    return {"tactile_now": batch.tactile_now[i], "tactile_prev": batch.tactile_prev[i],
            "vis_tokens": quantize_tokens(qmodel, tokens), "proprio": batch.proprio[i]}


@dataclass(frozen=True)
class QuantReport:
    """Float vs int8 on held-out data [N]."""

    samples: int
    float_rmse_N: float  # float model vs label
    int8_rmse_N: float  # int8 model vs label
    int8_vs_float_rmse_N: float  # the quantization error
    int8_vs_float_max_N: float
    per_task_int8_vs_float_rmse_N: dict[str, float]
    input_clamped: int
    per_task_float_rmse_N: dict[str, float] = field(default_factory=dict)  # vs label
    per_task_int8_rmse_N: dict[str, float] = field(default_factory=dict)  # vs label


def evaluate(qmodel: QModel, model: ForceNet, batch: synthetic.SyntheticBatch) -> QuantReport:
    """Run float and int8 over ``batch``; RMS errors overall and per task."""
    data = to_tensors(batch)
    model.eval()
    with torch.no_grad():
        f_float = model(data.tactile, data.image, data.proprio).double().numpy()
    f_int = np.empty(len(batch))
    clamped = 0
    for i in range(len(batch)):
        r = int8_forward(qmodel, sample_inputs(qmodel, model, batch, i))
        f_int[i] = r.force_mN / 1000.0
        clamped += r.input_clamped
    label = batch.force_N.astype(np.float64)
    diff = f_int - f_float

    def per_task(err: np.ndarray) -> dict[str, float]:
        return {name: float(np.sqrt(np.mean(err[batch.task == k] ** 2)))
                for k, name in enumerate(synthetic.TASKS) if np.any(batch.task == k)}

    return QuantReport(samples=len(batch),
                       float_rmse_N=float(np.sqrt(np.mean((f_float - label) ** 2))),
                       int8_rmse_N=float(np.sqrt(np.mean((f_int - label) ** 2))),
                       int8_vs_float_rmse_N=float(np.sqrt(np.mean(diff**2))),
                       int8_vs_float_max_N=float(np.max(np.abs(diff))),
                       per_task_int8_vs_float_rmse_N=per_task(diff), input_clamped=clamped,
                       per_task_float_rmse_N=per_task(f_float - label),
                       per_task_int8_rmse_N=per_task(f_int - label))


def quantize_checkpoint(model: ForceNet, model_dir: Path | None, calib_samples: int = 1000,
                        seed: int = 0) -> QModel:
    """PTQ of ``model`` with a synthetic calibration draw (seed + CALIBRATION_SEED_OFFSET)."""
    calib_seed = seed + CALIBRATION_SEED_OFFSET
    data = to_tensors(synthetic.generate(calib_samples, calib_seed))
    meta: dict = {"calibration": {"samples": calib_samples, "seed": calib_seed,
                                  "data": "synthetic stand-in (tfg.nn.synthetic)"}}
    if model_dir is not None and (model_dir / WEIGHTS_FILE).exists():
        meta["weights_sha256"] = file_sha256(model_dir / WEIGHTS_FILE)
    return build_qmodel(model, calibrate(model, data), meta)
