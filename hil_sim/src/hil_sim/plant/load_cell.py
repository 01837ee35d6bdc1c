# SPDX-License-Identifier: Apache-2.0
"""A load cell clamped between the fingers, read by an HX711, for calibration.

The block: a stiff, unbreakable object (``LoadCell.block``) of known stiffness,
floating between the pads (held by the fingers alone) with its centre 1 cm
from the fingertip end, where the paper measures force. The strain gauges
read the force inside the block.

The HX711: a sigma-delta ADC at 10 or 80 samples/s; each conversion is the mean
force over its period, converted to counts at the bridge's sensitivity plus
an offset, gain error and white noise, rounded to an integer and clipped to
24 bits. ``HX711Board`` adds what a typical Arduino sketch does on top: tare
at start, a scale factor, one text line per conversion (see ``format_line``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hil_sim.plant.catalog import rigid_block
from hil_sim.plant.objects import ObjectParams
from hil_sim.plant.params import GRAVITY_M_S2, PadParams

_FULL_SCALE_COUNTS = 1 << 23


@dataclass(frozen=True)
class LoadCellParams:
    """A 5 kg bar load cell on an HX711 board, clamped between the pads."""

    block_width_m: float = 0.020
    """Width of the clamped block (m). Assumption (cell + two plates)."""
    block_size_m: float = 0.0127
    """Block height and depth: the cell's 1/2 inch section (m). Datasheet-typical."""
    block_stiffness_N_per_m: float = 2.0e5
    """Block stiffness across the jaw (N/m). Assumption: ~0.25 mm at 49 N."""
    block_mass_kg: float = 0.030
    """Block mass (kg). Assumption."""
    from_tip_m: float = 0.010
    """Block centre's distance from the fingertip end (m). Paper (force measured
    1 cm from the fingertip end)."""
    capacity_N: float = 5.0 * GRAVITY_M_S2
    """Rated capacity (N). Assumption: a 5 kg cell (the gripper peaks at 45 N)."""
    sensitivity_V_per_V: float = 1.0e-3
    """Rated output at capacity (V/V). Datasheet-typical (1 mV/V)."""
    excitation_V: float = 5.0
    """Bridge excitation = HX711 AVDD (V). Assumption (board on 5 V)."""
    gain: int = 128
    """HX711 channel A gain. HX711 datasheet (full scale +-0.5 AVDD / gain)."""
    rate_Hz: float = 10.0
    """Output data rate: 10 or 80 (samples/s). HX711 datasheet (RATE pin)."""
    noise_N_rms_10Hz: float = 0.004
    """Reading noise at 10 Hz (N rms). Assumption: datasheet 50 nV input noise is far
    below what a real cell + board shows; ~0.4 g is typical."""
    noise_N_rms_80Hz: float = 0.010
    """Reading noise at 80 Hz (N rms). Assumption (datasheet ratio ~ 2x)."""
    offset_counts: int = 83_000
    """Zero-load output (counts): bridge imbalance. Assumption."""
    gain_error_frac: float = 0.0
    """True sensitivity / rated - 1 (1). Set it to test a miscalibrated reference."""
    tare_error_N: float = 0.0
    """Force on the cell while a board tares it (N): the block resting on a pad, say.
    Every tared reading is then low by it. Set it to test a mis-tared reference."""

    @property
    def counts_per_N(self) -> float:
        """Rated counts per newton (counts/N)."""
        volts_per_N = self.sensitivity_V_per_V * self.excitation_V / self.capacity_N
        lsb_V = 0.5 * self.excitation_V / self.gain / _FULL_SCALE_COUNTS
        return volts_per_N / lsb_V

    @property
    def noise_N_rms(self) -> float:
        """Noise at the configured rate (N rms)."""
        return self.noise_N_rms_80Hz if self.rate_Hz > 40.0 else self.noise_N_rms_10Hz


