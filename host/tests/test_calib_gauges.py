# SPDX-License-Identifier: Apache-2.0
"""Gauge readers: typed readings, line streams, an HX711 board on a pty."""

from __future__ import annotations

import io
import os
import select
import tty

import pytest

from tfg.calib.gauges import LineGauge, ManualGauge, SerialGauge, parse_reading


def test_parse_reading_accepts_crlf_and_grams() -> None:
    assert parse_reading(b"12.345\r\n") == pytest.approx(12.345)
    assert parse_reading("1000", unit="g") == pytest.approx(9.80665)


def test_parse_reading_rejects_text() -> None:
    with pytest.raises(ValueError, match="not a number"):
        parse_reading(b"HX711 ready\n")


def test_manual_gauge_prompts_once_per_step_and_reads_stdin() -> None:
    out = io.StringIO()
    gauge = ManualGauge(io.StringIO("1.5\n3.25\n"), out)
    assert [gauge.read(10), gauge.read(20)] == [1.5, 3.25]
    assert out.getvalue().count("gauge reading in N?") == 2
    assert "PWM 20" in out.getvalue()


def test_manual_gauge_asks_again_after_a_typo() -> None:
    out = io.StringIO()
    gauge = ManualGauge(io.StringIO("1,5\n1.5\n"), out)
    assert gauge.read(10) == 1.5
    assert "not a number" in out.getvalue()


def test_manual_gauge_end_of_input_is_an_error() -> None:
    with pytest.raises(RuntimeError, match="no gauge reading"):
        ManualGauge(io.StringIO(""), io.StringIO()).read(10)


def _stream(chunks: list[bytes]):
    it = iter(chunks)
    return lambda: next(it, b"")


def test_line_gauge_waits_for_settled_readings_across_split_lines() -> None:
    # The first chunk is what arrived before the step (dropped), the rest during it.
    chunks = [b"9.9\n", b"1.0\n2.0\n3.", b"0\n4.00\n4.01\n4.0", b"0\n"]
    gauge = LineGauge(_stream(chunks), lambda _s: None, settle_tol_N=0.02)
    assert gauge.read(10) == pytest.approx(4.0033, abs=1e-3)


def test_line_gauge_that_never_settles_times_out() -> None:
    values = iter(range(1000))
    gauge = LineGauge(lambda: f"{next(values)}\n".encode(), lambda _s: None, timeout_s=1.0)
    with pytest.raises(RuntimeError, match="did not settle"):
        gauge.read(50)


def test_line_gauge_keeps_garbage_lines_aside() -> None:
    gauge = LineGauge(_stream([b"", b"tare done\n2.0\n2.0\n2.0\n"]), lambda _s: None)
    assert gauge.read(10) == pytest.approx(2.0)
    assert gauge.bad_lines == [b"tare done"]


def test_serial_gauge_reads_hx711_board_lines_through_a_pty() -> None:
    from hil_sim.plant import HX711Board, LoadCell

    cell = LoadCell(rng=3)
    board = HX711Board(cell, tare_samples=3, eol=b"\r\n")
    t_ns = 0
    for _ in range(3):  # tare on no load
        t_ns += 100_000_000
        cell.observe(t_ns, 0.0, 0.1)
    board.lines()
    master, slave = os.openpty()
    tty.setraw(slave)
    gauge = SerialGauge(os.ttyname(slave), 115200, settle_tol_N=0.05, timeout_s=2.0)

    def feed(_s: float) -> None:
        nonlocal t_ns
        t_ns += 100_000_000
        cell.observe(t_ns, 12.0, 0.1)
        os.write(master, board.read())
        # The kernel hands pty bytes to the other side asynchronously: on a busy machine
        # the next poll would find nothing yet, as a real port's reader would one poll later.
        select.select([slave], [], [], 0.5)

    gauge._wait = feed
    try:
        assert gauge.read(60) == pytest.approx(12.0, abs=0.03)
    finally:
        gauge.close()
        os.close(master)
        os.close(slave)
