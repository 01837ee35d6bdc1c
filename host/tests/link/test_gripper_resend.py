# SPDX-License-Identifier: Apache-2.0
"""A command in flight when the port vanishes: re-sent after the reconnect with the same
sequence number, so the firmware answers it without running it twice; after a restart of the
device (a new session, shown by its uptime) it is not re-sent but reported in one line."""

from __future__ import annotations

import threading
import time

import pytest
from conftest import make_pty_gripper

from tfg.gripper import DeviceRestarted, Gripper
from tfg.link.transport import SerialTransport


def _lose_the_answer(g: Gripper, unplug, plug_back) -> None:
    """The next frame written reaches the device, which runs and answers it; then the port
    vanishes before the host reads that answer, and comes back 0.3 s later."""
    real_write = g.t.write

    def write_then_unplug(data: bytes) -> None:
        g.t.write = real_write
        real_write(data)
        time.sleep(0.2)  # the device has it and has answered into the pty
        unplug()
        threading.Timer(0.3, plug_back).start()

    g.t.write = write_then_unplug


def _connected(vg) -> Gripper:
    g = Gripper(
        SerialTransport(vg.link), reply_timeout_s=0.25, reconnect=True, reconnect_timeout_s=10.0
    )
    g.connect()
    g.configure_telemetry(state_hz=50.0, link_status_period_ms=50)
    g.wait(0.3)
    return g


def test_a_command_whose_answer_was_lost_runs_once_after_the_reconnect(vg):
    g = _connected(vg)
    dup_before = g.link_status.rx_dup
    _lose_the_answer(g, vg.unplug, vg.plug)
    g.grasp(2.0, speed=5.0)  # answered OK: the first answer, from the device's reply store
    assert g.reconnects == 1
    g.wait(0.3)
    # The re-sent frame was recognised as one the device had: not run a second time.
    assert g.link_status.rx_dup == dup_before + 1
    assert g.state().grasp_state in ("CLOSING", "CONTACT", "HOLDING", "NO_PART")
    g.close()


def test_a_command_in_flight_is_not_resent_to_a_restarted_gripper(vg, tmp_path):
    g = _connected(vg)
    g.wait(0.7)  # the device has been up a while

    def restart() -> None:
        # A power cycle: a new firmware session (uptime from 0) behind the same port name.
        new = make_pty_gripper(vg.link)
        vg.rig, vg.port = new.rig, new.port
        vg.plug()

    _lose_the_answer(g, vg.unplug, restart)
    with pytest.raises(DeviceRestarted) as exc:
        g.grasp(2.0, speed=5.0)
    text = str(exc.value)
    assert "\n" not in text and "restarted" in text and "`grasp` was not sent again" in text
    g.wait(0.3)
    assert g.state().grasp_state == "IDLE"  # the new session never got the grasp
    g.ping()  # the session goes on after the error
    g.close()
