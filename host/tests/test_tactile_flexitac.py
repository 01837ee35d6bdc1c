# SPDX-License-Identifier: Apache-2.0
"""FlexiTac AA 55 frame reader: clean streams, garbage, cut frames, and agreement with
the flexitac package's own parser on the same bytes."""

from __future__ import annotations

import numpy as np
import pytest

from tfg.tactile.flexitac import MARKER, FlexiTacReader, encode, frame_taxels, to_pads

ROWS, COLS = 16, 32


def _frames(n: int, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [rng.integers(0, 256, (ROWS, COLS), dtype=np.uint8) for _ in range(n)]


def test_clean_stream_gives_every_frame_in_order_even_split_across_reads():
    frames = _frames(5)
    data = b"".join(encode(f) for f in frames) + MARKER  # the next frame's marker
    r = FlexiTacReader(ROWS, COLS)
    got = []
    for i in range(0, len(data), 37):  # arbitrary read sizes
        got += r.feed(data[i:i + 37])
    assert len(got) == 5 and all((a == b).all() for a, b in zip(got, frames, strict=True))
    assert r.malformed == 0 and r.skipped_bytes == 0


def test_garbage_before_and_between_frames_is_skipped():
    f = _frames(2, 1)
    data = b"\x00\x13\xaa" + encode(f[0]) + encode(f[1]) + MARKER
    r = FlexiTacReader(ROWS, COLS)
    got = r.feed(data)
    assert len(got) == 2 and (got[1] == f[1]).all()
    assert r.skipped_bytes == 3


def test_a_frame_cut_short_is_dropped_and_counted_and_the_next_one_survives():
    f = _frames(3, 2)
    cut = encode(f[0])[:-40]  # 40 taxel bytes lost on the wire
    data = cut + encode(f[1]) + encode(f[2]) + MARKER
    r = FlexiTacReader(ROWS, COLS)
    got = r.feed(data)
    assert r.malformed >= 1
    assert len(got) == 2 and (got[0] == f[1]).all() and (got[1] == f[2]).all()


def test_marker_bytes_inside_a_frame_are_data():
    f = np.zeros((ROWS, COLS), np.uint8)
    f[3, 4:6] = (0xAA, 0x55)
    r = FlexiTacReader(ROWS, COLS)
    got = r.feed(encode(f) + MARKER)
    assert len(got) == 1 and (got[0] == f).all()


def test_random_bytes_never_raise_and_never_yield_a_wrong_shape():
    rng = np.random.default_rng(5)
    r = FlexiTacReader(ROWS, COLS)
    for _ in range(50):
        for fr in r.feed(rng.integers(0, 256, 700, dtype=np.uint8).tobytes() + MARKER):
            assert fr.shape == (ROWS, COLS)


def test_to_pads_splits_the_board_along_its_columns():
    f = np.arange(ROWS * COLS, dtype=np.uint16).reshape(ROWS, COLS)
    pads = to_pads(f)
    assert pads.shape == (2, ROWS, COLS // 2) and pads[1, 0, 0] == COLS // 2


def _flexitac_parse(data: bytes, rows: int, cols: int) -> list[np.ndarray]:
    sensor_mod = pytest.importorskip("flexitac.sensor")
    # The package's parser is the sensor's frame pop on its byte buffer (no port opened).
    s = sensor_mod.FlexiTacSensor("unused", rows=rows, cols=cols, baseline=0.0)
    s._buf.extend(data)
    out = []
    while (fr := s._pop_frame()) is not None:
        out.append(fr)
    return out


def test_same_frames_as_the_flexitac_package_on_a_clean_stream():
    frames = _frames(6, 7)
    data = b"\x01\x02" + b"".join(encode(f) for f in frames) + MARKER
    theirs = _flexitac_parse(data, ROWS, COLS)
    ours = FlexiTacReader(ROWS, COLS).feed(data)
    assert len(ours) == len(theirs) == 6
    assert all((a == b).all() for a, b in zip(ours, theirs, strict=True))
    # the non-strict mode is byte-for-byte the package's behaviour
    loose = FlexiTacReader(ROWS, COLS, strict=False).feed(data)
    assert all((a == b).all() for a, b in zip(loose, theirs, strict=True))


def test_where_the_package_returns_a_misaligned_frame_ours_drops_it():
    f = _frames(2, 8)
    data = encode(f[0])[:-40] + encode(f[1]) + MARKER
    theirs = _flexitac_parse(data, ROWS, COLS)
    ours = FlexiTacReader(ROWS, COLS).feed(data)
    assert not any((t == f[1]).all() for t in theirs[:1])  # theirs: shifted garbage first
    assert len(ours) == 1 and (ours[0] == f[1]).all()


@pytest.mark.parametrize("rows", [12, 16])
def test_the_frame_length_is_read_off_the_marker_spacing(rows):
    rng = np.random.default_rng(rows)
    frames = [rng.integers(0, 256, (rows, COLS), dtype=np.uint8) for _ in range(6)]
    frames[2][5, 7:9] = (0xAA, 0x55)  # a marker inside the data does not fool it
    data = b"\x13\x37" + b"".join(encode(f) for f in frames)
    assert frame_taxels(data) == rows * COLS


def test_too_few_or_no_markers_give_no_frame_length():
    f = _frames(3, 4)
    assert frame_taxels(b"".join(encode(x) for x in f)) is None  # three markers: not settled
    rng = np.random.default_rng(9)
    noise = bytearray(rng.integers(0, 256, 20000, dtype=np.uint8).tobytes())
    for at in rng.choice(19998, 60, replace=False):  # markers at random places
        noise[at:at + 2] = MARKER
    assert frame_taxels(bytes(noise)) is None
