# SPDX-License-Identifier: Apache-2.0
"""Position mode figures over the link, in simulated time (firmware in lockstep, XL430 models):

    python -m hil_sim.scenarios.position_moves

Moves: accuracy (true jaw width against the target when ARRIVED is reported) and settle time
(from the move_to command to the ARRIVED event) for a series of widths. Blocked moves: a part
between the fingers, a ceiling; the peak and held true force, the width where it stopped.
Prints a Markdown table; nothing is asserted (host/tests/link/test_gripper_position.py does).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

WIDTHS_MM = (80.0, 60.0, 40.0, 20.0, 10.0, 5.0, 30.0)
#: (part width mm, stiffness N/m per side, ceiling N, commanded speed mm/s)
BLOCKED = (
    (30.0, 3000.0, 2.0, 20.0),
    (30.0, 20000.0, 2.0, 20.0),
    (30.0, 3000.0, 10.0, 20.0),
    (30.0, 20000.0, 10.0, 20.0),
)


def _gripper(rig, probe=None):
    from tfg.gripper import Gripper
    from tfg.link.transport import LockstepTransport

    g = Gripper(LockstepTransport(rig, on_advance=probe))
    g.connect()
    g.set_mode("position")
    return g


def moves(speed_mm_s: float = 20.0) -> list[dict]:
    from hil_sim.scenarios.grip_rig import GripRig

    rig = GripRig()
    g = _gripper(rig)
    rows = []
    for w in WIDTHS_MM:
        start = g.t.clock()
        g.move_to(w, speed_mm_s)
        r = g.wait_move(20.0)
        rows.append(
            {
                "target_mm": w,
                "arrived": r.arrived,
                "settle_s": g.t.clock() - start,
                "reported_mm": r.width_mm,
                "true_err_um": rig.true_width_um() - w * 1000,
            }
        )
    return rows


def blocked(part_mm: float, k_N_per_m: float, ceiling_N: float, speed_mm_s: float) -> dict:
    from hil_sim.scenarios.grip_rig import GripRig

    rig = GripRig()
    peak = {"N": 0.0}

    def probe(r) -> None:
        peak["N"] = max(peak["N"], r.true_force_N())

    g = _gripper(rig, probe)
    rig.spring_object(part_mm * 1000, k_N_per_m)
    g.move_to(5.0, speed_mm_s, ceiling_N)
    r = g.wait_move(40.0)
    g.wait(1.0)
    return {
        "part": f"{part_mm:g} mm, {k_N_per_m / 1000:g} N/mm",
        "ceiling_N": ceiling_N,
        "speed_mm_s": speed_mm_s,
        "blocked": not r.arrived,
        "at_mm": r.width_mm,
        "peak_N": peak["N"],
        "held_N": rig.mean_force_N(100),
        "est_N": g.state().force_N,
    }


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m hil_sim.scenarios.position_moves", description=__doc__.split("\n\n")[0]
    )
    ap.add_argument("--speed", type=float, default=20.0, help="move speed, mm/s (default 20)")
    args = ap.parse_args(argv)
    print(
        f"| target mm | outcome | settle s | reported mm | true error um |  (speed "
        f"{args.speed:g} mm/s, from the previous width)"
    )
    print("|---|---|---|---|---|")
    for m in moves(args.speed):
        print(
            f"| {m['target_mm']:g} | {'ARRIVED' if m['arrived'] else 'BLOCKED'} | "
            f"{m['settle_s']:.3f} | {m['reported_mm']:.3f} | {m['true_err_um']:+.0f} |"
        )
    print()
    print(
        "| part | ceiling N | asked mm/s | outcome | stopped at mm | peak N | held N | estimate N |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for spec in BLOCKED:
        b = blocked(*spec)
        print(
            f"| {b['part']} | {b['ceiling_N']:g} | {b['speed_mm_s']:g} | "
            f"{'BLOCKED' if b['blocked'] else 'ARRIVED'} | {b['at_mm']:.2f} | "
            f"{b['peak_N']:.2f} | {b['held_N']:.2f} | {b['est_N']:.2f} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
