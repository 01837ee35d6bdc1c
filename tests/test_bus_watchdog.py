# SPDX-License-Identifier: Apache-2.0
"""A firmware stall trips the servos' Bus Watchdog; the firmware notices and re-arms it."""

from __future__ import annotations

from hil_sim.bus_rig import BusRig
from hil_sim.scenarios.servo_pair import make_servo_pair, run_cfg

MS = 1_000_000


def test_tripped_bus_watchdog_is_detected_and_rearmed_without_reboot(firmware_lib):
    bus = make_servo_pair()
    rig = BusRig(bus)
    rig.start(run_cfg(rig.fw, 2_000_000))
    while rig.fw.state != "RUNNING":
        rig.run_for(MS)
    rig.run_for(5 * MS)
    rig.fw.events()
    watchdog = bus[1].register("BUS_WATCHDOG")
    assert watchdog > 0

    # The firmware stalls for 300 ms (e.g. a debugger halt): no packet reaches the servos.
    bus.advance_to(rig.now_ns + 300 * MS)
    assert bus[1].register("BUS_WATCHDOG") == -1
    assert bus[2].register("BUS_WATCHDOG") == -1

    rig.fw.halt_until(bus.now_ns)
    events = []
    for _ in range(200):
        rig.fw.calib_drive(150, 150)  # refused while grip_app waits out the stale feedback
        rig.run_for(MS)
        events += rig.fw.events()
    tripped = {e.id for e in events if e.kind == "WATCHDOG"}
    assert tripped == {1, 2}
    for servo in bus.servos:
        assert servo.register("BUS_WATCHDOG") == watchdog
        assert servo.register("TORQUE_ENABLE") == 1
        assert servo.register("PRESENT_PWM") == 150  # goals are obeyed again
    assert not any(e.kind in ("ALERT", "RECOVERED") for e in events)  # no reboot needed
