# SPDX-License-Identifier: Apache-2.0
"""Protocol 2.0 framing against the e-manual's packets (the ROBOTIS e-manual's example packets)."""

from __future__ import annotations

import pytest

from tfg.dxl import protocol2 as p2


def h(text: str) -> bytes:
    return bytes.fromhex(text)


# (id, instruction, params, wire bytes) straight from the e-manual examples.
INSTRUCTION_VECTORS = [
    (1, p2.PING, b"", "FF FF FD 00 01 03 00 01 19 4E"),
    (0xFE, p2.PING, b"", "FF FF FD 00 FE 03 00 01 31 42"),
    (1, p2.READ, p2.read_params(132, 4), "FF FF FD 00 01 07 00 02 84 00 04 00 1D 15"),
    (1, p2.WRITE, p2.write_params(116, (512).to_bytes(4, "little")),
     "FF FF FD 00 01 09 00 03 74 00 00 02 00 00 CA 89"),
    (1, p2.REBOOT, b"", "FF FF FD 00 01 03 00 08 2F 4E"),
    (0xFE, p2.SYNC_READ, p2.sync_read_params(132, 4, [1, 2]),
     "FF FF FD 00 FE 09 00 82 84 00 04 00 01 02 CE FA"),
    (0xFE, p2.SYNC_WRITE,
     p2.sync_write_params(116, 4, {1: (150).to_bytes(4, "little"), 2: (170).to_bytes(4, "little")}),
     "FF FF FD 00 FE 11 00 83 74 00 04 00 01 96 00 00 00 02 AA 00 00 00 82 87"),
    (0xFE, p2.BULK_READ, p2.bulk_read_params([(1, 144, 2), (2, 146, 1)]),
     "FF FF FD 00 FE 0D 00 92 01 90 00 02 00 02 92 00 01 00 1A 05"),
    (0xFE, p2.BULK_WRITE, p2.bulk_write_params([(1, 32, b"\xa0\x00"), (2, 31, b"\x50")]),
     "FF FF FD 00 FE 10 00 93 01 20 00 02 00 A0 00 02 1F 00 01 00 50 B7 68"),
]

STATUS_VECTORS = [
    (1, 0, bytes((0x06, 0x04, 0x26)), "FF FF FD 00 01 07 00 55 00 06 04 26 65 5D"),
    (2, 0, bytes((0x06, 0x04, 0x26)), "FF FF FD 00 02 07 00 55 00 06 04 26 6F 6D"),
    (1, 0, (166).to_bytes(4, "little"), "FF FF FD 00 01 08 00 55 00 A6 00 00 00 8C C0"),
    (1, 0, b"", "FF FF FD 00 01 04 00 55 00 A1 0C"),
    (2, 0, (2079).to_bytes(4, "little"), "FF FF FD 00 02 08 00 55 00 1F 08 00 00 BA BE"),
    (1, 0, bytes((0x77, 0x00)), "FF FF FD 00 01 06 00 55 00 77 00 C3 69"),
    (2, 0, bytes((0x24,)), "FF FF FD 00 02 05 00 55 00 24 8B A9"),
]


@pytest.mark.parametrize("servo_id, inst, params, wire", INSTRUCTION_VECTORS)
def test_instruction_encoding_matches_emanual(servo_id, inst, params, wire):
    assert p2.encode_instruction(servo_id, inst, params) == h(wire)


@pytest.mark.parametrize("servo_id, err, params, wire", STATUS_VECTORS)
def test_status_encoding_matches_emanual(servo_id, err, params, wire):
    assert p2.encode_status(servo_id, err, params) == h(wire)


@pytest.mark.parametrize("servo_id, inst, params, wire", INSTRUCTION_VECTORS)
def test_decoder_recovers_emanual_instructions(servo_id, inst, params, wire):
    (pkt,) = p2.decode_all(h(wire))
    assert (pkt.id, pkt.instruction, pkt.params, pkt.error) == (servo_id, inst, params, None)


def test_decoder_reads_status_error_byte():
    (pkt,) = p2.decode_all(p2.encode_status(3, 0x87, b"\x01\x02"))
    assert pkt.is_status and pkt.error == 0x87 and pkt.params == b"\x01\x02"


