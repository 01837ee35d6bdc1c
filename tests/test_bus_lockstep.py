# SPDX-License-Identifier: Apache-2.0
"""The host-compiled firmware brings up and cycles a simulated XL430 pair in lockstep."""

from __future__ import annotations

import pytest

from hil_sim.bus_rig import BusRig
from hil_sim.scenarios.cycle_stats import cycle_timings
from hil_sim.scenarios.servo_pair import make_servo_pair, run_cfg, wire_limit_us
from hil_sim.xl430.bus import ServoBus

MS = 1_000_000


def bring_up(bus, baud_bps=2_000_000, limit_ms=3000):
    rig = BusRig(bus, keep_wire=True)
    rig.start(run_cfg(rig.fw, baud_bps))
    events = []
    while rig.fw.state != "RUNNING" and rig.now_ns < limit_ms * MS:
        rig.run_for(MS)
        events += rig.fw.events()
    if rig.fw.state == "RUNNING":
        rig.run_for(5 * MS)  # grip_app accepts commands once it has seen fresh feedback
    return rig, events


def test_bringup_finds_servos_left_at_other_rates_and_configures_them(firmware_lib):
    bus = make_servo_pair(bauds_bps=(57600, 4_000_000))
    rig, events = bring_up(bus)
    assert rig.fw.state == "RUNNING"
    found = {(e.id, e.value) for e in events if e.kind == "SERVO_FOUND"}
    assert found == {(1, 57600), (2, 4_000_000)}
    for servo in bus.servos:
        assert servo.baud_bps == 2_000_000
        assert servo.register("RETURN_DELAY_TIME") == 0
        assert servo.register("OPERATING_MODE") == 16
        assert servo.register("TORQUE_ENABLE") == 1
        assert servo.register("BUS_WATCHDOG") > 0
    # Exactly one finger is mirrored.
    reversed_bits = [s.register("DRIVE_MODE") & 1 for s in bus.servos]
    assert sorted(reversed_bits) == [0, 1]
    # Indirect addresses point at PWM, load, velocity, position, temperature.
    indirect = [bus[1].register(f"INDIRECT_ADDRESS_{n}") for n in range(1, 14)]
    assert indirect == [124, 125, 126, 127, 128, 129, 130, 131, 132, 133, 134, 135, 146]


@pytest.mark.parametrize("baud_bps", [2_000_000, 4_000_000])
def test_1khz_cycle_with_rdt0_fits_with_margin(firmware_lib, baud_bps):
    rig, _ = bring_up(make_servo_pair(), baud_bps)
    before = rig.fw.stats()
    first = len(rig.wire)
    rig.run_for(1000 * MS)
    after = rig.fw.stats()
    assert after.cycles - before.cycles == 1000
    assert after.cycles_failed == before.cycles_failed
    assert after.overruns == 0
    timings = cycle_timings(rig.wire[first:], baud_bps)
    assert len(timings) >= 999
    worst = max(t.duration_us for t in timings)
    assert wire_limit_us(baud_bps) <= worst < 0.6 * 1000


def test_feedback_follows_the_servos(firmware_lib):
    bus = make_servo_pair()
    rig, _ = bring_up(bus)
    rig.fw.calib_drive(300, 300)
    rig.run_for(500 * MS)
    for i, servo in enumerate(bus.servos):
        fb = rig.fw.feedback(i)
        assert fb.valid
        assert fb.present_pwm == servo.register("PRESENT_PWM")
        # Position is one cycle old at most: within one cycle's motion.
        assert abs(fb.present_position - servo.register("PRESENT_POSITION")) < 20
        assert fb.present_temp_C == servo.register("PRESENT_TEMPERATURE")
        assert fb.supply_dV == servo.register("PRESENT_INPUT_VOLTAGE") == 120
    # Same command, mirrored finger: the two servos turn opposite ways physically.
    assert bus[1].velocity_rad_s * bus[2].velocity_rad_s < 0


def test_no_servo_on_the_bus_is_reported_with_what_was_tried(firmware_lib):
    rig, events = bring_up(ServoBus([]), limit_ms=4000)
    failed = [e for e in events if e.kind == "BRINGUP_FAILED"]
    assert rig.fw.state != "RUNNING"
    assert failed and failed[0].code == 110  # TFG_ERR_DXL_NO_SERVO
