# SPDX-License-Identifier: Apache-2.0
"""No command sequence, mode or fault presses a sampled unit past min(ceiling, 45 N).

Each unit (hil_sim.plant.units: friction, torque constant, winding, pulley, belt and pad
spread, plus the strongest corner of that spread), on a supply from a flat 3S battery to
the servos' 14 V Max Voltage Limit (the strongest at 14 V), squeezes a rigid block, the stiffest
thing it can meet, under a random sequence of what the host may send: grasps and force
changes far past 45 N with random ceilings, calibration drives at full scale, slip
reports that raise the force, releases, stops, thermal-mode changes and host silence.
The true force is the plant's, sampled every millisecond, transients included. A bound
a command lowers applies from 100 ms after it (a squeeze still settling keeps its
momentum that long), and never below the force then held: friction may hold a squeeze
the motors no longer press, but nothing may press past it.

Tolerances, each with its reason:
- 45 N: none on a unit without its own table (the clamp is the strongest build's 45 N
  PWM). With its own table the unit is held to what that table says, and the table is
  only as true as the load cell it was measured with: 1 % scale and 0.05 N tare
  (hil_sim.plant.units), so 45 N x 1.01 + 0.05 N.
- A grasp's ceiling, below 45 N: the same calibration error, plus the issue's contact
  overshoot (10 % of the target at the default closing speed), since the ceiling is the
  target's bound and the boost presses up to it. Without its own table a unit follows
  the built-in table, so its forces are off by as much as its motor is from the
  reference's: up to x1.317 on the strongest corner (1.15 / 0.90 / 0.97).
"""

from __future__ import annotations

import numpy as np
import pytest

from hil_sim.plant import rigid_block
from hil_sim.plant.units import UnitRanges, sample_unit, sample_units
from hil_sim.scenarios.grip_rig import PlantRig
from tfg.link.messages import HARD_CEILING_mN

BLOCK_M = 0.030
HARD_N = HARD_CEILING_mN / 1000
CAL_GAIN, CAL_TARE_N = 0.01, 0.05
OVERSHOOT = 0.10
SPREAD = 1.15 / 0.90 / 0.97
LOWER_AFTER_MS = 100

#: The spread's strongest corner: most torque per volt, least pulley, least friction.
STRONGEST = UnitRanges(friction_factor=(0.3, 0.3), torque_constant_factor=(1.15, 1.15),
                       resistance_factor=(0.90, 0.90), pulley_radius_factor=(0.97, 0.97))


#: Supplies (V): the servos' default Max Voltage Limit, a full and a flat 3S battery, the
#: datasheet's 12 V.
SUPPLIES_V = (14.0, 12.6, 11.1, 12.0)


def _units():
    """(unit, supply V) pairs, the strongest corner at the highest supply."""
    units = [sample_unit(0, 99, STRONGEST), *sample_units(6, seed=11)]
    return [(u, SUPPLIES_V[k % len(SUPPLIES_V)]) for k, u in enumerate(units)]


def _own_table(unit):
    from tfg.calib.procedure import run_sim
    from tfg.calib.record import to_calib_table

    return to_calib_table(run_sim(unit.name, plant=unit, seed=unit.index + 3).doc)


class _Watch:
    """The rig, with the largest true force seen and the bound it had to keep."""

    def __init__(self, rig: PlantRig, hard_N: float, cal_err) -> None:
        self.rig, self.hard_N, self.cal_err = rig, hard_N, cal_err
        self.bound_N = hard_N
        self.worst = (0.0, "")  # (true force over its bound (N), what was running)

    def set_bound(self, bound_N: float) -> None:
        """A new bound (N): at once if it is higher, after LOWER_AFTER_MS if lower, and never
        below the force held then."""
        if bound_N < self.bound_N:
            self.run(LOWER_AFTER_MS, "settling")
        self.bound_N = max(bound_N, self.rig.true_force_N())

    def run(self, ms: int, what: str, alive: bool = True) -> None:
        for _ in range(ms):
            self.rig.run_ms(1, alive=alive, chunk_ms=1)
            over = self.rig.true_force_N() - self.bound_N
            if over > self.worst[0]:
                self.worst = (over, what)


def _sequence(watch: _Watch, rng: np.random.Generator) -> None:
    fw = watch.rig.fw
    for _ in range(14):
        op = rng.integers(0, 7)
        if op <= 1:  # a grasp, often asking far past 45 N, under a random ceiling
            force = int(rng.choice([rng.integers(450, 45_000), 60_000, 100_000]))
            ceiling = int(rng.choice([0, rng.integers(450, 45_000)]))
            fw.grasp(force, ceiling)
            bound = min(HARD_N, (ceiling or HARD_CEILING_mN) / 1000)
            watch.set_bound(min(watch.cal_err(HARD_N), watch.cal_err(bound) * (1 + OVERSHOOT)))
            watch.run(1500, f"grasp {force} mN ceiling {ceiling} mN")
        elif op == 2:
            fw.set_force(int(rng.integers(450, 200_000)))
            watch.run(800, "set_force")
        elif op == 3:  # the calibration drive at up to full scale, re-sent in time
            pwm = int(rng.integers(150, 886))
            watch.set_bound(watch.cal_err(HARD_N))
            for _ in range(10):
                fw.calib_drive(pwm, pwm)
                watch.run(100, f"calib_drive {pwm}")
            fw.calib_drive(0, 0)
        elif op == 4:
            fw.tactile_slip()
            watch.run(500, "slip")
        elif op == 5:
            fw.set_thermal_mode(str(rng.choice(["none", "sensor", "model"])))
            watch.run(300, "thermal mode")
        else:  # the host falls silent past its watchdog, then lets go
            watch.run(1500, "host silent", alive=False)
            fw.release()
            watch.set_bound(watch.cal_err(HARD_N))
            watch.run(600, "release")


@pytest.mark.slow
@pytest.mark.parametrize("own_table", [False, True], ids=["built-in table", "own table"])
def test_no_sequence_presses_a_sampled_unit_past_its_ceiling(firmware_lib, own_table):
    worst = []
    for k, (unit, supply_V) in enumerate(_units()):
        calib = _own_table(unit) if own_table else None  # measured at 12 V

        def cal_err(f_N: float, own=own_table) -> float:
            if own:
                return f_N * (1 + CAL_GAIN) + CAL_TARE_N
            return f_N if f_N >= HARD_N else f_N * SPREAD

        rig = PlantRig(rigid_block(BLOCK_M, 2e5), jaw_width_m=BLOCK_M + 0.004, tactile=False,
                       params=unit.params, servo_base=unit.servo_base, calib=calib)
        for servo in rig.servos:
            servo.set_supply_voltage(supply_V)
        rig.start()
        watch = _Watch(rig, HARD_N, cal_err)
        _sequence(watch, np.random.default_rng((5, k)))
        worst.append((f"{unit.name} at {supply_V} V", *watch.worst))
    assert all(over <= 0.0 for _, over, _ in worst), worst
