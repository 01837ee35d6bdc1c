# SPDX-License-Identifier: Apache-2.0
"""The teleoperation leader's emulated spring and operator-force estimate, in simulated time:

    python -m hil_sim.scenarios.leader_spring                  # default and rig calibration
    python -m hil_sim.scenarios.leader_spring --calib default  # one of them

Stiffness: for each set k, the operator's fingers (``hil_sim.plant.operator``) squeeze the
rings to five held levels across the travel the spring covers below 8 N (under the 10 N
push limit); the emulated stiffness is the least-squares slope of the true finger force
against the true ring squeeze past rest. At each hold: the peak-to-peak true ring speed
(chatter) and the estimate's error. Estimate: held squeezes of 0.5-20 N on a 0.5 N/mm
spring; beyond the push limit the fingers overpower the rings (they close to the stop), so
those points say what the estimate reads there, not how well it tracks. Drag: the force felt
above the spring while squeezing at 10 mm/s, and the estimate's error meanwhile. Prints Markdown
tables; nothing is asserted (tests/test_teleop_leader.py does).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence

from hil_sim.scenarios.leader_rig import Hold, LeaderRig, Spring

K_N_PER_MM = (0.05, 0.2, 0.5, 1.0, 2.0)
LEVELS = (0.2, 0.4, 0.6, 0.8, 1.0)
F_TOP_N = 8.0
EST_K_N_PER_MM = 0.5
EST_FORCES_N = (0.5, 1.0, 2.0, 3.0, 5.0, 7.0, 9.0, 12.0, 16.0, 20.0)
SQUEEZE_SPEED_M_S = 0.01  # the operator's fingers close at 10 mm/s between holds
END_MARGIN_MM = 3.0       # keep the deepest squeeze this far from the closed stop


def squeeze_to(rig: LeaderRig, spring: Spring, force_N: float) -> Hold:
    """Fingers aim where the spring (and their own compliance) would hold force_N."""
    d_m = force_N / spring.k_N_per_mm * 1e-3
    target = rig.rest_travel_m(spring) + d_m + force_N / rig.fingers.params.stiffness_N_per_m
    rig.move_fingers(target, SQUEEZE_SPEED_M_S)
    return rig.hold(settle_ms=1500.0)


def _slope(xs: list[float], ys: list[float]) -> float:
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return (sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True))
            / sum((x - mx) ** 2 for x in xs))


def stiffness_run(k_N_per_mm: float, calib=None) -> dict:
    """Held squeezes across the spring's travel; the fitted stiffness and the holds."""
    spring = Spring(k_N_per_mm)
    rig = LeaderRig(calib=calib)
    rig.start(spring)
    rest_mm = rig.rest_travel_m(spring) * 1e3
    room_mm = rig.plant.params.transmission.travel_per_finger_m * 1e3 - rest_mm - END_MARGIN_MM
    top_N = min(F_TOP_N, k_N_per_mm * room_mm)
    holds = [squeeze_to(rig, spring, top_N * f) for f in LEVELS]
    k_fit = _slope([h.travel_mm - rest_mm for h in holds], [h.force_N for h in holds])
    return {"k_set": k_N_per_mm, "k_fit": k_fit, "holds": holds, "rest_mm": rest_mm}


def estimate_run(calib=None) -> list[Hold]:
    """Held squeezes of EST_FORCES_N on an EST_K_N_PER_MM spring (rising)."""
    spring = Spring(EST_K_N_PER_MM)
    rig = LeaderRig(calib=calib)
    rig.start(spring)
    stop_m = rig.plant.params.transmission.travel_per_finger_m
    out = []
    for f in EST_FORCES_N:
        d_m = min(f, spring.push_max_N) / spring.k_N_per_mm * 1e-3
        ring_m = min(rig.rest_travel_m(spring) + d_m, stop_m)
        if f > spring.push_max_N:
            ring_m = stop_m  # overpowered: the ring ends at the closed stop
        rig.move_fingers(ring_m + f / rig.fingers.params.stiffness_N_per_m, SQUEEZE_SPEED_M_S)
        out.append(rig.hold(settle_ms=1500.0))
    return out


