# SPDX-License-Identifier: Apache-2.0
"""Sampled gripper units: the spread between one built TF-Gripper and the next.

A calibration table is fitted on one unit; a controller tuned on the nominal
plant must say what it does on another. ``sample_unit(rng)`` draws one unit's
deviations from the nominal build (``GripperParams()`` on ``XL430Params()``)
over the ranges of ``UnitRanges``, every (lo, hi) pair uniform. The ranges are
the reactive-force issue's specification of a build's spread (chain friction
x0.3-x3, torque constant +-15 %, winding resistance +-10 %, pulley radius
+-3 %, belt and pad stiffness +-30 %); where a number is ours it says why.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from hil_sim.plant.load_cell import LoadCellParams
from hil_sim.plant.params import OPEN_COUNTS, GripperParams
from hil_sim.xl430.params import RPM_TO_RAD_S, XL430Params

Range = tuple[float, float]


@dataclass(frozen=True)
class UnitRanges:
    """Multipliers on the nominal build, and absolute offsets where named."""

    friction_factor: Range = (0.3, 3.0)
    """Every friction of the chain (gear train and rail, static, kinetic and viscous)
    times this (1), drawn log-uniform (a factor, as likely halved as doubled). Issue
    spec: belts tensioned tight or loose, gears run in or new."""
    torque_constant_factor: Range = (0.85, 1.15)
    """Motor torque (= back-EMF) constant (1). Issue spec (magnet and winding spread)."""
    resistance_factor: Range = (0.90, 1.10)
    """Winding resistance (1). Issue spec."""
    pulley_radius_factor: Range = (0.97, 1.03)
    """Pulley pitch radius (1). Issue spec (printed pulleys, belt seating)."""
    belt_stiffness_factor: Range = (0.7, 1.3)
    """Belt stiffness (1). Issue spec (tension, span)."""
    pad_stiffness_factor: Range = (0.7, 1.3)
    """Pad stiffness (1). Issue spec (cast silicone hardness)."""
    horn_offset_counts: Range = (-40.0, 40.0)
    """Open stop's Present Position minus the reference build's (1/4096 rev), per servo.
    Assumption: the horn's screw play and the finger's fit on the belt, ~3.5 degrees;
    a horn refitted one spline tooth off would be ~160 counts and shows in `tfg calib`."""
    load_cell_gain_error: Range = (-0.01, 0.01)
    """The reference load cell's scale error (1). Assumption: a cell calibrated with a
    known weight to 1 %."""
    load_cell_tare_error_N: Range = (-0.05, 0.05)
    """Force on the cell while its board tared (N): the block resting on a pad. Assumption."""


@dataclass(frozen=True)
class Unit:
    """One sampled gripper: its plant parameters, its servos' and its calibration gauge."""

    index: int
    factors: dict = field(default_factory=dict)
    """What was drawn (name -> value), for reports."""
    params: GripperParams = field(default_factory=GripperParams)
    servo_base: XL430Params = field(default_factory=XL430Params)
    load_cell: LoadCellParams = field(default_factory=LoadCellParams)

    @property
    def name(self) -> str:
        return f"unit-{self.index:03d}"


def _u(rng: np.random.Generator, r: Range) -> float:
    return float(rng.uniform(r[0], r[1]))


def _servo_base(gp: GripperParams, kt_factor: float, r_factor: float) -> XL430Params:
    """XL430 datasheet figures that give torque constant x kt_factor and resistance x
    r_factor once the gripper's chain friction is lumped in (``servo_params``), with the
    gear train's viscous loss unchanged (it belongs to the gears, not the motor)."""
    base = XL430Params()
    nominal = GripperParams().servo_params(base)
    kt = nominal.torque_constant_Nm_per_A * kt_factor
    ohm = nominal.winding_resistance_ohm * r_factor
    coulomb = gp.servo_params(base).coulomb_friction_Nm
    viscous = nominal.viscous_friction_Nm_s_per_rad
    current = base.rated_V / ohm
    # No-load speed where k_t (V - k_t w0) / R = T_coulomb + b w0 with the unit's own k_t.
    w0 = (kt * base.rated_V / ohm - coulomb) / (viscous + kt * kt / ohm)
    return base.with_(stall_current_A=current, stall_torque_Nm=kt * current - coulomb,
                      no_load_speed_rpm=w0 / RPM_TO_RAD_S)


def sample_unit(rng: np.random.Generator | int, index: int = 0,
                ranges: UnitRanges = UnitRanges()) -> Unit:
    """Draw one unit (rng: a Generator or an int seed)."""
    rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    r = ranges
    lo, hi = r.friction_factor
    drawn = {"friction_factor": math.exp(_u(rng, (math.log(lo), math.log(hi))))}
    drawn |= {name: _u(rng, getattr(r, name)) for name in (
        "torque_constant_factor", "resistance_factor",
        "pulley_radius_factor", "belt_stiffness_factor", "pad_stiffness_factor")}
    horn = (int(round(_u(rng, r.horn_offset_counts))), int(round(_u(rng, r.horn_offset_counts))))
    nominal = GripperParams()
    t = nominal.transmission
    f = drawn["friction_factor"]
    opens = tuple(s * (OPEN_COUNTS + h) * 2.0 * math.pi / 4096
                  for s, h in zip((1, -1), horn, strict=True))
    trans = t.__class__(**{
        **asdict(t),
        "pulley_radius_m": t.pulley_radius_m * drawn["pulley_radius_factor"],
        "belt_stiffness_N_per_m": t.belt_stiffness_N_per_m * drawn["belt_stiffness_factor"],
        "gearbox_coulomb_friction_Nm": t.gearbox_coulomb_friction_Nm * f,
        "gearbox_static_friction_Nm": t.gearbox_static_friction_Nm * f,
        "rail_coulomb_friction_N": t.rail_coulomb_friction_N * f,
        "rail_static_friction_N": t.rail_static_friction_N * f,
        "rail_viscous_N_s_per_m": t.rail_viscous_N_s_per_m * f,
        "closing_sign": t.closing_sign, "open_angle_rad": opens})
    pad = nominal.pad.__class__(**{
        **asdict(nominal.pad),
        "stiffness_N_per_m": nominal.pad.stiffness_N_per_m * drawn["pad_stiffness_factor"]})
    gp = nominal.with_(transmission=trans, pad=pad)
    servo = _servo_base(gp, drawn["torque_constant_factor"], drawn["resistance_factor"])
    cell = LoadCellParams(gain_error_frac=_u(rng, r.load_cell_gain_error),
                          tare_error_N=_u(rng, r.load_cell_tare_error_N))
    factors = {**drawn, "horn_offset_counts": horn, "load_cell_gain_error": cell.gain_error_frac,
               "load_cell_tare_error_N": cell.tare_error_N}
    return Unit(index, factors, gp, servo, cell)


def sample_units(n: int, seed: int = 0, ranges: UnitRanges = UnitRanges()) -> list[Unit]:
    """n units, unit i drawn from its own stream (seed, i): reproducible one at a time."""
    return [sample_unit(np.random.default_rng((seed, 7919, i)), i, ranges) for i in range(n)]


def nominal_unit() -> Unit:
    """The reference build, as a Unit (factors all 1, no offsets, a perfect gauge)."""
    return Unit(-1, {}, GripperParams(), XL430Params(), LoadCellParams())
