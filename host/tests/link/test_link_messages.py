# SPDX-License-Identifier: Apache-2.0
"""The generated Python messages: layout, round trips, and the checks the firmware makes."""

from __future__ import annotations

import math
import struct

import pytest

from tfg.link import messages as m
from tfg.link.codec import LinkError


def test_grasp_is_packed_little_endian_in_schema_order() -> None:
    g = m.Grasp(force_mN=2000, ceiling_mN=5000, speed_mm_s=50, width_hint_um=30000)
    assert g.encode() == struct.pack("<iiHI", 2000, 5000, 50, 30000)
    assert m.Grasp.decode(g.encode()) == g


@pytest.mark.parametrize("cls", list(m.MESSAGES.values()), ids=lambda c: c.SPEC.name)
def test_every_message_round_trips_from_its_defaults(cls) -> None:
    msg = cls()
    payload = msg.encode()
    assert cls.SPEC.min_len <= len(payload) <= cls.SPEC.max_len
    assert cls.decode(payload) == msg
    assert m.decode_payload(cls.SPEC.id, payload) == msg


def test_enums_and_flags_come_back_typed() -> None:
    s = m.State(grasp_state=m.GraspState.HOLDING, mode=m.Mode.TELEOP_LEADER,
                fault_flags=m.Fault.OVERHEAT | m.Fault.BUS, finger_vel_um_s=(-5, 7))
    back = m.State.decode(s.encode())
    assert back.grasp_state is m.GraspState.HOLDING
    assert back.mode is m.Mode.TELEOP_LEADER
    assert back.fault_flags == m.Fault.OVERHEAT | m.Fault.BUS
    assert isinstance(back.fault_flags, m.Fault)
    assert back.finger_vel_um_s == (-5, 7)
    assert [g.name for g in m.GraspState] == ["IDLE", "OPENING", "CLOSING", "CONTACT", "HOLDING",
                                             "SLIP", "PART_LOST", "NO_PART", "RELEASING",
                                             "FAULT", "CALIBRATING"]


@pytest.mark.parametrize("msg, fragment", [
    (m.Grasp(force_mN=m.HARD_CEILING_mN + 1), "grasp.force_mN = 45001 outside 0..45000 mN"),
    (m.Grasp(force_mN=-1), "outside"),
    (m.Open(width_um=200001), "open.width_um"),
    (m.State(finger_vel_um_s=(1, 2, 3)), "needs 2 values"),
    (m.Ack(err=9999), "is not a Err"),
    (m.SetMode(mode=7), "is not a Mode"),
    (m.Grasp(force_mN=1.5), "must be an integer"),
    (m.VisualTokens(scale=math.nan), "outside"),
    (m.TactileChunk(counts=tuple(range(129))), "at most 128"),
    (m.CalibPut(data=bytes(257)), "at most 256"),
])
def test_encode_refuses_what_the_firmware_would_refuse(msg, fragment) -> None:
    with pytest.raises(LinkError) as info:
        msg.encode()
    assert fragment in str(info.value)
    assert info.value.err in (m.Err.LINK_FIELD_RANGE, m.Err.LINK_PAYLOAD_LONG)


def test_decode_errors_carry_the_firmware_codes() -> None:
    ok = m.Grasp(force_mN=10).encode()
    with pytest.raises(LinkError) as e:
        m.Grasp.decode(ok[:-1])
    assert e.value.err == m.Err.LINK_PAYLOAD_SHORT
    with pytest.raises(LinkError) as e:
        m.Grasp.decode(ok + b"\0")
    assert e.value.err == m.Err.LINK_PAYLOAD_LONG
    with pytest.raises(LinkError) as e:
        m.Grasp.decode(struct.pack("<iiHI", m.HARD_CEILING_mN + 1, 0, 0, 0))
    assert e.value.err == m.Err.LINK_FIELD_RANGE
    with pytest.raises(LinkError) as e:
        m.TactileChunk.decode(m.TactileChunk(counts=(1, 2)).encode()[:-1])
    assert e.value.err == m.Err.LINK_PAYLOAD_LONG
    with pytest.raises(LinkError) as e:
        m.decode_payload(0xEE, b"")
    assert e.value.err == m.Err.LINK_UNKNOWN_MSG


def test_guarded_commands_default_to_their_magic() -> None:
    assert m.Reboot().magic == 0x52424F54
    assert m.Reboot.decode(m.Reboot().encode()).magic == 0x52424F54
    with pytest.raises(LinkError):
        m.Reboot.decode(struct.pack("<I", 0))
    assert m.Bootloader().encode() == struct.pack("<I", 0x44465521)


def test_hello_reply_takes_appended_fields_from_newer_firmware() -> None:
    r = m.HelloReply(proto_version=1, schema_hash=m.SCHEMA_HASH, unit_serial=tuple(range(12)),
                     capabilities=m.Capability.USB | m.Capability.TACTILE)
    payload = r.encode() + b"future"
    assert m.HelloReply.decode(payload) == r


def test_units_are_in_field_names() -> None:
    for cls in m.MESSAGES.values():
        for f in cls.SPEC.fixed + ((cls.SPEC.tail,) if cls.SPEC.tail else ()):
            suffix = {"mN": "_mN", "um": "_um", "us": "_us", "ms": "_ms", "mm/s": "_mm_s",
                      "um/s": "_um_s", "dC": "_dC"}.get(f.unit)
            if suffix:
                assert f.name.endswith(suffix), f"{cls.SPEC.name}.{f.name}"


def test_commands_name_a_reply_and_classes_match_ids() -> None:
    for msg_id, cls in m.MESSAGES.items():
        spec = cls.SPEC
        if spec.cls == m.MsgClass.COMMAND:
            assert msg_id < 0x40
            assert m.MESSAGES[spec.reply_id].SPEC.cls == m.MsgClass.REPLY
        else:
            assert spec.reply_id is None
    assert m.Hello.SPEC.reply_id == m.HelloReply.SPEC.id
    assert m.Ping.SPEC.reply_id == m.Pong.SPEC.id
    assert m.Grasp.SPEC.reply_id == m.Ack.SPEC.id
