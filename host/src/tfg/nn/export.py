# SPDX-License-Identifier: Apache-2.0
"""``tfg export``: quantized.json -> force_net_model.h/.c (+ MODEL_CARD.md).

The generated C is the layer table of ``firmware/core/nn/nn_net.h`` (schema
``TFG_NN_SCHEMA_VERSION``) wrapped in an ``nn_model_t`` (``firmware/core/nn/nn_model.h``):
weights, biases, multipliers, shifts, zero points, the softmax exp table, the raw-input
quantization constants, the arena layout and size, and the model hash (SHA-256 of the
canonical stream nn_model.h defines, truncated; :func:`model_hash` is its Python twin).
The header refuses, at build time, an nn_net.h / nn_model.h of another schema version.

Deterministic: the output is a pure function of quantized.json (integers and strings),
so ``--check`` regenerates in memory and compares bytes. quantized.json itself is tied
to the checkpoint by the SHA-256 of weights.safetensors it records.
"""

from __future__ import annotations

import hashlib
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tfg.fileio import read_text_bounded, write_atomic
from tfg.nn import int8_ref
from tfg.nn.model import ForceNetConfig, mac_count, total_macs
from tfg.nn.quantize import QMODEL_FILE, QModel, file_sha256
from tfg.nn.train import WEIGHTS_FILE

TFG_NN_SCHEMA_VERSION = 1
"""nn_net.h layer-table layout the generated tables target (NN_NET_SCHEMA_VERSION)."""
TFG_NN_MODEL_SCHEMA_VERSION = 1
"""nn_model.h layout and hash stream (NN_MODEL_SCHEMA_VERSION)."""
HASH_BYTES = 16
NAME = "force_net"
HEADER = f"{NAME}_model.h"
SOURCE = f"{NAME}_model.c"
CARD = "MODEL_CARD.md"
OP_CODES = {"fully_connected": 1, "conv2d": 2, "batch_matmul": 3, "softmax": 4, "add": 5,
            "transpose": 6}
C_STRUCT = {"fully_connected": ("nn_fc_t", "fc"), "conv2d": ("nn_conv_t", "conv"),
            "batch_matmul": ("nn_bmm_t", "bmm"), "softmax": ("nn_softmax_t", "softmax"),
            "add": ("nn_add_t", "add")}
INPUT_ORDER = ("tactile", "visual", "proprio")
"""Network inputs in arena order (one contiguous input region, as nn_net.h wants)."""
# Cortex-M4 (AAPCS) sizes of the generated tables, for the flash estimate.
_STRUCT_BYTES = {"nn_fc_t": 40, "nn_conv_t": 48, "nn_bmm_t": 36, "nn_softmax_t": 12,
                 "nn_add_t": 40, "nn_layer_t": 20, "nn_net_t": 32, "nn_input_t": 24,
                 "nn_model_t": 44}


@dataclass
class CArray:
    """A const array of the generated source."""

    name: str
    ctype: str  # int8_t or int32_t
    values: list[int]

    @property
    def nbytes(self) -> int:
        return len(self.values) * (1 if self.ctype == "int8_t" else 4)


@dataclass
class CLayer:
    """One nn_layer_t and its parameter struct (fields in nn_kernels.h order)."""

    name: str
    op: str
    in_off: int
    in2_off: int
    out_off: int
    fields: list[tuple[str, int | str]]  # scalar, or the name of a CArray
    arrays: list[CArray] = field(default_factory=list)


@dataclass
class CInput:
    """One nn_input_t."""

    name: str
    off: int
    channels: int
    channel_size: int
    zp: int
    offset: list[int] | None
    multiplier: list[int] | None
    shift: list[int] | None


@dataclass
class CModel:
    """Everything the generated C contains, in the form both emitters and the hash use."""

    layers: list[CLayer]
    inputs: list[CInput]
    arena_bytes: int
    input_off: int
    input_bytes: int
    output_off: int
    output_bytes: int
    output: tuple[int, int, int]  # zp, multiplier, shift
    offsets: dict[str, int]  # tensor -> arena offset
    qmodel: QModel


# ---- arena layout ----

