# SPDX-License-Identifier: Apache-2.0
"""The TF-Gripper plant: two XL430s, belts, fingers, pads and one object.

Coupling (why it is stable): each servo gets a ``load_fn`` that closes over the
plant. The servo evaluates it at every one of its own 0.1 ms substeps with its
own current angle and velocity, so the stiff parts (belt, pad, and through
them a rigid object) act inside the servo's semi-implicit integration, where
the motor's reflected inertia (~46 kg at the fingertip) and back-EMF damping
(~3000 N*s/m) keep them far from any stability limit. Everything slow (the
object's position across the jaw, its deformation, slip, stem and fluid) is
the plant's state, frozen inside a plant step and advanced by ``advance_to``
every ``GripperParams.step_s`` after both servos have reached the step's end.
A servo that the bus advanced further on its own still sees correct pad
forces; only the object state lags by at most one plant step.

Sign conventions: finger travel x (m) is 0 at the open stop and grows while
closing; finger i's shaft closes in the physical direction closing_sign[i]
(finger 2 is mirrored). Forces are >= 0 and press the object.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from hil_sim.plant.events import EventLog
from hil_sim.plant.mechanics import FingerChain, ObjectBody
from hil_sim.plant.objects import ObjectParams
from hil_sim.plant.params import GripperParams
from hil_sim.plant.tactile_contact import NO_CONTACT, TactileContact, pad_contact
from hil_sim.xl430.params import XL430Params
from hil_sim.xl430.servo import XL430

#: Observer: called after every plant step with the plant and the step length (s).
Observer = Callable[["GripperPlant", float], None]
#: External push on a carriage: (finger index, travel m, closing speed m/s) -> closing force (N).
ExternalPush = Callable[[int, float, float], float]


@dataclass(frozen=True)
class GraspOutcome:
    """What happened to the object during the trial so far."""

    broken: bool
    over_deformed: bool
    """Deformation ever exceeded the object's limit."""
    slipped: bool
    """The object slid along the pads at least once."""
    dropped: bool
    detached: bool
    """A vine tomato came off its stem."""
    spilled_m3: float
    peak_force_N: float
    """Largest squeeze force seen (N)."""
    peak_deformation_frac: float
    slip_m: float

    @property
    def stable(self) -> bool:
        """The paper's "stable grasp": no slip, drop, over-deformation or damage."""
        return not (self.broken or self.over_deformed or self.slipped or self.dropped
                    or self.spilled_m3 > 0.0)


