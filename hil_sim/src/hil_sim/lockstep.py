# SPDX-License-Identifier: Apache-2.0
"""ctypes binding of libtfg_fw, the host-compiled firmware in lockstep.

The simulator owns time. ``Firmware`` mirrors the C ABI in
``firmware/ports/host/tfg_fw.h`` and ``firmware/app/bus_app.h``; keep the
structures here in the same order as there (``ABI_VERSION`` guards it).
"""

from __future__ import annotations

import ctypes
import os
from dataclasses import dataclass
from pathlib import Path

from hil_sim import fw_structs

ABI_VERSION = 2
N_SERVOS = 2
LIB_ENV = "TFG_FW_LIB"
_LIB_REL = Path("build/host-lib/ports/host/libtfg_fw.so")


class FirmwareNotBuilt(RuntimeError):
    """The lockstep library is missing or of another ABI version."""


# Generated from firmware/app/bus_app.h (fw_structs.py, firmware/tools/gen_fw_structs.py).
BusAppCfg = fw_structs.BusAppCfg
BusFeedback = fw_structs.BusFeedback
BusEvent = fw_structs.BusEvent


class BusStats(fw_structs.BusStats):
    """bus_stats_t, as a dict too."""

    def as_dict(self) -> dict[str, int]:
        return {name: getattr(self, name) for name, _ in self._fields_}


EVENT_NAMES = {
    1: "SERVO_FOUND", 2: "BRINGUP_DONE", 3: "BRINGUP_FAILED", 4: "FAULT",
    5: "ALERT", 6: "RECOVERED", 7: "RESUMED", 8: "WATCHDOG",
}
STATE_NAMES = {0: "BRINGUP", 1: "RUNNING", 2: "RECOVERING", 3: "FAULT"}


@dataclass(frozen=True)
class Event:
    """A bus event from the firmware: time (us), kind, servo ID, error code, value."""

    t_us: int
    kind: str
    id: int
    code: int
    value: int


def find_library(root: Path | None = None) -> Path:
    """Locate libtfg_fw.so: $TFG_FW_LIB, else build/host-lib under the repo root."""
    if os.environ.get(LIB_ENV):
        return Path(os.environ[LIB_ENV])
    start = root or Path(__file__).resolve()
    for parent in [start, *start.parents]:
        candidate = parent / _LIB_REL
        if candidate.exists():
            return candidate
    raise FirmwareNotBuilt(
        f"{_LIB_REL} not found above {start}: run `make build` (or set {LIB_ENV})"
    )


TX_HOOK = ctypes.CFUNCTYPE(None)


def _bind(lib: ctypes.CDLL) -> None:
    u8p = ctypes.POINTER(ctypes.c_uint8)
    u64p = ctypes.POINTER(ctypes.c_uint64)
    sigs = {
        "tfg_fw_abi_version": (ctypes.c_uint32, []),
        "tfg_fw_banner_text": (ctypes.c_char_p, []),
        "tfg_fw_start": (None, [ctypes.POINTER(BusAppCfg)]),
        "tfg_fw_advance_to": (None, [ctypes.c_uint64]),
        "tfg_fw_halt_until": (None, [ctypes.c_uint64]),
        "tfg_fw_now_ns": (ctypes.c_uint64, []),
        "tfg_fw_next_event_ns": (ctypes.c_uint64, []),
        "tfg_fw_take_tx": (ctypes.c_size_t, [u8p, u64p, ctypes.c_size_t]),
        "tfg_fw_put_rx": (ctypes.c_size_t, [u8p, u64p, ctypes.c_size_t]),
        "tfg_fw_set_tx_hook": (None, [TX_HOOK]),
        "tfg_fw_uart_baud": (ctypes.c_uint32, []),
        "tfg_fw_uart_collisions": (ctypes.c_uint32, []),
        "tfg_fw_steps": (ctypes.c_uint64, []),
        "bus_app_default_cfg": (BusAppCfg, []),
        "bus_app_set_goal_pwm": (None, [ctypes.POINTER(ctypes.c_int16)]),
        "bus_app_state": (ctypes.c_int, []),
        "bus_app_feedback": (ctypes.c_bool, [ctypes.c_uint8, ctypes.POINTER(BusFeedback)]),
        "bus_app_stats": (None, [ctypes.POINTER(BusStats)]),
        "bus_app_pop_event": (ctypes.c_bool, [ctypes.POINTER(BusEvent)]),
    }
    for name, (restype, argtypes) in sigs.items():
        fn = getattr(lib, name)
        fn.restype = restype
        fn.argtypes = argtypes


