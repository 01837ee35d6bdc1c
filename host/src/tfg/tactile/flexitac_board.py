# SPDX-License-Identifier: Apache-2.0
"""A FlexiTac board on a serial port as a tactile source: its frame geometry read off the
stream when not given, its baseline taken from the first frames and checked for a press."""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator

import numpy as np

from tfg.tactile.flexitac import FlexiTacReader, frame_taxels, to_pads
from tfg.tactile.stream import TactileFrame, TactileStream, host_features

log = logging.getLogger(__name__)

#: Columns of every FlexiTac board made so far (two 16-column pads), when none are given.
DEFAULT_COLS = 32
#: How long the stream is read to find its frame length (s of wall clock).
PROBE_S = 2.0
#: Stream bytes kept: the probe reads at most this much, and it says what the frames were
#: when none fitted the given shape (four of the largest frames, 64 x 128).
SAMPLE_BYTES = 40_000
#: Frames whose median is the baseline (count).
BASELINE_FRAMES = 30
#: A baseline taxel this far above its pad's median is pressed, not at rest (counts; the
#: board's counts are the ADC's 10 bits, its noise a few counts).
PRESSED_COUNTS = 100
#: Pressed taxels that make a pad count as loaded at start-up (count).
PRESSED_TAXELS = 3


def geometry_hint(taxels: int, cols: int | None = None) -> str:
    """The --rows/--cols that give frames of taxels bytes (text for an error)."""
    for c in (cols, DEFAULT_COLS, 16):
        if c and taxels % c == 0:
            return f"--rows {taxels // c} --cols {c}"
    return f"--rows R --cols C with R x C = {taxels}"


def pressed_pads(baseline: np.ndarray) -> list[tuple[int, int, float]]:
    """Pads of a (pads, rows, cols) baseline that something pressed while it was taken:
    (pad, pressed taxels, counts of the highest above its pad's median)."""
    out = []
    for pad, values in enumerate(np.asarray(baseline, dtype=float)):
        above = values - np.median(values)
        n = int((above >= PRESSED_COUNTS).sum())
        if n >= PRESSED_TAXELS:
            out.append((pad, n, float(above.max())))
    return out


class FlexiTacDevice:
    """A FlexiTac board (``AA 55`` frames at 2 Mbit/s). One board's rows x cols frame is
    split into two pads along the columns. Bytes are ADC >> 2: counts = byte * 4 (10-bit).
    rows/cols None: read off the stream (its frame length; 32 columns unless cols is given).
    The baseline is the median of the first BASELINE_FRAMES frames, then frozen; a pad
    pressed meanwhile is named in a warning (it would read zero where pressed)."""

    def __init__(self, port: str, rows: int | None = None, cols: int | None = None,
                 baud: int = 2_000_000, pads: int = 2, probe_s: float = PROBE_S) -> None:
        import serial  # pyserial

        from tfg.serial_port import open_exclusive

        try:
            self.ser = open_exclusive(port, baud, timeout_s=0.05)  # PortInUse: one line
        except serial.SerialException as exc:
            raise OSError(f"cannot open {port}: {exc}") from exc
        self.port = port
        self.name = f"FlexiTac on {port}"
        self._given = rows is not None and cols is not None
        self._sample = bytearray()
        try:
            rows, cols = (rows, cols) if self._given else self._probe(rows, cols, probe_s)
            if cols % pads:
                raise ValueError(f"--cols {cols} does not split into {pads} pads: give an "
                                 "even column count")
        except BaseException:
            self.ser.close()
            raise
        self.reader = FlexiTacReader(rows, cols)
        self.rows, self.cols, self.pads = rows, cols // pads, pads
        self._base: list[np.ndarray] = []
        self._baseline: np.ndarray | None = None
        self._seq = 0

    def _read(self) -> bytes:
        data = self.ser.read(4096)
        if len(self._sample) < SAMPLE_BYTES:
            self._sample += data[:SAMPLE_BYTES - len(self._sample)]
        return data

    def _probe(self, rows: int | None, cols: int | None, probe_s: float) -> tuple[int, int]:
        """rows and cols from the stream's frame length (the one not given, or rows with
        DEFAULT_COLS); the bytes read stay in the sample for the reader."""
        end = time.monotonic() + probe_s
        while (taxels := frame_taxels(bytes(self._sample))) is None:
            if time.monotonic() > end or len(self._sample) >= SAMPLE_BYTES:
                raise ValueError(
                    f"no FlexiTac frames on {self.port} in {probe_s:g} s ({len(self._sample)} "
                    "bytes, no evenly spaced AA 55 markers): is it a FlexiTac board, sending "
                    "at 2 Mbit/s?")
            self._read()
        if rows is not None:
            cols, fits = taxels // rows, taxels % rows == 0
        else:
            cols = cols or DEFAULT_COLS
            rows, fits = taxels // cols, taxels % cols == 0
        if not fits or rows < 1 or cols < 2:
            raise ValueError(f"FlexiTac frames on {self.port} are {taxels} taxels, which the "
                             f"given shape does not divide: run with {geometry_hint(taxels)}")
        log.info("%s: %d x %d taxels per frame (from the stream)", self.port, rows, cols)
        return rows, cols

    def _no_frame_fitted(self) -> ValueError:
        taxels = frame_taxels(bytes(self._sample))
        seen = (f"its frames are {taxels} taxels: run with {geometry_hint(taxels)}"
                if taxels else "no evenly spaced AA 55 markers either: is it a FlexiTac board?")
        return ValueError(
            f"no valid frame from {self.name} as --rows {self.reader.rows} --cols "
            f"{self.reader.cols} ({self.reader.malformed} malformed); {seen}")

    def _take_baseline(self, counts: np.ndarray) -> None:
        self._base.append(counts)
        if len(self._base) < BASELINE_FRAMES:
            return
        self._baseline = np.median(np.stack(self._base), axis=0)
        for pad, n, peak in pressed_pads(self._baseline):
            log.warning("pad %d was pressed while its baseline was taken (%d taxels, up to "
                        "%.0f counts above the rest): it reads zero there; release the pads "
                        "and start again", pad, n, peak)

    def frames(self, seconds: float, stream: TactileStream | None = None
               ) -> Iterator[TactileFrame]:
        end = time.monotonic() + seconds
        pending = bytes(self._sample)  # what the probe read is the stream's start
        while time.monotonic() < end:
            for f in self.reader.feed(pending or self._read()):
                counts = to_pads(f.astype(np.uint16) * 4, self.pads)
                if self._baseline is None:
                    self._take_baseline(counts)
                    continue
                proc = np.clip(counts.astype(float) - self._baseline, -32768, 32767)
                self._seq += 1
                yield TactileFrame(self._seq, int(time.monotonic() * 1e6), counts,
                                   proc.astype(np.int16), host_features(proc))
            pending = b""
        if stream is not None:
            stream.malformed += self.reader.malformed
        if self.reader.frames == 0 and self.reader.malformed:
            raise self._no_frame_fitted()
