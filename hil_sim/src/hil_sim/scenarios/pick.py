# SPDX-License-Identifier: Apache-2.0
"""Pick one simulated object with force control, through the real host link.

The host talks to the host-compiled firmware over the framed link exactly as
to a board (``Gripper`` over ``LockstepTransport``): handshake, grasp at a
force inside the object's window, lift (the plant stops supporting it and
accelerates it upward), hold, put down, release. The plant decides what
happened: held, slipped, dropped, crushed.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from hil_sim.lockstep_transport import LockstepTransport
from hil_sim.plant import sample_object
from hil_sim.scenarios.grip_rig import PlantRig
from tfg.gripper import Gripper

GAP_MM = 4.0  # air between each finger and the object at the start (mm)


#: Longest wait for HOLDING before the lift goes on without it (s of simulated time).
HOLD_WAIT_S = 10.0


@dataclass
class PickReport:
    """Outcome of one pick; forces in N, times in s of simulated time."""

    object_kind: str
    object_width_mm: float
    target_N: float
    outcome: str
    peak_force_N: float
    tracking_rms_N: float
    slip_mm: float
    states: list[str] = field(default_factory=list)
    trace_t_s: list[float] = field(default_factory=list, repr=False)
    trace_true_N: list[float] = field(default_factory=list, repr=False)
    trace_est_N: list[float] = field(default_factory=list, repr=False)
    tact_t_s: list[float] = field(default_factory=list, repr=False)
    tact_sum: list[tuple[int, int]] = field(default_factory=list, repr=False)
    tactile_onsets: int = 0  # contact onsets the firmware handed to the grasp (count)
    tact_sum_peak: int = 0   # largest telemetry tact_sum, both pads together (counts)
    t_holding_s: float = float("nan")  # when telemetry first said HOLDING (s); nan: never
    holding_true_N: float = float("nan")  # the plant's grip force then (N)

    def as_dict(self) -> dict:
        d = asdict(self)
        for k in ("trace_t_s", "trace_true_N", "trace_est_N", "tact_t_s", "tact_sum"):
            d.pop(k)
        return d

    def render(self) -> str:
        return "\n".join([
            f"object: {self.object_kind}, {self.object_width_mm:.1f} mm wide; "
            f"target {self.target_N:.2f} N",
            f"grasp states: {' -> '.join(self.states)}",
            f"outcome: {self.outcome.upper()}",
            f"peak force {self.peak_force_N:.2f} N, tracking error {self.tracking_rms_N:.2f} N RMS "
            f"while holding, slip {self.slip_mm:.2f} mm",
            f"tactile: peak sum {self.tact_sum_peak} counts, {self.tactile_onsets} onsets "
            f"handed to the grasp",
            f"HOLDING at {self.t_holding_s:.2f} s with {self.holding_true_N:.2f} N true force "
            f"(the lift waits for it)" if self.t_holding_s == self.t_holding_s
            else "never HOLDING: lifted after the wait ran out",
        ])


def run_pick(kind: str = "tomato", seed: int = 1, force_N: float | None = None,
             lift_accel_m_s2: float = 2.0, hold_s: float = 2.0) -> PickReport:
    """Grasp, lift, hold and put down one sampled object; report what the plant saw."""
    obj = sample_object(kind, seed)
    rig = PlantRig(obj, jaw_width_m=obj.width_m + 2 * GAP_MM * 1e-3)
    trace: tuple[list[float], list[float], list[float]] = ([], [], [])
    last_est = [0.0]

    def probe(r) -> None:
        t = r.now_ns / 1e9
        if not trace[0] or t - trace[0][-1] >= 0.005:
            trace[0].append(t)
            trace[1].append(r.true_force_N())
            trace[2].append(last_est[0])

    transport = LockstepTransport(rig, on_advance=probe)
    gripper = Gripper(transport)
    gripper.connect()
    states: list[str] = []
    tact: tuple[list[float], list[tuple[int, int]]] = ([], [])

    def on_state(s) -> None:
        last_est[0] = s.force_N
        tact[0].append(s.t_s)
        tact[1].append(tuple(s.tact_sum))
        name = s.grasp_state
        if not states or states[-1] != name:
            states.append(name)

    gripper.subscribe(on_state)
    lo, hi = obj.force_window_N
    target = force_N if force_N is not None else obj.window_mid_N
    gripper.grasp(target, ceiling_N=min(45.0, hi * 1.5), speed=20.0,
                  width_hint=obj.width_m * 1e3)
    # Close, contact, settle: the lift waits for HOLDING (the force in its band), at most
    # HOLD_WAIT_S, and goes on anyway (the report says so) if it never comes.
    t_holding, holding_N = float("nan"), float("nan")
    end = rig.now_ns / 1e9 + HOLD_WAIT_S
    while rig.now_ns / 1e9 < end:
        gripper.wait(0.005)
        if gripper.state().grasp_state == "HOLDING":
            t_holding, holding_N = rig.now_ns / 1e9, rig.true_force_N()
            break
    gripper.wait(0.2)
    t_hold0 = rig.now_ns / 1e9
    rig.plant.set_lift(lift_accel_m_s2)
    gripper.wait(0.3)
    rig.plant.set_lift(0.0)  # carried at constant speed: gravity only
    gripper.wait(hold_s)
    t_hold1 = rig.now_ns / 1e9
    rig.plant.place_on_table()
    gripper.release(width_mm=obj.width_m * 1e3 + 2 * GAP_MM, speed=20.0)
    gripper.wait(1.0)
    gripper.close()

    out = rig.plant.outcome()
    if out.broken or out.over_deformed:
        outcome = "crushed"
    elif out.dropped:
        outcome = "dropped"
    elif out.slipped:
        outcome = "slipped"
    else:
        outcome = "held"
    held = [f for t, f in zip(trace[0], trace[1], strict=True) if t_hold0 <= t <= t_hold1]
    rms = (sum((f - target) ** 2 for f in held) / len(held)) ** 0.5 if held else float("nan")
    bridge = rig.tactile.fw_tactile.bridge() if rig.tactile is not None else {}
    onsets = int(bridge.get("onsets_used", 0))
    peak = max((a + b for a, b in tact[1]), default=0)
    return PickReport(kind, obj.width_m * 1e3, target, outcome, out.peak_force_N, rms,
                      out.slip_m * 1e3, states, *trace, *tact, onsets, peak, t_holding,
                      holding_N)


def plot_pick(report: PickReport, path: str) -> None:
    """Force over time (true from the plant, estimated by the firmware) and, below it on the
    same time axis, the tactile sum of each pad from state telemetry, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, tx) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True,
                                 gridspec_kw={"height_ratios": [3, 2]})
    ax.plot(report.trace_t_s, report.trace_true_N, label="true grip force (plant)")
    ax.plot(report.trace_t_s, report.trace_est_N, label="firmware estimate (telemetry)", lw=0.8)
    ax.axhline(report.target_N, ls="--", c="k", lw=0.8, label="target")
    if report.t_holding_s == report.t_holding_s:
        for a in (ax, tx):
            a.axvline(report.t_holding_s, c="g", lw=0.8, ls=":")
        ax.annotate(f"HOLDING ({report.holding_true_N:.2f} N)", (report.t_holding_s, 0.0),
                    xytext=(3, 3), textcoords="offset points", color="g", fontsize=8)
    ax.set_ylabel("force [N]")
    ax.set_title(f"{report.object_kind}: {report.outcome}; {report.tactile_onsets} tactile "
                 f"onsets to the grasp")
    ax.legend(loc="best", fontsize=8)
    if report.tact_sum:
        for pad, name in enumerate(("left pad", "right pad")):
            tx.plot(report.tact_t_s, [s[pad] for s in report.tact_sum], lw=0.9, label=name)
        tx.legend(loc="best", fontsize=8)
    tx.set_xlabel("simulated time [s]")
    tx.set_ylabel("tactile sum [counts]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
