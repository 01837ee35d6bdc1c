# SPDX-License-Identifier: Apache-2.0
"""Force control in closed loop: firmware (lockstep) + gripper plant (hil_sim.plant).

The true force is the plant's pad contact force; the firmware only sees its
servos' feedback. Tolerances are the issue's: steady-state error within
max(0.2 N, 2 %) after calibration, nothing above 45 N, contact overshoot
within 10 % of the target at the default closing speed.
"""

from __future__ import annotations

import numpy as np
import pytest

from hil_sim.grip_lockstep import ERR
from hil_sim.plant import rigid_block, sample_object
from hil_sim.scenarios.grip_rig import PlantRig, plant_calibration

BLOCK_M = 0.030


#: A lighter calibration than `tfg calib force` would run: dense where friction bends the
#: line, sparse where it is straight (the plant is linear there).
FAST_CALIB_PWMS = (7, 8, 10, 15, 30, 60, 120, 180, 225)


@pytest.fixture(scope="module")
def calib(firmware_lib):
    return plant_calibration(FAST_CALIB_PWMS)


def block_rig(calib, gap_m=0.002, **kw) -> PlantRig:
    rig = PlantRig(rigid_block(BLOCK_M, 1e6), jaw_width_m=BLOCK_M + 2 * gap_m, calib=calib,
                   tactile=False, **kw)
    rig.start()
    return rig


