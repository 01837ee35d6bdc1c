# SPDX-License-Identifier: Apache-2.0
"""Objects for the paper's five tasks, sampled per trial from documented ranges.

``sample_object(kind, rng)`` draws one ``ObjectParams``; the ranges are the
``*Ranges`` dataclasses below, every (lo, hi) pair uniform unless said
otherwise. "task table" = the force windows and sizes of
the paper's task set; "assumption" = our choice with its reason, picked so
that a grasp at the middle of the task's force window is stable for
(nearly) every sample while the window's edges are where failures start, as
the paper's tasks describe. Replace them with measured produce when you have it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hil_sim.plant.objects import DropperParams, ObjectParams, VineParams

Range = tuple[float, float]
#: The kinds ``sample_object`` knows.
KINDS = ("tofu", "chip", "tomato", "dropper", "vine_tomato")
_MU_KINETIC_RATIO = 0.8  # assumption: kinetic = 0.8 x static, typical for elastomers
_SOLID_N_PER_M = 2.0e4  # assumption: stiffness once an object is squeezed solid
_CHIP_MODULUS_PA = 50e6  # assumption: brittle fried starch (for the tactile patch only)
_RUBBER_MODULUS_PA = 2e6  # assumption: dropper bulb rubber (for the tactile patch only)


@dataclass(frozen=True)
class TofuRanges:
    """Soft tofu cubes."""

    edge_m: Range = (0.02, 0.05)
    """Cube edge (m). Task table."""
    youngs_modulus_Pa: Range = (50e3, 120e3)
    """Compressive modulus (Pa). Assumption: medium-firm tofu (silken is ~10 kPa and
    could not hold 2 N below 20 % strain); K = E * edge (whole face in contact)."""
    fracture_stress_Pa: Range = (12e3, 30e3)
    """Stress at which the cube crumbles (Pa); break force = stress * face area."""
    fracture_strain: Range = (0.30, 0.45)
    """Strain at which it crumbles whatever the force (1). Assumption."""
    density_kg_m3: Range = (1030.0, 1080.0)
    """Density (kg/m^3). Assumption (slightly denser than water)."""
    mu_static: Range = (0.5, 0.8)
    """Wet tofu on silicone (1). Assumption."""
    relaxation_s: Range = (0.01, 0.05)
    """Viscoelastic time constant c/K (s). Assumption."""
    deform_limit_frac: float = 0.20
    """Over-deformation threshold (1). Task table."""
    force_window_N: Range = (2.0, 5.0)
    """Task table."""


@dataclass(frozen=True)
class ChipRanges:
    """Potato chips: thin curved shells, either side up."""

    diameter_m: Range = (0.04, 0.06)
    """Chip size (m), along the pad's u and v. Assumption (a crisp)."""
    thickness_m: Range = (1.0e-3, 1.6e-3)
    """Shell thickness (m). Assumption."""
    bow_m: Range = (4.0e-3, 10.0e-3)
    """Height of the chip's dome (m). Assumption."""
    dome_down_width_frac: float = 0.4
    """Share of the dome the jaw spans when the chip lies dome down (1). Assumption:
    the fingers meet the rim, so the chip presents a narrower width."""
    dome_up_stiffness_N_per_m: Range = (250.0, 600.0)
    """Arch stiffness squeezed across the dome (N/m). Assumption."""
    dome_down_stiffness_N_per_m: Range = (600.0, 1500.0)
    """Arch stiffness squeezed at the rim (N/m). Assumption (shorter lever)."""
    break_force_N: Range = (1.2, 1.8)
    """Squeeze that snaps it (N). Task table: breaks at ~1.5 N."""
    mass_kg: Range = (1.5e-3, 3.0e-3)
    """Mass (kg). Assumption."""
    mu_static: Range = (0.4, 0.7)
    """Oily, salted chip on silicone (1). Assumption."""
    force_window_N: Range = (0.45, 1.2)
    """Assumption: the gripper's floor up to well below the ~1.5 N breakage."""


