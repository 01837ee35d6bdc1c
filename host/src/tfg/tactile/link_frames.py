# SPDX-License-Identifier: Apache-2.0
"""Full tactile frames from the host link: ``tactile_chunk`` telemetry put back together.

The firmware sends each frame as chunks of whole rows of one pad (2 pads x 16 rows x
16 columns: 4 chunks of 8 rows), all with the frame's number (``frame_id``, 16 bits)
and scan start time. The counts are the firmware's processed map (offset-free,
crosstalk-compensated, baseline-subtracted; negative noise sent as 0), so a frame
from the link has ``processed`` and the same numbers in ``raw``. A frame whose
chunks do not all arrive (telemetry dropped under backpressure) is dropped and
counted in ``incomplete``; chunks of a shape that does not fit are counted in
``malformed``.
"""

from __future__ import annotations

import numpy as np

from tfg.tactile.stream import TactileFrame

N_PADS = 2


class ChunkAssembler:
    """Collects tactile_chunk messages into TactileFrame objects."""

    def __init__(self) -> None:
        self.incomplete = 0
        self.malformed = 0
        self._id: int | None = None
        self._t_us = 0
        self._got: set[int] = set()
        self._n_chunks = 0
        self._img: np.ndarray | None = None

    def feed(self, chunk) -> TactileFrame | None:
        """Add one ``messages.TactileChunk``; returns the frame it completes, else None."""
        rows_end = chunk.row0 + chunk.n_rows
        counts = list(chunk.counts)
        if len(counts) != chunk.n_rows * chunk.n_cols or chunk.pad >= N_PADS:
            self.malformed += 1
            return None
        if chunk.frame_id != self._id:
            if self._id is not None:
                self.incomplete += 1
            self._start(chunk)
        img = self._img
        if img is None or img.shape[2] != chunk.n_cols or rows_end > img.shape[1]:
            grown = max(rows_end, img.shape[1] if img is not None else 0)
            self._img = np.zeros((N_PADS, grown, chunk.n_cols), np.int16)
            if img is not None and img.shape[2] == chunk.n_cols:
                self._img[:, : img.shape[1]] = img
            img = self._img
        img[chunk.pad, chunk.row0 : rows_end] = (
            np.asarray(counts, np.int32).reshape(chunk.n_rows, chunk.n_cols).clip(0, 32767)
        )
        self._got.add(chunk.chunk_index)
        if len(self._got) < self._n_chunks:
            return None
        frame = TactileFrame(self._id, self._t_us, img.astype(np.uint16), img.copy(), None)
        self._id = None
        return frame

    def _start(self, chunk) -> None:
        self._id = chunk.frame_id
        self._t_us = chunk.t_scan_us
        self._got = set()
        self._n_chunks = chunk.n_chunks
        rows = chunk.n_chunks // N_PADS * chunk.n_rows
        self._img = np.zeros((N_PADS, max(rows, chunk.row0 + chunk.n_rows), chunk.n_cols), np.int16)
