# SPDX-License-Identifier: Apache-2.0
"""ctypes binding of the grip application in libtfg_fw (ABI: firmware/ports/host/tfg_fw_grip.h).

``GripFirmware`` is a ``lockstep.Firmware`` with the grasp commands, status,
events, configuration and calibration records of ``firmware/app/grip_app.h``.
Units are the firmware's: mN, um, um/s, 0.1 degC, PWM counts. The structures
below mirror the C ones field for field; ``GripFirmware`` checks their sizes
against the library's at load time (``tfg_fw_grip_sizeof``).

Calibration records are tfg's (``tfg.link.calib_table``); the record size is checked
against the library's at load time.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

from hil_sim import fw_structs
from hil_sim.lockstep import Firmware, FirmwareNotBuilt
from tfg.link.calib_table import CALIB_RECORD_BYTES
from tfg.link.messages import Err, GraspState

GRIP_ABI_VERSION = 2
N_FINGERS = 2
HARD_CEILING_mN = 45_000
FORCE_MIN_mN = 450
PWM_ABS_MAX = 300

#: The grasp states by number: the link schema's enum, which grasp_sm.h is tied to.
STATE_NAMES = {s.value: s.name for s in GraspState}
EVENT_NAMES = {1: "STATE", 2: "LIMIT", 3: "REFUSED", 4: "HOST_TIMEOUT", 5: "HOST_BACK", 6: "CALIB"}
WHY_NAMES = {
    0: "", 1: "COMMAND", 2: "STALL", 3: "TACTILE", 4: "SETTLED", 5: "MOTION", 6: "MIN_WIDTH",
    7: "WIDTH_DROP", 8: "ARRIVED", 9: "BLOCKED", 10: "RELEASED", 11: "FAULT", 12: "RECOVERED",
    13: "HOST", 14: "QUIET",
}
THERMAL_MODES = {"none": 0, "sensor": 1, "model": 2}
CALIB_SOURCES = {0: "default", 1: "stored", 2: "host"}
FLAG_READY, FLAG_HOST_LOST, FLAG_FROZEN = 1, 2, 4

# tfg_err_t by name and number: the link's Err, generated from firmware/core/tfg_err.h.
ERR = {e.name: e.value for e in Err}
ERR_NAMES = {v: k for k, v in ERR.items()}

_i32, _u32, _i16, _u16, _u8, _f32 = (ctypes.c_int32, ctypes.c_uint32, ctypes.c_int16,
                                     ctypes.c_uint16, ctypes.c_uint8, ctypes.c_float)


# The structs crossing the ABI are generated from the C headers (fw_structs.py, by
# firmware/tools/gen_fw_structs.py); the classes here only add what Python wants of them.
ForceCtrlCfg = fw_structs.ForceCtrlCfg
GraspCfg = fw_structs.GraspCfg
ThermalCfg = fw_structs.ThermalCfg
GripAppCfg = fw_structs.GripAppCfg
GraspEventC = fw_structs.GraspEventC


class GripStatus(fw_structs.GripStatus):
    """grip_status_t, with its state by name."""

    @property
    def state_name(self) -> str:
        return STATE_NAMES.get(self.state, "?")


@dataclass(frozen=True)
class GraspEvent:
    """One grasp event: time (us), kind, states before/after, why, tfg_err code, value."""

    t_us: int
    kind: str
    from_state: str
    to_state: str
    why: str
    code: int
    value: int


def _bind(lib: ctypes.CDLL) -> None:
    u8p = ctypes.POINTER(ctypes.c_uint8)
    sigs = {
        "tfg_fw_grip_abi_version": (_u32, []),
        "tfg_fw_grip_sizeof": (_u32, [_u32]),
        "tfg_fw_grip_grasp": (_i32, [_i32, _i32, _i32, _i32]),
        "tfg_fw_grip_set_force": (_i32, [_i32]),
        "tfg_fw_grip_release": (_i32, [_i32, _i32]),
        "tfg_fw_grip_stop": (_i32, []),
        "tfg_fw_grip_calib_drive": (_i32, [_i16, _i16]),
        "tfg_fw_grip_host_alive": (None, []),
        "tfg_fw_grip_tactile_contact": (None, []),
        "tfg_fw_grip_tactile_slip": (None, []),
        "tfg_fw_grip_status": (None, [ctypes.POINTER(GripStatus)]),
        "tfg_fw_grip_pop_event": (ctypes.c_bool, [ctypes.POINTER(GraspEventC)]),
        "tfg_fw_grip_get_cfg": (None, [ctypes.POINTER(GripAppCfg)]),
        "tfg_fw_grip_set_cfg": (_i32, [ctypes.POINTER(GripAppCfg)]),
        "tfg_fw_grip_set_thermal_mode": (_i32, [_u8]),
        "tfg_fw_grip_set_mode": (_i32, [_u8]),
        "tfg_fw_grip_set_leader_spring": (_i32, [_i32, _i32, _i32, _i32, _i32]),
        "tfg_fw_grip_calib_put": (_i32, [u8p, _u32]),
        "tfg_fw_grip_calib_get": (_u32, [u8p, _u32]),
        "tfg_fw_grip_calib_default": (_u32, [u8p, _u32]),
        "tfg_fw_grip_calib_erase": (_i32, []),
        "tfg_fw_nvm_get": (_u32, [u8p, _u32]),
        "tfg_fw_nvm_put": (_u32, [u8p, _u32]),
        "tfg_fw_nvm_fail_next": (None, [_u32]),
    }
    for name, (restype, argtypes) in sigs.items():
        fn = getattr(lib, name)
        fn.restype = restype
        fn.argtypes = argtypes


def _buf(data: bytes):
    return (ctypes.c_uint8 * max(1, len(data))).from_buffer_copy(data or b"\0")


class GripFirmware(Firmware):
    """The lockstep firmware with its grip application (one instance per process)."""

    def __init__(self, path=None) -> None:
        super().__init__(path)
        lib = self._lib
        try:
            _bind(lib)
        except AttributeError as exc:
            raise FirmwareNotBuilt(
                f"{self.path} has no grip ABI ({exc}): run `make build`") from exc
        got = lib.tfg_fw_grip_abi_version()
        if got != GRIP_ABI_VERSION:
            raise FirmwareNotBuilt(
                f"{self.path} has grip ABI {got}, hil_sim expects {GRIP_ABI_VERSION}")
        for which, cls in enumerate((GripStatus, GripAppCfg, GraspEventC)):
            if lib.tfg_fw_grip_sizeof(which) != ctypes.sizeof(cls):
                raise FirmwareNotBuilt(
                    f"{cls.__name__} is {ctypes.sizeof(cls)} bytes here, "
                    f"{lib.tfg_fw_grip_sizeof(which)} in {self.path}: mirror out of date")
        if lib.tfg_fw_grip_sizeof(3) != CALIB_RECORD_BYTES:
            raise FirmwareNotBuilt("calibration record size differs from the firmware's")

    # -- commands (return the tfg_err code: 0, a LIMIT_* clamp used, or a refusal) ----------
    def grasp(self, force_mN: int, ceiling_mN: int = 0, speed_um_s: int = 0,
              width_hint_um: int = 0) -> int:
        return self._lib.tfg_fw_grip_grasp(force_mN, ceiling_mN, speed_um_s, width_hint_um)

    def set_force(self, force_mN: int) -> int:
        return self._lib.tfg_fw_grip_set_force(force_mN)

    def release(self, width_um: int = 0, speed_um_s: int = 0) -> int:
        return self._lib.tfg_fw_grip_release(width_um, speed_um_s)

    def stop(self) -> int:
        return self._lib.tfg_fw_grip_stop()

    def calib_drive(self, pwm_left: int, pwm_right: int) -> int:
        return self._lib.tfg_fw_grip_calib_drive(pwm_left, pwm_right)

    def host_alive(self) -> None:
        self._lib.tfg_fw_grip_host_alive()

    def tactile_contact(self) -> None:
        self._lib.tfg_fw_grip_tactile_contact()

    def tactile_slip(self) -> None:
        self._lib.tfg_fw_grip_tactile_slip()

    # -- state ------------------------------------------------------------------------------
    def grip_status(self) -> GripStatus:
        out = GripStatus()
        self._lib.tfg_fw_grip_status(ctypes.byref(out))
        return out

    def grip_events(self) -> list[GraspEvent]:
        """Pop every pending grasp event."""
        out: list[GraspEvent] = []
        ev = GraspEventC()
        while self._lib.tfg_fw_grip_pop_event(ctypes.byref(ev)):
            out.append(GraspEvent(ev.t_us, EVENT_NAMES.get(ev.type, str(ev.type)),
                                  STATE_NAMES.get(getattr(ev, "from"), "?"),
                                  STATE_NAMES.get(ev.to, "?"),
                                  WHY_NAMES.get(ev.why, str(ev.why)), ev.code, ev.value))
        return out

    def grip_cfg(self) -> GripAppCfg:
        out = GripAppCfg()
        self._lib.tfg_fw_grip_get_cfg(ctypes.byref(out))
        return out

    def set_grip_cfg(self, cfg: GripAppCfg) -> int:
        return self._lib.tfg_fw_grip_set_cfg(ctypes.byref(cfg))

    def set_thermal_mode(self, mode: str | int) -> int:
        value = THERMAL_MODES[mode] if isinstance(mode, str) else mode
        return self._lib.tfg_fw_grip_set_thermal_mode(value)

    def set_mode(self, mode: int) -> int:
        """Switch the grip mode (0 force, 1 position, 2 teleop leader); only while IDLE."""
        return self._lib.tfg_fw_grip_set_mode(mode)

    def set_leader_spring(self, stiffness_mN_per_mm: int, preload_mN: int, rest_width_um: int,
                          damping_mN_per_mm_s: int = 0, push_max_mN: int = 10_000) -> int:
        """The leader's spring; the firmware clamps it (LIMIT_FORCE when it had to)."""
        return self._lib.tfg_fw_grip_set_leader_spring(stiffness_mN_per_mm, preload_mN,
                                                       rest_width_um, damping_mN_per_mm_s,
                                                       push_max_mN)

    # -- calibration and storage -------------------------------------------------------------
    def calib_put(self, record: bytes) -> int:
        return self._lib.tfg_fw_grip_calib_put(_buf(record), len(record))

    def calib_get(self) -> bytes:
        out = (ctypes.c_uint8 * CALIB_RECORD_BYTES)()
        n = self._lib.tfg_fw_grip_calib_get(out, CALIB_RECORD_BYTES)
        return bytes(out[:n])

    def calib_default(self) -> bytes:
        out = (ctypes.c_uint8 * CALIB_RECORD_BYTES)()
        n = self._lib.tfg_fw_grip_calib_default(out, CALIB_RECORD_BYTES)
        return bytes(out[:n])

    def calib_erase(self) -> int:
        return self._lib.tfg_fw_grip_calib_erase()

    def nvm_get(self, n: int = 1024) -> bytes:
        out = (ctypes.c_uint8 * n)()
        got = self._lib.tfg_fw_nvm_get(out, n)
        return bytes(out[:got])

    def nvm_put(self, data: bytes) -> int:
        """Overwrite the stored area (as if flashed); takes effect at the next start()."""
        return self._lib.tfg_fw_nvm_put(_buf(data), len(data))

    def nvm_fail_next(self, n_ops: int) -> None:
        self._lib.tfg_fw_nvm_fail_next(n_ops)