@dataclass(frozen=True)
class TomatoRanges:
    """Cherry tomatoes with a ripeness parameter."""

    diameter_m: Range = (0.02, 0.03)
    """Diameter (m). Task table."""
    ripeness: Range = (0.0, 1.0)
    """0 firm .. 1 overripe (1). Assumption: uniform over a harvest."""
    force_at_20pct_N: Range = (12.0, 4.5)
    """Squeeze that deforms it by 20 % of its diameter (N), firm -> ripe (linear in
    ripeness, then x U(0.9, 1.1)). Assumption: above the 0.5-7 N window's middle for
    every sample, inside it for ripe ones (why ripeness makes the task hard)."""
    burst_force_N: Range = (30.0, 6.0)
    """Squeeze that bursts the skin (N), firm -> ripe (linear, then x U(0.85, 1.15)).
    Assumption: a ripe tomato bursts near the window's top."""
    density_kg_m3: Range = (950.0, 1030.0)
    """Density (kg/m^3). Assumption."""
    mu_static: Range = (0.6, 0.9)
    """Tomato skin on silicone (1). Assumption."""
    relaxation_s: Range = (0.005, 0.02)
    """Viscoelastic time constant (s). Assumption."""
    deform_limit_frac: float = 0.20
    """Task table."""
    force_window_N: Range = (0.5, 7.0)
    """Task table."""


@dataclass(frozen=True)
class VineRanges:
    """A cherry tomato still on the vine (TomatoRanges for the fruit)."""

    detach_force_N: Range = (1.0, 3.5)
    """Pedicel break-off tension (N). Assumption: below the friction a mid-window
    grip holds (2 x 0.6 x 3.5 N = 4.2 N), above what a 2 N grip holds for some."""
    stem_stiffness_N_per_m: Range = (150.0, 400.0)
    """Stem compliance along the pull (N/m). Assumption."""
    force_window_N: Range = (2.0, 5.0)
    """Task table."""


@dataclass(frozen=True)
class DropperRanges:
    """Rubber-bulb droppers (liquid transfer)."""

    bulb_diameter_m: Range = (0.012, 0.016)
    """Bulb diameter: the width the jaw squeezes (m). Assumption."""
    bulb_length_m: Range = (0.025, 0.035)
    """Bulb length along the pad's v (m). Assumption."""
    bulb_volume_m3: Range = (1.5e-6, 3.0e-6)
    """Relaxed air volume (m^3). Assumption (1.5-3 mL)."""
    bulb_stiffness_N_per_m: Range = (350.0, 700.0)
    """Rubber wall stiffness (N/m). Assumption: 3 N squeezes 4-9 mm."""
    empty_mass_kg: Range = (0.004, 0.008)
    """Mass without liquid (kg). Assumption."""
    tip_radius_m: Range = (0.20e-3, 0.35e-3)
    """Tip bore radius (m). Assumption: liquid fills in 0.1-0.6 s."""
    tip_length_m: float = 0.02
    """Narrow part of the tip (m). Assumption."""
    mu_static: Range = (0.6, 0.9)
    """Rubber bulb on silicone (1). Assumption."""
    force_window_N: Range = (0.8, 3.0)
    """Task table."""


def _rng(rng: np.random.Generator | int | None) -> np.random.Generator:
    if isinstance(rng, np.random.Generator):
        return rng
    return np.random.default_rng(rng)


def _u(rng: np.random.Generator, r: Range) -> float:
    return float(rng.uniform(r[0], r[1]))


def _lerp(r: Range, x: float) -> float:
    return r[0] + (r[1] - r[0]) * x