class GripperPlant:
    """Two finger servos coupled through the transmission to one object.

    servos: (finger 1, finger 2) XL430s; their own parameters decide motor and
    friction (use ``GripperParams.servo_params`` or ``build``). obj: the object,
    or None. jaw_width_m: the jaw width the servos' present angles mean (m),
    default fully open; the plant sets the end stops around it.
    object_centre_m: the object's centre across the jaw (m, + towards finger 2).
    """

    def __init__(self, servos: Sequence[XL430], obj: ObjectParams | None = None,
                 params: GripperParams | None = None, *, jaw_width_m: float | None = None,
                 object_centre_m: float = 0.0) -> None:
        if len(servos) != 2:
            raise ValueError("the gripper needs exactly two servos (finger 1, finger 2)")
        self.params = params or GripperParams()
        self.servos: tuple[XL430, XL430] = (servos[0], servos[1])
        t = self.params.transmission
        self._r = t.pulley_radius_m
        self._sign = t.closing_sign
        self._half_w = 0.5 * self.params.max_width_m
        width = self.params.max_width_m if jaw_width_m is None else float(jaw_width_m)
        if not 0.0 <= width <= self.params.max_width_m:
            raise ValueError(f"jaw width {width} m outside 0..{self.params.max_width_m} m")
        travel0 = self._half_w - 0.5 * width
        span = t.travel_per_finger_m / self._r
        self._theta_open: list[float] = []
        for s, sign in zip(self.servos, self._sign, strict=True):
            theta0 = s.angle_rad - sign * travel0 / self._r
            self._theta_open.append(theta0)
            lo, hi = sorted((theta0, theta0 + sign * span))
            s.set_stops(lo, hi)
            s.load_inertia_kgm2 = t.carriage_mass_kg * self._r**2 + t.pulley_inertia_kgm2
        self.chain = FingerChain(t.belt_stiffness_N_per_m, self.params.pad)
        self._visc = t.rail_viscous_N_s_per_m
        self._pad_c = self.params.pad.damping_N_s_per_m
        self.now_ns = max(s.now_ns for s in self.servos)
        self._h_ns = max(1, int(round(self.params.step_s * 1e9)))
        self._quiet_ns = max(self._h_ns, int(round(self.params.quiet_step_s * 1e9)))
        self._quiet = False
        self._observers: list[Observer] = []
        self._push: ExternalPush | None = None
        self.body: ObjectBody | None = None
        self.events = EventLog()
        self.set_object(obj, centre_m=object_centre_m)
        for i, s in enumerate(self.servos):
            s.load_fn = self._make_load(i)

    @classmethod
    def build(cls, obj: ObjectParams | None = None, params: GripperParams | None = None, *,
              ids: tuple[int, int] = (1, 2), jaw_width_m: float | None = None,
              servo_base: XL430Params | None = None, baud_bps: int | None = None,
              object_centre_m: float = 0.0) -> GripperPlant:
        """Make two XL430s with the gripper's friction (``servo_params``), shafts at
        the angles that mean jaw_width_m (default open), and the plant around them."""
        params = params or GripperParams()
        t = params.transmission
        sp = params.servo_params(servo_base)
        width = params.max_width_m if jaw_width_m is None else jaw_width_m
        travel = 0.5 * (params.max_width_m - width)
        servos = [XL430(sid, sp, baud_bps=baud_bps,
                        angle_rad=a0 + sign * travel / t.pulley_radius_m)
                  for sid, a0, sign in zip(ids, t.open_angle_rad, t.closing_sign, strict=True)]
        return cls(servos, obj, params, jaw_width_m=width, object_centre_m=object_centre_m)

    # -- set-up and scenario inputs --------------------------------------------------
    def set_object(self, obj: ObjectParams | None, *, centre_m: float = 0.0) -> None:
        """Put a new object between the fingers (or none); starts a new event log."""
        if obj is not None and obj.width_m > self.params.max_width_m:
            raise ValueError(f"object {obj.width_m} m wider than the open jaw")
        self.body = ObjectBody(obj, centre_m=centre_m) if obj is not None else None
        self.events = EventLog()
        self._next_spill_m3 = self.params.drop_volume_m3
        self._cache_geometry()
        self._forces = self._elastic_forces()
        self._in_contact = [f > 0.0 for f in self._forces]
        self._quiet = False

    def set_lift(self, accel_m_s2: float) -> None:
        """The hand carries the object off the table, accelerating up at accel (m/s^2);
        the grip must now hold m * (g + accel) by friction."""
        body = self._need_body()
        body.supported = False
        body.hand_accel_m_s2 = float(accel_m_s2)

    def place_on_table(self) -> None:
        """Put the object back down: gravity supported again, no hand acceleration."""
        body = self._need_body()
        body.supported = True
        body.hand_accel_m_s2 = 0.0

    def set_pull(self, force_N: float) -> None:
        """External force pulling the object out of the grip along the pads (N, >= 0)."""
        self._need_body().pull_N = max(0.0, float(force_N))

    def set_retreat(self, speed_m_s: float) -> None:
        """Move the hand away from the vine at speed (m/s): the stem stretches and pulls
        the tomato out of the grip until it detaches or slips out."""
        body = self._need_body()
        if body.p.vine is None:
            raise ValueError(f"a {body.p.kind} is not on a vine")
        body.retreat_speed_m_s = float(speed_m_s)

    def set_dropper_tip(self, place: str) -> None:
        """Where the dropper's tip is: "air", "liquid" (in the source) or "target"."""
        body = self._need_body()
        if body.dropper is None:
            raise ValueError(f"a {body.p.kind} has no tip")
        if place not in ("air", "liquid", "target"):
            raise ValueError(f"tip place {place!r} is not air, liquid or target")
        body.dropper.tip = place

    def set_external_push(self, fn: ExternalPush | None) -> None:
        """Something outside the jaw pushing the carriages (an operator's fingers in rings on
        a teleoperation leader): fn gives finger i's closing force (N, negative pulls open) at
        its pulley travel and closing speed, evaluated at every servo substep like the pads."""
        self._push = fn
        self._quiet = False

    def add_observer(self, fn: Observer) -> None:
        """Call fn(plant, step_s) after every plant step (e.g. a load cell)."""
        self._observers.append(fn)

    # -- time ---------------------------------------------------------------------------
    def advance_to(self, t_ns: int) -> None:
        """Advance servos and object to t_ns (ns); earlier times are ignored."""
        while self.now_ns < t_ns:
            t_next = min(self.now_ns + (self._quiet_ns if self._quiet else self._h_ns), t_ns)
            for s in self.servos:
                s.advance_to(t_next)
            h_s = (t_next - self.now_ns) * 1e-9
            self.now_ns = t_next
            self._step(t_next, h_s)

    def _step(self, t_ns: int, h_s: float) -> None:
        body = self.body
        p = self.params
        if body is not None and body.present:
            y1, y2 = self._pad_faces_rigid()
            chain = self.chain
            body.solve_lateral(y1, y2, chain, body.lateral_resist_N(p.gravity_m_s2,
                                                                     p.table_friction_coeff))
            f1, f2, slope = body.squeeze(y1, y2, chain)
            body.step_deformation(min(f1, f2), slope, h_s)
            f1, f2, _ = body.squeeze(y1, y2, chain)
            body.check_damage(min(f1, f2), t_ns, self.events)
            body.step_tangential(f1 + f2, p.gravity_m_s2, p.pad, h_s, t_ns, self.events)
            if body.dropper is not None:
                body.dropper.step(body.deformation_m, h_s)
                while body.dropper.spilled_m3 >= self._next_spill_m3:
                    self.events.add(t_ns, "spill", body.dropper.spilled_m3)
                    self._next_spill_m3 += p.drop_volume_m3
            self._forces = (f1, f2) if body.present else (0.0, 0.0)
        else:
            self._forces = (0.0, 0.0)
        self._cache_geometry()
        for i, f in enumerate(self._forces):
            touching = f > 0.0
            if touching != self._in_contact[i]:
                self._in_contact[i] = touching
                self.events.add(t_ns, "contact" if touching else "contact_lost", f, finger=i + 1)
        self._quiet = self._is_quiet()
        for fn in self._observers:
            fn(self, h_s)

    def _is_quiet(self) -> bool:
        """Nothing moves: coarse steps lose nothing."""
        if any(s.velocity_rad_s != 0.0 for s in self.servos):
            return False
        body = self.body
        if body is None or not body.present:
            return True
        if body.sliding or abs(body.deformation_rate_m_s) > 1e-7:
            return False
        if body.attached and body.retreat_speed_m_s != 0.0:
            return False
        d = body.dropper
        return d is None or abs(d.pressure_Pa(body.deformation_m)) < 1.0

    # -- the servo side -------------------------------------------------------------------
    def _make_load(self, i: int) -> Callable[[float, float], float]:
        sign = self._sign[i]
        r = self._r
        theta0 = self._theta_open[i]

        def load(angle_rad: float, velocity_rad_s: float) -> float:
            x = sign * r * (angle_rad - theta0)
            v = sign * r * velocity_rad_s
            push = self._push(i, x, v) if self._push is not None else 0.0
            return -sign * r * (self._finger_force(i, x, v) + self._visc * v - push)

        return load

    def _finger_force(self, i: int, travel_m: float, velocity_m_s: float) -> float:
        """Normal force on finger i at pulley travel (m) and closing speed (m/s) (N)."""
        if not self._obj_here:
            return 0.0
        if i == 0:
            u = (travel_m - self._half_w) - self._obj_lo
        else:
            u = self._obj_hi - (self._half_w - travel_m)
        f = self.chain.force(u)
        if f <= 0.0:
            return 0.0
        f += self._pad_c * velocity_m_s
        return f if f > 0.0 else 0.0

    def _cache_geometry(self) -> None:
        body = self.body
        self._obj_here = body is not None and body.present
        if self._obj_here:
            hw = body.half_width_m()
            self._obj_lo = body.centre_m - hw
            self._obj_hi = body.centre_m + hw

    def _pulley_travel(self, i: int) -> float:
        return self._sign[i] * self._r * (self.servos[i].angle_rad - self._theta_open[i])

    def _pad_faces_rigid(self) -> tuple[float, float]:
        """Pad faces implied by the pulleys alone (m, jaw frame)."""
        return (self._pulley_travel(0) - self._half_w, self._half_w - self._pulley_travel(1))

    def _elastic_forces(self) -> tuple[float, float]:
        body = self.body
        if body is None or not body.present:
            return (0.0, 0.0)
        f1, f2, _ = body.squeeze(*self._pad_faces_rigid(), self.chain)
        return (f1, f2)

    def _need_body(self) -> ObjectBody:
        if self.body is None:
            raise ValueError("no object in the gripper")
        self._quiet = False  # a scenario input changes: step finely again
        return self.body

    # -- state --------------------------------------------------------------------------
    @property
    def pulley_travel_m(self) -> tuple[float, float]:
        """Each pulley's belt travel from the open stop (m): what the encoders see."""
        return (self._pulley_travel(0), self._pulley_travel(1))

    @property
    def finger_travel_m(self) -> tuple[float, float]:
        """Each carriage's travel from its open stop (m): pulley travel less belt stretch."""
        ch = self.chain
        return tuple(self._pulley_travel(i) - ch.belt_stretch(self._forces[i]) for i in (0, 1))

    @property
    def finger_position_m(self) -> tuple[float, float]:
        """Undeformed pad faces across the jaw (m, centre 0, finger 2 on the + side)."""
        x1, x2 = self.finger_travel_m
        return (x1 - self._half_w, self._half_w - x2)

    @property
    def jaw_width_m(self) -> float:
        """Distance between the undeformed pad faces (m)."""
        y1, y2 = self.finger_position_m
        return y2 - y1

    @property
    def contact_force_N(self) -> tuple[float, float]:
        """Normal force on each finger's pad (N), after the last plant step."""
        return self._forces

    @property
    def squeeze_force_N(self) -> float:
        """Force squeezing the object: the smaller finger force (N)."""
        return min(self._forces)

    @property
    def object_force_N(self) -> float:
        """Force inside the object from its elastic law (N): what a strain gauge in a
        load cell block reads."""
        body = self.body
        if body is None or not body.present:
            return 0.0
        return max(0.0, body.elastic(body.deformation_m)[0])

    @property
    def object_deformation_m(self) -> float:
        """Width reduction of the object (m); 0 without one."""
        return self.body.deformation_m if self.body is not None else 0.0

    @property
    def object_deformation_frac(self) -> float:
        """Width reduction / undeformed width (1)."""
        return self.body.deformation_m / self.body.p.width_m if self.body is not None else 0.0

    @property
    def slip_distance_m(self) -> float:
        """How far the object has slid along the pads, out of the grip (m)."""
        return self.body.slip_m if self.body is not None else 0.0

    @property
    def slip_velocity_m_s(self) -> float:
        """Object sliding speed along the pads (m/s); 0 while it sticks."""
        return self.body.slip_velocity_m_s if self.body is not None else 0.0

    @property
    def force_floor_N(self) -> float:
        """Kinetic friction of the chain at the fingertip with these servos (N)."""
        return self.servos[0].params.coulomb_friction_Nm / self._r

    @property
    def breakaway_N(self) -> float:
        """Static friction of the chain at the fingertip with these servos (N)."""
        return self.servos[0].params.static_friction_Nm / self._r

    def outcome(self) -> GraspOutcome:
        """Summary of this trial so far."""
        body = self.body
        if body is None:
            return GraspOutcome(False, False, False, False, False, 0.0, 0.0, 0.0, 0.0)
        counts = self.events.counts()
        return GraspOutcome(
            broken=body.broken, over_deformed=body.ever_over_deformed,
            slipped=counts.get("slip_start", 0) > 0, dropped=not body.present,
            detached=counts.get("detach", 0) > 0,
            spilled_m3=body.dropper.spilled_m3 if body.dropper is not None else 0.0,
            peak_force_N=body.peak_force_N, peak_deformation_frac=body.peak_deformation_frac,
            slip_m=body.slip_m)

    def mechanical_energy_J(self) -> float:
        """Kinetic energy of both drive trains + elastic energy of belts, pads and
        object (J); for sanity checks (it never grows with the torque off)."""
        e = 0.0
        for s in self.servos:
            j = s.params.output_inertia_kgm2 + s.load_inertia_kgm2
            e += 0.5 * j * s.velocity_rad_s**2
        body = self.body
        if body is not None and body.present:
            u1, u2 = body.overlaps(*self._pad_faces_rigid())
            e += self.chain.energy(u1) + self.chain.energy(u2) + body.elastic_energy_J()
        return e

    def contact_for_tactile(self) -> TactileContact:
        """Both pads' contact patches now, for the tactile pad model."""
        body = self.body
        if body is None or not body.present:
            return TactileContact(self.now_ns, (NO_CONTACT, NO_CONTACT))
        o = body.p
        centre_v = o.grasp_v_m + body.slip_m
        pads = tuple(
            pad_contact(self.params.pad, o, self.chain.pad_compression(f)
                        + 0.5 * body.deformation_m, f, centre_v, body.slip_velocity_m_s)
            for f in self._forces)
        return TactileContact(self.now_ns, pads)
