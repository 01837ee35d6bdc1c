# SPDX-License-Identifier: Apache-2.0
"""How fast and how true the firmware's force loop is, against what physics allows.

For each task object type, sampled objects (``hil_sim.scenarios.grasp_campaign.object_for``)
are grasped through the firmware in lockstep (``PlantRig``: the firmware's own grasp,
default closing speed, no width hint, the jaw ``gap_m`` outside the object on each side)
at the middle of their force window, and the plant's true pad force is recorded every
millisecond. Per grasp:

- bound: the fastest possible contact-to-target time from the model's own parameters
  (``physical_bound_s``): both fingers driven at the 45 N PWM clamp from the first touch,
  slowed only by the motors' damping, the object and the pads and belts in series; no
  inertia, no detection delay, so nothing can beat it;
- rise: first touch to the first time the true force is within +-5 % of the target;
- settle: first touch to the last time it leaves that band (within the record);
- overshoot: peak true force over the target before the steps below (%);
- holding: first touch to the HOLDING event, and the true force then (N);
- reported: p95 over the contact of |reported - true| / max(0.1 N, 5 % of true), the
  firmware's own force as telemetry carries it (1.0 = at the issue's tolerance);
- step: after the hold, the target stepped +20 % then -20 %: time from each command to
  within +-5 % of the new target for good (ms, nan = not within 1 s);
- track: a 10 Hz target sequence (the on-board network's rate) within +-20 % of the
  middle for 2 s: RMS of true force minus the target in force (N).

Baselines beside the learned nothing here: the bound is the only reference that matters
for a controller. Run: ``tfg bench force`` (``--record`` writes the results file).
"""

from __future__ import annotations

import math
import platform
import subprocess
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from hil_sim.plant import KINDS

#: The force the PWM clamp presses with at stall (N): the paper's 45 N ceiling.
CLAMP_N = 45.0
BAND = 0.05
REPORT_FLOOR_N = 0.1


@dataclass(frozen=True)
class Protocol:
    """One grasp's script; SI units in the names."""

    gap_m: float = 0.004
    record_s: float = 1.5
    step_settle_s: float = 1.0
    track_s: float = 2.0
    track_period_s: float = 0.1


def pad_damping_N_s_per_m(params=None) -> float:
    """A driven finger's damping at its pad (N*s/m): back-EMF plus the gear's viscous loss,
    through the pulley radius, from the simulated XL430's parameters."""
    from hil_sim.plant import GripperParams

    gp = params or GripperParams()
    sp = gp.servo_params()
    kt = sp.torque_constant_Nm_per_A
    c_shaft = kt * kt / sp.winding_resistance_ohm + sp.viscous_friction_Nm_s_per_rad
    r = gp.transmission.pulley_radius_m
    return c_shaft / (r * r)


def chain_compliance_m_per_N(params=None) -> float:
    """Squeeze per newton the fingers' own pads and belts add, both sides (m/N)."""
    from hil_sim.plant import GripperParams

    gp = params or GripperParams()
    per_finger = 1.0 / gp.pad.stiffness_N_per_m + 1.0 / gp.transmission.belt_stiffness_N_per_m
    return 2.0 * per_finger


def physical_bound_s(obj, target_N: float, params=None, steps: int = 4000) -> float:
    """Least time (s) from first touch to target_N: the squeeze rate is at most
    2 (F_clamp - F) / c, and the squeeze F needs is the object's deformation plus the
    chain's compliance; integrated over the force (inertia and detection left out)."""
    from hil_sim.plant.mechanics import ObjectBody

    c = pad_damping_N_s_per_m(params)
    comp = chain_compliance_m_per_N(params)
    body = ObjectBody(obj)
    t = 0.0
    d_prev, f_prev = 0.0, 0.0
    # March the object's deformation: each step adds its own and the chain's squeeze,
    # covered at the rate the clamp's excess over the force allows.
    d_max = obj.width_m
    dd = d_max / steps
    d = 0.0
    while f_prev < target_N and d < d_max:
        d += dd
        f, _ = body.elastic(d)
        ds = (d - d_prev) + comp * (f - f_prev)
        f_mid = 0.5 * (f + f_prev)
        if f_mid >= CLAMP_N:
            return math.inf
        t += ds / (2.0 * (CLAMP_N - f_mid) / c)
        d_prev, f_prev = d, f
    return t if f_prev >= target_N else math.inf


