# SPDX-License-Identifier: Apache-2.0
"""Host side of the link framing: the same bytes as firmware/core/link/link_frame.c.

On the wire a frame is ``COBS(header | payload | CRC-32) 0x00``; the 9-byte header is
``<BBBHI``: protocol version, message ID, flags, sequence number, sender time (us). The CRC is
IEEE 802.3 (``zlib.crc32``) over header and payload, little-endian. ``FrameDecoder`` accepts
bytes in chunks of any size (one byte at a time too), drops and counts bad frames with the same
reasons, in the same order, as the firmware, and resynchronises at the next delimiter.
``SeqTracker`` mirrors link_seq.c: losses counted, duplicates refused.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, fields
from enum import IntEnum

from tfg.link import messages
from tfg.link.codec import LinkError, Message
from tfg.link.messages import MAX_PAYLOAD, MESSAGES, PROTO_VERSION, Err, MsgClass

# The framing's numbers live in the link schema ([framing]), generated into messages.py.
DELIM = messages.FRAMING_DELIM
"""Frame delimiter byte."""
HEADER = struct.Struct("<BBBHI")
"""Frame header: version, message ID, flags, sequence number, sender time (us)."""
HEADER_LEN = HEADER.size
"""Header bytes (9)."""
assert HEADER_LEN == messages.FRAMING_HEADER_LEN, "framing.HEADER differs from the schema"
CRC_LEN = messages.FRAMING_CRC_LEN
"""CRC-32 bytes after the payload."""
FLAG_SYNC = messages.FRAMING_FLAG_SYNC
"""Header flags bit 0: sequence numbering (re)starts at this frame."""
MIN_RAW = HEADER_LEN + CRC_LEN
"""Shortest decoded frame: header and CRC (bytes)."""
MAX_RAW = HEADER_LEN + MAX_PAYLOAD + CRC_LEN
"""Longest decoded frame (bytes)."""
SEQ_WINDOW = messages.FRAMING_SEQ_WINDOW
"""Sequence numbers remembered behind the newest (count), as LINK_SEQ_WINDOW."""
SEQ_RESYNC_AFTER = messages.FRAMING_SEQ_RESYNC_AFTER
"""Stale frames in a row taken as a sender restart (count), as LINK_SEQ_RESYNC_AFTER."""


def cobs_max_len(n: int) -> int:
    """Longest COBS encoding of n bytes, without the delimiter (bytes)."""
    return n + (n + 253) // 254 + (1 if n == 0 else 0)


def wire_max_len(n_payload: int) -> int:
    """Longest frame on the wire for a payload of n_payload bytes, delimiter included."""
    return cobs_max_len(HEADER_LEN + n_payload + CRC_LEN) + 1


MAX_WIRE = wire_max_len(MAX_PAYLOAD)
"""Longest frame on the wire (bytes)."""


def crc32(data: bytes | bytearray | memoryview) -> int:
    """CRC-32 (IEEE 802.3, as in the firmware)."""
    return zlib.crc32(data)


def cobs_encode(data: bytes | bytearray | memoryview) -> bytes:
    """COBS-encode data (no delimiter); canonical: no empty block after a final 0xFF block."""
    out = bytearray()
    segments = bytes(data).split(b"\x00")
    last = len(segments) - 1
    for k, seg in enumerate(segments):
        while len(seg) >= 254:
            out.append(0xFF)
            out += seg[:254]
            seg = seg[254:]
            if k == last and not seg:
                return bytes(out)  # the data ended exactly on a full block
        out.append(len(seg) + 1)
        out += seg
    return bytes(out)


def _cobs_walk(enc: bytes) -> tuple[bytearray, bool]:
    """Undo COBS like the firmware's streaming decoder: (decoded bytes, blocks well formed).

    The decoded length counts what the firmware would hold: the implied zero after a block is
    only added once the next block starts, so a trailing one never counts.
    """
    out = bytearray()
    i, n, pending, empty_tail = 0, len(enc), False, False
    while i < n:
        code = enc[i]
        # An empty block right after a full one (i > 0, no zero pending) adds nothing.
        empty_tail = code == 1 and not pending and i > 0
        end = i + code
        if pending:
            out += b"\x00"
        out += enc[i + 1:end]
        pending = code != 0xFF
        i = end
    return out, i == n and not empty_tail


def cobs_decode(enc: bytes | bytearray | memoryview) -> bytes:
    """Decode one COBS block sequence (no delimiter); LinkError(LINK_COBS) if malformed."""
    enc = bytes(enc)
    if 0 in enc:
        raise LinkError(Err.LINK_COBS, "COBS data contains a 0x00")
    out, ok = _cobs_walk(enc)
    if not ok:
        raise LinkError(Err.LINK_COBS, "COBS blocks broken (truncated block or empty tail)")
    return bytes(out)


@dataclass(frozen=True)
class Frame:
    """A decoded frame: header fields and payload bytes."""

    msg_id: int
    seq: int
    t_us: int
    payload: bytes
    flags: int = 0
    version: int = PROTO_VERSION
    crc: int = 0

    def message(self) -> Message:
        """The payload decoded as its message (LinkError if malformed)."""
        cls = MESSAGES.get(self.msg_id)
        if cls is None:
            raise LinkError(Err.LINK_UNKNOWN_MSG, f"unknown message ID 0x{self.msg_id:02X}")
        return cls.decode(self.payload)


def encode_frame(msg_id: int, payload: bytes, seq: int, t_us: int = 0, flags: int = 0,
                 version: int = PROTO_VERSION) -> bytes:
    """One frame on the wire: COBS(header, payload, CRC-32) and the 0x00 delimiter."""
    if len(payload) > MAX_PAYLOAD:
        raise LinkError(Err.LINK_PAYLOAD_LONG, f"payload of {len(payload)} bytes > {MAX_PAYLOAD}")
    body = HEADER.pack(version, msg_id, flags, seq & 0xFFFF, t_us & 0xFFFFFFFF) + payload
    return cobs_encode(body + struct.pack("<I", zlib.crc32(body))) + b"\x00"


class Direction(IntEnum):
    """Which messages a decoder accepts (link_dir_t)."""

    TO_DEVICE = 1
    TO_HOST = 2
    ANY = 3


def _dir_of(cls: MsgClass) -> int:
    return Direction.TO_DEVICE if cls == MsgClass.COMMAND else Direction.TO_HOST


@dataclass
class RxStats:
    """Receive counters, as link_rx_stats_t: each frame candidate ends in exactly one."""

    bytes: int = 0
    frames: int = 0
    err_cobs: int = 0
    err_crc: int = 0
    err_too_long: int = 0
    err_too_short: int = 0
    err_version: int = 0
    err_unknown: int = 0
    err_length: int = 0

    @property
    def dropped(self) -> int:
        """Frames dropped for any reason (count)."""
        return sum(getattr(self, f.name) for f in fields(self) if f.name.startswith("err_"))


class FrameDecoder:
    """Streaming decoder: feed() any chunk of received bytes, get the frames it completed.

    Bad frames are dropped and counted in ``stats``; ``errors`` keeps the reason of each (an
    Err) until cleared. Payloads are checked for length against the schema, not decoded.
    """

    def __init__(self, accept: Direction = Direction.TO_HOST) -> None:
        self.accept = int(accept)
        self.stats = RxStats()
        self.errors: list[Err] = []
        self._held = bytearray()
        self._discarding = False
        self._specs = {i: (m.SPEC, _dir_of(m.SPEC.cls)) for i, m in MESSAGES.items()}

    @property
    def held(self) -> int:
        """Encoded bytes of the frame in progress (bytes)."""
        return len(self._held)

    def _drop(self, err: Err, counter: str) -> None:
        setattr(self.stats, counter, getattr(self.stats, counter) + 1)
        self.errors.append(err)

    def _overflowed(self, enc: bytes | bytearray) -> bool:
        """True if the firmware's decoder would have run out of buffer on these bytes."""
        out, _ = _cobs_walk(bytes(enc))
        return len(out) > MAX_RAW

    def _finish(self, enc: bytes, out: list[Frame]) -> None:
        raw, ok = _cobs_walk(enc)
        if len(raw) > MAX_RAW:
            self._drop(Err.LINK_TOO_LONG, "err_too_long")
            return
        if not ok:
            self._drop(Err.LINK_COBS, "err_cobs")
            return
        n = len(raw)
        if n < MIN_RAW:
            self._drop(Err.LINK_TOO_SHORT, "err_too_short")
            return
        crc = int.from_bytes(raw[n - CRC_LEN:], "little")
        if zlib.crc32(memoryview(raw)[:n - CRC_LEN]) != crc:
            self._drop(Err.LINK_CRC, "err_crc")
            return
        version, msg_id, flags, seq, t_us = HEADER.unpack_from(raw, 0)
        entry = self._specs.get(msg_id)
        if version != PROTO_VERSION and (entry is None or not entry[0].extensible):
            self._drop(Err.LINK_VERSION, "err_version")
            return
        if entry is None or not self.accept & entry[1]:
            self._drop(Err.LINK_UNKNOWN_MSG, "err_unknown")
            return
        spec = entry[0]
        n_payload = n - MIN_RAW
        if n_payload < spec.min_len:
            self._drop(Err.LINK_PAYLOAD_SHORT, "err_length")
            return
        if n_payload > spec.max_len or (
                spec.tail_elem and (n_payload - spec.min_len) % spec.tail_elem):
            self._drop(Err.LINK_PAYLOAD_LONG, "err_length")
            return
        self.stats.frames += 1
        out.append(Frame(msg_id, seq, t_us, bytes(raw[HEADER_LEN:n - CRC_LEN]), flags, version,
                         crc))

    def feed(self, data: bytes | bytearray | memoryview) -> list[Frame]:
        """Consume received bytes; returns the frames they completed, in order."""
        data = bytes(data)
        self.stats.bytes += len(data)
        out: list[Frame] = []
        pos, n = 0, len(data)
        while pos < n:
            z = data.find(0, pos)
            if z < 0:
                if not self._discarding:
                    self._held += data[pos:]
                    # Cheap bound first: fewer encoded bytes than this cannot overflow.
                    if len(self._held) > MAX_RAW and self._overflowed(self._held):
                        self._drop(Err.LINK_TOO_LONG, "err_too_long")
                        self._discarding = True
                        self._held.clear()
                break
            chunk = data[pos:z]
            pos = z + 1
            if self._discarding:
                self._discarding = False
                continue
            if self._held:
                self._held += chunk
                enc = bytes(self._held)
                self._held.clear()
            else:
                enc = chunk
            if enc:
                self._finish(enc, out)
        return out