def plan_arena(qmodel: QModel) -> tuple[dict[str, int], int]:
    """Arena offset of every tensor and the arena size.

    The inputs sit first, contiguous, in :data:`INPUT_ORDER`; every other tensor gets the
    lowest offset free of all tensors alive at the same time (alive from the first layer
    writing it to the last layer reading it; the output lives to the end).
    """
    t = qmodel.tensors
    inputs = [qmodel.doc["inputs"][k]["tensor"] for k in INPUT_ORDER]
    n_layers = len(qmodel.layers)
    first: dict[str, int] = {name: -1 for name in inputs}
    last: dict[str, int] = {name: -1 for name in inputs}
    for i, layer in enumerate(qmodel.layers):
        out = layer["output"]["tensor"]
        first.setdefault(out, i)
        last[out] = max(last.get(out, i), i)
        for ref in layer["inputs"]:
            last[ref["tensor"]] = max(last.get(ref["tensor"], i), i)
    last[qmodel.doc["output"]["tensor"]] = n_layers
    offsets: dict[str, int] = {}
    pos = 0
    for name in inputs:
        offsets[name] = pos
        pos += t[name]["size"]
    for name in sorted((n for n in first if n not in offsets), key=lambda n: (first[n], n)):
        busy = sorted((offsets[o], offsets[o] + t[o]["size"]) for o in offsets
                      if first[o] <= last[name] and first[name] <= last[o])
        cand = 0
        for lo, hi in busy:
            if cand + t[name]["size"] <= lo:
                break
            cand = max(cand, hi)
        offsets[name] = cand
    arena = max(offsets[n] + t[n]["size"] for n in offsets)
    return offsets, (arena + 3) // 4 * 4


# ---- qmodel -> C model ----

def _flat(values: object) -> list[int]:
    return [int(v) for v in np.asarray(values, dtype=np.int64).reshape(-1)]


def _mac_arrays(prefix: str, layer: dict) -> list[CArray]:
    return [CArray(f"k_{prefix}_weights", "int8_t", _flat(layer["weights"])),
            CArray(f"k_{prefix}_bias", "int32_t", _flat(layer["bias"])),
            CArray(f"k_{prefix}_multiplier", "int32_t", _flat(layer["multiplier"])),
            CArray(f"k_{prefix}_shift", "int8_t", _flat(layer["shift"]))]


def _c_layer(layer: dict, offsets: dict[str, int]) -> CLayer:
    op, name = layer["op"], layer["name"]

    def off(ref: dict) -> int:
        return offsets[ref["tensor"]] + ref["offset"]

    ins = layer["inputs"]
    in2 = off(ins[1]) if len(ins) > 1 else 0
    out = layer["output"]
    arrays: list[CArray] = []
    if op == "conv2d":
        c, h, w = ins[0]["shape"]
        o, _, kh, kw = np.asarray(layer["weights"]).shape
        arrays = _mac_arrays(name, layer)
        fields = [("in_c", c), ("in_h", h), ("in_w", w), ("out_c", o), ("k_h", kh),
                  ("k_w", kw), ("stride_h", layer["stride"][0]), ("stride_w", layer["stride"][1]),
                  ("pad_h", layer["padding"][0]), ("pad_w", layer["padding"][1]),
                  ("in_zp", layer["input_zp"]), ("out_zp", layer["output_zp"]),
                  ("act_min", layer["act_min"]), ("act_max", layer["act_max"]),
                  ("weights", arrays[0].name), ("bias", arrays[1].name),
                  ("multiplier", arrays[2].name), ("shift", arrays[3].name)]
    elif op == "fully_connected":
        batch, n_in = ins[0]["shape"]
        n_out = len(layer["bias"])
        arrays = _mac_arrays(name, layer)
        fields = [("batch", batch), ("in_features", n_in), ("out_features", n_out),
                  ("in_zp", layer["input_zp"]), ("out_zp", layer["output_zp"]),
                  ("act_min", layer["act_min"]), ("act_max", layer["act_max"]),
                  ("weights", arrays[0].name), ("bias", arrays[1].name),
                  ("multiplier", arrays[2].name), ("shift", arrays[3].name)]
    elif op == "batch_matmul":
        b, m, k = ins[0]["shape"]
        n = ins[1]["shape"][1]
        fields = [("batch", b), ("m", m), ("n", n), ("k", k), ("lhs_zp", layer["lhs_zp"]),
                  ("rhs_zp", layer["rhs_zp"]), ("out_zp", layer["output_zp"]),
                  ("act_min", layer["act_min"]), ("act_max", layer["act_max"]),
                  ("multiplier", layer["multiplier"]), ("shift", layer["shift"])]
    elif op == "softmax":
        rows, cols = ins[0]["shape"]
        table = int8_ref.softmax_exp_table(layer["input_multiplier"], layer["input_left_shift"])
        arrays = [CArray(f"k_{name}_exp", "int32_t", _flat(table))]
        fields = [("rows", rows), ("cols", cols), ("diff_min", layer["diff_min"]),
                  ("exp_table", arrays[0].name)]
    elif op == "add":
        fields = [("size", int(np.prod(ins[0]["shape"]))), ("a_zp", layer["a_zp"]),
                  ("b_zp", layer["b_zp"]), ("out_zp", layer["output_zp"]),
                  ("a_multiplier", layer["a_multiplier"]),
                  ("b_multiplier", layer["b_multiplier"]),
                  ("out_multiplier", layer["out_multiplier"]), ("a_shift", layer["a_shift"]),
                  ("b_shift", layer["b_shift"]), ("out_shift", layer["out_shift"]),
                  ("left_shift", layer["left_shift"]), ("act_min", layer["act_min"]),
                  ("act_max", layer["act_max"])]
    else:
        raise ValueError(f"layer {name!r}: op {op!r} has no C export")
    return CLayer(name, op, off(ins[0]), in2, off(out), fields, arrays)


