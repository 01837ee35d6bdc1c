# SPDX-License-Identifier: Apache-2.0
"""Reader for FlexiTac boards: binary frames ``AA 55`` + rows * cols uint8 taxels.

The FlexiTac Arduino firmware sends, for every frame, the marker ``0xAA 0x55`` and then
one byte per taxel (the 10-bit ADC reading shifted right by 2), rows outer (mux
channel), columns inner (shift register). There is no length or checksum, so a frame
is only trusted when the next marker follows it right where it should: a frame cut by
lost bytes, or garbage that happens to contain ``AA 55``, is dropped and counted.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

MARKER = b"\xaa\x55"
#: Markers in a row, evenly spaced, that settle a stream's frame length (count).
SPACING_REPEATS = 4


class FlexiTacReader:
    """Incremental parser: feed() bytes, get complete (rows, cols) uint8 frames.

    strict: also require the next frame's marker right after a frame (costs one frame
    of latency, catches misaligned frames); without it, behaves like the flexitac package.
    """

    def __init__(self, rows: int = 16, cols: int = 32, strict: bool = True,
                 max_buffer: int = 1 << 16) -> None:
        if rows <= 0 or cols <= 0:
            raise ValueError("rows and cols must be positive")
        self.rows, self.cols, self.strict = rows, cols, strict
        self.frame_bytes = rows * cols
        self.max_buffer = max_buffer
        self._buf = bytearray()
        self.frames = 0
        self.malformed = 0
        self.skipped_bytes = 0

    def feed(self, data: bytes) -> list[np.ndarray]:
        """Parse data; return every frame completed by it (possibly none)."""
        self._buf.extend(data)
        if len(self._buf) > self.max_buffer:  # a stream with no markers at all
            drop = len(self._buf) - self.max_buffer
            del self._buf[:drop]
            self.skipped_bytes += drop
        out: list[np.ndarray] = []
        n = self.frame_bytes
        while True:
            idx = self._buf.find(MARKER)
            if idx < 0:
                keep = 1 if self._buf[-1:] == MARKER[:1] else 0
                self.skipped_bytes += len(self._buf) - keep
                del self._buf[: len(self._buf) - keep]
                break
            if idx > 0:
                self.skipped_bytes += idx
                del self._buf[:idx]
            need = 2 + n + (2 if self.strict else 0)
            if len(self._buf) < need:
                break
            if self.strict and self._buf[2 + n: 4 + n] != MARKER:
                # Not followed by a marker: this frame lost or gained bytes. Resync on
                # the next marker after this one.
                self.malformed += 1
                del self._buf[:2]
                continue
            payload = bytes(self._buf[2: 2 + n])
            del self._buf[: 2 + n]
            self.frames += 1
            out.append(np.frombuffer(payload, dtype=np.uint8).reshape(self.rows, self.cols).copy())
        return out


def encode(frame: np.ndarray) -> bytes:
    """One FlexiTac frame as the board sends it (marker + row-major uint8)."""
    return MARKER + np.ascontiguousarray(frame, dtype=np.uint8).tobytes()


def to_pads(frame: np.ndarray, pads: int = 2) -> np.ndarray:
    """Split one board's (rows, cols) frame into (pads, rows, cols / pads) along the columns."""
    rows, cols = frame.shape
    if cols % pads:
        raise ValueError(f"{cols} columns do not split into {pads} pads")
    return np.stack(np.split(np.asarray(frame), pads, axis=1))


def frame_taxels(data: bytes) -> int | None:
    """Taxels per frame of a FlexiTac byte stream (rows * cols): the marker spacing that
    repeats SPACING_REPEATS times in a row, less the marker; None while data shows none.

    Marker bytes inside a frame's data give other spacings, which do not repeat."""
    starts, at = [], data.find(MARKER)
    while at >= 0:
        starts.append(at)
        at = data.find(MARKER, at + len(MARKER))
    present = set(starts)
    gaps = Counter(b - a for a, b in zip(starts, starts[1:], strict=False))
    for gap, _ in gaps.most_common():
        if gap <= len(MARKER):
            continue
        if any(all(p + k * gap in present for k in range(1, SPACING_REPEATS)) for p in starts):
            return gap - len(MARKER)
    return None
