# SPDX-License-Identifier: Apache-2.0
"""ctypes binding of the force network app in libtfg_fw (firmware/app/force_net_app.h).

``ForceNetApp(fw)`` binds to an already loaded ``lockstep.Firmware`` (the same library, so
the same firmware): enable/disable adaptation, read the counters, and run one inference on
explicit inputs (``infer``, for the cross-check with the Python integer reference).
"""

from __future__ import annotations

import ctypes

import numpy as np

from hil_sim import fw_structs
from hil_sim.lockstep import Firmware, FirmwareNotBuilt

FLAGS = {"ENABLED": 1, "TOKENS_STALE": 2, "NO_TACTILE": 4, "MODEL_BAD": 8, "ADAPTING": 16}


class ForceNetStats(fw_structs.ForceNetStats):
    """force_net_app_stats_t (generated: hil_sim/fw_structs.py), as a dict too."""

    def as_dict(self) -> dict:
        return {name: getattr(self, name) for name, _ in self._fields_}


ForceNetCfg = fw_structs.ForceNetCfg


class ForceNetApp:
    """The firmware's force network app (one per loaded library)."""

    def __init__(self, fw: Firmware) -> None:
        lib = fw._lib
        i16p, i8p, i32p = (ctypes.POINTER(t) for t in (ctypes.c_int16, ctypes.c_int8,
                                                       ctypes.c_int32))
        try:
            sigs = {
                "force_net_app_enable": (ctypes.c_uint32, [ctypes.c_bool]),
                "force_net_app_stats": (None, [ctypes.POINTER(ForceNetStats)]),
                "force_net_app_stats_bytes": (ctypes.c_uint32, []),
                "force_net_app_infer": (ctypes.c_uint32, [i16p, i16p, i8p, i32p, i32p]),
                "force_net_app_token_count": (ctypes.c_uint32, []),
                "force_net_app_token_dim": (ctypes.c_uint32, []),
                "force_net_app_set_cfg": (ctypes.c_uint32, [ctypes.POINTER(ForceNetCfg)]),
                "force_net_app_get_cfg": (None, [ctypes.POINTER(ForceNetCfg)]),
            }
            for name, (restype, argtypes) in sigs.items():
                fn = getattr(lib, name)
                fn.restype, fn.argtypes = restype, argtypes
        except AttributeError as exc:
            raise FirmwareNotBuilt(f"{fw.path} has no force network app ({exc}): "
                                   "run `make build`") from exc
        if lib.force_net_app_stats_bytes() != ctypes.sizeof(ForceNetStats):
            raise FirmwareNotBuilt(f"{fw.path}: force_net_app_stats_t is "
                                   f"{lib.force_net_app_stats_bytes()} bytes, this binding "
                                   f"{ctypes.sizeof(ForceNetStats)}: update both")
        self._lib = lib

    @property
    def token_shape(self) -> tuple[int, int]:
        """(tokens, dim) the linked model reads; (0, 0) in a build without it."""
        return self._lib.force_net_app_token_count(), self._lib.force_net_app_token_dim()

    def enable(self, on: bool = True) -> None:
        """Let the network's force reach the grip (HOLDING/SLIP only), or stop it, directly
        (over the link: Gripper.set_mode("adaptive")). RuntimeError if the firmware refuses
        (no network in the build, or the model failed its boot check)."""
        rc = self._lib.force_net_app_enable(bool(on))
        if rc != 0:
            raise RuntimeError(f"the firmware refused to enable the force network (tfg_err "
                               f"{rc}): built without it, or the model failed its boot check")

    def set_rate(self, rate_hz: float) -> None:
        """Run the network at rate_hz (10..500 Hz); ValueError if the firmware refuses."""
        cfg = ForceNetCfg()
        self._lib.force_net_app_get_cfg(ctypes.byref(cfg))
        cfg.period_us = int(round(1e6 / rate_hz))
        rc = self._lib.force_net_app_set_cfg(ctypes.byref(cfg))
        if rc != 0:
            raise ValueError(f"force network rate {rate_hz:g} Hz refused (tfg_err {rc}); "
                             "use 10..500 Hz")

    def stats(self) -> ForceNetStats:
        out = ForceNetStats()
        self._lib.force_net_app_stats(ctypes.byref(out))
        return out

    def infer(self, now: np.ndarray, prev: np.ndarray, tokens: np.ndarray,
              proprio: np.ndarray) -> tuple[int, int]:
        """One inference: pads now / 20 ms earlier int16 [2][16][16] counts, tokens int8
        [tokens][dim], proprio (width_um, force_mN, velocity_um_s). (tfg_err_t, force mN)."""
        n = np.ascontiguousarray(now, np.int16)
        p = np.ascontiguousarray(prev, np.int16)
        t = np.ascontiguousarray(tokens, np.int8)
        pr = np.ascontiguousarray(proprio, np.int32)
        out = ctypes.c_int32(0)
        rc = self._lib.force_net_app_infer(
            n.ctypes.data_as(ctypes.POINTER(ctypes.c_int16)),
            p.ctypes.data_as(ctypes.POINTER(ctypes.c_int16)),
            t.ctypes.data_as(ctypes.POINTER(ctypes.c_int8)),
            pr.ctypes.data_as(ctypes.POINTER(ctypes.c_int32)), ctypes.byref(out))
        return int(rc), int(out.value)