class SeqVerdict(IntEnum):
    """What to do with a frame, by its sequence number (link_seq_verdict_t)."""

    NEW = 0
    LATE = 1
    RESTART = 2
    DUP = 3
    STALE = 4

    @property
    def accepted(self) -> bool:
        return self <= SeqVerdict.RESTART


@dataclass
class SeqStats:
    """Counters of a SeqTracker, as link_seq_stats_t."""

    accepted: int = 0
    lost: int = 0
    late: int = 0
    dup: int = 0
    stale: int = 0
    restarts: int = 0


class SeqTracker:
    """Sequence numbers of one direction: gaps counted lost, duplicates and stale refused."""

    def __init__(self) -> None:
        self.stats = SeqStats()
        self._started = False
        self._last = 0
        self._seen = 0
        self._span = 0
        self._stale_run = 0

    def _restart(self, seq: int) -> SeqVerdict:
        self._started, self._last, self._seen, self._span, self._stale_run = True, seq, 1, 1, 0
        self.stats.restarts += 1
        self.stats.accepted += 1
        return SeqVerdict.RESTART

    def check(self, seq: int, flags: int = 0) -> SeqVerdict:
        """Classify the frame with sequence number seq and header flags."""
        ahead = (seq - self._last) & 0xFFFF
        if self._started and ahead == 0:
            self.stats.dup += 1
            return SeqVerdict.DUP
        if not self._started or flags & FLAG_SYNC:
            return self._restart(seq)
        if ahead < 0x8000:
            self.stats.lost += ahead - 1
            self._seen = 1 if ahead >= SEQ_WINDOW else ((self._seen << ahead) | 1) & 0xFFFFFFFF
            self._span = min(SEQ_WINDOW, self._span + ahead)
            self._last, self._stale_run = seq, 0
            self.stats.accepted += 1
            return SeqVerdict.NEW
        behind = (self._last - seq) & 0xFFFF
        if behind < self._span:
            bit = 1 << behind
            if self._seen & bit:
                self.stats.dup += 1
                return SeqVerdict.DUP
            self._seen |= bit
            self.stats.lost -= 1
            self.stats.late += 1
            self.stats.accepted += 1
            self._stale_run = 0
            return SeqVerdict.LATE
        self._stale_run += 1
        if self._stale_run >= SEQ_RESYNC_AFTER:
            return self._restart(seq)
        self.stats.stale += 1
        return SeqVerdict.STALE


class FrameEncoder:
    """Numbers and frames outgoing messages: SYNC on the first, seq +1 per frame.

    To retransmit a command that got no ack in time, send the same bytes again: the device
    sees the same sequence number, answers again and does not execute it twice.
    """

    def __init__(self, first_seq: int = 0) -> None:
        self.next_seq = first_seq & 0xFFFF
        self._synced = False

    def frame(self, msg: Message, t_us: int = 0) -> bytes:
        """The wire bytes of msg (encoded and checked against the schema)."""
        flags = 0 if self._synced else FLAG_SYNC
        wire = encode_frame(msg.SPEC.id, msg.encode(), self.next_seq, t_us, flags)
        self.next_seq = (self.next_seq + 1) & 0xFFFF
        self._synced = True
        return wire
