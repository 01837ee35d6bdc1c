# SPDX-License-Identifier: Apache-2.0
"""The host port's UART is half duplex like the board's: bytes already on their way (a late
reply) that land while the firmware then sends a request are lost, not received whole."""

from __future__ import annotations

from hil_sim.bus_rig import BusRig
from hil_sim.scenarios.servo_pair import make_servo_pair, run_cfg

MS = 1_000_000  # ns
SYNC_READ = 0x82


def _running_rig() -> BusRig:
    rig = BusRig(make_servo_pair(), keep_wire=True)
    rig.start(run_cfg(rig.fw, 2_000_000))
    while rig.fw.state != "RUNNING":
        rig.run_for(MS)
    rig.run_for(5 * MS)
    return rig


def test_bytes_landing_during_the_next_request_are_lost(firmware_lib):
    rig = _running_rig()
    reads = [w.t_request_ns for w in rig.wire if w.request[7] == SYNC_READ]
    next_read = reads[-1] + MS  # the 1 kHz cycle: the next SYNC_READ starts a period later
    before = rig.fw.uart_collisions
    # Five bytes queued now, landing 10..50 us into that request's 80 us on the line.
    rig.fw.put_rx(b"\xff\xff\xfd\x00\x02", [next_read + (10 + 10 * k) * 1000 for k in range(5)])
    rig.run_for(2 * MS)
    assert [w.t_request_ns for w in rig.wire if w.request[7] == SYNC_READ][-2] == next_read
    assert rig.fw.uart_collisions - before == 5