class Firmware:
    """The host-compiled firmware, advanced in simulated time (ns).

    Only one instance per process: the firmware's state is static, as on the MCU.
    """

    _TX_MAX = 4096

    def __init__(self, path: Path | None = None) -> None:
        self.path = path or find_library()
        try:
            self._lib = ctypes.CDLL(str(self.path))
        except OSError as exc:
            raise FirmwareNotBuilt(f"cannot load {self.path}: {exc}; run `make build`") from exc
        _bind(self._lib)
        got = self._lib.tfg_fw_abi_version()
        if got != ABI_VERSION:
            raise FirmwareNotBuilt(
                f"{self.path} has ABI {got}, hil_sim expects {ABI_VERSION}: run `make build`"
            )
        self._tx_bytes = (ctypes.c_uint8 * self._TX_MAX)()
        self._tx_times = (ctypes.c_uint64 * self._TX_MAX)()

    @property
    def banner(self) -> str:
        return self._lib.tfg_fw_banner_text().decode()

    def default_cfg(self) -> BusAppCfg:
        return self._lib.bus_app_default_cfg()

    def start(self, cfg: BusAppCfg | None = None) -> None:
        """Reset to t = 0 and start the bus application."""
        self._lib.tfg_fw_start(ctypes.byref(cfg) if cfg is not None else None)

    def advance_to(self, t_ns: int) -> None:
        self._lib.tfg_fw_advance_to(t_ns)

    def halt_until(self, t_ns: int) -> None:
        """Time passes to t_ns while the firmware does not run (a halted or stalled MCU)."""
        self._lib.tfg_fw_halt_until(t_ns)

    @property
    def now_ns(self) -> int:
        return self._lib.tfg_fw_now_ns()

    def next_event_ns(self) -> int:
        return self._lib.tfg_fw_next_event_ns()

    def take_tx(self) -> tuple[bytes, list[int]]:
        """Bytes sent since the last call, and the time each one's stop bit ended (ns)."""
        n = self._lib.tfg_fw_take_tx(self._tx_bytes, self._tx_times, self._TX_MAX)
        return bytes(self._tx_bytes[:n]), list(self._tx_times[:n])

    def put_rx(self, data: bytes, t_done_ns: list[int]) -> int:
        """Queue bytes that land on the firmware's UART at the given times (ns)."""
        n = len(data)
        if n == 0:
            return 0
        buf = (ctypes.c_uint8 * n).from_buffer_copy(data)
        times = (ctypes.c_uint64 * n)(*t_done_ns)
        return self._lib.tfg_fw_put_rx(buf, times, n)

    def set_tx_hook(self, hook) -> None:
        """Call hook() right after the firmware queues bytes (None: remove)."""
        self._hook = TX_HOOK(hook) if hook is not None else TX_HOOK()  # keep a reference
        self._lib.tfg_fw_set_tx_hook(self._hook)

    @property
    def uart_baud(self) -> int:
        return self._lib.tfg_fw_uart_baud()

    @property
    def uart_collisions(self) -> int:
        return self._lib.tfg_fw_uart_collisions()

    @property
    def steps(self) -> int:
        return self._lib.tfg_fw_steps()

    def set_goal_pwm(self, left: int, right: int) -> None:
        """Bus-level Goal PWM; grip_app rewrites it every cycle, so drive raw PWM with
        GripFirmware.calib_drive instead."""
        arr = (ctypes.c_int16 * N_SERVOS)(left, right)
        self._lib.bus_app_set_goal_pwm(arr)

    @property
    def state(self) -> str:
        return STATE_NAMES.get(self._lib.bus_app_state(), "?")

    def feedback(self, index: int) -> BusFeedback:
        out = BusFeedback()
        if not self._lib.bus_app_feedback(index, ctypes.byref(out)):
            raise IndexError(f"servo index {index} out of range 0..{N_SERVOS - 1}")
        return out

    def stats(self) -> BusStats:
        out = BusStats()
        self._lib.bus_app_stats(ctypes.byref(out))
        return out

    def events(self) -> list[Event]:
        """Pop every pending event."""
        out: list[Event] = []
        ev = BusEvent()
        while self._lib.bus_app_pop_event(ctypes.byref(ev)):
            out.append(Event(ev.t_us, EVENT_NAMES.get(ev.type, str(ev.type)), ev.id, ev.code,
                             ev.value))
        return out
