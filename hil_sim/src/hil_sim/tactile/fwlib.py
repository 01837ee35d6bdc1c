# SPDX-License-Identifier: Apache-2.0
"""ctypes binding of the tactile firmware in libtfg_fw.so.

Two ways in:
* ``TactProc``: the C signal chain (``tact_proc_*``) alone, fed frame by frame;
  any number of instances (each owns its memory).
* ``TactLockstep``: the scan + chain (``tactile_app``) in simulated time against
  analog maps the simulator sets (``tfg_fw_tact_*``); one per process (static state).
* ``FirmwareTactile``: the same scan inside the whole firmware (``lockstep.Firmware``,
  ``tfg_fw_start``): maps in, frame records, faults and the bridge's counters out.

Structures mirror firmware/core/tactile/*.h and firmware/ports/host/tfg_fw_tactile.h;
their sizes are checked against the library at load.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hil_sim import fw_structs
from hil_sim.lockstep import FirmwareNotBuilt, find_library

ABI_VERSION = 2
N_PADS = 2
MAX_ROWS = 16
MAX_COLS = 32
MAX_PER_PAD = MAX_ROWS * MAX_COLS
MAX_TAXELS = N_PADS * MAX_PER_PAD
COL_DRIVE = {"595": 0, "mux": 1}

u8, u16, u32 = ctypes.c_uint8, ctypes.c_uint16, ctypes.c_uint32
i16, i32 = ctypes.c_int16, ctypes.c_int32


# Generated from the tactile headers (hil_sim/fw_structs.py, firmware/tools/gen_fw_structs.py).
ScanCfg = fw_structs.TactScanCfg
Steps = fw_structs.TactSteps
ProcCfg = fw_structs.TactProcCfg
AppCfg = fw_structs.TactileAppCfg
Frame = fw_structs.TactFrame
Features = fw_structs.TactFeatures
Event = fw_structs.TactEvent
Faults = fw_structs.TactFaults
ScanStats = fw_structs.TactScanStats
Record = fw_structs.TactRecord
BridgeStats = fw_structs.TactileBridgeStats


_SIZES = [ScanCfg, ProcCfg, Frame, Features, Event, Faults, None, ScanStats, Record,
          BridgeStats]

EVENT_NAMES = {1: "CONTACT_ONSET", 2: "CONTACT_END", 3: "SLIP", 4: "FAULT",
               5: "FAULT_CLEARED", 6: "BASELINE_DONE", 7: "FRAMES_LOST"}
FAULT_NAMES = {450: "DEAD_ROW", 451: "DEAD_COL", 452: "SHORTED_COL", 453: "PAD_DISCONNECTED",
               454: "SATURATED", 455: "SCAN_TIMEOUT"}


@dataclass(frozen=True)
class TactEvent:
    """A tactile event: firmware time (us), frame number, kind, pad, row/col (-1: none)."""

    t_us: int
    frame_seq: int
    kind: str
    pad: int
    row: int
    col: int
    code: int
    value: int

    @property
    def fault(self) -> str:
        return FAULT_NAMES.get(self.code, "")


def _event(e: Event) -> TactEvent:
    return TactEvent(e.t_us, e.frame_seq, EVENT_NAMES.get(e.type, str(e.type)),
                     -1 if e.pad == 0xFF else e.pad, -1 if e.row == 0xFF else e.row,
                     -1 if e.col == 0xFF else e.col, e.code, e.value)


def features_dict(f: Features) -> dict[str, float]:
    """Features as plain numbers; centroid in taxels (NaN when nothing is pressed)."""
    none = f.centroid_row_q8 == -(2**31)
    return {
        "total_counts": f.total_counts, "area_taxels": f.area_taxels,
        "active_taxels": f.active_taxels,
        "peak_counts": f.peak_counts,
        "centroid_row": float("nan") if none else f.centroid_row_q8 / 256.0,
        "centroid_col": float("nan") if none else f.centroid_col_q8 / 256.0,
        "slip_permille": f.slip_permille, "d_total_permille": f.d_total_permille,
        "n_saturated": f.n_saturated,
    }


_LIB: ctypes.CDLL | None = None


def load(path: Path | None = None) -> ctypes.CDLL:
    """Load libtfg_fw.so once, bind the tactile functions and check the structure sizes."""
    global _LIB
    if _LIB is not None:
        return _LIB
    path = path or find_library()
    try:
        lib = ctypes.CDLL(str(path))
    except OSError as exc:
        raise FirmwareNotBuilt(f"cannot load {path}: {exc}; run `make build`") from exc
    if not hasattr(lib, "tfg_fw_tact_abi_version"):
        raise FirmwareNotBuilt(f"{path} has no tactile ABI: run `make build`")
    vp = ctypes.c_void_p
    sigs = {
        "tfg_fw_tact_abi_version": (u32, []),
        "tfg_fw_tact_sizeof": (ctypes.c_size_t, [u32]),
        "tfg_fw_tact_start": (u32, [ctypes.POINTER(AppCfg), u32]),
        "tfg_fw_tact_advance_to": (None, [ctypes.c_uint64]),
        "tfg_fw_tact_now_ns": (ctypes.c_uint64, []),
        "tfg_fw_tact_set_map": (None, [u8, ctypes.POINTER(u16), ctypes.c_size_t]),
        "tfg_fw_tact_take_records": (ctypes.c_size_t, [ctypes.POINTER(Record), ctypes.c_size_t]),
        "tfg_fw_tact_records_lost": (u32, []),
        "tfg_fw_tact_last_frame": (ctypes.c_bool, [ctypes.POINTER(Frame)]),
        "tfg_fw_tact_processed": (None, [ctypes.POINTER(i16)]),
        "tfg_fw_tact_proc_copy_out": (None, [vp, ctypes.POINTER(i16)]),
        "tfg_fw_tact_steps": (ctypes.c_uint64, []),
        "tfg_fw_tact_glitches": (u32, []),
        "tfg_fw_tact_faults": (ctypes.c_bool, [u8, ctypes.POINTER(Faults)]),
        "tfg_fw_tact_bridge_stats": (None, [ctypes.POINTER(BridgeStats)]),
        "tactile_app_default_cfg": (AppCfg, []),
        "tactile_app_pop_event": (ctypes.c_bool, [ctypes.POINTER(Event)]),
        "tactile_app_freeze_baseline": (None, [ctypes.c_bool]),
        "tactile_app_capture_baseline": (ctypes.c_int, []),
        "tactile_app_pad_usable": (ctypes.c_bool, [u8]),
        "tactile_app_scan_stats": (None, [ctypes.POINTER(ScanStats)]),
        "tact_scan_frame_time_us": (u32, [ctypes.POINTER(ScanCfg), u32]),
        "tact_proc_default_cfg": (ProcCfg, []),
        "tact_scan_default_cfg": (ScanCfg, []),
        "tact_proc_init": (ctypes.c_bool, [vp, ctypes.POINTER(ProcCfg), u8, u8, u8]),
        "tact_proc_frame": (None, [vp, ctypes.POINTER(Frame)]),
        "tact_proc_capture_baseline": (ctypes.c_int, [vp]),
        "tact_proc_freeze_baseline": (None, [vp, ctypes.c_bool]),
        "tact_proc_set_gain": (ctypes.c_int, [vp, u8, ctypes.POINTER(u16)]),
        "tact_proc_pop_event": (ctypes.c_bool, [vp, ctypes.POINTER(Event)]),
        "tact_proc_features": (ctypes.POINTER(Features), [vp, u8]),
        "tact_proc_faults": (ctypes.POINTER(Faults), [vp, u8]),
        "tact_proc_pad_usable": (ctypes.c_bool, [vp, u8]),
        "tact_proc_in_contact": (ctypes.c_bool, [vp, u8]),
        "tact_proc_baseline_ready": (ctypes.c_bool, [vp]),
        "tact_xtalk_595": (None, [ctypes.POINTER(u16), ctypes.POINTER(u16), u8, u8, u16]),
        "tact_xtalk_mux": (None, [ctypes.POINTER(u16), ctypes.POINTER(u16), u8, u8, u16, u8, vp]),
    }
    for name, (res, args) in sigs.items():
        fn = getattr(lib, name)
        fn.restype, fn.argtypes = res, args
    if lib.tfg_fw_tact_abi_version() != ABI_VERSION:
        raise FirmwareNotBuilt(f"{path}: tactile ABI {lib.tfg_fw_tact_abi_version()}, "
                               f"hil_sim expects {ABI_VERSION}: run `make build`")
    for i, cls in enumerate(_SIZES):
        if cls is not None and lib.tfg_fw_tact_sizeof(i) != ctypes.sizeof(cls):
            raise FirmwareNotBuilt(f"{path}: {cls.__name__} is {lib.tfg_fw_tact_sizeof(i)} bytes "
                                   f"in C, {ctypes.sizeof(cls)} here: rebuild or fix fwlib.py")
    _LIB = lib
    return lib


def _u16p(a: np.ndarray):
    return a.ctypes.data_as(ctypes.POINTER(u16))


class TactProc:
    """The firmware's tactile signal chain, frame by frame (integer C code)."""

    def __init__(self, rows: int = 16, cols: int = 16, col_drive: str = "595",
                 cfg: ProcCfg | None = None) -> None:
        self.lib = load()
        self.rows, self.cols = rows, cols
        self.cfg = cfg if cfg is not None else self.lib.tact_proc_default_cfg()
        self._mem = ctypes.create_string_buffer(self.lib.tfg_fw_tact_sizeof(6))
        self._p = ctypes.cast(self._mem, ctypes.c_void_p)
        if not self.lib.tact_proc_init(self._p, ctypes.byref(self.cfg), rows, cols,
                                       COL_DRIVE[col_drive]):
            raise ValueError("tact_proc_init refused the configuration")
        self._frame = Frame()
        self._frame.rows, self._frame.cols = rows, cols
        self._raw = np.frombuffer(self._frame.raw, dtype=np.uint16).reshape(N_PADS, MAX_PER_PAD)
        self._out = np.zeros(MAX_TAXELS, dtype=np.int16)
        self.seq = 0

    def frame(self, raw: np.ndarray | list, t_end_us: int, t_start_us: int | None = None,
              seq: int | None = None) -> list[TactEvent]:
        """Process one frame; raw: (2, rows, cols) counts. Returns the events it raised."""
        n = self.rows * self.cols
        for pad in range(N_PADS):
            self._raw[pad, :n] = np.asarray(raw[pad], dtype=np.uint16).reshape(-1)
        f = self._frame
        f.seq = self.seq if seq is None else seq
        f.t_end_us = t_end_us & 0xFFFFFFFF
        f.t_start_us = (t_end_us if t_start_us is None else t_start_us) & 0xFFFFFFFF
        self.seq = f.seq + 1
        self.lib.tact_proc_frame(self._p, ctypes.byref(f))
        return self.events()

    def events(self) -> list[TactEvent]:
        out, e = [], Event()
        while self.lib.tact_proc_pop_event(self._p, ctypes.byref(e)):
            out.append(_event(e))
        return out

    def features(self, pad: int) -> dict[str, float]:
        return features_dict(self.lib.tact_proc_features(self._p, pad).contents)

    def total(self, pad: int) -> int:
        return self.lib.tact_proc_features(self._p, pad).contents.total_counts

    def faults(self, pad: int) -> Faults:
        f = Faults()
        ctypes.pointer(f)[0] = self.lib.tact_proc_faults(self._p, pad).contents
        return f

    def processed(self) -> np.ndarray:
        """Processed frame (counts, int16), shape (2, rows, cols)."""
        self.lib.tfg_fw_tact_proc_copy_out(self._p, self._out.ctypes.data_as(ctypes.POINTER(i16)))
        n = self.rows * self.cols
        return self._out.reshape(N_PADS, MAX_PER_PAD)[:, :n].reshape(N_PADS, self.rows, self.cols)

    def freeze(self, frozen: bool = True) -> None:
        self.lib.tact_proc_freeze_baseline(self._p, frozen)

    def capture_baseline(self) -> int:
        return self.lib.tact_proc_capture_baseline(self._p)

    def set_gain(self, pad: int, gain_q8: np.ndarray) -> int:
        g = np.ascontiguousarray(gain_q8, dtype=np.uint16).reshape(-1)
        return self.lib.tact_proc_set_gain(self._p, pad, _u16p(g))

    @property
    def baseline_ready(self) -> bool:
        return self.lib.tact_proc_baseline_ready(self._p)

    def usable(self, pad: int) -> bool:
        return self.lib.tact_proc_pad_usable(self._p, pad)

    def in_contact(self, pad: int) -> bool:
        return self.lib.tact_proc_in_contact(self._p, pad)


