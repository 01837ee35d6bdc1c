# SPDX-License-Identifier: Apache-2.0
"""tactile_chunk telemetry put back together into whole frames (tfg.tactile.link_frames)."""

from __future__ import annotations

import numpy as np

from tfg.link.messages import TactileChunk
from tfg.tactile.link_frames import ChunkAssembler


def _chunks(frame_id: int, img: np.ndarray, rows_per_chunk: int = 8) -> list[TactileChunk]:
    pads, rows, cols = img.shape
    per_pad = rows // rows_per_chunk
    out = []
    for i in range(pads * per_pad):
        pad, row0 = divmod(i, per_pad)
        row0 *= rows_per_chunk
        block = img[pad, row0 : row0 + rows_per_chunk]
        out.append(
            TactileChunk(
                frame_id,
                1000 + frame_id,
                pad,
                row0,
                rows_per_chunk,
                cols,
                i,
                pads * per_pad,
                [int(v) for v in block.reshape(-1)],
            )
        )
    return out


def test_four_chunks_make_one_frame_of_both_pads():
    img = np.arange(2 * 16 * 16).reshape(2, 16, 16) % 1500
    asm = ChunkAssembler()
    got = [asm.feed(c) for c in _chunks(7, img)]
    assert got[:3] == [None, None, None]
    frame = got[3]
    assert frame.seq == 7 and frame.t_us == 1007
    assert np.array_equal(frame.processed, img)
    assert asm.incomplete == 0


def test_a_frame_missing_a_chunk_is_dropped_and_counted():
    img = np.ones((2, 16, 16), int)
    asm = ChunkAssembler()
    first = _chunks(1, img)
    for c in first[:2]:  # the rest was dropped by the device under backpressure
        assert asm.feed(c) is None
    frames = [f for c in _chunks(2, img * 5) if (f := asm.feed(c)) is not None]
    assert len(frames) == 1 and frames[0].seq == 2 and int(frames[0].processed.max()) == 5
    assert asm.incomplete == 1


def test_a_chunk_whose_counts_do_not_fit_its_shape_is_refused():
    asm = ChunkAssembler()
    bad = TactileChunk(3, 0, 0, 0, 8, 16, 0, 4, [1, 2, 3])
    assert asm.feed(bad) is None
    assert asm.malformed == 1
