# SPDX-License-Identifier: Apache-2.0
"""Gripper plant: servo -> pulley -> belt -> carriage, against a rigid block and free.

Tolerances: steady force on a rigid block within 0.1 N of 0.2 N/count * PWM -
0.45 N (the paper's resolution and floor, derived pulley radius); slope
0.200 +- 0.005 N/count, intercept -0.45 +- 0.05 N; 0.1 ms and 1 ms plant
steps agree within 0.5 %. Forces sag by up to 1 % over a run as the
winding warms (the XL430 model's copper tempco), which the tolerance allows.
"""

from __future__ import annotations

import math

import pytest

from hil_sim.plant import GripperParams, GripperPlant, plant_bus, rigid_block
from hil_sim.plant.scripted import enable_pwm_mode, run_for, set_pwm
from tfg.dxl import protocol2 as p2
from tfg.dxl.control_table import BY_NAME

BLOCK_W = 0.030


def block_plant(params: GripperParams | None = None, stiffness: float = 1.0e6) -> GripperPlant:
    plant = GripperPlant.build(rigid_block(BLOCK_W, stiffness), params, jaw_width_m=BLOCK_W)
    enable_pwm_mode(plant)
    return plant


def steady_forces(pwms: list[int], params: GripperParams | None = None) -> list[float]:
    """Squeeze after stepping PWM up through pwms, 1.2 s each (approach from below)."""
    plant = block_plant(params)
    out = []
    for pwm in pwms:
        set_pwm(plant, pwm)
        run_for(plant, 1.2)
        out.append(plant.squeeze_force_N)
    return out


def test_force_on_rigid_block_is_linear_in_pwm_minus_the_friction_floor():
    # Measured on the plant, not recomputed from its parameters: the paper's 0.2 N per PWM
    # count and its 0.45 N friction floor are what the pulley radius and the chain's
    # friction must produce together.
    pwms = [10, 25, 50, 100, 150, 225]
    forces = steady_forces(pwms)
    n = len(pwms)
    mx, my = sum(pwms) / n, sum(forces) / n
    slope = sum((x - mx) * (y - my) for x, y in zip(pwms, forces, strict=True)) / sum(
        (x - mx) ** 2 for x in pwms)
    intercept = my - slope * mx
    assert slope == pytest.approx(0.200, abs=0.005)
    assert intercept == pytest.approx(-0.45, abs=0.05)
    for pwm, f in zip(pwms, forces, strict=True):
        # 1 %: the winding warms by ~1 K over the run (copper +0.39 %/K), as it should.
        assert f == pytest.approx(0.2 * pwm - 0.45, abs=0.1 + 0.01 * f)


def test_pwm_below_breakaway_does_not_move_the_fingers():
    plant = GripperPlant.build()
    enable_pwm_mode(plant)
    set_pwm(plant, 2)  # 0.4 N of drive < 0.63 N breakaway
    run_for(plant, 0.3)
    assert plant.jaw_width_m == pytest.approx(plant.params.max_width_m, abs=1e-9)
    set_pwm(plant, 10)
    run_for(plant, 0.3)
    assert plant.jaw_width_m < plant.params.max_width_m - 1e-4


def test_both_fingers_close_to_the_stops_and_open_again_with_the_mirrored_servo():
    plant = GripperPlant.build()
    enable_pwm_mode(plant)
    s1, s2 = plant.servos
    pos0 = (s1.register("PRESENT_POSITION"), s2.register("PRESENT_POSITION"))
    set_pwm(plant, 885)
    run_for(plant, 0.3)
    assert s1.velocity_rad_s > 0.0 > s2.velocity_rad_s  # mirrored: opposite physical turns
    assert plant.finger_travel_m[0] == pytest.approx(plant.finger_travel_m[1], rel=1e-6)
    speed = s1.velocity_rad_s * plant.params.transmission.pulley_radius_m
    assert speed == pytest.approx(61.0 * 2 * math.pi / 60 * 8.5e-3, rel=0.05)
    run_for(plant, 1.2)
    assert plant.jaw_width_m == pytest.approx(0.0, abs=1e-9)
    assert plant.finger_travel_m == pytest.approx((0.0475, 0.0475), abs=1e-9)
    assert s1.register("PRESENT_POSITION") > pos0[0] and s2.register("PRESENT_POSITION") > pos0[1]
    set_pwm(plant, -885)
    run_for(plant, 1.5)
    assert plant.jaw_width_m == pytest.approx(0.095, abs=1e-9)


def test_mirrored_finger_without_drive_mode_reverse_opens_for_positive_pwm():
    plant = GripperPlant.build(jaw_width_m=0.05)
    enable_pwm_mode(plant)
    plant.servos[1].set_register("TORQUE_ENABLE", 0)
    plant.servos[1].set_register("DRIVE_MODE", 0)
    plant.servos[1].set_register("TORQUE_ENABLE", 1)
    set_pwm(plant, 300)
    run_for(plant, 0.2)
    x1, x2 = plant.finger_travel_m
    assert x1 > 0.0225 + 1e-3 and x2 < 0.0225 - 1e-3