def xtalk_compensate(v: np.ndarray, fs: int, col_drive: str = "595",
                     iterations: int = 2) -> np.ndarray:
    """The firmware's crosstalk compensation of one pad (v: rows x cols counts, offset removed)."""
    lib = load()
    rows, cols = v.shape
    src = np.ascontiguousarray(np.clip(v, 0, 4095), dtype=np.uint16)
    dst = np.zeros_like(src)
    if col_drive == "595":
        lib.tact_xtalk_595(_u16p(src), _u16p(dst), rows, cols, fs)
    else:
        work = ctypes.create_string_buffer(4 * MAX_PER_PAD * 2 + 2 * MAX_COLS * MAX_COLS)
        lib.tact_xtalk_mux(_u16p(src), _u16p(dst), rows, cols, fs, iterations,
                           ctypes.cast(work, ctypes.c_void_p))
    return dst


class TactLockstep:
    """tactile_app (scan + chain) in simulated time; analog input from maps (counts)."""

    def __init__(self, cfg: AppCfg | None = None, conv_ns: int = 0) -> None:
        self.lib = load()
        self.cfg = cfg if cfg is not None else self.lib.tactile_app_default_cfg()
        err = self.lib.tfg_fw_tact_start(ctypes.byref(self.cfg), conv_ns)
        if err != 0:
            raise ValueError(f"tactile_app_init refused the configuration (error {err})")
        self.rows, self.cols = self.cfg.scan.rows, self.cfg.scan.cols
        self._rec = (Record * 256)()

    @staticmethod
    def default_cfg() -> AppCfg:
        return load().tactile_app_default_cfg()

    def set_maps(self, maps: list[np.ndarray] | np.ndarray) -> None:
        """What each pad's ADC reads from now on: (2, rows, cols) counts."""
        for pad in range(N_PADS):
            m = np.ascontiguousarray(maps[pad], dtype=np.uint16).reshape(-1)
            self.lib.tfg_fw_tact_set_map(pad, _u16p(m), m.size)

    def advance_to(self, t_ns: int) -> None:
        self.lib.tfg_fw_tact_advance_to(int(t_ns))

    @property
    def now_ns(self) -> int:
        return self.lib.tfg_fw_tact_now_ns()

    def records(self) -> list[Record]:
        n = self.lib.tfg_fw_tact_take_records(self._rec, 256)
        return [Record.from_buffer_copy(self._rec[i]) for i in range(n)]

    def events(self) -> list[TactEvent]:
        out, e = [], Event()
        while self.lib.tactile_app_pop_event(ctypes.byref(e)):
            out.append(_event(e))
        return out

    def scan_stats(self) -> dict[str, int]:
        s = ScanStats()
        self.lib.tactile_app_scan_stats(ctypes.byref(s))
        return {n: getattr(s, n) for n, _ in s._fields_}

    def last_frame(self) -> tuple[int, int, np.ndarray] | None:
        """(seq, t_end_us, raw (2, rows, cols)) of the last completed frame, or None."""
        f = Frame()
        if not self.lib.tfg_fw_tact_last_frame(ctypes.byref(f)):
            return None
        raw = np.frombuffer(f.raw, dtype=np.uint16).reshape(N_PADS, MAX_PER_PAD)
        n = self.rows * self.cols
        return f.seq, f.t_end_us, raw[:, :n].reshape(N_PADS, self.rows, self.cols).copy()

    def processed(self) -> np.ndarray:
        out = np.zeros(MAX_TAXELS, dtype=np.int16)
        self.lib.tfg_fw_tact_processed(out.ctypes.data_as(ctypes.POINTER(i16)))
        n = self.rows * self.cols
        return out.reshape(N_PADS, MAX_PER_PAD)[:, :n].reshape(N_PADS, self.rows, self.cols)

    def freeze(self, frozen: bool = True) -> None:
        self.lib.tactile_app_freeze_baseline(frozen)

    def usable(self, pad: int) -> bool:
        return self.lib.tactile_app_pad_usable(pad)

    @property
    def glitches(self) -> int:
        return self.lib.tfg_fw_tact_glitches()

    def frame_time_us(self, conv_ns: int = 1286) -> int:
        return self.lib.tact_scan_frame_time_us(ctypes.byref(self.cfg.scan), conv_ns)


