# SPDX-License-Identifier: Apache-2.0
"""SYNTHETIC STAND-IN training data for the force adaptation network.

This is NOT simulator or recorded data. It exists so the whole path (train ->
quantize -> export -> C executor) runs end to end before ``hil_sim`` can produce
demonstrations of the paper's five tasks with a physical plant, tactile pads and a
wrist-camera renderer. Replace it with hil_sim demonstrations (then teleop recordings)
as soon as they exist; nothing here should be read as a model of a real object.

Each sample is one instant of a grasp in progress:

- ``task``: index into :data:`TASKS` (the paper's five tasks);
- ``tactile_now`` / ``tactile_prev``: uint16 [2][16][16], baseline-subtracted taxel
  ADC counts (12-bit, 0..4095) of both pads now and ``HISTORY_MS`` earlier; the
  contact is a pressure blob whose size and intensity follow the applied force and the
  object's stiffness; slip shows as a blob shifted between the two frames;
- ``image``: float32 [3][32][32] in [0, 1], a tiny wrist view whose colour and shape
  say which object it is (and the ripeness of a tomato, the liquid level of a dropper);
- ``proprio``: int32 [3] = (width_um, force_mN, velocity_um_s): finger opening, the
  force target currently commanded, closing speed (positive = closing);
- ``force_N``: the demonstrated target force (label): the middle of the task's force
  window moved by the hidden object property (firmness, ripeness, thickness, liquid
  mass, attachment) and raised when the object slips.

The commanded force in ``proprio`` is deliberately off the label (the controller is
still converging), so the network must read stiffness from tactile blob size vs force,
the object from the image and slip from the frame difference. Generation is seeded and
vectorised per sample; 4,000 samples take about a second.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TASKS = ("tofu", "chip", "cherry_tomato", "dropper", "vine_tomato")
"""The paper's five tasks, in label order."""

FORCE_WINDOW_N = {
    "tofu": (2.0, 5.0),
    "chip": (0.6, 1.2),  # breaks near 1.5 N: demonstrations stay well below
    "cherry_tomato": (0.5, 7.0),  # ripe and soft at the bottom, green and firm at the top
    "dropper": (0.8, 3.0),
    "vine_tomato": (2.0, 5.0),
}
"""Demonstrated force window per task [N] (the paper's task set)."""

PADS = 2
TAXELS = 16
TACTILE_FULL_SCALE = 4095
"""12-bit ADC, baseline subtracted."""
HISTORY_MS = 20
"""Age of the second tactile frame; 4 scans at 200 Hz."""
TAXEL_PITCH_MM = 1.5
IMAGE_SIZE = 32

# Per-task object parameters: (stiffness at u=0, at u=1) [N/mm], radius of curvature [mm].
_STIFFNESS_N_PER_MM = {
    "tofu": (0.4, 2.0),
    "chip": (6.0, 12.0),
    "cherry_tomato": (4.0, 0.6),
    "dropper": (1.2, 1.2),
    "vine_tomato": (3.5, 0.8),
}
_RADIUS_MM = {"tofu": (12.0, 25.0), "chip": (20.0, 30.0), "cherry_tomato": (10.0, 15.0),
              "dropper": (5.0, 7.0), "vine_tomato": (11.0, 16.0)}
# How the hidden property u moves the label inside the window: +1 more force with u.
_FORCE_SIGN = {"tofu": 1.0, "chip": 1.0, "cherry_tomato": -1.0, "dropper": 1.0,
               "vine_tomato": 1.0}
_TAXEL_SAT_N = 0.35  # taxel force where a piezo-resistive cell reaches ~63 % of full scale
_NOISE_COUNTS = 12.0