def wait_state(rig, state, limit_ms=8000):
    for _ in range(limit_ms // 10):
        if rig.fw.grip_status().state_name == state:
            return
        rig.run_ms(10)
    raise AssertionError(f"not {state} after {limit_ms} ms: {rig.fw.grip_status().state_name}")


def test_positive_pwm_closes_both_fingers(calib):
    rig = PlantRig(calib=calib, tactile=False)
    rig.start()
    pos0 = [rig.fw.feedback(i).present_position for i in range(2)]
    rig.fw.calib_drive(40, 40)
    rig.run_ms(300)
    # Finger 2 is mirrored (its shaft turns the other way) yet closes too: Drive Mode reverse.
    assert all(t > 1e-4 for t in rig.plant.pulley_travel_m)
    assert all(rig.fw.feedback(i).present_position > pos0[i] for i in range(2))
    assert rig.servos[0].velocity_rad_s * rig.servos[1].velocity_rad_s < 0
    assert rig.fw.grip_status().width_um < 94_000


def test_stored_calibration_is_loaded_at_boot(calib):
    rig = block_rig(calib)
    st = rig.fw.grip_status()
    assert st.calib_source == 1  # stored
    assert st.calib_err == 0


def test_commandable_from_045_to_45_N_within_02_N_or_2_percent(calib):
    rig = block_rig(calib)
    targets_mN = (450, 1000, 2000, 5000, 10000, 20000, 30000, 45000)
    assert rig.fw.grasp(targets_mN[0]) == 0
    wait_state(rig, "HOLDING")
    errors = []
    for target in targets_mN:
        assert rig.fw.set_force(target) == 0
        rig.run_ms(1000)
        true_N = rig.mean_force_N(50)
        est_N = rig.fw.grip_status().force_est_mN / 1000
        tol = max(0.2, 0.02 * target / 1000)
        errors.append((target, true_N))
        assert abs(true_N - target / 1000) <= tol, errors
        # The firmware's own estimate (PWM through the table, at rest) agrees too; near 45 N
        # the hard clamp, set by the cooler housing sensor, bites first and it reads low.
        assert abs(est_N - true_N) <= max(0.3, 0.04 * true_N)
    assert rig.fw.grip_status().state_name == "HOLDING"


def test_nothing_gets_above_45_N(calib):
    rig = block_rig(calib)
    assert rig.fw.grasp(100_000) == ERR["LIMIT_FORCE"]
    wait_state(rig, "HOLDING")
    rig.run_ms(1500)
    assert rig.fw.set_force(80_000) == ERR["LIMIT_FORCE"]
    rig.run_ms(500)
    codes = {e.code for e in rig.fw.grip_events() if e.kind == "LIMIT"}
    assert ERR["LIMIT_FORCE"] in codes  # the request was clamped, and said so
    assert codes <= {ERR["LIMIT_FORCE"], ERR["LIMIT_PWM"]}
    assert rig.mean_force_N(50) <= 45.0 * 1.02
    assert rig.fw.grip_status().target_mN == 45_000


def test_grasp_ceiling_is_obeyed(calib):
    rig = block_rig(calib)
    assert rig.fw.grasp(20_000, 8_000) == ERR["LIMIT_FORCE"]
    wait_state(rig, "HOLDING")
    assert rig.fw.set_force(30_000) == ERR["LIMIT_FORCE"]
    rig.run_ms(1500)
    assert rig.mean_force_N(50) <= 8.0 + 0.2


def peak_overshoot(calib, obj, target_mN, gap_m=0.004):
    rig = PlantRig(obj, jaw_width_m=obj.width_m + 2 * gap_m, calib=calib, tactile=False)
    rig.start()
    assert rig.fw.grasp(target_mN) == 0
    wait_state(rig, "HOLDING", limit_ms=12000)
    rig.run_ms(500)
    out = rig.plant.outcome()
    return (out.peak_force_N - target_mN / 1000) / (target_mN / 1000), rig, out


@pytest.mark.parametrize("kind,target_mN", [
    ("block", 2000), ("tofu", 3500),
    pytest.param("block", 5000, marks=pytest.mark.slow),
    pytest.param("tomato", 3750, marks=pytest.mark.slow),
])
def test_contact_overshoot_within_10_percent_at_default_speed(calib, kind, target_mN):
    obj = rigid_block(BLOCK_M, 1e6) if kind == "block" else sample_object(
        kind, np.random.default_rng(3))
    overshoot, rig, out = peak_overshoot(calib, obj, target_mN)
    assert overshoot <= 0.10, (kind, target_mN, out.peak_force_N)
    assert not out.broken
    assert abs(rig.mean_force_N(50) - target_mN / 1000) <= max(0.2, 0.02 * target_mN / 1000) + 0.1


def test_host_silence_keeps_the_force_it_had(calib):
    rig = block_rig(calib)
    cfg = rig.fw.grip_cfg()
    cfg.grasp.host_timeout_us = 300_000
    assert rig.fw.set_grip_cfg(cfg) == 0
    rig.fw.grasp(5000)
    wait_state(rig, "HOLDING")
    rig.run_ms(500)
    before = rig.mean_force_N(50)
    pwm_before = list(rig.fw.grip_status().pwm)
    rig.run_ms(800, alive=False)  # the host falls silent (watchdog: 0.3 s here)
    st = rig.fw.grip_status()
    assert st.flags & 2  # host lost
    assert st.state_name == "HOLDING"
    assert abs(rig.mean_force_N(50) - before) <= 0.1  # neither dropped nor raised
    assert all(abs(a - b) <= 1 for a, b in zip(st.pwm, pwm_before, strict=True))
    kinds = [e.kind for e in rig.fw.grip_events()]
    assert "HOST_TIMEOUT" in kinds and "HOST_BACK" in kinds  # mean_force_N talks again


def test_opening_runs_at_full_speed_when_no_speed_is_given():
    # Nothing is touched while opening: from 30 mm to fully open (94 mm) at the fastest
    # speed (25 mm/s) is under 4 s of simulated time, where 4 mm/s took ~16 s.
    rig = PlantRig(jaw_width_m=0.030, tactile=False)
    rig.start()
    assert rig.fw.release(0, 0) == 0
    t0 = rig.now_ns
    wait_state(rig, "OPENING", limit_ms=200)
    wait_state(rig, "IDLE", limit_ms=8000)
    assert (rig.now_ns - t0) / 1e9 < 4.0
    assert rig.fw.grip_status().width_um > 90_000


@pytest.mark.parametrize("calib_kind", ["default", "unit"])
def test_a_calibration_drive_at_its_clamp_stays_under_45_N(calib, calib_kind):
    # 232 counts (the old clamp) pressed 45.76 N on the nominal simulated unit; the clamp is
    # the PWM that presses 45 N on it, with the built-in table and with the unit's own.
    rig = block_rig(calib if calib_kind == "unit" else None)
    assert rig.fw.calib_drive(300, 300) == 0  # accepted; the controller clamps what it sends
    for _ in range(30):
        rig.run_ms(100)
        rig.fw.calib_drive(300, 300)  # the host re-sends within its watchdog
    assert rig.fw.grip_status().state_name == "CALIBRATING"
    assert rig.mean_force_N(50) <= 45.0


def _touch_to_band_ms(calib, obj, target_N: float, limit_ms: int = 4000):
    """ms from first touch to the true force within 5 % of target_N, and the true force
    when the firmware said HOLDING (N)."""
    rig = PlantRig(obj, jaw_width_m=obj.width_m + 0.008, calib=calib, tactile=False)
    rig.start()
    assert rig.fw.grasp(int(round(target_N * 1000))) == 0
    while rig.true_force_N() < 0.005:
        rig.run_ms(1)
    rise, at_holding = None, None
    for ms in range(limit_ms):
        rig.run_ms(1)
        f = rig.true_force_N()
        if rise is None and abs(f - target_N) <= 0.05 * target_N:
            rise = ms
        if at_holding is None and rig.fw.grip_status().state_name == "HOLDING":
            at_holding = f
        if rise is not None and at_holding is not None:
            break
    return rise, at_holding


@pytest.mark.parametrize("kind", ["tomato", pytest.param("vine_tomato", marks=pytest.mark.slow)])
def test_the_boost_brings_a_soft_object_to_its_band_fast_and_holding_means_in_band(calib, kind):
    # Open loop (the set-point's PWM alone) the fruit creeps up with damping / stiffness:
    # 2.1 s (tomato) and 2.6 s (vine) to the band; the boost gets there in 0.44 and 0.56 s.
    obj = sample_object(kind, np.random.default_rng((0, 2 if kind == "tomato" else 4, 0)))
    target = obj.window_mid_N
    rise, at_holding = _touch_to_band_ms(calib, obj, target)
    assert rise is not None and rise <= 1000, (kind, rise)
    assert at_holding is not None
    assert abs(at_holding - target) <= max(0.1, 0.05 * target), (kind, at_holding)


def test_a_rigid_part_is_boosted_without_overshoot(calib):
    rig = block_rig(calib)
    assert rig.fw.grasp(5000) == 0
    wait_state(rig, "HOLDING")
    rig.run_ms(300)
    assert rig.plant.outcome().peak_force_N <= 5.0 * 1.05
    assert abs(rig.mean_force_N(50) - 5.0) <= 0.2
