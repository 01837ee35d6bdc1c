# SPDX-License-Identifier: Apache-2.0
"""The firmware's grip application closing simulated fingers on an object.

``PlantRig``: the firmware in lockstep with the gripper plant
(``hil_sim.plant.GripperPlant``: belts, pads, task objects), the true force
being the plant's pad contact force. ``GripRig``: the same without the plant,
for quick checks of the servo side alone: the object is a rigid stop on each
servo's output (``XL430.set_stops``: the stop takes the torque) or a linear
spring (``XL430.load_fn``), the true force the torque over the pulley pitch
radius of the default calibration (8.5 mm: travel 53.407 mm per turn).

Sign and frame: bring-up reverses servo 2 (Drive Mode), so positive Goal PWM
turns servo 1 CCW (+angle) and servo 2 CW (-angle); both mean "closing".
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from hil_sim.bus_rig import BusRig
from hil_sim.grip_lockstep import GripFirmware
from hil_sim.xl430.bus import ServoBus
from hil_sim.xl430.params import XL430Params
from hil_sim.xl430.servo import XL430
from tfg.calib.clamp import clamp_counts, drivable_steps, reach_ceiling
from tfg.link.calib_table import CalibTable
from tfg.link.messages import HARD_CEILING_mN

MS = 1_000_000
COUNT_RAD = 2.0 * math.pi / 4096
TRAVEL_UM_PER_REV = 53407
PULLEY_RADIUS_M = TRAVEL_UM_PER_REV * 1e-6 / (2.0 * math.pi)
WIDTH_OPEN_UM = 95000
POS_OPEN = 200
#: PWM steps of the quick calibration (counts): dense at the bottom where friction bends it,
#: topping out under the firmware's datasheet 45 N PWM (227 at 25 degC), which caps even the
#: calibration drive.
CALIB_PWMS = (7, 8, 9, 10, 12, 15, 20, 30, 45, 65, 90, 120, 150, 180, 210, 225)


def _prepare_nvm(fw: GripFirmware, calib: CalibTable | None, keep: bool) -> None:
    # The host port's storage outlives tfg_fw_start (flash survives a reboot), so a rig
    # says what its board holds: its calibration, nothing, or what is there already.
    if keep:
        return
    fw.nvm_put(calib.encode() if calib is not None else b"")


def _check_loaded(fw: GripFirmware, calib: CalibTable | None, keep: bool) -> None:
    # A rig given a calibration runs on it or not at all: a refused record would leave the
    # firmware on its default table and every figure measured would be the default's.
    st = fw.grip_status()
    if calib is not None and not keep and st.calib_source != 1:
        raise RuntimeError(f"the firmware refused the rig's calibration (tfg_err "
                           f"{st.calib_err}) and runs on its default table")


def _running_pwm(points: list[tuple[int, int]]) -> int:
    """PWM (counts) where the line through the first two steps that press more with more
    PWM reaches no force: the running friction. Below those steps a finger with much
    friction only holds what the approach left (tfg.calib.fit flags them too)."""
    pairs = zip(points, points[1:], strict=False)
    # "More": at least half the least slope a table may have (50 mN per count), not noise.
    (p0, f0), (p1, f1) = next((a, b) for a, b in pairs
                              if a[1] > 0 and b[1] - a[1] >= 50 * (b[0] - a[0]))
    return max(0, int(math.floor(p0 - f0 * (p1 - p0) / (f1 - f0))))


def _sweep_for(fw, pwms: tuple[int, ...]) -> tuple[int, ...]:
    """The steps of pwms the firmware drives as asked under its stored table (the rest
    would be flattened by its clamp; tfg.calib.clamp)."""
    active = CalibTable.decode(fw.calib_get())
    return drivable_steps(pwms, clamp_counts(active.calib_id, active.points))[0]


def _to_ceiling(points: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """points [(pwm, mN)] carried along their top line to 45 N (tfg.calib.clamp)."""
    table = reach_ceiling([(p, f / 1000) for p, f in points])
    return [(p, int(round(f * 1000))) for p, f in table]


def _run_id(rig) -> int:
    """A measured table's calib_id: the simulated ms its run ended at (never 0, which
    marks a table not measured on the unit)."""
    return max(1, rig.now_ns // MS) & 0xFFFFFFFF


def _measure_breakaway(rig, dwell_ms: int = 60) -> int:
    """Smallest PWM that starts both free fingers moving (the shafts leave stiction)."""
    for pwm in range(1, 40):
        rig.fw.calib_drive(pwm, pwm)
        moving = [False, False]
        for _ in range(dwell_ms):
            rig.run_ms(1)
            moving = [m or s.velocity_rad_s != 0.0 for m, s in zip(moving, rig.servos,
                                                                     strict=True)]
        if all(moving):
            rig.fw.calib_drive(0, 0)
            rig.run_ms(200)
            return pwm
    raise RuntimeError("fingers never broke away below 40 counts")


@dataclass
class SpringObject:
    """A linear object between the pads: contact at width_um, stiffness k_N_per_m per side."""

    width_um: float
    k_N_per_m: float


class GripRig:
    """Firmware (lockstep) + ServoBus of two XL430s, with object helpers.

    cycle_period_us: bus cycle period (the firmware's control rate follows it);
    watchdog_20ms: servo Bus Watchdog (raise it for slow cycles); params: XL430Params.
    """

    def __init__(self, *, cycle_period_us: int = 1000, watchdog_20ms: int | None = None,
                 params: XL430Params | None = None, baud_bps: int = 2_000_000,
                 calib: CalibTable | None = None) -> None:
        self.fw = GripFirmware()
        self.calib = calib
        p = params or XL430Params()
        self.servos = [XL430(1, p, angle_rad=POS_OPEN * COUNT_RAD),
                       XL430(2, p, angle_rad=-POS_OPEN * COUNT_RAD)]
        self.bus = ServoBus(self.servos)
        self.rig = BusRig(self.bus, firmware=self.fw)
        self.cfg = self.fw.default_cfg()
        self.cfg.run_baud_bps = baud_bps
        self.cfg.cycle_period_us = cycle_period_us
        if watchdog_20ms is not None:
            self.cfg.watchdog_20ms = watchdog_20ms
        self.spring: SpringObject | None = None

    # -- time -----------------------------------------------------------------------------
    @property
    def now_ns(self) -> int:
        return self.rig.now_ns

    def start(self, limit_ms: int = 3000, keep_nvm: bool = False) -> None:
        """Reset to t = 0, bring the servos up, wait until the grip app is ready. Storage:
        kept as it is if keep_nvm, else the rig's calibration, else erased (a fresh board)."""
        _prepare_nvm(self.fw, self.calib, keep_nvm)
        self.rig.start(self.cfg)
        while not (self.fw.grip_status().flags & 1) and self.rig.now_ns < limit_ms * MS:
            self.rig.run_for(MS)
        if not self.fw.grip_status().flags & 1:
            raise RuntimeError(f"grip app not ready after {limit_ms} ms (bus {self.fw.state})")
        _check_loaded(self.fw, self.calib, keep_nvm)

    def run_ms(self, ms: float, alive: bool = True, chunk_ms: float = 100.0) -> None:
        """Advance ms of simulated time; unless alive=False the host says it is alive every
        chunk_ms, as a connected host's frames would."""
        end = self.rig.now_ns + int(ms * MS)
        while self.rig.now_ns < end:
            if alive:
                self.fw.host_alive()
            self.rig.run_until(min(end, self.rig.now_ns + int(chunk_ms * MS)))

    # -- geometry ---------------------------------------------------------------------------
    @staticmethod
    def angles_for_width(width_um: float) -> tuple[float, float]:
        """Physical output angles (rad) of servo 1 and 2 when the jaw is at width_um."""
        counts = (WIDTH_OPEN_UM - width_um) / 2 * 4096 / TRAVEL_UM_PER_REV
        a = (POS_OPEN + counts) * COUNT_RAD
        return a, -a

    def true_width_um(self) -> float:
        a1 = self.servos[0].angle_rad / COUNT_RAD - POS_OPEN
        a2 = -self.servos[1].angle_rad / COUNT_RAD - POS_OPEN
        return WIDTH_OPEN_UM - (a1 + a2) * TRAVEL_UM_PER_REV / 4096

    # -- objects ----------------------------------------------------------------------------
    def clamp_rigid(self, width_um: float) -> None:
        """Both fingers fixed at width_um (closing and opening blocked): a rigid object."""
        a1, a2 = self.angles_for_width(width_um)
        for servo, a in zip(self.servos, (a1, a2), strict=True):
            servo.motor.angle_rad = a
            servo.motor.velocity_rad_s = 0.0
            servo.set_stops(a, a)
        self.spring = None

    def rigid_object(self, width_um: float) -> None:
        """A rigid object of width_um: closing stops there, opening is free."""
        a1, a2 = self.angles_for_width(width_um)
        self.servos[0].set_stops(None, a1)
        self.servos[1].set_stops(a2, None)
        self.spring = None

    def spring_object(self, width_um: float, k_N_per_m: float) -> None:
        """A compliant object: each pad meets a spring of k_N_per_m at width_um."""
        a1, a2 = self.angles_for_width(width_um)
        k_rot = k_N_per_m * PULLEY_RADIUS_M**2  # N*m per rad at the output
        self.servos[0].set_stops(None, None)
        self.servos[1].set_stops(None, None)
        self.servos[0].load_fn = lambda ang, _w: -k_rot * (ang - a1) if ang > a1 else 0.0
        self.servos[1].load_fn = lambda ang, _w: -k_rot * (ang - a2) if ang < a2 else 0.0
        self.spring = SpringObject(width_um, k_N_per_m)

    def remove_object(self) -> None:
        for servo in self.servos:
            servo.set_stops(None, None)
            servo.load_fn = None
        self.spring = None

    def finger_forces_N(self) -> tuple[float, float]:
        """True force each pad presses the object with (N, >= 0)."""
        if self.spring is not None:
            w = self.true_width_um()
            pen = max(0.0, (self.spring.width_um - w) / 2) * 1e-6
            f = self.spring.k_N_per_m * pen
            return f, f
        f1 = max(0.0, self.servos[0].stop_torque_Nm) / PULLEY_RADIUS_M
        f2 = max(0.0, -self.servos[1].stop_torque_Nm) / PULLEY_RADIUS_M
        return f1, f2

    def true_force_N(self) -> float:
        """Grip force on the object (N): the mean of the two pads' pushes."""
        f1, f2 = self.finger_forces_N()
        return 0.5 * (f1 + f2)

    def mean_force_N(self, window_ms: int = 20, step_ms: float = 0.5) -> float:
        """True grip force averaged over window_ms (sampled every step_ms), advancing time."""
        n = max(1, int(window_ms / step_ms))
        total = 0.0
        for _ in range(n):
            self.run_ms(step_ms)
            total += self.true_force_N()
        return total / n

    # -- calibration ------------------------------------------------------------------------
    def measure_calibration(self, width_um: float = 40000, hold_ms: int = 30,
                            pwms: tuple[int, ...] = CALIB_PWMS) -> CalibTable:
        """What `tfg calib force` does, quickly: clamp the jaw on a rigid gauge, step the PWM,
        read the true force; friction from the zero crossing and a free-finger ramp."""
        pwms = _sweep_for(self.fw, pwms)
        self.clamp_rigid(width_um)
        points = []
        for pwm in pwms:
            self.fw.calib_drive(pwm, pwm)
            self.run_ms(hold_ms)
            points.append((pwm, int(round(self.mean_force_N(10) * 1000))))
        self.fw.calib_drive(0, 0)
        self.run_ms(100)  # drive off before the gauge goes: nothing may run off
        points = [(p, f) for p, f in points if f > 0]
        running = _running_pwm(points)
        points = _to_ceiling(points)
        self.remove_object()
        self.run_ms(100)
        breakaway = _measure_breakaway(self)
        self.clamp_rigid(width_um)
        self.fw.stop()
        temp = self.servos[0].register("PRESENT_TEMPERATURE")
        return CalibTable(points, max(breakaway, running), running, ref_temp_dC=temp * 10,
                          pos_open_counts=(POS_OPEN, POS_OPEN),
                          travel_um_per_rev=TRAVEL_UM_PER_REV, width_open_um=WIDTH_OPEN_UM,
                          calib_id=_run_id(self))

    def calibrate(self) -> CalibTable:
        """Measure a calibration and make it the firmware's active (stored) one."""
        table = self.measure_calibration()
        rc = self.fw.calib_put(table.encode())
        if rc != 0:
            raise RuntimeError(f"firmware refused the measured calibration: {rc}")
        return table


class PlantRig:
    """Firmware (lockstep) + GripperPlant on one simulated wire.

    obj: the object between the fingers (``hil_sim.plant.catalog``), or None;
    jaw_width_m: start width (default open); calib: a CalibTable planted in the
    firmware's storage before start (as if `tfg calib force` had stored it).
    tactile: render the plant's pad contacts into the firmware's tactile ADC
    (``hil_sim.tactile.plant_feed.PlantTactile``, kept as ``self.tactile``); True for the
    default pad model, a ``hil_sim.tactile.PadParams`` for another, False for pads at rest.
    tactile_faults: faults of pad 0 and pad 1 (``hil_sim.tactile.PadFaults`` or None).
    """

    def __init__(self, obj=None, *, jaw_width_m: float | None = None, params=None,
                 cycle_period_us: int = 1000, watchdog_20ms: int | None = None,
                 servo_base: XL430Params | None = None, calib: CalibTable | None = None,
                 baud_bps: int = 2_000_000, tactile=True, tactile_faults=(None, None),
                 tactile_seed: int = 0) -> None:
        from hil_sim.plant import GripperParams, GripperPlant, plant_bus

        self.fw = GripFirmware()
        self.params = params or GripperParams()
        self.plant = GripperPlant.build(obj, self.params, jaw_width_m=jaw_width_m,
                                        servo_base=servo_base)
        self.servos = self.plant.servos
        self.rig = BusRig(plant_bus(self.plant), firmware=self.fw)
        self.cfg = self.fw.default_cfg()
        self.cfg.run_baud_bps = baud_bps
        self.cfg.cycle_period_us = cycle_period_us
        if watchdog_20ms is not None:
            self.cfg.watchdog_20ms = watchdog_20ms
        self.calib = calib
        self.tactile = None
        if tactile is not False:
            from hil_sim.tactile.plant_feed import PlantTactile

            pad_params = None if tactile is True else tactile
            self.tactile = PlantTactile(self.plant, self.fw, pad_params, tactile_seed,
                                        faults=tuple(tactile_faults))

    @property
    def now_ns(self) -> int:
        return self.rig.now_ns

    def geometry(self) -> dict:
        """Jaw geometry of this plant in calibration-record terms."""
        t = self.params.transmission
        opens = tuple(int(round(abs(a) * 4096 / (2 * math.pi))) for a in t.open_angle_rad)
        return {"pos_open_counts": opens,
                "travel_um_per_rev": int(round(2 * math.pi * t.pulley_radius_m * 1e6)),
                "width_open_um": int(round(self.params.max_width_m * 1e6))}

    def start(self, limit_ms: int = 3000, keep_nvm: bool = False) -> None:
        """Storage as GripRig.start says, reset to t = 0, bring up, wait until ready."""
        _prepare_nvm(self.fw, self.calib, keep_nvm)
        self.rig.start(self.cfg)
        while not (self.fw.grip_status().flags & 1) and self.rig.now_ns < limit_ms * MS:
            self.rig.run_for(MS)
        if not self.fw.grip_status().flags & 1:
            raise RuntimeError(f"grip app not ready after {limit_ms} ms (bus {self.fw.state})")
        _check_loaded(self.fw, self.calib, keep_nvm)

    def run_ms(self, ms: float, alive: bool = True, chunk_ms: float = 100.0) -> None:
        """Advance ms of simulated time, the host alive every chunk_ms unless alive=False."""
        end = self.rig.now_ns + int(ms * MS)
        while self.rig.now_ns < end:
            if alive:
                self.fw.host_alive()
            self.rig.run_until(min(end, self.rig.now_ns + int(chunk_ms * MS)))

    def true_force_N(self) -> float:
        """Grip force (N): the mean of the two pads' contact forces."""
        f1, f2 = self.plant.contact_force_N
        return 0.5 * (f1 + f2)

    def mean_force_N(self, window_ms: int = 20, step_ms: float = 1.0) -> float:
        """True grip force averaged over window_ms (sampled every step_ms), advancing time."""
        n = max(1, int(window_ms / step_ms))
        total = 0.0
        for _ in range(n):
            self.run_ms(step_ms)
            total += self.true_force_N()
        return total / n

    def measure_calibration(self, block_width_m: float = 0.02, hold_ms: int = 200,
                            pwms: tuple[int, ...] = CALIB_PWMS, *, gauge=None,
                            read_force_N=None) -> CalibTable:
        """What `tfg calib force` does, quickly: a stiff gauge block between the fingers,
        PWM steps, the true force; friction from the zero crossing and a free-finger ramp.
        Leaves the jaw open and empty. gauge: the block (ObjectParams, default a rigid
        block_width_m one); read_force_N(pwm, hold_ms): the reference reading of a step
        (N), default the plant's settled true force."""
        from hil_sim.plant import rigid_block

        pwms = _sweep_for(self.fw, pwms)
        breakaway = _measure_breakaway(self)
        self.plant.set_object(gauge or rigid_block(block_width_m, 2e5))
        block_width_m = gauge.width_m if gauge is not None else block_width_m
        # Run up to the block, touch it gently, let go: every step then presses from below
        # (friction makes the force depend on the way it was reached).
        width_um = block_width_m * 1e6
        for pwm, stop in ((150, lambda: self.fw.grip_status().width_um < width_um + 3000),
                          (20, lambda: self.true_force_N() > 0.3)):
            self.fw.calib_drive(pwm, pwm)
            t_end = self.now_ns + 15000 * MS
            while not stop() and self.now_ns < t_end:
                self.run_ms(5)
        self.fw.calib_drive(0, 0)
        self.run_ms(300)
        points = []
        for pwm in pwms:
            self.fw.calib_drive(pwm, pwm)
            force_N = (read_force_N(pwm, hold_ms) if read_force_N is not None
                       else self._settled_force_N(hold_ms))
            points.append((pwm, int(round(force_N * 1000))))
            if force_N * 1000 >= HARD_CEILING_mN:
                break  # a strong unit: the table covers 45 N, higher steps only load the gauge
        self.fw.calib_drive(0, 0)
        points = [(p, f) for p, f in points if f > 0]
        running = _running_pwm(points)
        points = _to_ceiling(points)
        self.fw.stop()
        self.plant.set_object(None)
        temp = self.servos[0].register("PRESENT_TEMPERATURE")
        return CalibTable(points, max(breakaway, running), running, ref_temp_dC=temp * 10,
                          calib_id=_run_id(self), **self.geometry())

    def _settled_force_N(self, min_ms: int, tol_N: float = 0.005,
                         limit_ms: int = 3000) -> float:
        """Wait at least min_ms, then until two 50 ms means agree within tol_N (N)."""
        self.run_ms(min_ms)
        last = self.mean_force_N(50)
        for _ in range(limit_ms // 50):
            now = self.mean_force_N(50)
            if abs(now - last) < tol_N:
                return now
            last = now
        return last


@functools.lru_cache(maxsize=4)
def plant_calibration(pwms: tuple[int, ...] = CALIB_PWMS) -> CalibTable:
    """One simulated calibration of the default plant per process (tests share it); the
    jaw starts a few mm outside the 20 mm gauge, as a user would place it."""
    rig = PlantRig(jaw_width_m=0.026, tactile=False)  # the force side only: faster
    rig.start()
    return rig.measure_calibration(pwms=pwms)


@functools.lru_cache(maxsize=4)
def servo_calibration() -> CalibTable:
    """One simulated calibration of two bare XL430s at rigid stops per process."""
    rig = GripRig()
    rig.start()
    return rig.measure_calibration()


#: The simulated unit's calibration as `tfg calib force --sim --unit sim_unit` wrote it.
SIM_UNIT_CALIB = "calib/sim_unit.json"


def load_calib(spec: str) -> CalibTable | None:
    """A scenario's --calib: "default" (None: nothing stored, the firmware's own table),
    "rig" (``plant_calibration``: the rig's quick true-force calibration of the plant) or
    the path of a `calib/<unit>.json` file (e.g. from `tfg calib force --sim`)."""
    if spec == "default":
        return None
    if spec == "rig":
        return plant_calibration()
    from pathlib import Path

    from tfg.calib.record import load_calibration

    if not Path(spec).is_file():
        raise ValueError(f"no calibration file {spec}: make one with `tfg calib force --sim "
                         f"--unit sim_unit --out {spec}`, or pass --calib default")
    # The same checked reader as `tfg calib show`: one line on any damaged or wrong field.
    return CalibTable.from_doc(load_calibration(spec))
