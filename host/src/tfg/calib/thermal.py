# SPDX-License-Identifier: Apache-2.0
"""`tfg calib thermal`: the paper's 20 % PWM / 20 min drift test, once per compensation mode.

The simulated run is ``hil_sim.scenarios.force_drift``: a fresh, cold unit is
calibrated, then holds at the force 20 % PWM gives at the calibration
temperature for the test's minutes with the firmware's thermal compensation
off ("none"), from the housing sensor ("sensor") and from its two-node winding
model ("model"). Drift = true force relative to the first sample of the hold.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from tfg._sim import require_hil_sim

#: What each mode is judged against (max |drift| over the test, %): the paper's
#: uncompensated figure (~9 %, a reference, not a limit), its sensor figure (< 4 %),
#: and this project's goal for the model (< 2 %).
LIMITS_PCT = {"none": None, "sensor": 4.0, "model": 2.0}
PAPER = {"none": "~9 %", "sensor": "< 4 %", "model": "(goal < 2 %)"}


@dataclass
class ModeResult:
    """One mode's figures (N, %) and its series (s, N, degC)."""

    mode: str
    target_N: float
    start_N: float
    end_N: float
    end_drift_pct: float
    max_drift_pct: float
    limit_pct: float | None
    t_s: list[float]
    force_N: list[float]
    winding_C: list[float]
    sensor_C: list[float]

    @property
    def ok(self) -> bool:
        return self.limit_pct is None or self.max_drift_pct < self.limit_pct

    def as_dict(self, series: bool = False) -> dict:
        d = {"mode": self.mode, "target_N": round(self.target_N, 4),
             "start_N": round(self.start_N, 4), "end_N": round(self.end_N, 4),
             "end_drift_pct": round(self.end_drift_pct, 3),
             "max_drift_pct": round(self.max_drift_pct, 3), "limit_pct": self.limit_pct,
             "within_limit": self.ok}
        if series:
            d["series"] = {"t_s": self.t_s, "force_N": self.force_N,
                           "winding_C": self.winding_C, "sensor_C": self.sensor_C}
        return d


def run_sim(minutes: float = 20.0, period_us: int = 100_000, rig: str = "servo",
            modes: tuple[str, ...] = ("none", "sensor", "model"),
            sample_s: float = 10.0, each=None) -> list[ModeResult]:
    """The drift test on the simulated unit for each mode (simulated minutes); each(items,
    n), if given, wraps the modes' loop (a progress display)."""
    fd = require_hil_sim("hil_sim.scenarios.force_drift")

    table = fd.calibrate(rig)
    out = []
    for mode in (each(modes, len(modes)) if each else modes):
        r = fd.run_mode(mode, table, rig=rig, minutes=minutes, period_us=period_us,
                        sample_s=sample_s)
        out.append(ModeResult(mode, r.target_N, r.start_N, r.end_N, r.end_drift_pct,
                              r.max_drift_pct, LIMITS_PCT.get(mode),
                              [s[0] for s in r.series], [s[1] for s in r.series],
                              [s[2] for s in r.series], [s[3] for s in r.series]))
    return out


def plot_thermal(results: list[ModeResult], path: str | Path, title: str = "") -> Path:
    """Force against time for each mode (top, % of the start) and temperatures (bottom)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, (ax, axt) = plt.subplots(2, 1, figsize=(7.0, 6.4), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 2]})
    colours = {"none": "tab:red", "sensor": "tab:orange", "model": "tab:green"}
    for r in results:
        minutes = [t / 60.0 for t in r.t_s]
        c = colours.get(r.mode)
        ax.plot(minutes, r.force_N, color=c,
                label=f"{r.mode}: {r.end_drift_pct:+.2f} % at the end, max {r.max_drift_pct:.2f} %")
        axt.plot(minutes, r.winding_C, color=c, label=f"{r.mode}: winding (simulated)")
        axt.plot(minutes, r.sensor_C, color=c, ls=":", label=f"{r.mode}: housing sensor")
    if results:
        target = results[0].target_N
        ax.axhline(target, color="grey", lw=0.8, ls="--", label=f"target {target:.2f} N")
        for pct in (2.0, 4.0):
            ax.axhspan(target * (1 - pct / 100), target * (1 + pct / 100), color="grey",
                       alpha=0.07)
    ax.set_ylabel("true grip force (N)")
    ax.set_title(title or "thermal drift at 20 % PWM, 25 degC ambient")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    axt.set_ylabel("temperature (degC)")
    axt.set_xlabel("time holding (min)")
    axt.grid(alpha=0.3)
    axt.legend(fontsize=7, loc="upper left", ncol=2)
    fig.tight_layout()
    from tfg.fileio import write_atomic

    try:
        path = write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=110))
    finally:
        plt.close(fig)
    return path


def report_lines(results: list[ModeResult]) -> list[str]:
    """One line per mode: drift at the end, max |drift|, the paper's figure, verdict."""
    lines = []
    for r in results:
        limit = "" if r.limit_pct is None else (
            f"  {'within' if r.ok else 'ABOVE'} < {r.limit_pct:g} %")
        lines.append(f"{r.mode:7s} target {r.target_N:6.2f} N  drift at the end "
                     f"{r.end_drift_pct:+6.2f} %  max |drift| {r.max_drift_pct:5.2f} %  "
                     f"paper {PAPER.get(r.mode, '-')}{limit}")
    return lines