def build_cmodel(qmodel: QModel) -> CModel:
    """Lay out the arena and translate every layer and input into C form."""
    offsets, arena = plan_arena(qmodel)
    t, spec = qmodel.tensors, qmodel.doc["inputs"]
    inputs = []
    for key in INPUT_ORDER:
        name = spec[key]["tensor"]
        shape = t[name]["shape"]
        channels = shape[0]
        per = int(np.prod(shape[1:])) if len(shape) > 1 else 1
        pre = "offset" not in spec[key]
        inputs.append(CInput(key, offsets[name], channels, per, t[name]["zero_point"],
                             None if pre else _flat(spec[key]["offset"]),
                             None if pre else _flat(spec[key]["multiplier"]),
                             None if pre else _flat(spec[key]["shift"])))
    first = spec[INPUT_ORDER[0]]["tensor"]
    input_bytes = sum(t[spec[k]["tensor"]]["size"] for k in INPUT_ORDER)
    out = qmodel.doc["output"]
    return CModel(layers=[_c_layer(layer, offsets) for layer in qmodel.layers], inputs=inputs,
                  arena_bytes=arena, input_off=offsets[first], input_bytes=input_bytes,
                  output_off=offsets[out["tensor"]], output_bytes=t[out["tensor"]]["size"],
                  output=(t[out["tensor"]]["zero_point"], out["mN_multiplier"], out["mN_shift"]),
                  offsets=offsets, qmodel=qmodel)


# ---- model hash (the stream of nn_model.h) ----

def _word(v: int) -> bytes:
    return struct.pack("<I", int(v) & 0xFFFFFFFF)


def _array(values: list[int] | None, ctype: str) -> bytes:
    if values is None:
        return _word(0)
    if ctype == "int8_t":
        return _word(1) + bytes(int(v) & 0xFF for v in values)
    return _word(1) + b"".join(_word(v) for v in values)