def sample_tofu(rng: np.random.Generator, r: TofuRanges = TofuRanges()) -> ObjectParams:
    """One tofu cube."""
    edge = _u(rng, r.edge_m)
    modulus = _u(rng, r.youngs_modulus_Pa)
    k = modulus * edge
    mu = _u(rng, r.mu_static)
    return ObjectParams(
        kind="tofu", width_m=edge, height_m=edge, depth_m=edge,
        mass_kg=_u(rng, r.density_kg_m3) * edge**3,
        stiffness_K=k, stiffness_exponent=1.0, damping_N_s_per_m=k * _u(rng, r.relaxation_s),
        densify_deform_m=0.8 * edge, densify_stiffness_N_per_m=_SOLID_N_PER_M,
        deform_limit_frac=r.deform_limit_frac,
        break_force_N=_u(rng, r.fracture_stress_Pa) * edge * edge,
        break_deform_frac=_u(rng, r.fracture_strain), broken_stiffness_factor=0.2,
        mu_static=mu, mu_kinetic=_MU_KINETIC_RATIO * mu, shape="box",
        force_window_N=r.force_window_N, modulus_Pa=modulus)


def sample_chip(rng: np.random.Generator, r: ChipRanges = ChipRanges()) -> ObjectParams:
    """One potato chip, dome up or dome down with equal odds."""
    size = _u(rng, r.diameter_m)
    thick = _u(rng, r.thickness_m)
    bow = _u(rng, r.bow_m)
    dome_up = bool(rng.random() < 0.5)
    span = bow if dome_up else r.dome_down_width_frac * bow
    k = _u(rng, r.dome_up_stiffness_N_per_m if dome_up else r.dome_down_stiffness_N_per_m)
    mu = _u(rng, r.mu_static)
    return ObjectParams(
        kind="chip", width_m=thick + span, height_m=size, depth_m=size,
        mass_kg=_u(rng, r.mass_kg), stiffness_K=k, stiffness_exponent=1.0,
        damping_N_s_per_m=0.5, densify_deform_m=0.9 * span,
        densify_stiffness_N_per_m=_SOLID_N_PER_M, deform_limit_frac=math.inf,
        break_force_N=_u(rng, r.break_force_N), break_deform_frac=math.inf,
        broken_stiffness_factor=0.05, mu_static=mu, mu_kinetic=_MU_KINETIC_RATIO * mu,
        shape="chip", force_window_N=r.force_window_N, modulus_Pa=_CHIP_MODULUS_PA,
        side_up="dome_up" if dome_up else "dome_down")


def sample_tomato(rng: np.random.Generator, r: TomatoRanges = TomatoRanges(), *,
                  ripeness: float | None = None) -> ObjectParams:
    """One cherry tomato; ripeness drawn from r.ripeness unless given (0..1)."""
    d = _u(rng, r.diameter_m)
    ripe = _u(rng, r.ripeness) if ripeness is None else float(ripeness)
    if not 0.0 <= ripe <= 1.0:
        raise ValueError(f"ripeness {ripe} outside 0..1")
    f20 = _lerp(r.force_at_20pct_N, ripe) * _u(rng, (0.9, 1.1))
    k = f20 / (0.2 * d) ** 1.5
    mu = _u(rng, r.mu_static)
    # c is set for the given relaxation time at 10 % deformation (Hertz stiffness varies).
    k_at_10pct = 1.5 * k * math.sqrt(0.1 * d)
    return ObjectParams(
        kind="tomato", width_m=d, height_m=d, depth_m=d,
        mass_kg=_u(rng, r.density_kg_m3) * math.pi * d**3 / 6.0,
        stiffness_K=k, stiffness_exponent=1.5,
        damping_N_s_per_m=k_at_10pct * _u(rng, r.relaxation_s),
        densify_deform_m=0.6 * d, densify_stiffness_N_per_m=_SOLID_N_PER_M,
        deform_limit_frac=r.deform_limit_frac,
        break_force_N=_lerp(r.burst_force_N, ripe) * _u(rng, (0.85, 1.15)),
        break_deform_frac=math.inf, broken_stiffness_factor=0.1,
        mu_static=mu, mu_kinetic=_MU_KINETIC_RATIO * mu, shape="sphere",
        force_window_N=r.force_window_N, ripeness=ripe,
        # Hertz, sphere between two flats, d/2 per side: F = 4/3 E* sqrt(R) (d/2)^1.5.
        modulus_Pa=0.75 * k * 2.0**1.5 / math.sqrt(0.5 * d))


