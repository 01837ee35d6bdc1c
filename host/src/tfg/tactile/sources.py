# SPDX-License-Identifier: Apache-2.0
"""Where tactile frames come from: the simulated device (host-compiled firmware against
the simulated pads), a FlexiTac board on a serial port, or a recording."""

from __future__ import annotations

from collections.abc import Iterator

from tfg._sim import require_hil_sim
from tfg.tactile.flexitac_board import FlexiTacDevice
from tfg.tactile.stream import TactileFrame, TactileStream, load_recording

__all__ = ["FlexiTacDevice", "LinkDevice", "ReplaySource", "SimDevice"]


class SimDevice:
    """The firmware's scan and signal chain in lockstep with two simulated pads, with a
    scripted grasp: rest (baseline), press both pads to 3 N, hold, then pad 0 slides."""

    def __init__(self, seed: int = 0, step_s: float = 0.5e-3) -> None:
        tactile = require_hil_sim("hil_sim.tactile")
        self._fwlib = require_hil_sim("hil_sim.tactile.fwlib")
        self._contact = tactile.Contact
        self.ls = self._fwlib.TactLockstep()
        self.pp = tactile.PadPair(seed=seed)
        self.step_s = step_s
        self.t = 0.0
        self.rows, self.cols, self.pads = self.ls.rows, self.ls.cols, 2
        self.name = "sim (host-compiled firmware + simulated pads)"

    def contacts(self, t: float) -> tuple:
        if t < 0.15:
            return (None, None)
        f = min(3.0, 3.0 * (t - 0.15) / 0.05)
        slide = max(0.0, t - 0.4) * 20.0  # mm, 20 mm/s from 0.4 s
        c = self._contact(force_N=f, row_mm=15.0, col_mm=12.0, radius_mm=10.0, E_kPa=300.0)
        return (c.moved(0.0, slide), c)

    def frames(self, seconds: float, stream: TactileStream | None = None
               ) -> Iterator[TactileFrame]:
        end = self.t + seconds
        last_seq = -1
        feats: dict[int, list[dict]] = {}
        features_dict = self._fwlib.features_dict

        while self.t < end:
            self.ls.set_maps(self.pp.frames(self.contacts(self.t), self.t))
            self.t += self.step_s
            self.ls.advance_to(int(self.t * 1e9))
            for r in self.ls.records():
                feats[r.seq] = [features_dict(r.feat[p]) for p in range(2)]
            for e in self.ls.events():
                if stream is not None:
                    stream.add_event(e.t_us, e.frame_seq, e.kind, e.pad, e.row, e.col, e.code,
                                     e.value)
            got = self.ls.last_frame()
            if got is None or got[0] == last_seq:
                continue
            last_seq, t_us, raw = got
            yield TactileFrame(last_seq, t_us, raw, self.ls.processed().copy(),
                               feats.pop(last_seq, None))
            feats = {k: v for k, v in feats.items() if k > last_seq}


class ReplaySource:
    """Frames from a recording (.npz written by TactileStream.save)."""

    def __init__(self, path: str) -> None:
        self.rec = load_recording(path)
        self.rows, self.cols, self.pads = self.rec.rows, self.rec.cols, self.rec.pads
        self.name = f"recording {path}"

    def frames(self, seconds: float, stream: TactileStream | None = None
               ) -> Iterator[TactileFrame]:
        if stream is not None:
            stream.events.extend(self.rec.events)
        t0 = self.rec.frames[0].t_us if self.rec.frames else 0
        for f in self.rec.frames:
            if f.t_us - t0 > seconds * 1e6:
                break
            yield f


class LinkDevice:
    """Tactile frames of a TF-Gripper over the host link (``tactile_chunk`` telemetry): a
    board or ``tfg sim gripper`` on ``port``, or, with port None, the virtual gripper in
    this process (host-compiled firmware + plant + a cherry tomato, pads rendered from the
    plant's contact). grasp: close on the object first (3 N), so the pads show something.
    decimation: a frame every N scans (~540 scans/s)."""

    def __init__(self, port: str | None = None, grasp: bool = True,
                 decimation: int = 10) -> None:
        from tfg.gripper import Gripper
        from tfg.link.transport import SerialTransport

        if port is None:
            build_rig = require_hil_sim("hil_sim.virtual_gripper").build_rig
            lockstep = require_hil_sim("hil_sim.lockstep_transport")
            self.transport = lockstep.LockstepTransport(build_rig("tomato"))
            self.name = "virtual gripper (firmware + plant + tomato)"
        else:
            self.transport = SerialTransport(port)
            self.name = f"TF-Gripper on {port}"
        # A port's clock is the wall clock: a simulated gripper on a busy host answers late.
        self.gripper = Gripper(self.transport, reply_timeout_s=0.1 if port is None else 0.5)
        self.gripper.connect()
        self.gripper.configure_telemetry(100.0, 0, tactile_decimation=decimation)
        self.grasp = grasp
        self.rows, self.cols, self.pads = 16, 16, 2

    def _features(self) -> list[dict] | None:
        s = self.gripper._latest
        if s is None:
            return None
        return [{"total_counts": s.tact_sum[p], "area_taxels": s.tact_contact_taxels[p],
                 "peak_counts": 0, "centroid_row": s.tact_centroid[p][0],
                 "centroid_col": s.tact_centroid[p][1],
                 "slip_permille": int(round(s.slip_score * 1000)), "d_total_permille": 0,
                 "n_saturated": 0} for p in range(self.pads)]

    def frames(self, seconds: float, stream: TactileStream | None = None
               ) -> Iterator[TactileFrame]:
        g = self.gripper
        end = g.t.clock() + seconds
        if self.grasp:
            g.wait(min(0.2, seconds / 4))
            g.grasp(3.0, 5.0, 20.0, 25.0)
            self.grasp = False
        while g.t.clock() < end:
            g.poll(0.01)
            for e in g.events():
                if stream is not None:
                    # Tactile faults name their pad in value (firmware/app/tactile_link.h).
                    pad = (e.value >> 16) & 0xFF if e.kind.name.startswith("FAULT") else 0xFF
                    stream.add_event(e.t_event_us, 0, e.kind.name, -1 if pad == 0xFF else pad,
                                     code=int(e.code))
            for f in g.tactile_frames():
                if f.processed.shape != (self.pads, self.rows, self.cols):
                    self.rows, self.cols = f.processed.shape[1:]
                f.features = self._features()
                yield f