def test_crc_of_emanual_header_prefix():
    # The CRC of a whole packet is the CRC over everything before the CRC bytes.
    frame = h("FF FF FD 00 01 03 00 01")
    assert p2.crc16(frame) == 0x4E19


@pytest.mark.parametrize("raw, stuffed", [
    ("FF FF FD", "FF FF FD FD"),
    ("FF FF FD FD", "FF FF FD FD FD"),
    ("01 FF FF FD 02 FF FF FD", "01 FF FF FD FD 02 FF FF FD FD"),
    ("FF FF FF FD", "FF FF FF FD FD"),
    ("FF FD FF FF", "FF FD FF FF"),
    ("FF FF FD FF FF FD FD", "FF FF FD FD FF FF FD FD FD"),
])
def test_stuffing_inserts_fd_after_each_header_pattern(raw, stuffed):
    assert p2.stuff(h(raw)) == h(stuffed)
    assert p2.unstuff(h(stuffed)) == h(raw)


def test_stuffed_packet_fixes_length_and_crc_and_round_trips():
    # A WRITE whose data contains the header pattern, also at the very end.
    data = h("FF FF FD 00 FF FF FD")
    wire = p2.encode_instruction(1, p2.WRITE, p2.write_params(224, data))
    inst_and_params = 1 + 2 + len(data)
    assert wire[5] | wire[6] << 8 == inst_and_params + 2 + 2  # two stuffing bytes
    assert b"\xff\xff\xfd\x00" not in wire[4:]  # no false header inside
    (pkt,) = p2.decode_all(wire)
    assert pkt.params == p2.write_params(224, data)


def test_stuffing_round_trips_every_tricky_payload():
    tricky = [bytes(x) for x in ((0xFF, 0xFF, 0xFD) * 3, (0xFD,) * 5, (0xFF,) * 6 + (0xFD,))]
    for payload in tricky:
        wire = p2.encode_status(7, 0, payload)
        (pkt,) = p2.decode_all(wire)
        assert pkt.params == payload


def test_decoder_resyncs_after_garbage():
    good = p2.encode_instruction(1, p2.PING)
    noise = h("00 FF 13 FF FF FD 00 37 FF FF")
    items = p2.Decoder().feed(noise + good)
    packets = [i for i, _ in items if isinstance(i, p2.Packet)]
    assert packets == [p2.Packet(1, p2.PING, b"")]


def test_decoder_finds_packet_swallowed_by_corrupt_length():
    bad = bytearray(p2.encode_instruction(1, p2.PING))
    bad[5] = 0x0C  # LEN too long: it swallows the next packet's first bytes
    good = p2.encode_instruction(2, p2.READ, p2.read_params(132, 4))
    dec = p2.Decoder()
    items = dec.feed(bytes(bad) + good)
    assert isinstance(items[0][0], p2.CrcMismatch)
    assert items[-1][0] == p2.Packet(2, p2.READ, p2.read_params(132, 4))
    assert items[-1][1] == len(bad) + len(good) - 1
    assert dec.crc_errors == 1


def test_decoder_reports_index_of_last_byte_across_chunks():
    wire = p2.encode_instruction(1, p2.READ, p2.read_params(132, 4))
    dec = p2.Decoder()
    assert dec.feed(wire[:5]) == []
    items = dec.feed(b"\x00" * 0 + wire[5:])
    assert items == [(p2.Packet(1, p2.READ, p2.read_params(132, 4)), len(wire) - 6)]


def test_decoder_ignores_stuffed_header_as_start():
    # FF FF FD FD is stuffing, not a header; a decoder restarting there must not lock on.
    dec = p2.Decoder()
    assert dec.feed(h("FF FF FD FD 01 07 00 55")) == []
    assert dec.pending == 0


def test_decoder_flags_crc_mismatch_and_keeps_going():
    bad = bytearray(p2.encode_instruction(1, p2.PING))
    bad[-1] ^= 0x01
    good = p2.encode_instruction(1, p2.PING)
    items = p2.Decoder().feed(bytes(bad) + good)
    assert [type(i).__name__ for i, _ in items] == ["CrcMismatch", "Packet"]