def hash_stream(cm: CModel) -> bytes:
    """The canonical byte stream nn_model_hash() digests (see nn_model.h)."""
    parts = [_word(TFG_NN_MODEL_SCHEMA_VERSION), _word(TFG_NN_SCHEMA_VERSION),
             _word(len(cm.layers)), _word(cm.arena_bytes), _word(cm.input_off),
             _word(cm.input_bytes), _word(cm.output_off), _word(cm.output_bytes)]
    for layer in cm.layers:
        parts += [_word(OP_CODES[layer.op]), _word(layer.in_off), _word(layer.in2_off),
                  _word(layer.out_off)]
        arrays = {a.name: a for a in layer.arrays}
        for _, value in layer.fields:
            if isinstance(value, str):
                parts.append(_array(arrays[value].values, arrays[value].ctype))
            else:
                parts.append(_word(value))
    parts.append(_word(len(cm.inputs)))
    for inp in cm.inputs:
        parts += [_word(inp.off), _word(inp.channels), _word(inp.channel_size), _word(inp.zp),
                  _array(inp.offset, "int32_t"), _array(inp.multiplier, "int32_t"),
                  _array(inp.shift, "int8_t")]
    parts += [_word(v) for v in cm.output]
    return b"".join(parts)


def model_hash(cm: CModel) -> bytes:
    """SHA-256 of :func:`hash_stream`, truncated to HASH_BYTES."""
    return hashlib.sha256(hash_stream(cm)).digest()[:HASH_BYTES]


# ---- C text ----

def _c_int(v: int) -> str:
    return "(-2147483647 - 1)" if v == int8_ref.INT32_MIN else str(int(v))


def _c_array(a: CArray) -> list[str]:
    lines = [f"static const {a.ctype} {a.name}[{len(a.values)}] = {{"]
    per_line = 16 if a.ctype == "int8_t" else 8
    for i in range(0, len(a.values), per_line):
        lines.append("    " + ", ".join(_c_int(v) for v in a.values[i:i + per_line]) + ",")
    lines.append("};")
    return lines


def _c_struct(ctype: str, name: str, fields: list[tuple[str, int | str]]) -> list[str]:
    lines = [f"static const {ctype} {name} = {{"]
    for key, value in fields:
        lines.append(f"    .{key} = {value if isinstance(value, str) else _c_int(value)},")
    lines.append("};")
    return lines


def _provenance(qmodel: QModel) -> list[str]:
    meta = qmodel.doc.get("meta", {})
    sha = meta.get("weights_sha256", "unknown")
    # quantize calibrates on the data set the checkpoint was trained on: name that one.
    data = str(meta.get("calibration", {}).get("data", "unknown"))
    what = ("a SYNTHETIC stand-in, not demonstrations" if "synthetic" in data
            else "simulated, not real recordings" if "hil_sim" in data else "see MODEL_CARD.md")
    return [f"// GENERATED by `tfg export` from {QMODEL_FILE}: do not edit.",
            f"// Checkpoint {WEIGHTS_FILE} SHA-256 {sha}.",
            f"// Training data: {data} ({what})."]