@dataclass(frozen=True)
class SyntheticBatch:
    """Arrays of one generated data set (first axis = sample); see the module docstring."""

    task: np.ndarray  # int64 [n]
    tactile_now: np.ndarray  # uint16 [n][2][16][16], counts
    tactile_prev: np.ndarray  # uint16 [n][2][16][16], counts HISTORY_MS earlier
    image: np.ndarray  # float32 [n][3][32][32], 0..1
    proprio: np.ndarray  # int32 [n][3]: width_um, force_mN, velocity_um_s
    force_N: np.ndarray  # float32 [n], demonstrated target force
    slip: np.ndarray  # bool [n], slipping between the two frames

    def __len__(self) -> int:
        return int(self.task.shape[0])

    def subset(self, index: np.ndarray | slice) -> SyntheticBatch:
        """Rows ``index`` of every array."""
        return SyntheticBatch(*(getattr(self, f)[index] for f in self.__dataclass_fields__))


def _pad_frame(rng: np.random.Generator, grid: np.ndarray, centre: np.ndarray,
               radius_px: float, force_N: float) -> np.ndarray:
    """Counts [16][16] of one pad: Hertz-like pressure disc carrying ``force_N``."""
    dist2 = ((grid[0] - centre[0]) ** 2 + (grid[1] - centre[1]) ** 2) / (radius_px**2)
    profile = np.sqrt(np.clip(1.0 - dist2, 0.0, None))
    # Soft edge so a sub-taxel disc still registers, as a real pad's rubber spreads it.
    profile = profile + 0.15 * np.exp(-dist2 * 2.0)
    taxel_N = force_N * profile / max(float(profile.sum()), 1e-6)
    counts = TACTILE_FULL_SCALE * (1.0 - np.exp(-taxel_N / _TAXEL_SAT_N))
    counts = counts + rng.normal(0.0, _NOISE_COUNTS, counts.shape)
    return counts


def _tactile(rng: np.random.Generator, grid: np.ndarray, force_N: float, stiffness: float,
             radius_mm: float, centres: np.ndarray) -> np.ndarray:
    """Both pads (uint16 [2][16][16]) for one applied force, blobs at ``centres`` [2][2]."""
    indent_mm = force_N / stiffness
    contact_mm = np.sqrt(radius_mm * indent_mm)  # Hertz: a ~ sqrt(R * delta)
    radius_px = float(np.clip(contact_mm / TAXEL_PITCH_MM, 0.8, 7.5))
    frames = np.empty((PADS, TAXELS, TAXELS))
    for pad in range(PADS):
        frames[pad] = _pad_frame(rng, grid, centres[pad], radius_px, force_N)
    return np.clip(np.rint(frames), 0, TACTILE_FULL_SCALE).astype(np.uint16)


def _image(rng: np.random.Generator, yy: np.ndarray, xx: np.ndarray, task: str, u: float,
           size_frac: float) -> np.ndarray:
    """A 3x32x32 wrist view: grey table, dark finger bars, one coloured object."""
    img = np.full((3, IMAGE_SIZE, IMAGE_SIZE), 0.45 + rng.uniform(-0.08, 0.08))
    cy, cx = 16.0 + rng.normal(0.0, 1.5), 16.0 + rng.normal(0.0, 1.5)
    r = 4.0 + 6.0 * size_frac
    if task == "tofu":
        mask = (np.abs(yy - cy) < r) & (np.abs(xx - cx) < r)
        colour = (0.93, 0.91, 0.80)
    elif task == "chip":
        mask = ((yy - cy) / (0.6 * r)) ** 2 + ((xx - cx) / r) ** 2 < 1.0
        colour = (0.90, 0.72, 0.25)
    elif task == "dropper":
        mask = (np.abs(yy - cy) < 1.6 * r) & (np.abs(xx - cx) < 0.45 * r)
        colour = (0.75, 0.85, 0.95)
    else:
        mask = (yy - cy) ** 2 + (xx - cx) ** 2 < r * r
        red, green = np.array([0.85, 0.12, 0.10]), np.array([0.35, 0.70, 0.20])
        # Ripeness u: 0 green and firm, 1 red and soft.
        colour = tuple((1.0 - u) * green + u * red)
    for ch in range(3):
        img[ch][mask] = colour[ch]
    if task == "dropper":  # dark liquid column up to the fill level u
        level = cy + 1.6 * r - 3.2 * r * u
        liquid = mask & (yy > level)
        img[0][liquid], img[1][liquid], img[2][liquid] = 0.15, 0.25, 0.60
    if task == "vine_tomato":  # green stem above the fruit
        stem = (np.abs(xx - cx) < 1.0) & (yy < cy - r + 1) & (yy > cy - r - 7)
        img[0][stem], img[1][stem], img[2][stem] = 0.20, 0.55, 0.15
    for side in (xx < 3, xx > IMAGE_SIZE - 4):  # the two fingers
        img[:, side] = 0.1
    img = img * rng.uniform(0.85, 1.15) + rng.normal(0.0, 0.03, img.shape)
    return np.clip(img, 0.0, 1.0)


