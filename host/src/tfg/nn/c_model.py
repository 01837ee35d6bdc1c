# SPDX-License-Identifier: Apache-2.0
"""The exported force network as the firmware runs it: the C executor via ctypes.

Loads ``libtfg_force_net.so`` (models/CMakeLists.txt, host port: the generated model,
the kernels and executor of firmware/core/nn, nn_model_*), by default from
``build/host-lib/models`` under the repository root (``make build``), or from
``$TFG_FORCE_NET_LIB``. Used by the whole-network cross-check against
:func:`tfg.nn.quantize.int8_forward`.
"""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np

from tfg.host_build import find_built

LIB_ENV = "TFG_FORCE_NET_LIB"
_LIB_REL = "build/host-lib/models/libtfg_force_net.so"
NN_PATH_AUTO, NN_PATH_C, NN_PATH_SIMD = 0, 1, 2


class ModelNotBuilt(RuntimeError):
    """The shared library is missing: build the firmware first."""


def find_library() -> Path:
    """$TFG_FORCE_NET_LIB, else build/host-lib/models/libtfg_force_net.so in the repository."""
    found = find_built(_LIB_REL, LIB_ENV)
    if found is None:
        raise ModelNotBuilt(f"{_LIB_REL} not found: run `make build` (or set {LIB_ENV})")
    return found


class _ModelHead(ctypes.Structure):
    # Leading members of nn_model_t (nn_model.h); enough to reach the net.
    _fields_ = [("schema_version", ctypes.c_uint32), ("net", ctypes.c_void_p)]


class CForceNet:
    """ctypes view of ``g_force_net_model`` and the executor entry points."""

    def __init__(self, path: Path | None = None) -> None:
        self.lib = ctypes.CDLL(str(path or find_library()))
        i8p, i32p = ctypes.POINTER(ctypes.c_int8), ctypes.POINTER(ctypes.c_int32)
        vp, u32 = ctypes.c_void_p, ctypes.c_uint32
        sigs = {
            "nn_model_verify": (ctypes.c_int, [vp]),
            "nn_model_hash": (None, [vp, ctypes.POINTER(ctypes.c_uint8)]),
            "nn_model_set_input": (ctypes.c_int, [vp, u32, i32p, u32, i8p, u32, vp]),
            "nn_model_output": (ctypes.c_int32, [vp, i8p]),
            "nn_net_check": (ctypes.c_int, [vp, u32, vp]),
            "nn_net_run": (ctypes.c_int, [vp, i8p, u32, vp]),
            "nn_net_run_layer": (ctypes.c_int, [vp, u32, i8p, ctypes.c_int, vp]),
        }
        for name, (res, args) in sigs.items():
            fn = getattr(self.lib, name)
            fn.restype, fn.argtypes = res, args
        self.model = ctypes.addressof(_ModelHead.in_dll(self.lib, "g_force_net_model"))
        self.net = _ModelHead.from_address(self.model).net

    def verify(self) -> int:
        """nn_model_verify: 0 (TFG_OK) or a tfg_err_t."""
        return int(self.lib.nn_model_verify(self.model))

    def hash(self) -> bytes:
        """nn_model_hash of the loaded model (16 bytes)."""
        out = (ctypes.c_uint8 * 16)()
        self.lib.nn_model_hash(self.model, out)
        return bytes(out)

    def set_input(self, arena: np.ndarray, index: int, raw: np.ndarray) -> int:
        """nn_model_set_input of int32 raw values into ``arena`` (int8 numpy array)."""
        flat = np.ascontiguousarray(np.asarray(raw).reshape(-1), dtype=np.int32)
        return int(self.lib.nn_model_set_input(
            self.model, index, flat.ctypes.data_as(ctypes.POINTER(ctypes.c_int32)), flat.size,
            _i8(arena), arena.size, None))

    def run_layer(self, arena: np.ndarray, index: int, path: int = NN_PATH_AUTO) -> int:
        """nn_net_run_layer (the net must have passed nn_net_check for this arena)."""
        return int(self.lib.nn_net_run_layer(self.net, index, _i8(arena), path, None))

    def check(self, arena: np.ndarray) -> int:
        """nn_net_check for an arena of ``arena.size`` bytes."""
        return int(self.lib.nn_net_check(self.net, arena.size, None))

    def run(self, arena: np.ndarray) -> int:
        """nn_net_run over the whole table."""
        return int(self.lib.nn_net_run(self.net, _i8(arena), arena.size, None))

    def output_mN(self, arena: np.ndarray) -> int:
        """nn_model_output: the force in mN."""
        return int(self.lib.nn_model_output(self.model, _i8(arena)))


def _i8(arena: np.ndarray) -> ctypes._Pointer:
    if arena.dtype != np.int8 or not arena.flags["C_CONTIGUOUS"]:
        raise ValueError("arena must be a contiguous int8 array")
    return arena.ctypes.data_as(ctypes.POINTER(ctypes.c_int8))