def header_text(cm: CModel) -> str:
    """force_net_model.h."""
    cfg = cm.qmodel.config
    vis = cm.qmodel.tensors[cm.qmodel.doc["inputs"]["visual"]["tensor"]]
    digest = model_hash(cm)
    guard = f"{NAME.upper()}_MODEL_H"
    p = NAME.upper()
    lines = ["// SPDX-License-Identifier: Apache-2.0", *_provenance(cm.qmodel),
             "// The RETAF force adaptation network for the executor of nn_net.h: raw inputs",
             "// go in with nn_model_set_input (tactile: both pads now, then now minus the",
             f"// frame {cfg.history_ms} ms earlier, counts [4][16][16]; visual: int8 tokens "
             "[D][K]",
             "// quantized by the host; proprio: width_um, force_mN, velocity_um_s), nn_net_run,",
             "// and nn_model_output gives the target grip force in mN.",
             f"#ifndef {guard}", f"#define {guard}", "", '#include "nn/nn_model.h"', "",
             "/// Layer-table schema (nn_net.h NN_NET_SCHEMA_VERSION) these tables were made for.",
             f"#define TFG_NN_SCHEMA_VERSION {TFG_NN_SCHEMA_VERSION}u",
             "/// nn_model.h layout and hash stream (NN_MODEL_SCHEMA_VERSION) they were made for.",
             f"#define TFG_NN_MODEL_SCHEMA_VERSION {TFG_NN_MODEL_SCHEMA_VERSION}u",
             "#if TFG_NN_SCHEMA_VERSION != NN_NET_SCHEMA_VERSION",
             f'#error "{HEADER} was generated for another nn_net.h schema version: '
             'regenerate it with tfg export"',
             "#endif",
             "#if TFG_NN_MODEL_SCHEMA_VERSION != NN_MODEL_SCHEMA_VERSION",
             f'#error "{HEADER} was generated for another nn_model.h schema version: '
             'regenerate it with tfg export"',
             "#endif", "",
             "/// Arena the network needs (bytes): static int8_t arena[...] in the firmware.",
             f"#define {p}_ARENA_BYTES {cm.arena_bytes}u",
             "/// Multiply-accumulates per inference (count).",
             f"#define {p}_MACS {total_macs(cfg)}u",
             "/// Model hash (SHA-256 of the nn_model.h stream, truncated), as hex text.",
             f'#define {p}_MODEL_HASH_HEX "{digest.hex()}"',
             "/// First 4 hash bytes as a little-endian word, for compact reports.",
             f"#define {p}_MODEL_HASH_U32 0x{int.from_bytes(digest[:4], 'little'):08x}u",
             "/// Input indices for nn_model_set_input.",
             f"#define {p}_INPUT_TACTILE 0u", f"#define {p}_INPUT_VISUAL 1u",
             f"#define {p}_INPUT_PROPRIO 2u",
             "/// Tactile input: channels (pad0, pad1 now; pad0, pad1 change) x taxels (count).",
             f"#define {p}_TACTILE_CHANNELS {cfg.tactile_channels}u",
             f"#define {p}_TACTILE_TAXELS {cfg.taxels * cfg.taxels}u",
             "/// Age of the older tactile frame (ms).",
             f"#define {p}_HISTORY_MS {cfg.history_ms}u",
             "/// Visual tokens [TOKEN_DIM][VISUAL_TOKENS], streamed by the host as int8.",
             f"#define {p}_TOKEN_DIM {cfg.token_dim}u",
             f"#define {p}_VISUAL_TOKENS {cfg.visual_tokens}u",
             "/// Host-side token quantization: q = clamp(round(t / SCALE) + ZP) (float units).",
             f"#define {p}_VISUAL_SCALE {vis['scale']!r}",
             f"#define {p}_VISUAL_ZP ({vis['zero_point']})", "",
             "/// The model: layer table, input constants, output scaling to mN, hash.",
             f"extern const nn_model_t g_{NAME}_model;", "", "#endif", ""]
    return "\n".join(lines)


def source_text(cm: CModel) -> str:
    """force_net_model.c."""
    lines = ["// SPDX-License-Identifier: Apache-2.0", *_provenance(cm.qmodel),
             f'#include "{HEADER}"', "", "#include <stddef.h>", ""]
    layer_lines = [f"static const nn_layer_t k_layers[{len(cm.layers)}] = {{"]
    for layer in cm.layers:
        for a in layer.arrays:
            lines += _c_array(a)
        ctype, member = C_STRUCT[layer.op]
        lines += _c_struct(ctype, f"k_{layer.name}", layer.fields) + [""]
        layer_lines.append(
            f"    {{.op = {OP_CODES[layer.op]}u, .in_off = {layer.in_off}u, "
            f".in2_off = {layer.in2_off}u, .out_off = {layer.out_off}u, "
            f".p.{member} = &k_{layer.name}}}, // {layer.name}")
    lines += layer_lines + ["};", ""]
    lines += _c_struct("nn_net_t", "k_net", [
        ("schema_version", "TFG_NN_SCHEMA_VERSION"), ("n_layers", len(cm.layers)),
        ("layers", "k_layers"), ("arena_bytes", cm.arena_bytes), ("input_off", cm.input_off),
        ("input_bytes", cm.input_bytes), ("output_off", cm.output_off),
        ("output_bytes", cm.output_bytes)]) + [""]
    in_lines = [f"static const nn_input_t k_inputs[{len(cm.inputs)}] = {{"]
    for inp in cm.inputs:
        refs = []
        for key, ctype, values in (("offset", "int32_t", inp.offset),
                                   ("multiplier", "int32_t", inp.multiplier),
                                   ("shift", "int8_t", inp.shift)):
            if values is None:
                refs.append(f".{key} = NULL")
            else:
                arr = CArray(f"k_input_{inp.name}_{key}", ctype, values)
                lines += _c_array(arr)
                refs.append(f".{key} = {arr.name}")
        in_lines.append(f"    {{.off = {inp.off}u, .channels = {inp.channels}u, "
                        f".channel_size = {inp.channel_size}u, .zp = {inp.zp}, "
                        + ", ".join(refs) + f"}}, // {inp.name}")
    lines += [""] + in_lines + ["};", ""]
    digest = model_hash(cm)
    zp, mult, shift = cm.output
    lines += [f"const nn_model_t g_{NAME}_model = {{",
              "    .schema_version = TFG_NN_MODEL_SCHEMA_VERSION,", "    .net = &k_net,",
              f"    .n_inputs = {len(cm.inputs)}u,", "    .inputs = k_inputs,",
              f"    .output = {{.zp = {zp}, .multiplier = {mult}, .shift = {shift}}},",
              "    .hash = {" + ", ".join(f"0x{b:02x}u" for b in digest) + "},", "};", ""]
    return "\n".join(lines)


