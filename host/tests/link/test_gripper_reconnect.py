# SPDX-License-Identifier: Apache-2.0
"""A port that vanishes and comes back: the virtual gripper on a pty behind a stable name
(as udev's /dev/serial/by-id links are), unplugged and plugged again."""

from __future__ import annotations

import pytest

from tfg.gripper import Gripper, PortVanished
from tfg.link.transport import SerialTransport


def test_vanished_port_is_one_clear_line_without_reconnect(vg):
    g = Gripper(SerialTransport(vg.link), reply_timeout_s=0.25)
    g.connect()
    vg.unplug()
    with pytest.raises(PortVanished) as exc:
        g.ping()
    text = str(exc.value)
    assert "\n" not in text and "vanished" in text and vg.link in text
    g.close()


def test_reconnect_reopens_and_handshakes_when_the_port_comes_back(vg):
    import threading

    g = Gripper(
        SerialTransport(vg.link), reply_timeout_s=0.25, reconnect=True, reconnect_timeout_s=10.0
    )
    g.connect()
    g.configure_telemetry(state_hz=50.0)
    vg.unplug()
    back = threading.Timer(0.3, vg.plug)  # plugged in again while the host is waiting
    back.start()
    try:
        g.ping()  # survives: re-opened, handshake again, telemetry rate restored
    finally:
        back.join()
    assert g.reconnects == 1
    seen = g.states_seen
    g.wait(0.3)
    assert g.states_seen > seen  # telemetry flows on the new port
    g.close()


def test_reconnect_gives_up_with_one_line_when_the_port_stays_away(vg):
    g = Gripper(
        SerialTransport(vg.link), reply_timeout_s=0.25, reconnect=True, reconnect_timeout_s=0.3
    )
    g.connect()
    vg.unplug()
    with pytest.raises(PortVanished, match="did not come back within 0.3 s"):
        g.ping()
    g.close()
