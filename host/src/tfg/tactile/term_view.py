# SPDX-License-Identifier: Apache-2.0
"""Heatmaps of both pads in a terminal, for a machine without a display (over ssh, in a
container): unicode shade blocks, or ANSI 256-colour backgrounds on a colour terminal.

The scale is fixed in counts (``vmax``) as in the window and the PNG: a harder press is
darker blocks or brighter colour, never stretched to the frame's maximum. Each taxel is two
characters wide, so that a pad looks about as wide as it is tall.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from tfg.tactile.stream import TactileFrame

#: Shades from nothing pressed to the top of the scale.
SHADES = " \u2591\u2592\u2593\u2588"
#: xterm-256 colours from nothing pressed to the top of the scale (dark purple, blue,
#: teal, green, yellow: close to the PNG's viridis).
PALETTE_256 = (53, 54, 60, 61, 67, 31, 37, 43, 36, 35, 71, 113, 149, 185, 226)
#: ANSI: cursor home + clear screen; back to the terminal's own colours.
CLEAR = "\x1b[H\x1b[2J"
RESET = "\x1b[0m"
#: Pictures redrawn per second at most on a terminal (Hz).
REDRAW_HZ = 10.0
#: Spaces between the pads.
GAP = "    "


def level(value: float, vmax: float, steps: int) -> int:
    """Which of steps levels value (counts) falls in, 0 at or below zero, steps - 1 from
    vmax (counts) up."""
    if not value > 0:  # also NaN
        return 0
    return min(steps - 1, int(value / vmax * steps))


def _cell(value: float, vmax: float, colour: bool) -> str:
    if colour:
        return f"\x1b[48;5;{PALETTE_256[level(value, vmax, len(PALETTE_256))]}m  "
    return SHADES[level(value, vmax, len(SHADES))] * 2


def _header(pad: int, feat: dict | None) -> str:
    if not feat:
        return f"pad {pad}"
    row, col = feat.get("centroid_row", math.nan), feat.get("centroid_col", math.nan)
    where = "-" if math.isnan(row) else f"({row:.1f}, {col:.1f})"
    return (f"pad {pad}: total {int(feat['total_counts'])} counts, area "
            f"{int(feat['area_taxels'])} taxels, centroid {where}")


def render(frame: TactileFrame, vmax: float = 1500.0, colour: bool = False) -> str:
    """The frame (processed counts if present, else raw) as text: a line per pad's features,
    then the pads side by side, a line per taxel row, then the scale."""
    img = np.asarray(frame.processed if frame.processed is not None else frame.raw, float)
    feats = frame.features or [None] * img.shape[0]
    lines = [f"frame {frame.seq}, t = {frame.t_us / 1e6:.3f} s"]
    lines += [_header(p, feats[p]) for p in range(img.shape[0])]
    end = RESET if colour else ""
    for r in range(img.shape[1]):
        pads = ["".join(_cell(v, vmax, colour) for v in img[p, r]) + end
                for p in range(img.shape[0])]
        lines.append(GAP.join(pads))
    if colour:
        ramp = "".join(f"\x1b[48;5;{c}m " for c in PALETTE_256) + RESET
    else:
        ramp = SHADES[1:]
    lines.append(f"scale: 0 {ramp} {vmax:g} counts and above")
    return "\n".join(lines)


def show(frames, vmax: float = 1500.0, out=None, colour: bool | None = None) -> int:
    """Draw frames in the terminal: redrawn in place up to REDRAW_HZ on a terminal (colour
    unless NO_COLOR is set), only the last one as plain text when out is not a terminal.
    Returns how many frames came."""
    import os

    out = out or sys.stdout
    live = out.isatty()
    if colour is None:
        colour = live and not os.environ.get("NO_COLOR")
    n, last, shown_at = 0, None, -math.inf
    for frame in frames:
        n, last = n + 1, frame
        if live and time.monotonic() - shown_at >= 1.0 / REDRAW_HZ:
            shown_at = time.monotonic()
            print(CLEAR + render(frame, vmax, colour), file=out, flush=True)
    if last is not None:
        print((CLEAR if live else "") + render(last, vmax, colour), file=out, flush=True)
    return n
