# SPDX-License-Identifier: Apache-2.0
"""Closed-loop holds of the five task objects, through the firmware's own grasp.

Each trial is one sampled object (``hil_sim.plant.sample_object``) between the
fingers of the gripper plant, with the host-compiled firmware in lockstep
(``PlantRig``): the firmware's grasp state machine and force controller do the
whole grasp; this scenario only issues the commands a host would and moves the
"hand" (the plant's lift / vine retreat inputs). The plant decides what
happened. One trial (``Protocol``, times in simulated seconds):

1. the jaw starts ``gap_m`` (4 mm) outside the object on each side;
2. ``grasp(target)`` at the middle of the object's force window, default speed
   (4 mm/s jaw, no width hint), default ceiling (45 N);
3. wait for HOLDING (at most ``settle_limit_s``); a grasp that ends anywhere
   else fails as ``no_hold``;
4. stay on the table ``table_hold_s`` (soft objects creep to the target);
5. vine tomato only: the hand retreats at ``retreat_m_s`` until the pedicel
   detaches (at most ``retreat_limit_s``; else ``not_detached``);
6. lift at ``lift_accel_m_s2`` for ``lift_s``, carry ``carry_s`` (gravity only).

A trial is held when the plant saw no slip, drop, over-deformation, breakage
or spill (``GraspOutcome.stable``) and, for a vine tomato, the fruit came off
its stem. Overshoot = (peak squeeze - target) / target, the peak taken over
steps 2-4 (closing, contact, settling, resting: before the hand moves).

Run: ``python -m hil_sim.scenarios.grasp_campaign --calib calib/sim_unit.json``
(100 objects per type; ``--calib default`` for the firmware's built-in table).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from multiprocessing import get_context

import numpy as np

from hil_sim.plant import KINDS, sample_object
from hil_sim.scenarios.grip_rig import SIM_UNIT_CALIB, load_calib
from tfg.link.calib_table import CalibTable

#: Failure kinds, in the order they are reported.
FAILURES = ("no_hold", "slip", "drop", "over_deformation", "break", "spill", "not_detached")
#: HOLDING is honest when the true force is within this share of the target (1) ...
HOLD_BAND = 0.05
#: ... or within this much of it, whichever is more (N).
HOLD_BAND_FLOOR_N = 0.1
#: The deliberate damage case: a chip closed on at this force (mN) must break.
CHIP_BREAK_mN = 3000


@dataclass(frozen=True)
class Protocol:
    """One trial's script (see the module text); SI units in the names."""

    gap_m: float = 0.004
    settle_limit_s: float = 15.0
    table_hold_s: float = 0.5
    retreat_m_s: float = 0.03
    retreat_limit_s: float = 2.0
    lift_accel_m_s2: float = 2.0
    lift_s: float = 0.3
    carry_s: float = 1.0
    tactile: bool = False
    """Render the pads into the firmware's tactile scan (its onset and slip events then
    join the grasp). Off by default: these are the force path's figures, contact seen
    from the motors' load and the fingers' speed alone."""


@dataclass
class Trial:
    """What one trial did: forces in N, times in s of simulated time."""

    kind: str
    index: int
    target_N: float
    width_mm: float
    hold_state: str
    """Firmware state when closing ended (HOLDING for a grasp that settled)."""
    t_holding_s: float
    """From the grasp command to HOLDING (s); nan if it never got there."""
    peak_N: float
    overshoot_pct: float
    end_force_N: float
    """True squeeze at the end of the trial (mean of 50 ms)."""
    end_state: str
    """Firmware state at the end (HOLDING, SLIP, PART_LOST, ...)."""
    failures: list[str] = field(default_factory=list)
    holding_N: float = float("nan")
    """True squeeze when the firmware said HOLDING (N); nan if it never did."""

    @property
    def held(self) -> bool:
        return not self.failures

    @property
    def in_band(self) -> bool:
        """HOLDING was said with the true force within the band of the target."""
        return abs(self.holding_N - self.target_N) <= max(HOLD_BAND_FLOOR_N,
                                                          HOLD_BAND * self.target_N)


def object_for(kind: str, index: int, seed: int = 0):
    """The index-th sampled object of kind in the campaign with seed (reproducible alone)."""
    return sample_object(kind, np.random.default_rng((seed, KINDS.index(kind), index)))


def _failures(out, kind: str) -> list[str]:
    found = [("slip", out.slipped), ("drop", out.dropped),
             ("over_deformation", out.over_deformed), ("break", out.broken),
             ("spill", out.spilled_m3 > 0.0),
             ("not_detached", kind == "vine_tomato" and not out.detached)]
    return [name for name, hit in found if hit]


