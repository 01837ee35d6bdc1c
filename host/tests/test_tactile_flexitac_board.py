# SPDX-License-Identifier: Apache-2.0
"""`tfg tactile record --flexitac PORT` against a FlexiTac board simulated on a pty: the
frame geometry read off the stream, a wrong one refused in one line, a pad pressed while
the baseline is taken named in a warning."""

from __future__ import annotations

import os
import threading
import tty

import numpy as np
import pytest

from tfg.cli.main import main as tfg
from tfg.tactile.flexitac import encode
from tfg.tactile.stream import load_recording


class FakeBoard:
    """A board sending rows x 32 frames (at rest: a few counts of noise) on a pty until
    stopped; pressed: a 4 x 4 patch of pad 0 reads high from the first frame on."""

    def __init__(self, rows: int, pressed: bool = False) -> None:
        self.rows, self.pressed = rows, pressed
        self.master, slave = os.openpty()
        tty.setraw(slave)
        os.set_blocking(self.master, False)  # nobody reading: frames are lost, as on a board
        self.path = os.ttyname(slave)
        self._slave = slave
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._send, daemon=True)
        self._thread.start()

    def frame(self, rng) -> np.ndarray:
        f = rng.integers(0, 3, (self.rows, 32), dtype=np.uint8)
        if self.pressed:
            f[4:8, 4:8] = 200
        return f

    def _send(self) -> None:
        rng = np.random.default_rng(0)
        while not self._stop.is_set():
            try:
                os.write(self.master, encode(self.frame(rng)))
            except OSError:
                pass  # nobody reading yet: the pty's buffer is full
            self._stop.wait(0.003)

    def close(self) -> None:
        self._stop.set()
        self._thread.join()
        os.close(self.master)
        os.close(self._slave)


@pytest.fixture
def board12():
    b = FakeBoard(12)
    yield b
    b.close()


def test_a_12_row_board_is_recorded_with_its_own_geometry(board12, tmp_path, capsys):
    out = tmp_path / "rec.npz"
    rc = tfg(["tactile", "record", "--flexitac", board12.path, "--seconds", "0.6",
              "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    rec = load_recording(out)
    assert (rec.rows, rec.cols) == (12, 16) and len(rec.frames) > 0
    assert rec.malformed == 0 and rec.raw.shape[1:] == (2, 12, 16)


def test_a_wrong_shape_given_fails_in_one_line_naming_the_right_options(board12, tmp_path,
                                                                         capsys):
    out = tmp_path / "rec.npz"
    rc = tfg(["tactile", "record", "--flexitac", board12.path, "--rows", "16", "--cols", "32",
              "--seconds", "0.3", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2 and not out.exists()
    assert len(err.strip().splitlines()) == 1
    assert "no valid frame" in err and "--rows 12 --cols 32" in err


def test_a_pad_pressed_at_start_up_is_named_in_a_warning(tmp_path, capsys):
    board = FakeBoard(16, pressed=True)
    try:
        rc = tfg(["tactile", "record", "--flexitac", board.path, "--seconds", "0.6",
                  "--out", str(tmp_path / "rec.npz")])
    finally:
        board.close()
    err = capsys.readouterr().err
    assert rc == 0, err
    warned = [line for line in err.splitlines() if "baseline" in line]
    assert len(warned) == 1 and "pad 0 was pressed" in warned[0] and "16 taxels" in warned[0]


def test_an_unpressed_board_gives_no_warning(board12, tmp_path, capsys):
    rc = tfg(["tactile", "record", "--flexitac", board12.path, "--seconds", "0.4",
              "--out", str(tmp_path / "rec.npz")])
    assert rc == 0 and "pressed" not in capsys.readouterr().err


def test_rows_given_alone_take_their_columns_from_the_stream(board12, tmp_path, capsys):
    out = tmp_path / "rec.npz"
    rc = tfg(["tactile", "record", "--flexitac", board12.path, "--rows", "12", "--seconds",
              "0.4", "--out", str(out)])
    assert rc == 0, capsys.readouterr().err
    assert (load_recording(out).rows, load_recording(out).cols) == (12, 16)


def test_a_silent_port_says_no_frames_came(tmp_path, capsys):
    master, slave = os.openpty()
    tty.setraw(slave)
    try:
        rc = tfg(["tactile", "record", "--flexitac", os.ttyname(slave), "--seconds", "0.2",
                  "--out", str(tmp_path / "rec.npz")])
    finally:
        os.close(master)
        os.close(slave)
    err = capsys.readouterr().err
    assert rc == 2 and "no FlexiTac frames" in err and "(0 bytes" in err
