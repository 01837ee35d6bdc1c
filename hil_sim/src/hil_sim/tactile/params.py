# SPDX-License-Identifier: Apache-2.0
"""Parameters of the simulated FlexiTac-style resistive pad, with units and sources.

Every number is either a datasheet fact, a fact from the project notes
(the reference build: 16x16 taxels, row mux, 74HC595 or mux column drive,
one ADC), or an ASSUMPTION stated next to it, to be replaced by measurements.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class PadFaults:
    """Hardware faults to inject into one pad.

    dead_rows / dead_cols: open row / column lines (the row reads the ADC floor; an
    open column carries no current). shorted_cols: the film is punched through along
    a column (its taxels conduct ~1000 G_s, which also shunts their rows).
    disconnected: the pad's connector is off (every reading at the ADC floor).
    """

    dead_rows: tuple[int, ...] = ()
    dead_cols: tuple[int, ...] = ()
    shorted_cols: tuple[int, ...] = ()
    disconnected: bool = False


@dataclass(frozen=True)
class PadParams:
    """One pad: geometry, sensing film, readout, noise, drift, faults."""

    # --- geometry (project notes: 16x16, 16x32 variant) ---
    rows: int = 16
    cols: int = 16
    pitch_mm: float = 2.0  # ASSUMPTION: ~32 mm square pad at 16 taxels, electrodes fill the pitch
    cover_sigma_mm: float = 0.7  # ASSUMPTION: cover spreads a point load (Gaussian, 1 sigma)
    cover_E_kPa: float = 300.0  # ASSUMPTION: silicone fingertip cover (soft UMI-style), modulus
    poisson: float = 0.5  # rubber-like, incompressible

    # --- sensing film (piezo-resistive, Velostat-like) ---
    r_rest_ohm: float = 1.0e6  # ASSUMPTION: unloaded taxel resistance (film + electrode contact)
    p_half_kPa: float = 100.0  # ASSUMPTION: pressure where a taxel conducts like R_s (half scale)
    exponent: float = 1.3  # ASSUMPTION: conductance ~ P^n, n a bit above 1 (films: 1..1.5)
    gain_spread: float = 0.10  # ASSUMPTION: taxel-to-taxel sensitivity spread (1 sigma, fraction)
    tau_load_s: float = 0.001  # ASSUMPTION: film + cover follow a rising load within ~1 ms
    tau_unload_s: float = 0.030  # ASSUMPTION: and recovers slower: rate-dependent hysteresis
    creep_per_decade: float = 0.0  # conductance rise per decade of load time (fraction); films
    # creep a few % per decade, off by default because no baseline logic can undo it

    # --- readout (CD74HC4067 row mux, per-row pull-down, STM32 12-bit ADC) ---
    r_pulldown_ohm: float = 10.0e3  # ASSUMPTION: R_s on each row line
    v_drive_V: float = 3.3  # 74HC595 / mux output high at 3.3 V supply
    v_ref_V: float = 3.3  # STM32F405 VREF+ tied to VDDA
    adc_bits: int = 12  # STM32F405 ADC resolution
    col_drive: str = "595"  # "595": other columns driven low; "mux": other columns float

    # --- noise and drift ---
    noise_rms_counts: float = 2.0  # ASSUMPTION: ADC (~1.5 LSB rms at 28 cycles) + front-end noise
    spike_prob: float = 2.0e-6  # ASSUMPTION: rare EMI glitches, per sample
    spike_counts: float = 400.0  # ASSUMPTION: glitch height (counts)
    temp_rise_K: float = 3.0  # ASSUMPTION: pad warms by this after power-up / servo heating
    temp_tau_s: float = 300.0  # ASSUMPTION: time constant of that warm-up
    rest_tc_per_K: float = 0.02  # ASSUMPTION: rest conductance rises 2 %/K (film tempco)
    gain_tc_per_K: float = -0.002  # ASSUMPTION: sensitivity falls 0.2 %/K
    offset_drift_counts_per_min: float = 0.05  # ASSUMPTION: ADC offset tempco, < 1 LSB/10 min
    # (the readout has no amplifier: R_s straight into the ADC)
    drift: bool = True  # temperature and offset drift on

    faults: PadFaults = field(default_factory=PadFaults)

    @property
    def full_scale_counts(self) -> int:
        """ADC reading of V_drive (counts)."""
        top = (1 << self.adc_bits) - 1
        return int(round(top * min(1.0, self.v_drive_V / self.v_ref_V)))

    @property
    def g_rest(self) -> float:
        """Unloaded taxel conductance in units of G_s (unitless)."""
        return self.r_pulldown_ohm / self.r_rest_ohm

    @property
    def n_taxels(self) -> int:
        return self.rows * self.cols
