# SPDX-License-Identifier: Apache-2.0
"""Force accuracy and contact overshoot of the firmware on the gripper plant.

1. Range: one grasp of a stiff block (30 mm, 1 MN/m behind the soft pads), the
   target stepped up through 0.45-45 N with set_force; at each step the true pad
   force (mean of 50 ms) against the target and the firmware's own estimate.
2. Contact: close from a few mm outside an object at the default speed (no width
   hint) to a target; peak true force over the target (the plant's peak squeeze),
   and the held force 0.5, 2, 5 and 10 s after HOLDING (soft objects creep up).

Run: ``python -m hil_sim.scenarios.force_accuracy [--calib calib/sim_unit.json]``.
The calibration (stored in the firmware's storage before it boots) is by default
the simulated unit's `tfg calib force --sim --unit sim_unit` (``calib/sim_unit.json``:
load cell through its HX711 board, monotone fit); ``--calib default`` runs on the
firmware's built-in datasheet table, ``--calib rig`` on the rig's true-force one.
"""

from __future__ import annotations

import argparse

import numpy as np

from hil_sim.scenarios.grip_rig import SIM_UNIT_CALIB, PlantRig, load_calib

RANGE_mN = (450, 700, 1000, 2000, 5000, 10000, 20000, 30000, 45000)
CONTACT_CASES = (("block", 1000), ("block", 2000), ("block", 5000), ("tofu", 3500),
                 ("tomato", 3750), ("chip", 800), ("dropper", 1900), ("vine_tomato", 3500))


def _wait(rig: PlantRig, state: str, limit_ms: int = 15000) -> None:
    for _ in range(limit_ms // 10):
        if rig.fw.grip_status().state_name == state:
            return
        rig.run_ms(10)
    raise RuntimeError(f"not {state} after {limit_ms} ms: {rig.fw.grip_status().state_name}")


def force_range(calib, targets_mN=RANGE_mN, settle_ms: int = 1000) -> list[tuple]:
    """(target N, true N, estimate N) for each target, one grasp stepped upward."""
    from hil_sim.plant import rigid_block

    rig = PlantRig(rigid_block(0.03, 1e6), jaw_width_m=0.034, calib=calib, tactile=False)
    rig.start()
    rig.fw.grasp(targets_mN[0])
    _wait(rig, "HOLDING")
    rows = []
    for target in targets_mN:
        rig.fw.set_force(target)
        rig.run_ms(settle_ms)
        true_N = rig.mean_force_N(50)
        rows.append((target / 1000, true_N, rig.fw.grip_status().force_est_mN / 1000))
    return rows


HELD_AT_S = (0.5, 2.0, 5.0, 10.0)


def contact_overshoot(calib, kind: str, target_mN: int, seed: int = 3, gap_m: float = 0.004,
                      held_at_s: tuple[float, ...] = HELD_AT_S):
    """(peak N, [held N at each of held_at_s after HOLDING], broken) closing at the default
    speed onto one object."""
    from hil_sim.plant import rigid_block, sample_object

    obj = rigid_block(0.03, 1e6) if kind == "block" else sample_object(
        kind, np.random.default_rng(seed))
    rig = PlantRig(obj, jaw_width_m=obj.width_m + 2 * gap_m, calib=calib, tactile=False)
    rig.start()
    rig.fw.grasp(target_mN)
    _wait(rig, "HOLDING")
    t_hold = rig.now_ns
    held = []
    for t_s in held_at_s:
        rig.run_ms(max(0.0, t_s * 1000 - (rig.now_ns - t_hold) / 1e6))
        held.append(rig.mean_force_N(50))
    out = rig.plant.outcome()
    return out.peak_force_N, held, out.broken


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calib", default=SIM_UNIT_CALIB,
                    help=f"a calib/<unit>.json file (default {SIM_UNIT_CALIB}), 'default' "
                         "or 'rig'")
    args = ap.parse_args(argv)
    try:
        calib = load_calib(args.calib)
    except ValueError as exc:
        ap.error(str(exc))
    print(f"calibration: {args.calib}")
    print("target_N  true_N  error_N  limit_N  estimate_N")
    for target, true_N, est in force_range(calib):
        limit = max(0.2, 0.02 * target)
        print(f"{target:8.2f} {true_N:7.3f} {true_N - target:+8.3f} {limit:8.2f} {est:10.3f}")
    print("object  target_N  peak_N  overshoot_%  held_N at " +
          " / ".join(f"{t:g}" for t in HELD_AT_S) + " s after HOLDING  broken")
    for kind, target_mN in CONTACT_CASES:
        peak, held, broken = contact_overshoot(calib, kind, target_mN)
        t = target_mN / 1000
        held_txt = " / ".join(f"{h:.3f}" for h in held)
        print(f"{kind:7s} {t:8.2f} {peak:7.3f} {100 * (peak - t) / t:+11.1f}  {held_txt}  {broken}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