class FirmwareTactile:
    """The tactile side of the whole firmware in lockstep (``lockstep.Firmware``): the
    simulator sets what each pad's ADC reads, the firmware scans it inside fw_step.
    After ``Firmware.start`` every taxel reads the rest level (40 counts) until set."""

    def __init__(self, fw) -> None:
        self.lib = load(fw.path)
        cfg = self.lib.tactile_app_default_cfg()
        self.rows, self.cols = cfg.scan.rows, cfg.scan.cols
        self.cfg = cfg
        self._rec = (Record * 256)()

    def set_maps(self, maps) -> None:
        """What each pad's ADC reads from now on: (2, rows, cols) counts."""
        for pad in range(N_PADS):
            m = np.ascontiguousarray(maps[pad], dtype=np.uint16).reshape(-1)
            self.lib.tfg_fw_tact_set_map(pad, _u16p(m), m.size)

    def records(self) -> list[Record]:
        """Frame records (features of both pads, usable/contact flags) since the last call."""
        out: list[Record] = []
        while True:
            n = self.lib.tfg_fw_tact_take_records(self._rec, 256)
            out += [Record.from_buffer_copy(self._rec[i]) for i in range(n)]
            if n < 256:
                return out

    @property
    def records_lost(self) -> int:
        return self.lib.tfg_fw_tact_records_lost()

    def processed(self) -> np.ndarray:
        out = np.zeros(MAX_TAXELS, dtype=np.int16)
        self.lib.tfg_fw_tact_processed(out.ctypes.data_as(ctypes.POINTER(i16)))
        n = self.rows * self.cols
        return out.reshape(N_PADS, MAX_PER_PAD)[:, :n].reshape(N_PADS, self.rows, self.cols)

    def scan_stats(self) -> dict[str, int]:
        st = ScanStats()
        self.lib.tactile_app_scan_stats(ctypes.byref(st))
        return {n: getattr(st, n) for n, _ in st._fields_}

    def faults(self, pad: int) -> Faults:
        f = Faults()
        if not self.lib.tfg_fw_tact_faults(pad, ctypes.byref(f)):
            raise IndexError(f"pad {pad} out of range 0..{N_PADS - 1}")
        return f

    def usable(self, pad: int) -> bool:
        return self.lib.tactile_app_pad_usable(pad)

    def bridge(self) -> dict[str, int]:
        """The tactile bridge's counters (onsets/slips handed to the grasp, faults, ...)."""
        st = BridgeStats()
        self.lib.tfg_fw_tact_bridge_stats(ctypes.byref(st))
        return {n: getattr(st, n) for n, _ in st._fields_}