@dataclass
class Grasp:
    kind: str
    index: int
    target_N: float
    bound_ms: float
    rise_ms: float
    settle_ms: float
    overshoot_pct: float
    holding_ms: float
    holding_N: float
    reported_p95: float
    step_up_ms: float
    step_down_ms: float
    track_rms_N: float


def _band_times(t_ms, f, target):
    inside = np.abs(f - target) <= BAND * target
    first = np.nonzero(inside)[0]
    rise = float(t_ms[first[0]]) if len(first) else math.nan
    outside = np.nonzero(~inside)[0]
    if not len(first):
        settle = math.nan
    elif not len(outside) or outside[-1] + 1 >= len(t_ms):
        settle = math.nan if len(outside) and outside[-1] + 1 >= len(t_ms) else float(t_ms[0])
    else:
        settle = float(t_ms[outside[-1] + 1])
    return rise, settle


def _record(rig, ms: int):
    t, f, rep, st = [], [], [], []
    for _ in range(ms):
        rig.run_ms(1)
        s = rig.fw.grip_status()
        t.append(rig.now_ns / 1e6)
        f.append(rig.true_force_N())
        rep.append(s.force_est_mN / 1000)
        st.append(s.state_name)
    return np.array(t), np.array(f), np.array(rep), st


def _step(rig, target_N: float, settle_s: float) -> float:
    """Command target_N; ms until the true force is within the band for good (nan: not in
    settle_s)."""
    rig.fw.set_force(int(round(target_N * 1000)))
    t, f, _, _ = _record(rig, int(settle_s * 1000))
    t = t - t[0]
    _, settle = _band_times(t, f, target_N)
    return settle


def run_grasp(kind: str, index: int, calib=None, protocol: Protocol = Protocol(),
              seed: int = 0) -> Grasp:
    """One grasp of object index of kind, then the step and tracking tests."""
    from hil_sim.scenarios.grasp_campaign import object_for
    from hil_sim.scenarios.grip_rig import PlantRig

    p = protocol
    obj = object_for(kind, index, seed)
    target = obj.window_mid_N
    rig = PlantRig(obj, jaw_width_m=obj.width_m + 2 * p.gap_m, calib=calib, tactile=False)
    rig.start()
    rig.fw.grasp(int(round(target * 1000)))
    # Closing: wait for the first touch (at most 20 s of approach).
    for _ in range(20000):
        if rig.true_force_N() > 0.005:
            break
        rig.run_ms(1)
    t, f, rep, st = _record(rig, int(p.record_s * 1000))
    t = t - t[0]
    rise, settle = _band_times(t, f, target)
    hold_i = next((i for i, s in enumerate(st) if s == "HOLDING"), None)
    touching = f > 0.01
    err = np.abs(rep - f)[touching] / np.maximum(REPORT_FLOOR_N, BAND * f[touching])
    reported = float(np.percentile(err, 95)) if touching.any() else math.nan
    up = _step(rig, 1.2 * target, p.step_settle_s)
    down = _step(rig, 0.8 * target, p.step_settle_s)
    rig.fw.set_force(int(round(target * 1000)))
    rig.run_ms(300)
    rng = np.random.default_rng(1000 + index)
    sq = []
    n = int(p.track_s / p.track_period_s)
    for _ in range(n):
        goal = target * rng.uniform(1.0 - 4 * BAND, 1.0 + 4 * BAND)
        rig.fw.set_force(int(round(goal * 1000)))
        _, ff, _, _ = _record(rig, int(p.track_period_s * 1000))
        sq.extend(((ff - goal) ** 2).tolist())
    return Grasp(kind, index, target, 1000 * physical_bound_s(obj, target), rise, settle,
                 float(100 * (f.max() - target) / target),
                 float(t[hold_i]) if hold_i is not None else math.nan,
                 float(f[hold_i]) if hold_i is not None else math.nan, reported,
                 up, down, float(math.sqrt(np.mean(sq))))


def _job(args):
    return run_grasp(*args)


