# SPDX-License-Identifier: Apache-2.0
"""ctypes binding of libtfg_nn: the firmware's int8 kernels, compiled for the host.

Same call signatures as ``tfg.nn.int8_ref`` (plus ``path``: ``"auto"``,
``"c"`` or ``"simd"``, the inner loop the C kernel runs), so one case can be
fed to both. The library is ``firmware/ports/host/tfg_nn.h``, built beside
libtfg_fw by ``make build`` (``build/host-lib/ports/host/libtfg_nn.so``);
``$TFG_NN_LIB`` points at another build.
"""

from __future__ import annotations

import ctypes
from pathlib import Path
from typing import Any

import numpy as np

from tfg.host_build import find_built
from tfg.nn import int8_ref as ref

ABI_VERSION = 1
LIB_ENV = "TFG_NN_LIB"
LIB_REL = "build/host-lib/ports/host/libtfg_nn.so"
PATHS = {"auto": 0, "c": 1, "simd": 2}
#: tfg_err_t values the kernels return (firmware/core/tfg_err.h).
ERRORS = {400: "TFG_ERR_NN_ARG", 401: "TFG_ERR_NN_ARENA"}

_I8P = ctypes.POINTER(ctypes.c_int8)
_I32P = ctypes.POINTER(ctypes.c_int32)
_U32P = ctypes.POINTER(ctypes.c_uint32)
_U32 = ctypes.c_uint32
_I32 = ctypes.c_int32


class KernelLibraryError(RuntimeError):
    """libtfg_nn is missing, of another ABI version, or a kernel refused its arguments."""


def find_library() -> Path:
    """$TFG_NN_LIB, else libtfg_nn.so in the repository's host build."""
    found = find_built(LIB_REL, LIB_ENV)
    if found is None:
        raise KernelLibraryError(f"{LIB_REL} not found: run `make build` (or set {LIB_ENV})")
    return found


def _ptr(arr: np.ndarray, ctype: type) -> Any:
    return arr.ctypes.data_as(ctypes.POINTER(ctype))


def _i8(values: Any, name: str) -> np.ndarray:
    return np.ascontiguousarray(ref._ints(values, name, ref.INT8_MIN, ref.INT8_MAX),
                                dtype=np.int8)


def _i32(values: Any, name: str) -> np.ndarray:
    return np.ascontiguousarray(ref._ints(values, name, ref.INT32_MIN, ref.INT32_MAX),
                                dtype=np.int32)