# ---- sizes and the model card ----

def flash_bytes(cm: CModel) -> dict[str, int]:
    """Const data of the generated source: arrays exactly, tables at Cortex-M4 sizes."""
    arrays = sum(a.nbytes for layer in cm.layers for a in layer.arrays)
    arrays += sum(4 * len(i.offset) + 4 * len(i.multiplier) + len(i.shift)
                  for i in cm.inputs if i.offset is not None)
    tables = sum(_STRUCT_BYTES[C_STRUCT[layer.op][0]] for layer in cm.layers)
    tables += _STRUCT_BYTES["nn_layer_t"] * len(cm.layers) + _STRUCT_BYTES["nn_net_t"]
    tables += _STRUCT_BYTES["nn_input_t"] * len(cm.inputs) + _STRUCT_BYTES["nn_model_t"]
    return {"arrays": arrays, "tables": tables, "total": arrays + tables}


MCU_BENCH_FILE = "mcu_bench.json"
"""What ``tfg bench nn --model`` measured for the model (written there, read by the card)."""

_DATA_SYNTHETIC = """\
**Synthetic stand-in** (`tfg.nn.synthetic`), NOT demonstrations: procedurally generated
grasp instants of the paper's five tasks (force windows: tofu 2-5 N, chip 0.6-1.2 N,
cherry tomato 0.5-7 N, dropper 0.8-3 N, vine tomato 2-5 N), tactile pressure blobs
with slip as a shifted blob, a 3x32x32 wrist image with a colour/shape cue, and the
commanded force off the label. Its errors say that the pipeline works, not that the
network grips real objects. Replace with hil_sim demonstrations, then teleop recordings."""

_DATA_SIM = """**hil_sim demonstrations** (`hil_sim.datasets.force_demos`): simulated grasps, not
recordings of a real gripper. Each trial draws one object of the five tasks (tofu, chip,
cherry tomato, dropper, vine tomato) from the catalogue's ranges (`hil_sim.plant.catalog`)
and runs it in the gripper plant and the tactile pad model, without firmware: the fingers
close at a base command (the expert's resting force times a log-normal error, so some
grasps are too light and some too hard), the object is lifted (the vine pulled away from),
the base command changes once, and in most trials a pull along the pads ramps past what
friction holds, so the object slips part way. Samples are 10 ms control instants (every
slipping one kept). Inputs are what the firmware would have: both pads' processed frames
now and 20 ms earlier (crosstalk and baseline removed, ADC noise added), a rendered
3x32x32 wrist view, and (width, base command, closing speed).

Label: the force a scripted expert that sees the plant's true state would command
(`force_demos.expert_force_N`). It starts in the middle of the object's force window; it
is raised to 1.3 x the squeeze friction needs for the load the expert expects (weight,
lift, stem tension), or to 1.5 x the squeeze for the whole load when the object slid in
the last 20 ms; it is capped where the squeeze would deform the object to 70 % of its
deformation (or break-strain) limit and at 80 % of its break force; and it stays within
[0.45 N, top of the window]. The errors below say how closely the network follows that
expert on simulated objects it did not see, not how it grips real ones: teleoperation
recordings come next."""


