# SPDX-License-Identifier: Apache-2.0
"""The simulator as a judge: sampled units, their own calibration, targets across the window.

Every unit is a different build (``hil_sim.plant.units.sample_unit``: chain friction,
torque constant, winding resistance, pulley, belt and pad stiffness, horn offsets).
Per unit (all in lockstep, through the firmware):

1. ``tfg calib force --sim`` on that unit (``tfg.calib.procedure.run_sim``): its own
   load cell with noise (seeded per unit), a scale error and a tare error;
2. at the middle of each task window, one grasp-and-lift trial
   (``grasp_campaign.run_trial``) of an object sampled for that unit, once with the unit's
   calibration stored and once with the firmware's default table (nothing stored);
3. for the first ``sweep_units`` units, the same trial with the unit's calibration at
   targets across and beyond the window (``SWEEP``: fractions of the window, 0 = its
   bottom, 1 = its top; targets under the firmware's 0.45 N floor are left out).

The objects, the load cell's noise and the units differ from those the default table
and the controller's tuning were set on (the reference build). Baseline beside the
learned nothing: the default table is the trivial calibration; the sweep shows where
failures begin. Run: ``tfg bench units`` (``--record`` writes the results file and a
success-vs-target PNG per object).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import asdict, dataclass, field

import numpy as np

from hil_sim.plant import KINDS
from hil_sim.plant.units import Unit, sample_unit
from tfg.link.messages import PWM_45N_UNCALIBRATED

#: Targets of the sweep as fractions of each window (0: bottom, 1: top).
SWEEP = (-0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5)
#: The firmware's least commandable force (N): lower targets are clamped, so not swept.
MIN_TARGET_N = 0.45


@dataclass
class UnitTrial:
    """One trial on one unit: which calibration, where in the window, what happened."""

    unit: int
    kind: str
    calib: str
    """"unit" (its own `tfg calib force --sim`) or "default" (the firmware's table)."""
    fraction: float
    """Target as a fraction of the object's window (0: bottom, 1: top)."""
    target_N: float
    window_N: tuple[float, float]
    held: bool
    failures: list[str] = field(default_factory=list)
    peak_N: float = math.nan
    end_force_N: float = math.nan
    hold_state: str = ""
    holding_N: float = math.nan
    """True force when the firmware said HOLDING (N)."""
    in_band: bool = False
    """That force was within the band of the target (grasp_campaign.Trial.in_band)."""


@dataclass
class UnitResult:
    """One unit: what was drawn, its calibration's verdict, and its trials."""

    unit: int
    factors: dict
    calib_error: str | None
    """Why the unit's own calibration failed (None: it worked)."""
    force_at_clamp_N: float
    """Stall force this unit presses at the uncalibrated clamp (the strongest build's 45 N
    PWM, what it may press before its own table is stored), by its own table (N)."""
    trials: list[UnitTrial]


def calibrate(unit: Unit, seed: int):
    """The unit's own `tfg calib force --sim` table and its force at the uncalibrated clamp
    (N), or
    (None, nan, why) when the procedure refuses the unit."""
    from tfg.calib.procedure import run_sim
    from tfg.calib.record import to_calib_table
    try:
        res = run_sim(unit.name, plant=unit, seed=seed)
    except (RuntimeError, ValueError) as exc:
        return None, math.nan, str(exc)
    table = to_calib_table(res.doc)
    pwms, forces = zip(*table.points, strict=True)
    at_clamp = float(np.interp(PWM_45N_UNCALIBRATED, pwms, forces)) / 1000
    return table, at_clamp, None


def _target_N(window: tuple[float, float], fraction: float) -> float:
    lo, hi = window
    return lo + fraction * (hi - lo)


def _trial(unit: Unit, kind: str, calib_name: str, table, fraction: float, seed: int,
           protocol) -> UnitTrial:
    from hil_sim.scenarios.grasp_campaign import object_for, run_trial

    obj = object_for(kind, unit.index, seed)
    window = tuple(obj.force_window_N)
    target = _target_N(window, fraction)
    t = run_trial(obj, table, int(round(target * 1000)), protocol, unit.index, unit=unit)
    return UnitTrial(unit.index, kind, calib_name, fraction, target, window, t.held,
                     t.failures, t.peak_N, t.end_force_N, t.hold_state, t.holding_N, t.in_band)


def run_unit(index: int, seed: int = 0, kinds=KINDS, sweep: tuple[float, ...] = (),
             protocol=None) -> UnitResult:
    """Everything for unit index: calibrate, the middle trials, the sweep (if given)."""
    from hil_sim.scenarios.grasp_campaign import Protocol

    protocol = protocol or Protocol()
    unit = sample_unit(np.random.default_rng((seed, 7919, index)), index)
    table, at_clamp, why = calibrate(unit, seed=10_000 + 97 * seed + index)
    trials = []
    for kind in kinds:
        trials.append(_trial(unit, kind, "default", None, 0.5, seed, protocol))
        if table is not None:
            trials.append(_trial(unit, kind, "unit", table, 0.5, seed, protocol))
    for kind in kinds if table is not None else ():
        window = object_window(kind)
        for f in sweep:
            if f != 0.5 and _target_N(window, f) >= MIN_TARGET_N:
                trials.append(_trial(unit, kind, "unit", table, f, seed, protocol))
    return UnitResult(index, unit.factors, why, at_clamp, trials)


def object_window(kind: str) -> tuple[float, float]:
    """The force window of a kind (N): the same for every sample of it."""
    from hil_sim.scenarios.grasp_campaign import object_for

    return tuple(object_for(kind, 0).force_window_N)


def _job(args) -> UnitResult:
    return run_unit(*args)


def run(n_units: int = 50, sweep_units: int = 10, seed: int = 0, kinds=KINDS,
        sweep: tuple[float, ...] = SWEEP, jobs: int = 1, each=None) -> list[UnitResult]:
    """All units (the first sweep_units also swept), in jobs processes; each(results, n)
    wraps the stream of finished units (a progress display)."""
    work = [(i, seed, tuple(kinds), sweep if i < sweep_units else ()) for i in range(n_units)]
    wrap = each or (lambda it, n: it)
    if jobs <= 1:
        return list(wrap((_job(w) for w in work), len(work)))
    from concurrent.futures import ProcessPoolExecutor
    from multiprocessing import get_context

    with ProcessPoolExecutor(jobs, mp_context=get_context("spawn")) as ex:
        return list(wrap(ex.map(_job, work), len(work)))


def _trials(results: list[UnitResult]) -> list[UnitTrial]:
    return [t for r in results for t in r.trials]


def middle_summary(results: list[UnitResult]) -> list[dict]:
    """Per kind and calibration at the window's middle: held share and failure counts."""
    trials = [t for t in _trials(results) if t.fraction == 0.5]
    out = []
    for kind in dict.fromkeys(t.kind for t in trials):
        for calib in ("unit", "default"):
            ts = [t for t in trials if t.kind == kind and t.calib == calib]
            if not ts:
                continue
            fails = Counter(f for t in ts for f in t.failures)
            out.append({"kind": kind, "calib": calib, "n": len(ts),
                        "held_pct": 100.0 * sum(t.held for t in ts) / len(ts),
                        "in_band_pct": 100.0 * sum(t.in_band for t in ts) / len(ts),
                        "failures": dict(sorted(fails.items()))})
    return out


def sweep_summary(results: list[UnitResult]) -> list[dict]:
    """Per kind and target fraction (unit calibration): held share and failures."""
    trials = [t for t in _trials(results) if t.calib == "unit"]
    swept = {r.unit for r in results if any(t.fraction != 0.5 for t in r.trials)}
    trials = [t for t in trials if t.unit in swept]
    out = []
    for kind in dict.fromkeys(t.kind for t in trials):
        for f in sorted({t.fraction for t in trials if t.kind == kind}):
            ts = [t for t in trials if t.kind == kind and t.fraction == f]
            fails = Counter(x for t in ts for x in t.failures)
            out.append({"kind": kind, "fraction": f, "target_N": ts[0].target_N,
                        "n": len(ts), "held_pct": 100.0 * sum(t.held for t in ts) / len(ts),
                        "in_band_pct": 100.0 * sum(t.in_band for t in ts) / len(ts),
                        "failures": dict(sorted(fails.items()))})
    return out


def unit_lines(results: list[UnitResult]) -> list[str]:
    """How the units' calibrations went, and what the 45 N PWM presses on them."""
    ok = [r for r in results if r.calib_error is None]
    clamp = [r.force_at_clamp_N for r in ok]
    lines = [f"units: {len(results)}; own calibration refused on {len(results) - len(ok)}"]
    lines += [f"  unit {r.unit}: {r.calib_error}" for r in results if r.calib_error]
    if clamp:
        over = sum(c > 45.0 for c in clamp)
        lines.append(f"stall force at the uncalibrated clamp ({PWM_45N_UNCALIBRATED} counts) "
                     f"by each unit's own table: {min(clamp):.1f}..{max(clamp):.1f} N; {over} "
                     f"of {len(clamp)} units above 45 N")
    return lines


def table_lines(results: list[UnitResult]) -> list[str]:
    """The middle and the sweep as aligned text."""
    lines = unit_lines(results) + [
        "", "window middle: held % / HOLDING in band % (failures)",
        f"{'kind':12s}{'own calibration':36s}{'default table':36s}"]
    mid = middle_summary(results)
    for kind in dict.fromkeys(m["kind"] for m in mid):
        cells = []
        for calib in ("unit", "default"):
            m = next((x for x in mid if x["kind"] == kind and x["calib"] == calib), None)
            fails = ", ".join(f"{k} {v}" for k, v in m["failures"].items()) if m else ""
            cells.append(f"{m['held_pct']:3.0f} / {m['in_band_pct']:3.0f} % of {m['n']:3d} "
                         f"{fails[:16]:16s}" if m else "-")
        lines.append(f"{kind:12s}" + "".join(f"{c:36s}" for c in cells))
    sw = sweep_summary(results)
    if sw:
        lines += ["", "sweep (own calibration): target N -> held %, HOLDING in band % "
                      "(failures)"]
        for kind in dict.fromkeys(s["kind"] for s in sw):
            lo, hi = object_window(kind)
            lines.append(f"{kind}: window {lo:g}-{hi:g} N")
            for s in (x for x in sw if x["kind"] == kind):
                fails = ", ".join(f"{k} {v}" for k, v in s["failures"].items()) or "-"
                lines.append(f"  {s['fraction']:+5.2f}  {s['target_N']:6.2f} N  "
                             f"{s['held_pct']:5.0f} % of {s['n']:2d}  "
                             f"in band {s['in_band_pct']:3.0f} %  {fails}")
    return lines


def plot_curves(results: list[UnitResult], out_dir) -> list:
    """One PNG per object kind: held share against the target, the window shaded, failure
    counts per cause. Returns the paths written."""
    import matplotlib

    matplotlib.use("Agg")
    from pathlib import Path

    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    sw = sweep_summary(results)
    paths = []
    for kind in dict.fromkeys(s["kind"] for s in sw):
        rows = [s for s in sw if s["kind"] == kind]
        x = [s["target_N"] for s in rows]
        fig, ax = plt.subplots(figsize=(6.4, 3.6))
        lo, hi = object_window(kind)
        ax.axvspan(lo, hi, color="0.9", label="task window")
        ax.plot(x, [s["held_pct"] for s in rows], "o-", color="k", label="held %")
        causes = sorted({c for s in rows for c in s["failures"]})
        for c in causes:
            ax.plot(x, [100.0 * s["failures"].get(c, 0) / s["n"] for s in rows], ".--",
                    label=f"{c} %")
        ax.set_xlabel("commanded grip force (N)")
        ax.set_ylabel("% of trials")
        ax.set_ylim(-5, 105)
        ax.set_title(f"{kind}: success against target, {rows[0]['n']} sampled units, "
                     "own calibration", fontsize=9)
        ax.legend(fontsize=7, loc="best")
        fig.tight_layout()
        path = out_dir / f"units_{kind}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        paths.append(path)
    return paths


def to_doc(results: list[UnitResult]) -> dict:
    """Everything, JSON-ready."""
    return {"units": [asdict(r) for r in results], "middle": middle_summary(results),
            "sweep": sweep_summary(results)}


def record(path, results: list[UnitResult], command: str) -> None:
    """The results file (JSON: machine, commit, command, every unit and trial), a Markdown
    table beside it (same name, .md) and the PNGs in the same folder."""
    from pathlib import Path

    from hil_sim.scenarios.force_bench import machine
    from tfg.cli.output import dumps
    from tfg.fileio import write_atomic

    path = Path(path)
    body = {"format": "tfg-unit-campaign/1", "command": command, "machine": machine(),
            **to_doc(results)}
    write_atomic(path, dumps(body, indent=1) + "\n")
    pngs = plot_curves(results, path.parent)
    m = body["machine"]
    md = ["# Sampled units: own calibration, default table, target sweeps", "",
          f"`{command}` on {m['host']} ({m['cpus']} CPUs, commit {m['commit']}), lockstep "
          "simulation.", "", "```"] + table_lines(results) + ["```", ""]
    md += [f"![{p.stem}]({p.name})" for p in pngs] + [""]
    write_atomic(path.with_suffix(".md"), "\n".join(md))