class CKernels:
    """The C kernels, loaded once; each method mirrors the int8_ref function of its name."""

    def __init__(self, path: Path | None = None) -> None:
        self.path = Path(path) if path else find_library()
        try:
            self._lib = ctypes.CDLL(str(self.path))
        except OSError as exc:
            raise KernelLibraryError(f"cannot load {self.path}: {exc}") from None
        self._bind()
        version = self._lib.tfg_nn_abi_version()
        if version != ABI_VERSION:
            raise KernelLibraryError(f"{self.path} has ABI {version}, expected {ABI_VERSION}: "
                                     "rebuild with `make build`")
        self.stats: dict[str, int] = {}

    def _bind(self) -> None:
        sigs = {
            "tfg_nn_abi_version": (_U32, []),
            "tfg_nn_requantize": (_I32, [_I32P, _U32, _I32, _I32, _I32P]),
            "tfg_nn_fully_connected": (_I32, [_I8P, _U32, _U32, _I32, _I8P, _U32, _I32P, _I32,
                                              _I32P, _I8P, _I32, _I32, _I32, _I8P, _U32P]),
            "tfg_nn_conv2d": (_I32, [_I8P, _U32, _U32, _U32, _I32, _I8P, _U32, _U32, _U32,
                                     _I32P, _I32, _I32P, _I8P, _U32, _U32, _U32, _U32, _I32,
                                     _I32, _I32, _I8P, _U32P]),
            "tfg_nn_batch_matmul": (_I32, [_I8P, _I8P, _U32, _U32, _U32, _U32, _I32, _I32,
                                           _I32, _I32, _I32, _I32, _I32, _I32, _I8P, _U32P]),
            "tfg_nn_softmax_table": (_I32, [_I32, _I32, _I32P]),
            "tfg_nn_softmax": (_I32, [_I8P, _U32, _U32, _I32, _I32, _I32, _I32, _I8P]),
            "tfg_nn_add": (_I32, [_I8P, _I8P, _U32, _I32, _I32, _I32, _I32, _I32, _I32, _I32,
                                  _I32, _I32, _I32, _I32, _I32, _I8P, _U32P]),
        }
        for name, (restype, argtypes) in sigs.items():
            fn = getattr(self._lib, name)
            fn.restype = restype
            fn.argtypes = argtypes

    def _check(self, err: int, what: str) -> None:
        if err != 0:
            raise KernelLibraryError(f"C {what} refused its arguments: "
                                     f"{ERRORS.get(err, err)}")

    def _count(self, sat: np.ndarray, stats: dict[str, int] | None) -> None:
        if stats is not None:
            stats["sat_hi"] = stats.get("sat_hi", 0) + int(sat[0])
            stats["sat_lo"] = stats.get("sat_lo", 0) + int(sat[1])

    def requantize(self, acc: Any, multiplier: int, shift: int) -> np.ndarray:
        a = _i32(acc, "acc").reshape(-1)
        out = np.empty_like(a)
        self._check(self._lib.tfg_nn_requantize(_ptr(a, ctypes.c_int32), a.size, multiplier,
                                                shift, _ptr(out, ctypes.c_int32)), "requantize")
        return out.astype(np.int64).reshape(np.shape(acc))

    def fully_connected(self, x: Any, x_zp: int, w: Any, bias: Any, out_zp: int,
                        multiplier: Any, shift: Any, act_min: int, act_max: int, *,
                        path: str = "auto", stats: dict[str, int] | None = None) -> np.ndarray:
        xa, wa = _i8(x, "input"), _i8(w, "weights")
        if xa.ndim != 2 or wa.ndim != 2:
            raise ValueError("fully_connected: input and weights must be 2-D")
        n_out = wa.shape[0]
        b = None if bias is None else _i32(bias, "bias")
        m, s = _i32(multiplier, "multiplier"), _i8(shift, "shift")
        y = np.zeros((xa.shape[0], n_out), np.int8)
        sat = np.zeros(2, np.uint32)
        err = self._lib.tfg_nn_fully_connected(
            _ptr(xa, ctypes.c_int8), xa.shape[0], xa.shape[1], x_zp, _ptr(wa, ctypes.c_int8),
            n_out, None if b is None else _ptr(b, ctypes.c_int32), out_zp,
            _ptr(m, ctypes.c_int32), _ptr(s, ctypes.c_int8), act_min, act_max, PATHS[path],
            _ptr(y, ctypes.c_int8), _ptr(sat, ctypes.c_uint32))
        self._check(err, "fully_connected")
        self._count(sat, stats)
        return y

    def conv2d(self, x: Any, x_zp: int, w: Any, bias: Any, out_zp: int, multiplier: Any,
               shift: Any, stride: tuple[int, int] = (1, 1), padding: tuple[int, int] = (0, 0),
               act_min: int = -128, act_max: int = 127, *, path: str = "auto",
               stats: dict[str, int] | None = None) -> np.ndarray:
        xa, wa = _i8(x, "input"), _i8(w, "weights")
        if xa.ndim != 3 or wa.ndim != 4:
            raise ValueError("conv2d: input must be [C][H][W] and weights [O][C][kh][kw]")
        oc, _, kh, kw = wa.shape
        oh = ref.conv2d_output_size(xa.shape[1], kh, stride[0], padding[0])
        ow = ref.conv2d_output_size(xa.shape[2], kw, stride[1], padding[1])
        b = None if bias is None else _i32(bias, "bias")
        m, s = _i32(multiplier, "multiplier"), _i8(shift, "shift")
        y = np.zeros((oc, max(oh, 0), max(ow, 0)), np.int8)
        sat = np.zeros(2, np.uint32)
        err = self._lib.tfg_nn_conv2d(
            _ptr(xa, ctypes.c_int8), *xa.shape, x_zp, _ptr(wa, ctypes.c_int8), oc, kh, kw,
            None if b is None else _ptr(b, ctypes.c_int32), out_zp, _ptr(m, ctypes.c_int32),
            _ptr(s, ctypes.c_int8), stride[0], stride[1], padding[0], padding[1], act_min,
            act_max, PATHS[path], _ptr(y, ctypes.c_int8), _ptr(sat, ctypes.c_uint32))
        self._check(err, "conv2d")
        self._count(sat, stats)
        return y

    def batch_matmul(self, lhs: Any, rhs: Any, lhs_zp: int, rhs_zp: int, out_zp: int,
                     multiplier: int, shift: int, act_min: int, act_max: int, *,
                     path: str = "auto", stats: dict[str, int] | None = None) -> np.ndarray:
        la, ra = _i8(lhs, "lhs"), _i8(rhs, "rhs")
        if la.ndim != 3 or ra.ndim != 3:
            raise ValueError("batch_matmul: lhs and rhs must be 3-D")
        b, m, k = la.shape
        n = ra.shape[1]
        if ra.shape[0] != b or ra.shape[2] != k:
            raise ValueError(f"batch_matmul: lhs {la.shape} and rhs {ra.shape} do not match")
        out = np.zeros((b, m, n), np.int8)
        sat = np.zeros(2, np.uint32)
        err = self._lib.tfg_nn_batch_matmul(
            _ptr(la, ctypes.c_int8), _ptr(ra, ctypes.c_int8), b, m, n, k, lhs_zp, rhs_zp,
            out_zp, multiplier, shift, act_min, act_max, PATHS[path], _ptr(out, ctypes.c_int8),
            _ptr(sat, ctypes.c_uint32))
        self._check(err, "batch_matmul")
        self._count(sat, stats)
        return out

    def softmax_exp_table(self, input_multiplier: int, input_left_shift: int) -> np.ndarray:
        table = np.zeros(256, np.int32)
        self._check(self._lib.tfg_nn_softmax_table(input_multiplier, input_left_shift,
                                                   _ptr(table, ctypes.c_int32)), "softmax table")
        return table.astype(np.int64)

    def softmax(self, x: Any, input_multiplier: int, input_left_shift: int, diff_min: int, *,
                use_table: bool = True) -> np.ndarray:
        xa = _i8(x, "input")
        if xa.ndim != 2:
            raise ValueError("softmax: input must be [rows][cols]")
        y = np.zeros_like(xa)
        err = self._lib.tfg_nn_softmax(_ptr(xa, ctypes.c_int8), xa.shape[0], xa.shape[1],
                                       input_multiplier, input_left_shift, diff_min,
                                       int(use_table), _ptr(y, ctypes.c_int8))
        self._check(err, "softmax")
        return y

    def add(self, a: Any, a_zp: int, b: Any, b_zp: int, a_multiplier: int, a_shift: int,
            b_multiplier: int, b_shift: int, out_zp: int, out_multiplier: int, out_shift: int,
            left_shift: int = ref.ADD_LEFT_SHIFT, act_min: int = -128, act_max: int = 127, *,
            stats: dict[str, int] | None = None) -> np.ndarray:
        aa, ba = _i8(a, "a"), _i8(b, "b")
        if aa.shape != ba.shape:
            raise ValueError(f"add: a {aa.shape} and b {ba.shape} differ")
        y = np.zeros_like(aa)
        sat = np.zeros(2, np.uint32)
        err = self._lib.tfg_nn_add(
            _ptr(aa, ctypes.c_int8), _ptr(ba, ctypes.c_int8), aa.size, a_zp, b_zp, a_multiplier,
            a_shift, b_multiplier, b_shift, out_zp, out_multiplier, out_shift, left_shift,
            act_min, act_max, _ptr(y, ctypes.c_int8), _ptr(sat, ctypes.c_uint32))
        self._check(err, "add")
        self._count(sat, stats)
        return y
