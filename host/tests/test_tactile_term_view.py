# SPDX-License-Identifier: Apache-2.0
"""The terminal heatmap behind `tfg tactile view --text` (and without a display): a known
frame gives the expected shades at the pressed taxels and nothing elsewhere."""

from __future__ import annotations

import io

import numpy as np

from tfg.cli.main import main
from tfg.tactile.stream import TactileFrame
from tfg.tactile.term_view import PALETTE_256, SHADES, render, show

ROWS, COLS, VMAX = 4, 5, 1000.0
FIRST_GRID_LINE = 3  # after the frame line and one line per pad


def _frame() -> TactileFrame:
    processed = np.zeros((2, ROWS, COLS), np.int16)
    processed[0, 1, 2] = 1000  # the top of the scale
    processed[0, 2, 3] = 500   # half way
    processed[1, 3, 0] = 250   # a quarter
    processed[1, 0, 4] = -40   # below the baseline reads as nothing
    return TactileFrame(7, 1_500_000, np.zeros((2, ROWS, COLS), np.uint16), processed)


def _cells(text: str) -> list[list[str]]:
    """The grid back as one character per taxel, pads side by side (gap dropped)."""
    grid = text.splitlines()[FIRST_GRID_LINE:FIRST_GRID_LINE + ROWS]
    pad_chars = 2 * COLS
    out = []
    for line in grid:
        pads = (line[:pad_chars], line[pad_chars + 4:pad_chars * 2 + 4])
        out.append([p[2 * c] for p in pads for c in range(COLS)])
    return out


def test_pressed_taxels_get_their_shade_and_the_rest_stays_blank():
    cells = _cells(render(_frame(), VMAX))
    assert cells[1][2] == SHADES[-1]              # pad 0 (1, 2): full block
    assert cells[2][3] == SHADES[2]               # pad 0 (2, 3): 500 of 1000 -> middle
    assert cells[3][COLS + 0] == SHADES[1]        # pad 1 (3, 0): 250 of 1000 -> light
    pressed = {(1, 2), (2, 3), (3, COLS)}
    blank = [cells[r][c] for r in range(ROWS) for c in range(2 * COLS) if (r, c) not in pressed]
    assert set(blank) == {" "}


def test_each_taxel_is_two_characters_and_the_header_names_the_frame():
    lines = render(_frame(), VMAX).splitlines()
    assert lines[0] == "frame 7, t = 1.500 s"
    grid_line = lines[FIRST_GRID_LINE + 1]
    assert grid_line[4:6] == SHADES[-1] * 2 and len(grid_line) == 2 * (2 * COLS) + 4
    assert "1000 counts" in lines[-1]


def test_colour_mode_paints_the_pressed_taxel_with_the_top_colour():
    line = render(_frame(), VMAX, colour=True).splitlines()[FIRST_GRID_LINE + 1]
    cells = line.split("\x1b[48;5;")[1:]
    assert cells[2].startswith(f"{PALETTE_256[-1]}m") and cells[0].startswith(
        f"{PALETTE_256[0]}m")


def test_piped_show_prints_only_the_last_frame_without_escapes():
    out = io.StringIO()
    frames = [_frame(), _frame()]
    frames[-1].seq = 8
    assert show(iter(frames), VMAX, out=out) == 2
    text = out.getvalue()
    assert text.count("frame ") == 1 and "frame 8" in text and "\x1b" not in text


def test_view_without_a_display_draws_in_the_terminal(monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["tactile", "view", "--sim", "--seconds", "0.4"]) == 0
    out = capsys.readouterr().out
    assert SHADES[-1] in out and "pad 0: total" in out and "shown" in out


def test_text_is_drawn_even_with_a_display(monkeypatch, capsys):
    monkeypatch.setenv("DISPLAY", ":99")
    assert main(["tactile", "view", "--sim", "--seconds", "0.4", "--text"]) == 0
    assert SHADES[-1] in capsys.readouterr().out