def generate(n: int, seed: int = 0) -> SyntheticBatch:
    """``n`` synthetic grasp instants, deterministic for a given ``seed``."""
    if n < 1:
        raise ValueError(f"sample count must be >= 1 (got {n})")
    rng = np.random.default_rng(seed)
    grid = np.mgrid[0:TAXELS, 0:TAXELS].astype(np.float64)
    yy, xx = np.mgrid[0:IMAGE_SIZE, 0:IMAGE_SIZE].astype(np.float64)
    task_ix = rng.integers(0, len(TASKS), n)
    tactile_now = np.empty((n, PADS, TAXELS, TAXELS), np.uint16)
    tactile_prev = np.empty_like(tactile_now)
    images = np.empty((n, 3, IMAGE_SIZE, IMAGE_SIZE), np.float32)
    proprio = np.empty((n, 3), np.int32)
    force = np.empty(n, np.float32)
    slip = rng.random(n) < 0.3
    for i in range(n):
        task = TASKS[task_ix[i]]
        lo, hi = FORCE_WINDOW_N[task]
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        u = rng.random()  # the hidden property (firmness, ripeness, thickness, fill, ...)
        target = mid + 0.7 * half * _FORCE_SIGN[task] * (2.0 * u - 1.0)
        if slip[i]:
            slip_px = rng.uniform(0.7, 2.5)
            # Slipping means the commanded force is too low; the demonstrator squeezes harder.
            commanded = target * rng.uniform(0.45, 0.85)
            target = min(hi, target + 0.25 * half * slip_px)
            angle = rng.normal(0.0, 0.4)  # mostly along the pad's long (gravity) axis
            shift = slip_px * np.array([np.cos(angle), np.sin(angle)])
        else:
            commanded = target * float(np.exp(rng.normal(0.0, 0.3)))
            shift = rng.normal(0.0, 0.1, 2)
        commanded = float(np.clip(commanded, 0.3, 9.0))
        k0, k1 = _STIFFNESS_N_PER_MM[task]
        stiffness = k0 + (k1 - k0) * u
        r0, r1 = _RADIUS_MM[task]
        size_frac = rng.random()
        radius_mm = r0 + (r1 - r0) * size_frac
        prev_force = commanded * (1.0 + rng.normal(0.0, 0.05))
        centres = 7.5 + rng.normal(0.0, 0.6, (PADS, 2))  # where the object touches each pad
        tactile_now[i] = _tactile(rng, grid, commanded, stiffness, radius_mm, centres)
        tactile_prev[i] = _tactile(rng, grid, prev_force, stiffness, radius_mm, centres - shift)
        images[i] = _image(rng, yy, xx, task, u, size_frac)
        indent_mm = commanded / stiffness
        width_mm = 2.0 * radius_mm - 2.0 * indent_mm + rng.normal(0.0, 0.2)
        velocity_mm_s = (commanded - prev_force) / stiffness / (HISTORY_MS * 1e-3)
        proprio[i] = (round(max(width_mm, 0.0) * 1000.0), round(commanded * 1000.0),
                      round(velocity_mm_s * 1000.0 + rng.normal(0.0, 300.0)))
        force[i] = target
    return SyntheticBatch(task=task_ix.astype(np.int64), tactile_now=tactile_now,
                          tactile_prev=tactile_prev, image=images, proprio=proprio,
                          force_N=force, slip=slip)