def _data_text(training: dict) -> str:
    """The card's data section, for the data set config.json says the model was trained on."""
    kind = training.get("data_kind", "synthetic")
    if kind == "sim":
        return _DATA_SIM
    if kind == "synthetic":
        return _DATA_SYNTHETIC
    return f"Data set `{kind}` ({training.get('data', 'no description in config.json')})."


def _eval_rows(ev: dict) -> str:
    """Per-task held-out RMS errors [N]: float vs label, int8 vs label, int8 vs float."""
    keys = ("per_task_float_rmse_N", "per_task_int8_rmse_N", "per_task_int8_vs_float_rmse_N")
    tasks = sorted({t for k in keys for t in ev.get(k, {})})
    rows = ["| task | float vs label | int8 vs label | int8 vs float |", "|---|---|---|---|"]
    for t in tasks:
        cells = [f"{ev[k][t]:.3f}" if t in ev.get(k, {}) else "-" for k in keys]
        rows.append(f"| {t} | " + " | ".join(cells) + " |")
    rows.append(f"| **all** | {ev.get('float_rmse_N', '?')} | {ev.get('int8_rmse_N', '?')} | "
                f"{ev.get('int8_vs_float_rmse_N', '?')} (max {ev.get('int8_vs_float_max_N', '?')})"
                " |")
    return "\n".join(rows)


def load_mcu_bench(model_dir: Path) -> dict | None:
    """The recorded ``tfg bench nn --model`` figures of ``model_dir``, or None."""
    import json

    path = model_dir / MCU_BENCH_FILE
    try:
        return json.loads(read_text_bounded(path))
    except FileNotFoundError:
        return None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc}); rerun `tfg bench nn --model`") from None


def _mcu_text(cm: CModel, model_dir: Path) -> str:
    """The card's MCU cost lines: only figures a bench run of this very model produced."""
    rec = load_mcu_bench(model_dir)
    digest = model_hash(cm).hex()
    if rec is None or rec.get("model_hash") != digest:
        why = "none recorded" if rec is None else f"the record is of model {rec.get('model_hash')}"
        return (f"Not measured for this model ({why}): build the STM32 bench image and run "
                f"`tfg bench nn --model` (writes {MCU_BENCH_FILE}), then `tfg export`.")
    simd, c = rec["simd"], rec["c"]
    return (f"Measured by `{rec['command']}` on {rec['date']} ({rec['machine']}): per whole "
            f"inference (raw inputs quantized + network + output in mN), worst of "
            f"{simd['runs']} inputs:\n\n"
            f"- SIMD path (shipped): {simd['instr']:,} instructions -> ~{simd['est_cycles']:,} "
            f"cycles = **~{simd['est_ms']:.3f} ms** at 168 MHz (estimate; floor "
            f"{simd['floor_ms']:.3f} ms at 1 cycle/instruction);\n"
            f"- plain C path: {c['instr']:,} instructions -> ~{c['est_ms']:.3f} ms;\n"
            f"- {rec['macs']:,} MACs; arena {rec['arena_static_bytes']:,} B static; model data "
            f"{rec['model_flash_bytes']:,} B + kernel/executor code {rec['kernel_code_bytes']:,} B "
            f"of flash (from the image's map); C and SIMD bit-exact on the M4: "
            f"{'yes' if rec['bit_exact'] else 'NO'}.\n\n"
            f"Cycles are {rec['cycle_model']}, not a board measurement.")