def sample_vine_tomato(rng: np.random.Generator, r: VineRanges = VineRanges(),
                       fruit: TomatoRanges = TomatoRanges()) -> ObjectParams:
    """One cherry tomato hanging from the vine by its stem."""
    tomato = sample_tomato(rng, fruit)
    vine = VineParams(detach_force_N=_u(rng, r.detach_force_N),
                      stem_stiffness_N_per_m=_u(rng, r.stem_stiffness_N_per_m))
    return tomato.with_(kind="vine_tomato", vine=vine, force_window_N=r.force_window_N,
                        on_table=False)


def sample_dropper(rng: np.random.Generator, r: DropperRanges = DropperRanges()) -> ObjectParams:
    """One empty dropper lying on a rack."""
    d = _u(rng, r.bulb_diameter_m)
    length = _u(rng, r.bulb_length_m)
    vol = _u(rng, r.bulb_volume_m3)
    squeeze_max = 0.7 * d
    dropper = DropperParams(
        bulb_volume_m3=vol, displaced_area_m2=0.8 * vol / squeeze_max,
        pressure_area_m2=0.5 * d * length, empty_mass_kg=_u(rng, r.empty_mass_kg),
        tip_radius_m=_u(rng, r.tip_radius_m), tip_length_m=r.tip_length_m)
    mu = _u(rng, r.mu_static)
    return ObjectParams(
        kind="dropper", width_m=d, height_m=length, depth_m=d,
        mass_kg=dropper.empty_mass_kg, stiffness_K=_u(rng, r.bulb_stiffness_N_per_m),
        stiffness_exponent=1.0, damping_N_s_per_m=2.0, densify_deform_m=squeeze_max,
        densify_stiffness_N_per_m=_SOLID_N_PER_M, deform_limit_frac=math.inf,
        break_force_N=math.inf, break_deform_frac=math.inf, broken_stiffness_factor=1.0,
        mu_static=mu, mu_kinetic=_MU_KINETIC_RATIO * mu, shape="cylinder",
        force_window_N=r.force_window_N, dropper=dropper, modulus_Pa=_RUBBER_MODULUS_PA)


_SAMPLERS = {
    "tofu": sample_tofu,
    "chip": sample_chip,
    "tomato": sample_tomato,
    "dropper": sample_dropper,
    "vine_tomato": sample_vine_tomato,
}


def sample_object(kind: str, rng: np.random.Generator | int | None = None) -> ObjectParams:
    """Draw one object of ``kind`` (one of KINDS) with the default ranges.

    rng: a numpy Generator (shared across trials), an int seed (reproducible), or
    None (fresh entropy)."""
    try:
        sampler = _SAMPLERS[kind]
    except KeyError:
        raise ValueError(f"unknown object kind {kind!r}; known: {', '.join(KINDS)}") from None
    return sampler(_rng(rng))


def rigid_block(width_m: float = 0.03, stiffness_N_per_m: float = 1.0e6, *,
                mass_kg: float = 0.05, size_m: float = 0.03, mu: float = 0.8) -> ObjectParams:
    """A stiff, unbreakable block (tests, force-vs-PWM): linear spring of the given
    stiffness (N/m) across width_m (m)."""
    return ObjectParams(
        kind="block", width_m=width_m, height_m=size_m, depth_m=size_m, mass_kg=mass_kg,
        stiffness_K=stiffness_N_per_m, stiffness_exponent=1.0, damping_N_s_per_m=0.0,
        densify_deform_m=math.inf, densify_stiffness_N_per_m=0.0,
        deform_limit_frac=math.inf, break_force_N=math.inf, break_deform_frac=math.inf,
        broken_stiffness_factor=1.0, mu_static=mu, mu_kinetic=_MU_KINETIC_RATIO * mu,
        shape="box", force_window_N=(0.45, 45.0), modulus_Pa=70e9)
