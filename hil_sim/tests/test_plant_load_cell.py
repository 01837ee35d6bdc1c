# SPDX-License-Identifier: Apache-2.0
"""Load cell between the fingers and its HX711 board lines.

Tolerances: counts within 1 count + 4 sigma of the rated line; noise sigma
within 20 % of the configured figure over 400 readings; in the plant, the
10 Hz reading matches 0.2 N/count * PWM - 0.45 N within 0.15 N.
"""

from __future__ import annotations

import statistics

import pytest

from hil_sim.plant import GripperPlant, HX711Board, LoadCell, LoadCellParams
from hil_sim.plant.load_cell import format_line
from hil_sim.plant.scripted import enable_pwm_mode, run_for, set_pwm

S = 1_000_000_000


def feed(cell: LoadCell, force_N: float, seconds: float, dt_s: float = 1e-3,
         t0_ns: int = 0) -> int:
    """Hold force_N on the cell for a while (plant-free); returns the end time (ns)."""
    t = t0_ns
    step = int(dt_s * 1e9)
    for _ in range(int(round(seconds / dt_s))):
        t += step
        cell.observe(t, force_N, dt_s)
    return t


def test_counts_follow_the_rated_line_with_offset_and_integer_resolution():
    p = LoadCellParams(noise_N_rms_10Hz=0.0)
    cell = LoadCell(p, rng=0)
    for force in (0.0, 1.0, 10.0, 45.0):
        counts = cell.counts_for(force)
        assert isinstance(counts, int)
        assert counts == pytest.approx(p.offset_counts + force * p.counts_per_N, abs=1)
    assert p.counts_per_N == pytest.approx(43_800, rel=0.01)  # 1 mV/V, 5 V, 5 kg, gain 128


def test_gain_error_scales_the_reading():
    p = LoadCellParams(noise_N_rms_10Hz=0.0, gain_error_frac=0.01)
    counts = LoadCell(p, rng=0).counts_for(10.0)
    assert counts - p.offset_counts == pytest.approx(1.01 * 10.0 * p.counts_per_N, abs=1)


@pytest.mark.parametrize("rate_Hz,sigma_N", [(10.0, 0.004), (80.0, 0.010)])
def test_conversion_rate_and_noise(rate_Hz, sigma_N):
    p = LoadCellParams(rate_Hz=rate_Hz)
    cell = LoadCell(p, rng=1)
    feed(cell, 5.0, 400 / rate_Hz, dt_s=1.0 / rate_Hz / 4)
    samples = cell.take()
    assert len(samples) == 400
    assert samples[1][0] - samples[0][0] == int(round(1e9 / rate_Hz))
    forces = [(c - p.offset_counts) / p.counts_per_N for _, c in samples]
    assert statistics.mean(forces) == pytest.approx(5.0, abs=4 * sigma_N / 20)
    assert statistics.stdev(forces) == pytest.approx(sigma_N, rel=0.2)


def test_a_conversion_averages_the_force_over_its_period():
    cell = LoadCell(LoadCellParams(noise_N_rms_10Hz=0.0), rng=0)
    t = feed(cell, 0.0, 0.05)
    feed(cell, 10.0, 0.05, t0_ns=t)  # half the 100 ms period at 0 N, half at 10 N
    ((_, counts),) = cell.take()
    p = cell.p
    assert (counts - p.offset_counts) / p.counts_per_N == pytest.approx(5.0, abs=1e-3)


def test_board_tares_then_prints_one_newton_line_per_conversion():
    cell = LoadCell(LoadCellParams(noise_N_rms_10Hz=0.0), rng=0)
    board = HX711Board(cell, unit="N", decimals=3, tare_samples=5)
    t = feed(cell, 0.0, 0.5)
    assert board.read() == b""  # five conversions spent on the tare
    feed(cell, 12.345, 0.3, t0_ns=t)
    lines = board.lines()
    assert [line for _, line in lines] == [b"12.345\n"] * 3
    assert lines[0][0] == 600_000_000


def test_board_can_print_grams_with_crlf():
    cell = LoadCell(LoadCellParams(noise_N_rms_10Hz=0.0), rng=0)
    board = HX711Board(cell, unit="g", decimals=1, eol=b"\r\n", tare_samples=0)
    feed(cell, 9.80665, 0.1)
    (line,) = board.read().split(b"\r\n")[:-1]
    tare_free = float(line)
    assert tare_free == pytest.approx(1000.0 + cell.p.offset_counts / cell.p.counts_per_N
                                      / 9.80665 * 1000.0, rel=1e-4)


def test_format_line_refuses_non_finite_values():
    assert format_line(-0.5, 2) == b"-0.50\n"
    with pytest.raises(ValueError):
        format_line(float("nan"))


def test_cell_between_the_fingers_reads_the_grip_force():
    cell = LoadCell(rng=2)
    block = cell.block
    assert block.kind == "load_cell"
    assert block.grasp_v_m == pytest.approx(0.016 - 0.010)  # 1 cm from the fingertip end
    plant = GripperPlant.build(block, jaw_width_m=block.width_m + 1e-3)
    cell.attach(plant)
    board = HX711Board(cell, tare_samples=3)
    enable_pwm_mode(plant)
    run_for(plant, 0.3)  # tare with the fingers just off the block
    assert board.read() == b""
    set_pwm(plant, 100)
    run_for(plant, 2.0)
    values = [float(line) for line in board.read().split()]
    assert len(values) == 20
    assert statistics.mean(values[-5:]) == pytest.approx(0.2 * 100 - 0.45, abs=0.15)
    assert plant.contact_for_tactile().pads[0].centre_v_m == pytest.approx(0.006)


def test_seeded_cells_read_the_same():
    a, b = LoadCell(rng=5), LoadCell(rng=5)
    feed(a, 3.0, 1.0)
    feed(b, 3.0, 1.0)
    assert a.take() == b.take()


def test_start_time_sets_the_conversion_grid():
    cell = LoadCell(rng=0, t0_ns=2 * S)
    feed(cell, 1.0, 0.25, t0_ns=2 * S)
    assert [t for t, _ in cell.take()] == [2 * S + 100_000_000, 2 * S + 200_000_000]


def test_a_tare_taken_under_load_leaves_every_reading_low_by_that_load():
    quiet = LoadCellParams(noise_N_rms_10Hz=0.0)
    readings = {}
    for tare_error in (0.0, 0.04):
        cell = LoadCell(quiet.__class__(**{**quiet.__dict__, "tare_error_N": tare_error}), rng=0)
        board = HX711Board(cell, tare_samples=2, decimals=4)
        t = feed(cell, 0.0, 0.25)
        feed(cell, 3.0, 0.5, t0_ns=t)
        readings[tare_error] = float(board.lines()[-1][1])
    assert readings[0.0] == pytest.approx(3.0, abs=2e-4)
    assert readings[0.0] - readings[0.04] == pytest.approx(0.04, abs=2e-4)