def squeeze_drag(calib=None, speed_m_s: float = SQUEEZE_SPEED_M_S) -> dict:
    """While the fingers squeeze an EST_K_N_PER_MM spring at speed_m_s: the true force above
    the spring's (the damping the drive leaves, N), the ring speed (mm/s) and the
    estimate's error against the true force (N), means over the ramp's second half."""
    spring = Spring(EST_K_N_PER_MM)
    rig = LeaderRig(calib=calib)
    rig.start(spring)
    rest_m = rig.rest_travel_m(spring)
    n = int(0.02 / speed_m_s / 1e-3)  # 20 mm of finger travel
    drag = speed = err = 0.0
    samples = 0
    for k in range(1, n + 1):
        for i in (0, 1):
            rig.fingers.command(i, rest_m + speed_m_s * k * 1e-3, speed_m_s)
        rig.run_ms(1.0)
        if k > n // 2:
            st = rig.fw.grip_status()
            x_mm = (rig.ring_travel_m(0) - rest_m) * 1e3
            f = rig.true_force_N(0)
            drag += f - spring.k_N_per_mm * x_mm
            speed += rig.ring_speed_m_s(0) * 1e3
            err += st.op_force_mN / 1000 - 0.5 * (f + rig.true_force_N(1))
            samples += 1
    return {"drag_N": drag / samples, "speed_mm_s": speed / samples, "est_err_N": err / samples}


def rms(errors: list[float]) -> float:
    return math.sqrt(sum(e * e for e in errors) / len(errors)) if errors else float("nan")


def report(name: str, calib) -> None:
    print(f"\n## Calibration: {name}\n")
    print("| k set (N/mm) | k emulated (N/mm) | error | worst p-p ring speed held (mm/s) "
          "| estimate RMS error (N) |")
    print("|---|---|---|---|---|")
    for k in K_N_PER_MM:
        r = stiffness_run(k, calib)
        errs = [h.est_N - h.force_N for h in r["holds"]]
        pp = max(h.speed_pp_mm_s for h in r["holds"])
        print(f"| {k:.2f} | {r['k_fit']:.3f} | {100 * (r['k_fit'] / k - 1):+.1f} % "
              f"| {pp:.2f} | {rms(errs):.3f} |")
    holds = estimate_run(calib)
    print(f"\nEstimate on a {EST_K_N_PER_MM} N/mm spring (quality 2 good, 1 degraded):\n")
    print("| true (N) | estimate (N) | error (N) | quality | ring travel (mm) |")
    print("|---|---|---|---|---|")
    for h in holds:
        print(f"| {h.force_N:.2f} | {h.est_N:.2f} | {h.est_N - h.force_N:+.2f} | {h.quality} "
              f"| {h.travel_mm:.1f} |")
    inside = [h.est_N - h.force_N for h in holds if h.force_N <= 10.0]
    print(f"\nRMS error 0.5-10 N (the rings' range): {rms(inside):.3f} N; above 10 N the "
          f"fingers overpower the rings and the estimate reads the motor's limit.")
    d = squeeze_drag(calib)
    print(f"\nSqueezing at {d['speed_mm_s']:.1f} mm/s: {d['drag_N']:+.2f} N felt above the "
          f"spring (the back-EMF damping the drive leaves); estimate error while moving "
          f"{d['est_err_N']:+.2f} N (quality degraded).")


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calib", choices=("default", "rig", "both"), default="both",
                    help="firmware's default table, the rig's measured one, or both")
    args = ap.parse_args(argv)
    from hil_sim.scenarios.grip_rig import plant_calibration

    if args.calib in ("default", "both"):
        report("default (datasheet table)", None)
    if args.calib in ("rig", "both"):
        report("rig (plant_calibration)", plant_calibration())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
