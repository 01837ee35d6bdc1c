# SPDX-License-Identifier: Apache-2.0
"""The firmware's calibration record (force_calib_encode, firmware/core/force/force_calib.h)
to and from a ``tfg-calib/1`` document (host/src/tfg/calib/record.py).

Layout, little-endian: a 12-byte header (magic "TCAB", payload length, CRC-32 of the payload)
then a fixed 292-byte payload: schema_version u16, n_points u16, unit_id u32, calib_id u32,
ref_temp_dC i16, pwm_breakaway u16, pwm_running u16, reserved u16, pos_open_counts 2 x i32,
travel_um_per_rev u32, width_open_um u32, then 32 points of (pwm u16, reserved u16,
force_mN i32), unused ones zero. This is what `calib_put`/`calib_get` carry over the link.
"""

from __future__ import annotations

import struct
import zlib

MAGIC = 0x42414354
"""Record magic ("TCAB" little-endian)."""
SCHEMA_VERSION = 1
"""force_calib_t layout version this encoder writes (FORCE_CALIB_SCHEMA_VERSION)."""
MAX_POINTS = 32
"""Points in a record's table (FORCE_CALIB_MAX_POINTS)."""
HEADER_BYTES = 12
_FIXED = struct.Struct("<HHIIhHHHiiII")
_POINT = struct.Struct("<HHi")
PAYLOAD_BYTES = _FIXED.size + MAX_POINTS * _POINT.size
RECORD_BYTES = HEADER_BYTES + PAYLOAD_BYTES
"""Bytes of an encoded record (FORCE_CALIB_REC_BYTES = 304)."""


class RecordError(ValueError):
    """A document that cannot become a record, or bytes that are not one (one line)."""


def encode_record(doc: dict) -> bytes:
    """The record of a tfg-calib/1 document (forces N -> mN, temperature degC -> 0.1 degC).
    Range rules are the firmware's to apply (it refuses what it cannot use); this only
    refuses what the layout cannot hold."""
    try:
        pts = [(int(p["pwm_counts"]), int(round(float(p["force_N"]) * 1000))) for p in doc["table"]]
        fr, geo = doc["friction"], doc["geometry"]
        fixed = (
            SCHEMA_VERSION,
            len(pts),
            int(doc["unit_id"]),
            int(doc["calib_id"]),
            int(round(float(doc["temp_C"]) * 10)),
            int(fr["pwm_breakaway_counts"]),
            int(fr["pwm_running_counts"]),
            0,
            int(geo["pos_open_counts"][0]),
            int(geo["pos_open_counts"][1]),
            int(geo["travel_um_per_rev"]),
            int(geo["width_open_um"]),
        )
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise RecordError(f"not a tfg-calib/1 document: missing or bad field {exc}") from None
    if not 1 <= len(pts) <= MAX_POINTS:
        raise RecordError(f"{len(pts)} table points: a record holds 1..{MAX_POINTS}")
    try:
        payload = _FIXED.pack(*fixed)
        for i in range(MAX_POINTS):
            pwm, force = pts[i] if i < len(pts) else (0, 0)
            payload += _POINT.pack(pwm, 0, force)
    except struct.error as exc:
        raise RecordError(f"a field does not fit the record layout: {exc}") from None
    return struct.pack("<III", MAGIC, len(payload), zlib.crc32(payload)) + payload


def decode_record(rec: bytes) -> dict:
    """The tfg-calib/1 fields of a record (no "unit" name: the record has only unit_id)."""
    if len(rec) < HEADER_BYTES:
        raise RecordError(f"{len(rec)} bytes: shorter than a record header ({HEADER_BYTES})")
    magic, length, crc = struct.unpack_from("<III", rec, 0)
    if magic != MAGIC:
        raise RecordError(f"magic 0x{magic:08X} is not a calibration record's (0x{MAGIC:08X})")
    if length != PAYLOAD_BYTES or len(rec) < HEADER_BYTES + length:
        raise RecordError(
            f"record payload of {length} bytes ({len(rec) - HEADER_BYTES} "
            f"present), expected {PAYLOAD_BYTES}"
        )
    payload = bytes(rec[HEADER_BYTES : HEADER_BYTES + length])
    if zlib.crc32(payload) != crc:
        raise RecordError("record CRC-32 does not match its payload (damaged)")
    (ver, n, unit_id, calib_id, temp_dC, brk, run, _r, p0, p1, travel, width) = _FIXED.unpack_from(
        payload, 0
    )
    if ver != SCHEMA_VERSION or not 1 <= n <= MAX_POINTS:
        raise RecordError(
            f"record schema {ver} with {n} points: this tfg reads schema "
            f"{SCHEMA_VERSION}, 1..{MAX_POINTS} points"
        )
    pts = [_POINT.unpack_from(payload, _FIXED.size + _POINT.size * i) for i in range(n)]
    return {
        "schema": "tfg-calib/1",
        "unit_id": unit_id,
        "calib_id": calib_id,
        "temp_C": temp_dC / 10.0,
        "friction": {"pwm_breakaway_counts": brk, "pwm_running_counts": run},
        "geometry": {
            "pos_open_counts": [p0, p1],
            "travel_um_per_rev": travel,
            "width_open_um": width,
        },
        "table": [{"pwm_counts": p, "force_N": f / 1000.0} for p, _z, f in pts],
    }
