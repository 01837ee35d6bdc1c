# SPDX-License-Identifier: Apache-2.0
"""Heatmaps of both pads with their features: a PNG snapshot (headless) or a live window.

The colour scale is fixed in counts (``vmax``), never stretched to the frame's maximum,
so a harder press looks brighter.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tfg.tactile.stream import TactileFrame


def _figure(pads: int):
    import matplotlib

    if matplotlib.get_backend().lower() != "agg" and not has_display():
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, pads, figsize=(4.2 * pads, 4.6), squeeze=False)
    return fig, list(axes[0])


def has_display() -> bool:
    """Whether a window can be opened (an X11 or Wayland display is set)."""
    import os

    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _label(pad: int, feat: dict | None) -> str:
    if not feat:
        return f"pad {pad}"
    cr, cc = feat.get("centroid_row", float("nan")), feat.get("centroid_col", float("nan"))
    where = "-" if np.isnan(cr) else f"({cr:.1f}, {cc:.1f})"
    return (f"pad {pad}: total {int(feat['total_counts'])} counts, area "
            f"{int(feat['area_taxels'])}\ncentroid {where} taxel, slip "
            f"{int(feat['slip_permille'])} / 1000")


def _image(frame: TactileFrame) -> np.ndarray:
    return np.asarray(frame.processed if frame.processed is not None else frame.raw, dtype=float)


def draw(frame: TactileFrame, vmax: float = 1500.0, title: str = ""):
    """A matplotlib figure of the frame (processed counts if present, else raw)."""
    img = _image(frame)
    fig, axes = _figure(img.shape[0])
    for pad, ax in enumerate(axes):
        im = ax.imshow(img[pad], vmin=0, vmax=vmax, cmap="viridis", origin="upper")
        feat = frame.features[pad] if frame.features else None
        if feat and not np.isnan(feat.get("centroid_row", float("nan"))):
            ax.plot(feat["centroid_col"], feat["centroid_row"], "r+", ms=12, mew=2)
        ax.set_title(_label(pad, feat), fontsize=9)
        ax.set_xlabel("column")
        ax.set_ylabel("row")
        fig.colorbar(im, ax=ax, fraction=0.046, label="counts")
    fig.suptitle(title or f"frame {frame.seq}, t = {frame.t_us / 1e6:.3f} s", fontsize=10)
    fig.tight_layout()
    return fig


def snapshot(frame: TactileFrame, path: str | Path, vmax: float = 1500.0, title: str = "") -> Path:
    """Write the frame as a PNG (works without a display)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    fig = draw(frame, vmax, title)
    path = Path(path)
    from tfg.fileio import write_atomic

    try:
        path = write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=100))
    finally:
        plt.close(fig)
    return path


def live(frames, vmax: float = 1500.0) -> int:
    """Show frames as they come in a window; returns how many were shown."""
    import matplotlib.pyplot as plt

    if not has_display():
        raise RuntimeError("no display for a live view: use --text or --snapshot out.png")
    plt.ion()
    fig, axes, ims, shown = None, [], [], 0
    for frame in frames:
        img = _image(frame)
        if fig is None:
            fig, axes = _figure(img.shape[0])
            ims = [ax.imshow(img[p], vmin=0, vmax=vmax, cmap="viridis")
                   for p, ax in enumerate(axes)]
        for p, (ax, im) in enumerate(zip(axes, ims, strict=True)):
            im.set_data(img[p])
            ax.set_title(_label(p, frame.features[p] if frame.features else None), fontsize=9)
        shown += 1
        if shown % 10 == 0:  # ~50 Hz of redraws at the scan's ~500 Hz
            fig.canvas.draw_idle()
            plt.pause(0.001)
            if not plt.fignum_exists(fig.number):
                break
    return shown
