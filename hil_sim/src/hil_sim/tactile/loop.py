# SPDX-License-Identifier: Apache-2.0
"""The tactile path inside the whole firmware: scan rate, onset-to-CONTACT, held sum.

Unlike ``hil_sim.tactile.scenarios`` (tactile_app alone), everything here runs the
complete host-compiled firmware (``fw_main``: bus, tactile, bridge, grip, link) in
lockstep with the gripper plant, whose pad contacts the pad model renders into the
firmware's ADC (``hil_sim.tactile.plant_feed``)::

    python -m hil_sim.tactile.loop                  # all three, full size (several minutes)
    python -m hil_sim.tactile.loop --only scan onset
    python -m hil_sim.tactile.loop --hold-min 10 --json

Times are simulated. Needs a lockstep build (``make build`` or $TFG_FW_LIB).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace

import numpy as np

from hil_sim.plant import sample_object
from hil_sim.scenarios.grip_rig import PlantRig
from hil_sim.tactile.params import PadParams

GAP_M = 4e-3  # air between each finger and the object at the start (m)
MS = 1_000_000


def _rig(kind: str = "tomato", seed: int = 1, tactile=True, faults=(None, None)) -> PlantRig:
    obj = sample_object(kind, seed)
    rig = PlantRig(
        obj,
        jaw_width_m=obj.width_m + 2 * GAP_M,
        tactile=tactile,
        tactile_faults=faults,
        tactile_seed=seed,
    )
    rig.obj = obj
    rig.start()
    return rig


def _grasp(rig: PlantRig, force_N: float | None = None) -> None:
    obj = rig.obj
    target = force_N if force_N is not None else obj.window_mid_N
    lo, hi = obj.force_window_N
    rc = rig.fw.grasp(
        int(target * 1000), int(min(45.0, hi * 1.5) * 1000), 20000, int(obj.width_m * 1e6)
    )
    if rc not in (0, 300, 301, 302, 303, 304):
        raise RuntimeError(f"grasp refused by the firmware: {rc}")


def scan_rate(seconds: float = 1.0) -> dict:
    """Full-frame rate of both pads inside the whole firmware, gripper idle and open."""
    rig = _rig()
    ft = rig.tactile.fw_tactile
    ft.records()
    recs = []
    for _ in range(int(seconds * 10)):
        rig.run_ms(100)  # the records ring holds 256 frames (~0.47 s)
        recs += ft.records()
    ends = np.array([r.t_end_us for r in recs], dtype=float)
    period_us = float(np.diff(ends).mean())
    seqs = np.array([r.seq for r in recs])
    st = ft.scan_stats()
    return {
        "seconds": seconds,
        "frames": len(recs),
        "frame_period_us": period_us,
        "rate_hz": 1e6 / period_us,
        "seq_gaps": int(np.sum(np.diff(seqs) != 1)),
        "records_lost": ft.records_lost,
        "scan_overruns": st["overruns"],
        "scan_timeouts": st["timeouts"],
        "max_frame_us": st["max_frame_us"],
        "fw_steps_per_s": rig.fw.steps / (rig.now_ns / 1e9),
    }


def _contact_time(rig: PlantRig, limit_s: float = 4.0) -> tuple[float, float, str, float]:
    """Grasp; returns the times (s) of the first physical contact and of CLOSING->CONTACT,
    why CONTACT was entered, and the time of the tactile onset handed to the grasp (NaN if
    none)."""
    rig.fw.grip_events()
    _grasp(rig)
    end = rig.now_ns + int(limit_s * 1e9)
    while rig.now_ns < end:
        rig.run_ms(5)
        for e in rig.fw.grip_events():
            if e.kind == "STATE" and e.to_state == "CONTACT":
                touch = [ev.t_ns for ev in rig.plant.events.of("contact")]
                if not touch:
                    raise RuntimeError("CONTACT without a physical contact")
                onset = float("nan")
                if rig.tactile is not None and rig.tactile.fw_tactile.bridge()["onsets_used"]:
                    onset = rig.tactile.fw_tactile.bridge()["closing_onset_t_us"] / 1e6
                return min(touch) / 1e9, e.t_us / 1e6, e.why, onset
    raise RuntimeError(f"no CONTACT within {limit_s} s")


def onset_to_contact(
    n: int = 5, kinds: tuple[str, ...] = ("tomato", "tofu", "chip", "dropper", "vine_tomato")
) -> dict:
    """Latency from the first physical pad contact to the grasp's CONTACT state, with the
    pads (tactile onset) and without them (velocity/load), over n objects of each kind."""
    rows = []
    for kind in kinds:
        for seed in range(1, n + 1):
            row = {"kind": kind, "seed": seed}
            for name, tactile in (("tactile", True), ("force", False)):
                t_touch, t_contact, why, t_onset = _contact_time(_rig(kind, seed, tactile))
                row[f"{name}_ms"] = (t_contact - t_touch) * 1e3
                row[f"{name}_why"] = why
                if name == "tactile" and why == "TACTILE":
                    row["onset_to_contact_ms"] = (t_contact - t_onset) * 1e3
            rows.append(row)
    tact = np.array([r["tactile_ms"] for r in rows])
    force = np.array([r["force_ms"] for r in rows])
    o2c = np.array([r["onset_to_contact_ms"] for r in rows if "onset_to_contact_ms" in r])
    return {
        "grasps": len(rows),
        "onset_to_contact_ms_median": float(np.median(o2c)) if o2c.size else None,
        "onset_to_contact_ms_max": float(o2c.max()) if o2c.size else None,
        "tactile_ms_median": float(np.median(tact)),
        "tactile_ms_max": float(tact.max()),
        "force_ms_median": float(np.median(force)),
        "force_ms_max": float(force.max()),
        "by_tactile": sum(r["tactile_why"] == "TACTILE" for r in rows),
        "tactile_earlier": int(np.sum(tact < force)),
        "rows": rows,
    }


def hold(minutes: float = 10.0, pad: PadParams | None = None, sample_ms: float = 100.0) -> dict:
    """Grasp a tomato, hold it for `minutes` with the pads' drift on; the tactile sum of
    both pads (frame records) over time, and what a re-capture during the hold gets."""
    rig = _rig("tomato", 1, tactile=pad or True)
    ft = rig.tactile.fw_tactile
    _grasp(rig)
    end = rig.now_ns + 4000 * MS
    while rig.fw.grip_status().state_name != "HOLDING" and rig.now_ns < end:
        rig.run_ms(20)
    if rig.fw.grip_status().state_name != "HOLDING":
        raise RuntimeError(f"grasp did not reach HOLDING ({rig.fw.grip_status().state_name})")
    rig.run_ms(3000)  # the force settles (the sum follows it for ~3 s after HOLDING)
    ft.records()
    t0 = rig.now_ns
    t_s, sums, force = [], [], []
    refused = None
    while rig.now_ns - t0 < minutes * 60e9:
        rig.run_ms(sample_ms)
        recs = ft.records()
        if recs:
            t_s.append((rig.now_ns - t0) / 1e9)
            sums.append(
                float(np.mean([r.feat[0].total_counts + r.feat[1].total_counts for r in recs]))
            )
            force.append(rig.true_force_N())
        if refused is None and rig.now_ns - t0 >= minutes * 30e9:
            refused = int(ft.lib.tactile_app_capture_baseline())
    sums_a = np.array(sums)
    n_edge = max(1, len(sums_a) // 20)
    first, last = float(sums_a[:n_edge].mean()), float(sums_a[-n_edge:].mean())
    f = np.array(force)
    return {
        "minutes": minutes,
        "state": rig.fw.grip_status().state_name,
        "sum_start": first,
        "sum_end": last,
        "change_pct": 100 * (last - first) / first,
        "max_dev_pct": float(100 * np.abs(sums_a - first).max() / first),
        "force_change_pct": float(
            100 * (f[-n_edge:].mean() - f[:n_edge].mean()) / f[:n_edge].mean()
        ),
        "bridge": ft.bridge(),
        "recapture_during_hold": refused,
        "trace_t_s": t_s,
        "trace_sum": sums,
    }


def compressed_drift(tau_s: float = 10.0) -> PadParams:
    """The default pad with its warm-up time constant shortened to tau_s (s), so a short
    hold sees the whole temperature drift (tests)."""
    return replace(PadParams(), temp_tau_s=tau_s)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m hil_sim.tactile.loop", description="Tactile path inside the whole firmware."
    )
    ap.add_argument(
        "--only", nargs="+", choices=("scan", "onset", "hold"), default=("scan", "onset", "hold")
    )
    ap.add_argument("--hold-min", type=float, default=10.0, help="hold length (min)")
    ap.add_argument("--onset-n", type=int, default=5, help="objects per kind")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    out: dict = {}
    for name in args.only:
        t0 = time.perf_counter()
        if name == "scan":
            out[name] = scan_rate()
        elif name == "onset":
            out[name] = onset_to_contact(args.onset_n)
        else:
            out[name] = hold(args.hold_min)
            out[name].pop("trace_t_s")
            out[name].pop("trace_sum")
        out[name]["_wall_s"] = round(time.perf_counter() - t0, 1)
        if not args.json:
            res = {k: v for k, v in out[name].items() if k != "rows"}
            print(f"{name}: {res}", flush=True)
    if args.json:
        json.dump(out, sys.stdout, indent=2)
        print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