class LoadCell:
    """Conversions of a force into HX711 counts, one per 1/rate_Hz.

    Feed it with ``observe(t_ns, force_N, dt_s)`` (``attach`` does that from a
    GripperPlant every plant step); completed conversions queue in ``samples``.
    """

    def __init__(self, params: LoadCellParams | None = None,
                 rng: np.random.Generator | int | None = None, *, pad: PadParams | None = None,
                 t0_ns: int = 0) -> None:
        self.p = params or LoadCellParams()
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self._pad = pad or PadParams()
        self._period_ns = int(round(1e9 / self.p.rate_Hz))
        self._next_ns = t0_ns + self._period_ns
        self._acc_Ns = 0.0
        self._acc_s = 0.0
        #: Completed conversions not yet taken: (t_ns, counts).
        self.samples: list[tuple[int, int]] = []
        #: The last conversion (counts), None before the first.
        self.last_counts: int | None = None

    @property
    def block(self) -> ObjectParams:
        """The block to put between the fingers (``GripperPlant(obj=cell.block)``)."""
        p = self.p
        return rigid_block(p.block_width_m, p.block_stiffness_N_per_m, mass_kg=p.block_mass_kg,
                           size_m=p.block_size_m).with_(
            kind="load_cell", grasp_v_m=0.5 * self._pad.length_m - p.from_tip_m)

    def attach(self, plant) -> None:
        """Read the block's force from a GripperPlant after each of its steps."""
        plant.add_observer(lambda pl, h: self.observe(pl.now_ns, pl.object_force_N, h))

    def counts_for(self, force_N: float) -> int:
        """One noisy, quantised reading of a force held over a conversion (counts)."""
        p = self.p
        raw = (p.offset_counts + force_N * p.counts_per_N * (1.0 + p.gain_error_frac)
               + self.rng.normal(0.0, p.noise_N_rms * p.counts_per_N))
        return int(max(-_FULL_SCALE_COUNTS, min(_FULL_SCALE_COUNTS - 1, round(raw))))

    def observe(self, t_ns: int, force_N: float, dt_s: float) -> None:
        """The force held over the dt_s ending at t_ns (N); emits due conversions."""
        self._acc_Ns += force_N * dt_s
        self._acc_s += dt_s
        while t_ns >= self._next_ns:
            mean = self._acc_Ns / self._acc_s if self._acc_s > 0.0 else force_N
            counts = self.counts_for(mean)
            self.samples.append((self._next_ns, counts))
            self.last_counts = counts
            self._acc_Ns = 0.0
            self._acc_s = 0.0
            self._next_ns += self._period_ns

    def take(self) -> list[tuple[int, int]]:
        """Completed conversions since the last take: [(t_ns, counts), ...]."""
        out, self.samples = self.samples, []
        return out


def format_line(value: float, decimals: int = 3, eol: bytes = b"\n") -> bytes:
    """One board line: the value with fixed decimals, e.g. b"12.345\\n"."""
    if not math.isfinite(value):
        raise ValueError("a board prints finite numbers only")
    return f"{value:.{decimals}f}".encode("ascii") + eol


class HX711Board:
    """What an HX711 Arduino sketch prints: tared, scaled readings, one line each.

    unit: "N" (newtons) or "g" (grams-force, g = N / 9.80665 * 1000). The board
    tares with the first ``tare_samples`` conversions (no line printed for them),
    then prints ``(counts - tare) / scale`` per conversion with ``decimals``
    decimals and ``eol`` (Arduino's println sends b"\\r\\n"; readers should accept
    both). scale_counts_per_unit: default the cell's rated figure, exactly.
    """

    def __init__(self, cell: LoadCell, *, unit: str = "N", decimals: int = 3,
                 eol: bytes = b"\n", tare_samples: int = 10,
                 scale_counts_per_unit: float | None = None) -> None:
        if unit not in ("N", "g"):
            raise ValueError(f"unit {unit!r} is not N or g")
        self.cell = cell
        self.unit = unit
        self.decimals = decimals
        self.eol = eol
        self.tare_samples = tare_samples
        per_N = cell.p.counts_per_N
        self.scale = scale_counts_per_unit or (per_N if unit == "N" else per_N * GRAVITY_M_S2 / 1e3)
        self._tare_acc: list[int] = []
        self.tare_counts: float | None = None if tare_samples > 0 else 0.0

    def lines(self) -> list[tuple[int, bytes]]:
        """Lines for the conversions completed since the last call: [(t_ns, line)]."""
        out: list[tuple[int, bytes]] = []
        for t_ns, counts in self.cell.take():
            if self.tare_counts is None:
                self._tare_acc.append(counts)
                if len(self._tare_acc) >= self.tare_samples:
                    self.tare_counts = (sum(self._tare_acc) / len(self._tare_acc)
                                        + self.cell.p.tare_error_N * self.cell.p.counts_per_N)
                continue
            value = (counts - self.tare_counts) / self.scale
            out.append((t_ns, format_line(value, self.decimals, self.eol)))
        return out

    def read(self) -> bytes:
        """The bytes the board sent since the last call (serial-port style)."""
        return b"".join(line for _, line in self.lines())