def run_trial(obj, calib: CalibTable | None, target_mN: int | None = None,
              protocol: Protocol = Protocol(), index: int = 0, unit=None) -> Trial:
    """One close-and-hold of obj through the firmware; calib None = the firmware's default
    table (nothing stored), else that table stored as if `tfg calib force` had put it;
    unit: the gripper (``hil_sim.plant.units.Unit``), default the reference build."""
    from hil_sim.scenarios.grip_rig import PlantRig

    p = protocol
    target = int(round(obj.window_mid_N * 1000)) if target_mN is None else int(target_mN)
    build = {} if unit is None else {"params": unit.params, "servo_base": unit.servo_base}
    rig = PlantRig(obj, jaw_width_m=obj.width_m + 2 * p.gap_m, calib=calib, tactile=p.tactile,
                   **build)
    rig.start()  # refuses to go on if the firmware did not take calib
    t0 = rig.now_ns
    rc = rig.fw.grasp(target)
    if rc not in (0, 300, 301):  # OK, or a LIMIT_FORCE clamp it reports and uses
        raise RuntimeError(f"the firmware refused grasp({target} mN): tfg_err {rc}")
    state = "CLOSING"
    t_end = t0 + int(p.settle_limit_s * 1e9)
    while state in ("CLOSING", "CONTACT") and rig.now_ns < t_end:
        rig.run_ms(1)
        state = rig.fw.grip_status().state_name
    t_hold = (rig.now_ns - t0) / 1e9 if state == "HOLDING" else float("nan")
    holding_N = rig.true_force_N() if state == "HOLDING" else float("nan")
    rig.run_ms(p.table_hold_s * 1000)
    peak = rig.plant.outcome().peak_force_N
    failures = [] if state == "HOLDING" else ["no_hold"]
    if obj.vine is not None and rig.plant.body.present:
        rig.plant.set_retreat(p.retreat_m_s)
        t_stop = rig.now_ns + int(p.retreat_limit_s * 1e9)
        while (rig.now_ns < t_stop and rig.plant.body.attached and rig.plant.body.present):
            rig.run_ms(20)
        rig.plant.set_retreat(0.0)
    if rig.plant.body.present:
        rig.plant.set_lift(p.lift_accel_m_s2)
        rig.run_ms(p.lift_s * 1000)
        rig.plant.set_lift(0.0)
        rig.run_ms(p.carry_s * 1000)
    end_force = rig.mean_force_N(50)
    failures += _failures(rig.plant.outcome(), obj.kind)
    t_N = target / 1000
    return Trial(obj.kind, index, t_N, obj.width_m * 1e3, state, t_hold, peak,
                 100.0 * (peak - t_N) / t_N, end_force, rig.fw.grip_status().state_name,
                 failures, holding_N)


def _job(args: tuple) -> Trial:
    kind, index, seed, calib, target_mN, protocol = args
    return run_trial(object_for(kind, index, seed), calib, target_mN, protocol, index)


def run_campaign(calib: CalibTable | None, kinds: tuple[str, ...] = KINDS, n: int = 100,
                 seed: int = 0, jobs: int = 1, protocol: Protocol = Protocol(),
                 target_mN: int | None = None, each=None) -> list[Trial]:
    """n objects of each kind (window middle unless target_mN), in jobs processes (each
    loads its own firmware: the lockstep library holds one instance per process);
    each(trials, count), if given, wraps the stream of finished trials (a progress display)."""
    work = [(k, i, seed, calib, target_mN, protocol) for k in kinds for i in range(n)]
    wrap = each or (lambda it, count: it)
    if jobs <= 1:
        return list(wrap((_job(w) for w in work), len(work)))
    with ProcessPoolExecutor(jobs, mp_context=get_context("spawn")) as pool:
        return list(wrap(pool.map(_job, work, chunksize=4), len(work)))


@dataclass
class KindSummary:
    """One object type's figures: held share (%), failures by kind, overshoot (%)."""

    kind: str
    n: int
    held: int
    failures: dict[str, int]
    overshoot_max_pct: float
    overshoot_mean_pct: float
    t_holding_mean_s: float
    end_error_max_N: float
    """Largest |end force - target| among the held trials (N)."""
    in_band: int = 0
    """Trials whose HOLDING came with the true force in the band (count)."""

    @property
    def held_pct(self) -> float:
        return 100.0 * self.held / self.n if self.n else float("nan")