def run(kinds=KINDS, samples: int = 5, calib=None, protocol: Protocol = Protocol(),
        jobs: int = 1, each=None) -> list[Grasp]:
    """Every grasp of every kind (samples each), in order; each(results, n), if given, wraps
    the stream of finished grasps (a progress display)."""
    work = [(k, i, calib, protocol) for k in kinds for i in range(samples)]
    wrap = each or (lambda it, n: it)
    if jobs <= 1:
        return list(wrap((_job(w) for w in work), len(work)))
    from concurrent.futures import ProcessPoolExecutor
    from multiprocessing import get_context

    with ProcessPoolExecutor(jobs, mp_context=get_context("spawn")) as ex:
        return list(wrap(ex.map(_job, work), len(work)))


def _q(values, q):
    v = [x for x in values if not math.isnan(x)]
    return float(np.percentile(v, q)) if v else math.nan


def summarise(grasps: list[Grasp]) -> list[dict]:
    """Per kind: medians and p95 of the figures, and how many grasps never got in band."""
    out = []
    for kind in dict.fromkeys(g.kind for g in grasps):
        gs = [g for g in grasps if g.kind == kind]
        row = {"kind": kind, "n": len(gs), "target_N": gs[0].target_N}
        for name in ("bound_ms", "rise_ms", "settle_ms", "overshoot_pct", "holding_ms",
                     "reported_p95", "step_up_ms", "step_down_ms", "track_rms_N"):
            vals = [getattr(g, name) for g in gs]
            row[name] = {"median": _q(vals, 50), "p95": _q(vals, 95),
                         "missing": sum(math.isnan(x) for x in vals)}
        row["rise_over_bound_p95"] = _q([g.rise_ms / g.bound_ms for g in gs], 95)
        out.append(row)
    return out


def table_lines(summary: list[dict]) -> list[str]:
    """The summary as an aligned text table (p95 unless named)."""
    head = (f"{'kind':12s}{'n':>3s}{'bound':>7s}{'rise':>7s}{'rise/b':>7s}{'settle':>8s}"
            f"{'over%':>7s}{'hold':>7s}{'rep95':>7s}{'up':>7s}{'down':>7s}{'trackN':>7s}")
    lines = [head, "-" * len(head)]
    for r in summary:
        def p(name, row=r):
            return row[name]["p95"]
        miss = r["rise_ms"]["missing"]
        lines.append(
            f"{r['kind']:12s}{r['n']:3d}{p('bound_ms'):7.0f}{p('rise_ms'):7.0f}"
            f"{r['rise_over_bound_p95']:7.1f}{p('settle_ms'):8.0f}{p('overshoot_pct'):7.1f}"
            f"{p('holding_ms'):7.0f}{p('reported_p95'):7.1f}{p('step_up_ms'):7.0f}"
            f"{p('step_down_ms'):7.0f}{p('track_rms_N'):7.2f}"
            + (f"  ({miss} never in band)" if miss else ""))
    lines.append("times in ms from first touch, p95 over the samples; rep95: reported force "
                 "error / max(0.1 N, 5 %), p95 over contact; nan: not reached in the record")
    return lines


def machine() -> dict:
    """Where a result came from: host, CPU count, Python, and the commit if in git."""
    import os

    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, check=True,
                                cwd=Path(__file__).resolve().parent).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    return {"host": platform.node(), "machine": platform.machine(), "cpus": os.cpu_count(),
            "python": platform.python_version(), "commit": commit}


def record(path: Path, grasps: list[Grasp], summary: list[dict], command: str) -> None:
    """The results file: JSON (machine, commit, command, per-grasp and summary figures) and
    a Markdown table beside it (same name, .md)."""
    from tfg.cli.output import dumps
    from tfg.fileio import write_atomic

    body = {"format": "tfg-force-bench/1", "command": command, "machine": machine(),
            "summary": summary, "grasps": [asdict(g) for g in grasps]}
    text = dumps(body, indent=1)  # strict JSON: a figure not reached is null
    write_atomic(path, text + "\n")
    md = ["# Force loop benchmark", "", f"`{command}` on {body['machine']['host']} "
          f"({body['machine']['cpus']} CPUs, commit {body['machine']['commit']}), lockstep "
          "simulation.", "", "```"] + table_lines(summary) + ["```", ""]
    write_atomic(path.with_suffix(".md"), "\n".join(md))