def card_text(cm: CModel, model_dir: Path) -> str:
    """MODEL_CARD.md: data, training command, errors, MACs, MCU cost, arena, flash."""
    from tfg.nn.train import load_config

    cfg: ForceNetConfig = cm.qmodel.config
    _, doc = load_config(model_dir)
    training = doc.get("training", {})
    meta = cm.qmodel.doc.get("meta", {})
    ev = meta.get("evaluation", {})
    flash = flash_bytes(cm)
    rows = "\n".join(f"| {c.name} | {c.op} | {c.macs:,} | {c.elements:,} |" for c in mac_count(cfg))
    eval_data = meta.get("evaluation_data", "?")
    pad = f" pad {cfg.padding}" if cfg.padding else ""
    conv = f"{cfg.kernel}x{cfg.kernel}/{cfg.stride}{pad}"
    return f"""# force_net: RETAF force adaptation network (int8, on the MCU)

GENERATED by `tfg export` (regenerate, do not edit). Model hash `{model_hash(cm).hex()}`,
schema {TFG_NN_SCHEMA_VERSION} (nn_net.h) / {TFG_NN_MODEL_SCHEMA_VERSION} (nn_model.h).

## Data

{_data_text(training)}

## Training

`{training.get("command", "unknown")}`

{training.get("samples", "?")} samples, {training.get("epochs", "?")} epochs, seed
{training.get("seed", "?")}; MSE on the demonstrated force; final train loss
{training.get("final_train_loss", "?")} (normalised); held-out float RMSE
{training.get("val_rmse_N", "?")} N. QAT: {training.get("qat", "none (PTQ only)")}.

## Held-out evaluation ({ev.get("samples", "?")} samples of {eval_data}, seed {ev.get("seed", "?")})

RMS force error [N], `tfg quantize` (int8 = the integer reference the C is bit-exact to):

{_eval_rows(ev)}

Quantization target: int8 vs float <= 0.45 N (1 % of 45 N full scale), overall and per task.
Calibration: {meta.get("calibration", {})}.

## Network ({total_macs(cfg):,} MACs per inference on the MCU; budget 100,000)

Tactile 4x16x16 (both pads now + change over {cfg.history_ms} ms) -> conv {conv}
{cfg.conv1_channels} ch -> conv {conv} {cfg.token_dim} ch = {cfg.tactile_tokens} tactile tokens;
{cfg.visual_tokens} visual tokens [{cfg.token_dim}] from the host encoder; one joint-attention
layer with a single learned query (query/key and value/output projections folded
exactly); + proprio embedding; ReLU; FC {cfg.hidden}; FC 1 -> force [N] (int8) -> mN.

| layer | op | MACs | element ops |
|---|---|---|---|
{rows}

## MCU cost (STM32F405, Cortex-M4 at 168 MHz)

{_mcu_text(cm, model_dir)}

## Footprint

- Arena: {cm.arena_bytes} bytes (tensors reuse memory by lifetime; inputs first, contiguous).
- Flash (const data): {flash["arrays"]} bytes of arrays + ~{flash["tables"]} bytes of tables
  and parameter structs (Cortex-M4 sizes) = ~{flash["total"]} bytes.
"""


def render(model_dir: Path) -> dict[str, str]:
    """File name -> generated text for the model in ``model_dir``."""
    qmodel = QModel.load(model_dir)
    try:
        cm = build_cmodel(qmodel)
    except (TypeError, KeyError, IndexError, AttributeError) as exc:
        # A hand-edited or damaged file: a field of the wrong type or missing.
        raise ValueError(f"{model_dir / QMODEL_FILE}: malformed quantized model "
                         f"({type(exc).__name__}: {exc})") from None
    return {HEADER: header_text(cm), SOURCE: source_text(cm), CARD: card_text(cm, model_dir)}


def _check_checkpoint_link(model_dir: Path) -> list[str]:
    """quantized.json must come from the weights beside it."""
    weights = model_dir / WEIGHTS_FILE
    recorded = QModel.load(model_dir).doc.get("meta", {}).get("weights_sha256")
    if weights.exists() and recorded and recorded != file_sha256(weights):
        return [f"{model_dir / QMODEL_FILE} (made from other weights than {WEIGHTS_FILE}: "
                "run tfg quantize)"]
    return []


def export(model_dir: Path, out_dir: Path) -> list[Path]:
    """Write the generated files into ``out_dir``; returns their paths."""
    stale = _check_checkpoint_link(model_dir)
    if stale:
        raise ValueError(f"{stale[0]}")
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in render(model_dir).items():
        path = out_dir / name
        written.append(write_atomic(path, text))
    return written


def check(model_dir: Path, out_dir: Path) -> list[str]:
    """Names of generated files that are missing or differ from a fresh export."""
    stale = _check_checkpoint_link(model_dir)
    for name, text in render(model_dir).items():
        path = out_dir / name
        if not path.exists() or path.read_text() != text:
            stale.append(str(path))
    return stale
