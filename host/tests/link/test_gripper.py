# SPDX-License-Identifier: Apache-2.0
"""Gripper over LockstepTransport: the real firmware (libtfg_fw, `make build`) + sim servos."""

from __future__ import annotations

import pytest

import tfg.gripper as gripper_mod
from hil_sim.lockstep_transport import LockstepTransport
from tfg.gripper import CommandRefused, Gripper, HandshakeError
from tfg.link.messages import SCHEMA_HASH


def test_handshake_reports_the_device_identity(rig):
    g = Gripper(LockstepTransport(rig))
    info = g.connect()
    assert info.schema_hash == SCHEMA_HASH
    assert info.fw_version == "0.1.0"
    assert info.control_period_us == 1000
    assert info.unit_serial == "TFG-SIM-0001"  # hal_host_sys.c


def test_connect_refuses_another_schema_hash_with_what_to_do(rig, monkeypatch):
    monkeypatch.setattr(gripper_mod, "SCHEMA_HASH", SCHEMA_HASH ^ 0x1)
    g = Gripper(LockstepTransport(rig))
    with pytest.raises(HandshakeError) as exc:
        g.connect()
    text = str(exc.value)
    assert "\n" not in text
    assert f"0x{SCHEMA_HASH:08X}" in text and "flash" in text


def test_connect_refuses_another_protocol_version(rig, monkeypatch):
    monkeypatch.setattr(gripper_mod, "PROTO_VERSION", 2)
    g = Gripper(LockstepTransport(rig))
    with pytest.raises(HandshakeError, match="protocol 1"):
        g.connect()


def test_grasp_and_release_change_the_grasp_state_in_telemetry(rig):
    rig.spring_object(88000, 3000.0)
    g = Gripper(LockstepTransport(rig))
    g.connect()
    assert g.state().grasp_state == "IDLE"
    g.grasp(3.0, speed=20)
    seen = set()
    for s in g.telemetry(1.5):
        seen.add(s.grasp_state)
        if s.grasp_state in ("CONTACT", "HOLDING"):
            break
    assert "CLOSING" in seen and seen & {"CONTACT", "HOLDING"}
    assert g.state().target_force_N == pytest.approx(3.0)
    g.release()
    g.wait(0.05)
    assert g.state().grasp_state in ("RELEASING", "OPENING")
    kinds = [(e.state_from.name, e.state_to.name) for e in g.events()]
    assert ("IDLE", "CLOSING") in kinds


def test_force_above_the_hard_ceiling_is_refused_and_not_obeyed(gripper):
    # The schema bounds force_mN by the hard ceiling: refused before a byte is sent.
    with pytest.raises(ValueError, match="force_mN = 50000 outside 0..45000 mN"):
        gripper.grasp(50.0)
    gripper.wait(0.05)
    s = gripper.state()
    assert s.grasp_state == "IDLE" and s.goal_pwm == (0, 0)


def test_force_above_the_requested_ceiling_is_refused(gripper):
    with pytest.raises(CommandRefused, match="ceiling of 4 N"):
        gripper.grasp(5.0, ceiling_N=4.0)


def test_force_outside_the_schema_is_refused_before_sending(gripper):
    with pytest.raises(ValueError, match="force_mN"):
        gripper.grasp(200.0)


def test_telemetry_rate_follows_the_configuration(gripper):
    got = []
    unsubscribe = gripper.subscribe(got.append)
    gripper.wait(0.2)
    n_default = len(got)
    gripper.configure_telemetry(state_hz=1000)
    got.clear()
    gripper.wait(0.2)
    unsubscribe()
    assert 18 <= n_default <= 21  # 100 Hz
    assert 195 <= len(got) <= 201  # 1 kHz
    assert all(b.t_s > a.t_s for a, b in zip(got, got[1:], strict=False))


def test_keepalive_keeps_the_host_watchdog_quiet(gripper):
    gripper.wait(2.5)  # longer than the firmware's 1 s host timeout
    assert not gripper.state().fault_flags


def test_stop_hold_keeps_the_grip_without_squeezing_harder(rig):
    rig.spring_object(88000, 3000.0)
    g = Gripper(LockstepTransport(rig))
    g.connect()
    g.grasp(3.0, speed=20)
    for s in g.telemetry(3.0):
        if s.grasp_state == "HOLDING":
            break
    g.stop(hold=True)
    g.wait(0.3)
    s = g.state()
    assert s.grasp_state in ("CONTACT", "HOLDING", "SLIP")
    assert 0.45 <= s.target_force_N <= 3.0
