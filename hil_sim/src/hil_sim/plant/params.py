# SPDX-License-Identifier: Apache-2.0
"""Parameters of the TF-Gripper transmission, fingertip pads and plant stepping.

Every number is named with its unit and says where it comes from: "paper" =
the TF-Gripper paper's figures as summarised in the design notes (0.45-45 N,
~0.2 N resolution, 95 mm travel); "derived" = computed from other numbers
here or from the XL430 datasheet; "assumption" = our choice, with the reason.
Refine assumptions with measurements (``calib/``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from hil_sim.xl430.params import XL430Params

#: Standard gravity (m/s^2).
GRAVITY_M_S2 = 9.80665
#: Present Position at the open stop on the reference build (1/4096 rev).
OPEN_COUNTS = 200


@dataclass(frozen=True)
class TransmissionParams:
    """Servo output -> pulley -> timing belt -> fingertip carriage on a linear rail,
    one per finger. Friction anywhere in the chain is referred to the fingertip."""

    pulley_radius_m: float = 8.5e-3
    """Pulley pitch radius (m). Derived: the paper's ~0.2 N per PWM count with the
    XL430's 1.5 N*m stall torque over 885 counts gives 1.5 / (0.2 * 885) = 8.47 mm,
    which also puts 45 N near 25 % PWM. A 27-tooth GT2 pulley (8.59 mm) is the
    nearest stock part."""
    travel_per_finger_m: float = 47.5e-3
    """Carriage travel from the open stop to the closed stop (m). Paper: 95 mm jaw
    travel, split evenly between the two fingers. At the closed stops the two pad
    faces meet (jaw width 0)."""
    belt_stiffness_N_per_m: float = 1.0e5
    """Timing-belt stiffness between pulley and carriage (N/m). Assumption: a 6 mm
    glass-fibre GT2 belt (EA ~ 10-15 kN) over a ~0.1 m span. Backlash: 0."""
    carriage_mass_kg: float = 0.040
    """Carriage + finger + pad moving mass (kg). Assumption. It is added to the
    servo's output inertia as m * r^2; the motor's reflected inertia (~46 kg at
    the fingertip) dwarfs it, which is why the carriage moves with the pulley."""
    pulley_inertia_kgm2: float = 1.0e-6
    """Pulley + idler inertia at the servo shaft (kg*m^2). Assumption (aluminium)."""
    gearbox_coulomb_friction_Nm: float = 2.125e-3
    """Kinetic friction of the XL430 gear train at the output (N*m). Assumption,
    chosen with the rail figure below so the kinetic losses at the fingertip add up
    to the paper's 0.45 N force floor: 0.25 N of it. Replaces the XL430 model's
    generic 0.010 N*m (1.18 N here, more than the paper's whole floor)."""
    gearbox_static_friction_Nm: float = 3.0e-3
    """Break-away torque of the gear train (N*m). Assumption: 1.4 x kinetic."""
    rail_coulomb_friction_N: float = 0.20
    """Kinetic friction of rail carriage + belt + idler bearings (N). Assumption:
    the rest of the 0.45 N floor."""
    rail_static_friction_N: float = 0.28
    """Break-away force of rail + belt + idler (N). Assumption: 1.4 x kinetic."""
    rail_viscous_N_s_per_m: float = 2.0
    """Viscous loss of the greased rail and the belt bending (N*s/m). Assumption;
    small beside the motor's back-EMF damping (~3000 N*s/m at the fingertip)."""
    closing_sign: tuple[int, int] = (1, -1)
    """Physical shaft direction that closes each finger (+1 = CCW). Geometry: the
    second finger is mirrored, so the same CCW rotation opens it; the firmware
    sets Drive Mode reverse on that servo so that positive PWM closes both."""
    open_angle_rad: tuple[float, float] = (OPEN_COUNTS * 2.0 * math.pi / 4096,
                                           -OPEN_COUNTS * 2.0 * math.pi / 4096)
    """Physical shaft angle at the open stop for servos made by
    ``GripperPlant.build`` (rad). The reference build's assembly: horns fitted so the
    open stop reads Present Position 200 on both servos (``OPEN_COUNTS``; finger 2
    reads +200 in its reversed Drive Mode), as the firmware's default calibration
    assumes; the whole travel (5.6 rad) then fits in one turn of the absolute encoder."""

    @property
    def force_floor_N(self) -> float:
        """Kinetic friction of the whole chain at the fingertip (N): force lost at stall."""
        gear = self.gearbox_coulomb_friction_Nm / self.pulley_radius_m
        return gear + self.rail_coulomb_friction_N

    @property
    def breakaway_N(self) -> float:
        """Static friction of the whole chain at the fingertip (N)."""
        gear = self.gearbox_static_friction_Nm / self.pulley_radius_m
        return gear + self.rail_static_friction_N


@dataclass(frozen=True)
class PadParams:
    """Soft UMI-style fingertip pad carrying a FlexiTac tactile sensor."""

    thickness_m: float = 4.0e-3
    """Pad thickness (m). Assumption: silicone/foam over the 16x16 sensor."""
    width_m: float = 32.0e-3
    """Active pad width across the finger (m), the tactile ``u`` axis. Assumption:
    16 taxels at 2 mm pitch."""
    length_m: float = 32.0e-3
    """Active pad length along the finger (m), the tactile ``v`` axis, pointing to
    the fingertip end (the direction an object slips out). Assumption: 16 x 2 mm."""
    stiffness_N_per_m: float = 2.0e4
    """Normal stiffness of the pad under a typical contact (N/m). Assumption: soft
    silicone, ~1 mm compression at 20 N."""
    bottom_out_m: float = 3.0e-3
    """Compression at which the pad bottoms out on the finger (m). Assumption."""
    bottomed_stiffness_N_per_m: float = 4.0e5
    """Stiffness beyond bottom-out (N/m): the rigid finger behind it. Assumption."""
    damping_N_s_per_m: float = 15.0
    """Pad damping while compressed (N*s/m). Assumption (lossy elastomer)."""


@dataclass(frozen=True)
class GripperParams:
    """Everything the gripper plant needs besides the servos and the object."""

    transmission: TransmissionParams = field(default_factory=TransmissionParams)
    pad: PadParams = field(default_factory=PadParams)
    step_s: float = 1.0e-3
    """Plant step (s): object state (lateral position, deformation, slip, fluid)
    is updated this often; each servo integrates its own 0.1 ms substeps in
    between and sees the pad/belt reaction at every substep (see ``gripper.py``).
    Assumption: the object's own dynamics are >= 10 ms; tests check 1e-4 s agrees."""
    quiet_step_s: float = 10.0e-3
    """Plant step while nothing moves (s): both shafts held by stiction or a stop,
    the object at rest, no slip, stem or fluid flow. Long holds (thermal drift
    tests) then cost little; any motion returns to step_s. Assumption: matches
    the XL430 model's thermal step."""
    gravity_m_s2: float = GRAVITY_M_S2
    """Gravity along the slip axis (m/s^2). Physics."""
    table_friction_coeff: float = 0.4
    """Object-on-table friction that resists lateral pushing (1). Assumption."""
    drop_volume_m3: float = 0.05e-6
    """One drop of liquid (m^3): a spill event is counted per drop. Physics (~50 uL)."""

    @property
    def max_width_m(self) -> float:
        """Jaw width at the open stops (m), pad face to pad face."""
        return 2.0 * self.transmission.travel_per_finger_m

    @property
    def force_per_pwm_N(self) -> float:
        """Nominal stall force per Goal PWM count at 12 V (N/count), for defaults only;
        the simulated servo's own parameters decide the real figure."""
        p = self.servo_params()
        torque_per_count = (p.stall_torque_Nm + p.coulomb_friction_Nm) / p.pwm_full_scale
        return torque_per_count * p.supply_V / p.rated_V / self.transmission.pulley_radius_m

    def servo_params(self, base: XL430Params | None = None) -> XL430Params:
        """XL430 parameters for a gripper finger: ``base`` (default XL430Params())
        with the whole chain's friction lumped at the output shaft (N*m).

        Why lumped: the carriage moves with the pulley (belt stretch is modelled
        as a series spring in the contact), so rail friction acts on the shaft
        as force * radius, and the servo's stiction logic handles all of it."""
        t = self.transmission
        p = base or XL430Params()
        r = t.pulley_radius_m
        return p.with_(
            coulomb_friction_Nm=t.gearbox_coulomb_friction_Nm + t.rail_coulomb_friction_N * r,
            static_friction_Nm=t.gearbox_static_friction_Nm + t.rail_static_friction_N * r,
        )

    def with_(self, **changes) -> GripperParams:
        """A copy with some fields changed."""
        return replace(self, **changes)