def summarise(trials: list[Trial]) -> list[KindSummary]:
    out = []
    for kind in dict.fromkeys(t.kind for t in trials):
        ts = [t for t in trials if t.kind == kind]
        fails = Counter(f for t in ts for f in t.failures)
        held = [t for t in ts if t.held]
        times = [t.t_holding_s for t in ts if t.t_holding_s == t.t_holding_s]
        out.append(KindSummary(
            kind, len(ts), len(held), {f: fails[f] for f in FAILURES if fails[f]},
            max(t.overshoot_pct for t in ts), sum(t.overshoot_pct for t in ts) / len(ts),
            sum(times) / len(times) if times else float("nan"),
            max((abs(t.end_force_N - t.target_N) for t in held), default=float("nan")),
            sum(t.in_band for t in ts)))
    return out


def report_lines(summary: list[KindSummary], chip: list[Trial] | None) -> list[str]:
    lines = ["type         n  held %  failures                 overshoot max / mean %  "
             "to HOLDING s  end error max N  HOLDING in band %"]
    for s in summary:
        fails = ", ".join(f"{k} {v}" for k, v in s.failures.items()) or "-"
        lines.append(f"{s.kind:11s} {s.n:3d} {s.held_pct:7.1f}  {fails:24s} "
                     f"{s.overshoot_max_pct:+8.1f} / {s.overshoot_mean_pct:+6.1f}     "
                     f"{s.t_holding_mean_s:9.2f}  {s.end_error_max_N:10.3f}  "
                     f"{100.0 * s.in_band / s.n:12.0f}")
    lines.append(f"in band: the true force within max({HOLD_BAND_FLOOR_N} N, "
                 f"{100 * HOLD_BAND:g} %) of the target when the firmware said HOLDING")
    if chip is not None:
        broken = sum("break" in t.failures for t in chip)
        peak = max(t.peak_N for t in chip)
        lines.append(f"chip at {CHIP_BREAK_mN / 1000:g} N: {broken} of {len(chip)} broken "
                     f"(peak squeeze up to {peak:.2f} N)")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calib", default=SIM_UNIT_CALIB,
                    help=f"calibration: a calib/<unit>.json file (default {SIM_UNIT_CALIB}, "
                         "from `tfg calib force --sim`), 'default' (the firmware's table) or "
                         "'rig' (the rig's quick true-force calibration)")
    ap.add_argument("--n", type=int, default=100, help="objects per type (default 100)")
    ap.add_argument("--kinds", default=",".join(KINDS))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--chip-n", type=int, default=20,
                    help=f"chips closed on at {CHIP_BREAK_mN / 1000:g} N (default 20; 0: none)")
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--json", default=None, help="write every trial here")
    ap.add_argument("--tactile", action="store_true",
                    help="simulate the tactile pads too (their events join the grasp)")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    args = ap.parse_args(argv)
    kinds = tuple(k.strip() for k in args.kinds.split(",") if k.strip())
    unknown = [k for k in kinds if k not in KINDS]
    if unknown or args.n < 1:
        ap.error(f"--kinds takes {', '.join(KINDS)} and --n at least 1 (got {args.kinds!r}, "
                 f"{args.n})")
    try:
        calib = load_calib(args.calib)
    except ValueError as exc:
        ap.error(str(exc))
    t_wall = time.time()
    from tfg.cli import progress

    def shown_as(what: str):
        return lambda items, count: progress.steps(items, count, what, enabled=not args.quiet)

    protocol = Protocol(tactile=args.tactile)
    trials = run_campaign(calib, kinds, args.n, args.seed, args.jobs, protocol,
                          each=shown_as("grasps"))
    chip = (run_campaign(calib, ("chip",), args.chip_n, args.seed + 1, args.jobs, protocol,
                         target_mN=CHIP_BREAK_mN, each=shown_as("chips at 3 N"))
            if args.chip_n > 0 else None)
    print(f"calibration: {args.calib}; {args.n} objects per type, seed {args.seed}"
          + ("; tactile pads simulated" if args.tactile else ""))
    for line in report_lines(summarise(trials), chip):
        print(line)
    print(f"({time.time() - t_wall:.0f} s wall, {args.jobs} processes)")
    if args.json:
        from tfg.fileio import write_atomic

        doc = {"calib": args.calib, "trials": [asdict(t) for t in trials],
               "chip_3N": [asdict(t) for t in chip or []]}
        write_atomic(args.json, json.dumps(doc, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
