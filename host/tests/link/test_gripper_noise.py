# SPDX-License-Identifier: Apache-2.0
"""Line noise toward the firmware: a gripper that drives a monitor (reconnect=True) rides it
out as it rides out an unplug, in simulated time (the whole firmware in lockstep)."""

from __future__ import annotations

import random

import pytest

from tfg.gripper import Gripper, LinkTimeout


def _noisy_line(rig, seed: int = 1):
    """A lockstep transport whose host-to-firmware bytes get noise mixed in while noisy."""
    from hil_sim.lockstep_transport import LockstepTransport

    class NoisyLine(LockstepTransport):
        noisy_until_s = 0.0
        rng = random.Random(seed)

        def write(self, data: bytes) -> None:
            if self.clock() < self.noisy_until_s:
                # A burst of noise bytes (never a delimiter) after every byte of the frame.
                data = b"".join(bytes([b]) + self.rng.randbytes(3).replace(b"\0", b"\x55")
                                for b in data)
            super().write(data)

    return NoisyLine(rig)


def test_a_monitoring_gripper_rides_out_noise_and_reports_after_it(rig):
    line = _noisy_line(rig)
    g = Gripper(line, reconnect=True, reconnect_timeout_s=10.0)
    g.connect()
    g.configure_telemetry(state_hz=50.0)
    noise_end_s = line.clock() + 2.0  # longer than every try of a ping (4 x 0.1 s)
    line.noisy_until_s = noise_end_s
    after = [s for s in g.telemetry(duration_s=3.0) if line.clock() > noise_end_s]
    assert g.resyncs == 1 and g.reconnects == 0
    assert len(after) >= 40  # 50 Hz restored for the last second
    g.ping()  # the link answers as before


def test_without_reconnect_noise_is_one_line_as_before(rig):
    line = _noisy_line(rig)
    g = Gripper(line)
    g.connect()
    line.noisy_until_s = line.clock() + 2.0
    with pytest.raises(LinkTimeout, match="ping: no answer"):
        g.wait(2.0)


def test_noise_that_never_ends_gives_up_after_the_reconnect_time(rig):
    line = _noisy_line(rig)
    g = Gripper(line, reconnect=True, reconnect_timeout_s=1.0)
    g.connect()
    line.noisy_until_s = float("inf")
    with pytest.raises(LinkTimeout, match="has not answered for 1 s though the port is there"):
        g.wait(3.0)