def test_belt_stretch_and_pad_make_the_encoder_width_differ_under_load():
    plant = block_plant()
    set_pwm(plant, 150)
    run_for(plant, 1.2)
    f = plant.contact_force_N[0]
    stretch = plant.pulley_travel_m[0] - plant.finger_travel_m[0]
    assert stretch == pytest.approx(f / plant.params.transmission.belt_stiffness_N_per_m, rel=1e-6)
    # The pad and the belt give way; the block itself barely does.
    assert plant.jaw_width_m < BLOCK_W - 2 * f / plant.params.pad.stiffness_N_per_m * 0.9


def test_a_still_hold_takes_coarse_steps_and_keeps_its_force():
    plant = block_plant()
    steps = []
    plant.add_observer(lambda _plant, h: steps.append(h))
    set_pwm(plant, 100)
    run_for(plant, 1.5)
    settled = plant.squeeze_force_N
    n = len(steps)
    run_for(plant, 5.0)
    assert len(steps) - n < 1000  # mostly 10 ms steps, not 5000 of 1 ms
    assert max(steps[n:]) == pytest.approx(plant.params.quiet_step_s)
    assert plant.squeeze_force_N == pytest.approx(settled, abs=0.02)


def test_plant_step_of_0p1_ms_agrees_with_the_default_1_ms():
    coarse = steady_forces([100])[0]
    fine = steady_forces([100], GripperParams(step_s=1e-4))[0]
    assert fine == pytest.approx(coarse, rel=5e-3)


@pytest.mark.parametrize("step_s", [1e-3, 1e-4])
def test_energy_never_grows_with_torque_off(step_s):
    plant = GripperPlant.build(rigid_block(BLOCK_W, 2e5), GripperParams(step_s=step_s),
                               jaw_width_m=BLOCK_W - 1e-3)  # starts squeezed, 8 N
    energy = [plant.mechanical_energy_J()]
    assert energy[0] > 1e-3
    for _ in range(300):
        run_for(plant, 1e-3)
        energy.append(plant.mechanical_energy_J())
    assert all(b <= a + 1e-12 for a, b in zip(energy, energy[1:], strict=False))
    assert energy[-1] < 0.01 * energy[0]  # what stiction keeps squeezed is tiny


@pytest.mark.parametrize("step_s", [1e-3, 1e-4])
def test_full_pwm_slam_into_a_rigid_block_stays_bounded(step_s):
    plant = GripperPlant.build(rigid_block(BLOCK_W, 1e6), GripperParams(step_s=step_s),
                               jaw_width_m=0.05)
    enable_pwm_mode(plant)
    set_pwm(plant, 885)
    peak = 0.0
    for _ in range(40):
        run_for(plant, 10e-3)
        forces = plant.contact_force_N
        assert all(math.isfinite(f) for f in forces)
        peak = max(peak, *forces)
    stall_N = plant.servos[0].params.stall_torque_Nm / plant.params.transmission.pulley_radius_m
    assert 0.9 * stall_N < peak < 1.05 * stall_N  # motor-limited, no numerical spike


def test_plant_bus_steps_the_plant_between_packets():
    plant = GripperPlant.build(rigid_block(BLOCK_W), jaw_width_m=BLOCK_W + 1e-3)
    enable_pwm_mode(plant)
    bus = plant_bus(plant)
    baud = plant.servos[0].baud_bps
    data = {1: (100).to_bytes(2, "little"), 2: (100).to_bytes(2, "little")}
    req = p2.encode_instruction(0xFE, p2.SYNC_WRITE,
                                p2.sync_write_params(BY_NAME["GOAL_PWM"].addr, 2, data))
    assert bus.send(req, 1_000_000, baud) == []
    bus.advance_to(1_300_000_000)
    assert plant.now_ns == 1_300_000_000
    assert plant.squeeze_force_N == pytest.approx(0.2 * 100 - 0.45, abs=0.15)
    assert bus.servos == list(plant.servos)


def test_firmware_in_the_loop_squeezes_the_block_through_the_plant_bus():
    from hil_sim.bus_rig import BusRig
    from hil_sim.lockstep import FirmwareNotBuilt, find_library
    from hil_sim.scenarios.servo_pair import run_cfg

    try:
        find_library()
    except FirmwareNotBuilt as exc:
        pytest.skip(str(exc))
    plant = GripperPlant.build(rigid_block(BLOCK_W), jaw_width_m=BLOCK_W + 1e-3)
    rig = BusRig(plant_bus(plant))
    rig.start(run_cfg(rig.fw, 2_000_000))
    while rig.fw.state != "RUNNING" and rig.now_ns < 3 * 10**9:
        rig.run_for(1_000_000)
    assert rig.fw.state == "RUNNING"
    # The firmware reverses exactly the servo the plant mirrors.
    for servo, sign in zip(plant.servos, plant.params.transmission.closing_sign, strict=True):
        assert servo.register("DRIVE_MODE") & 1 == (1 if sign < 0 else 0)
    for _ in range(1500):  # a command every ms: calibration drive stops when the host goes quiet
        rig.fw.calib_drive(100, 100)
        rig.run_for(1_000_000)
    assert plant.now_ns == rig.now_ns
    assert plant.contact_force_N == pytest.approx((19.55, 19.55), abs=0.15)
