# SPDX-License-Identifier: Apache-2.0
"""`tfg calib force --port P`: the calibration over the host link (calib_drive), against the
virtual gripper with a simulated load cell in its jaws; the map must be the in-process one."""

from __future__ import annotations

import functools
import json
from pathlib import Path

import pytest

from tfg.cli.main import main
from tfg.link.messages import PWM_45N_UNCALIBRATED

STEPS = (10, 45, 150)


def _firmware_or_skip() -> None:
    from hil_sim.lockstep import FirmwareNotBuilt

    try:
        from hil_sim.grip_lockstep import GripFirmware

        GripFirmware()
    except FirmwareNotBuilt as exc:
        pytest.skip(str(exc))


def _lockstep_gripper(rig=None):
    from hil_sim.lockstep_transport import LockstepTransport
    from hil_sim.scenarios.grip_rig import PlantRig
    from tfg.gripper import Gripper

    rig = rig or PlantRig(jaw_width_m=0.026, tactile=False)
    t = LockstepTransport(rig, step_s=0.001)
    g = Gripper(t)
    g.connect()
    return rig, t, g


@functools.lru_cache(maxsize=1)
def _sim():
    from tfg.calib.procedure import run_sim

    return run_sim("linkunit", STEPS)


@functools.lru_cache(maxsize=1)
def _link():
    from hil_sim.plant import HX711Board, LoadCell
    from hil_sim.scenarios.grip_rig import PlantRig
    from tfg.calib.gauges import LineGauge
    from tfg.calib.link_procedure import LinkDevice, run_link
    from tfg.link.calib_record import decode_record

    rig = PlantRig(jaw_width_m=0.026, tactile=False)
    cell = LoadCell(rng=1)  # the same cell draw as the sim path's
    cell.attach(rig.plant)
    rig.plant.set_object(cell.block)  # in the jaws from the start, as on a bench
    board = HX711Board(cell, tare_samples=5)
    _, _, g = _lockstep_gripper(rig)
    dev = LinkDevice(g)
    g.wait(0.8)  # the board tares on the empty jaw, as in the sim path
    gauge = LineGauge(board.read, dev.wait)
    gauge.readings()
    geometry = decode_record(g.calib_get()[0])["geometry"]
    return run_link(
        dev,
        gauge,
        geometry,
        "linkunit",
        STEPS,
        touched=lambda: any(f > 0.3 for f in gauge.readings()),
    )


def _tolerance_N(*fits) -> float:
    # Within the fits' own residual, and never tighter than the gauge's settle band (0.02 N).
    return max(0.02, *(f.residual_rms_N for f in fits))


def test_link_calibration_agrees_with_the_in_process_sim_path() -> None:
    _firmware_or_skip()
    link, sim = _link(), _sim()
    tol = _tolerance_N(link.fit, sim.fit)
    # The measured steps, then the top line carried to 45 N (tfg.calib.clamp).
    assert [p for p, _ in link.table.points][: len(STEPS)] == list(STEPS)
    assert link.table.points[-1][1] == pytest.approx(45_000, abs=300)
    for (_, f_link_mN), row in zip(link.table.points, sim.doc["table"], strict=True):
        assert f_link_mN / 1000 == pytest.approx(row["force_N"], abs=tol)
    assert link.table.pwm_running == sim.doc["friction"]["pwm_running_counts"]
    assert link.table.pwm_breakaway == sim.doc["friction"]["pwm_breakaway_counts"]


def test_calib_drive_is_clamped_and_stops_when_the_host_falls_silent() -> None:
    _firmware_or_skip()
    _, t, g = _lockstep_gripper()
    g.wait(0.1)
    g.calib_drive(300, 300)
    g.wait(0.05)
    # The built-in table: the strongest build's 45 N PWM clamps the drive.
    assert max(g.state().goal_pwm) == PWM_45N_UNCALIBRATED
    t.advance(1.5)  # nothing sent: the host watchdog ends the drive
    g.wait(0.05)
    assert g.state().goal_pwm == (0, 0)
    with pytest.raises(ValueError, match="-300..300"):
        g.calib_drive(301, 0)


def test_calib_drive_is_refused_outside_force_mode() -> None:
    _firmware_or_skip()
    from tfg.gripper import CommandRefused

    _, _, g = _lockstep_gripper()
    g.wait(0.1)
    g.set_mode("position")
    with pytest.raises(CommandRefused, match="(?i)mode"):
        g.calib_drive(20, 20)
    g.wait(0.05)
    assert g.state().goal_pwm == (0, 0)


def test_set_thermal_mode_reaches_the_firmware() -> None:
    _firmware_or_skip()
    rig, _, g = _lockstep_gripper()
    for name, value in (("none", 0), ("sensor", 1), ("model", 2)):
        g.set_thermal_mode(name)
        assert rig.fw.grip_status().thermal_mode == value
    with pytest.raises(ValueError, match="thermal mode"):
        g.set_thermal_mode("magic")


def test_cli_calibrates_a_virtual_gripper_through_its_ports_and_pushes(
    tmp_path: Path, capsys
) -> None:
    _firmware_or_skip()
    from hil_sim.load_cell_pty import LoadCellPty
    from hil_sim.scenarios.grip_rig import PlantRig
    from hil_sim.virtual_gripper import PtyGripper
    from tfg.cli import device_cmd

    rig = PlantRig(jaw_width_m=0.026, tactile=False)
    cell = LoadCellPty(rig)
    out = tmp_path / "vg.json"
    try:
        with PtyGripper(rig) as vg:
            rc = main(
                [
                    "calib",
                    "force",
                    "--port",
                    vg.path,
                    "--unit",
                    "vg",
                    "--gauge",
                    "serial",
                    "--gauge-port",
                    cell.path,
                    "--pwm",
                    ",".join(map(str, STEPS)),
                    "--hold-ms",
                    "100",
                    "--out",
                    str(out),
                    "--push",
                ]
            )
            shown = capsys.readouterr()
            text = shown.out
            assert rc == 0, text
            assert "tfg: calibration steps: 3/3" in shown.err  # piped: a line per step here
            with device_cmd._session(vg.path) as g:
                stored_id = g.calib_get()[1]
    finally:
        cell.close()
    doc = json.loads(out.read_text())
    assert doc["source"] == "link/serial"
    assert stored_id == doc["calib_id"] and "read back identical" in text
    sim = _sim()
    tol = max(0.02, doc["fit"]["residual_rms_N"], sim.fit.residual_rms_N)
    for a, b in zip(doc["table"], sim.doc["table"], strict=True):
        assert a["force_N"] == pytest.approx(b["force_N"], abs=tol)


def test_quiet_calibration_over_the_link_shows_no_progress(tmp_path: Path, capsys) -> None:
    _firmware_or_skip()
    from hil_sim.load_cell_pty import LoadCellPty
    from hil_sim.scenarios.grip_rig import PlantRig
    from hil_sim.virtual_gripper import PtyGripper

    rig = PlantRig(jaw_width_m=0.026, tactile=False)
    cell = LoadCellPty(rig)
    out = tmp_path / "quiet.json"
    try:
        with PtyGripper(rig) as vg:
            rc = main(
                ["-q", "calib", "force", "--port", vg.path, "--unit", "quiet", "--gauge",
                 "serial", "--gauge-port", cell.path, "--pwm", "10,150", "--hold-ms", "100",
                 "--out", str(out)]
            )
    finally:
        cell.close()
    shown = capsys.readouterr()
    assert rc == 0, shown.err
    assert out.exists() and "calibration steps" not in shown.err


def test_cli_port_rules_are_one_line_each(capsys) -> None:
    assert main(["calib", "force", "--port", "/dev/null", "--unit", "u1"]) == 2
    assert "--gauge serial" in capsys.readouterr().err
    assert main(["calib", "force", "--sim", "--port", "/dev/null", "--unit", "u1"]) == 2
    assert "exclude" in capsys.readouterr().err
    assert (
        main(
            [
                "calib",
                "force",
                "--port",
                "/dev/nonexistent-tfg",
                "--unit",
                "u1",
                "--gauge",
                "manual",
            ]
        )
        == 2
    )
    assert "no such port" in capsys.readouterr().err


def _lockstep_with_cell(measured: bool = True):
    """A gripper with a load cell between its fingers; measured: its own table stored (the
    rig's calibration of the same plant), else the firmware's built-in one."""
    from hil_sim.plant import HX711Board, LoadCell
    from hil_sim.scenarios.grip_rig import PlantRig, plant_calibration

    rig = PlantRig(jaw_width_m=0.026, tactile=False,
                   calib=plant_calibration() if measured else None)
    cell = LoadCell(rng=1)
    cell.attach(rig.plant)
    rig.plant.set_object(cell.block)
    board = HX711Board(cell, tare_samples=5)
    _, _, g = _lockstep_gripper(rig)
    g.wait(0.8)  # tare on the empty jaw
    return rig, g, board


def test_link_drift_test_holds_the_20_percent_force_on_the_load_cell() -> None:
    _firmware_or_skip()
    from tfg.calib.gauges import LineGauge
    from tfg.calib.procedure import default_reference_doc
    from tfg.calib.thermal_link import run_link, target_at_pwm_N

    rig, g, board = _lockstep_with_cell()
    table = default_reference_doc()["table"]
    (res,) = run_link(
        g, LineGauge(board.read, g.wait), table, ("none",), minutes=0.05, sample_s=1.0
    )
    assert res.target_N == pytest.approx(target_at_pwm_N(table))
    assert res.start_N == pytest.approx(res.target_N, abs=1.0)  # the cell reads the grip
    assert len(res.t_s) == 4 and res.t_s[-1] >= 3.0
    assert res.max_drift_pct < 1.0  # 3 s: the copper has not warmed yet
    assert all(20 <= t <= 40 for t in res.sensor_C)
    assert rig.fw.grip_status().thermal_mode == 2  # left at the boot default
    g.wait(0.05)
    assert g.state().grasp_state in ("RELEASING", "OPENING", "IDLE")  # let go after the hold


def test_link_drift_test_is_refused_before_the_units_own_table() -> None:
    _firmware_or_skip()
    from tfg.calib.gauges import LineGauge
    from tfg.calib.procedure import default_reference_doc
    from tfg.calib.thermal_link import run_link

    _, g, board = _lockstep_with_cell(measured=False)
    with pytest.raises(RuntimeError, match="calibrate it first"):
        run_link(g, LineGauge(board.read, g.wait), default_reference_doc()["table"], ("none",),
                 minutes=0.05)
    assert g.state().grasp_state == "IDLE"  # nothing moved


def test_cli_drift_test_over_the_link_sets_each_mode_and_reports(
    tmp_path: Path, monkeypatch, capsys
) -> None:
    _firmware_or_skip()
    import contextlib
    import io
    import sys

    from tfg.cli import device_cmd

    _, g, _ = _lockstep_with_cell()
    modes_seen = []
    orig = g.set_thermal_mode
    monkeypatch.setattr(g, "set_thermal_mode", lambda m: (modes_seen.append(m), orig(m)))
    monkeypatch.setattr(device_cmd, "_session", lambda port: contextlib.nullcontext(g))
    # A person reads the gauge: 3 readings (0, 3, 6 s), the last 1 % low.
    monkeypatch.setattr(sys, "stdin", io.StringIO("35.0\n35.0\n34.65\n"))
    rc = main(
        [
            "calib",
            "thermal",
            "--port",
            "virtual",
            "--gauge",
            "manual",
            "--modes",
            "sensor",
            "--minutes",
            "0.1",
            "--sample-s",
            "3",
            "--cool-minutes",
            "0",
            "--png",
            str(tmp_path / "d.png"),
            "--json",
        ]
    )
    out = capsys.readouterr().out
    assert rc == 0, out
    doc = json.loads(out[out.index("{") :])
    assert [m["mode"] for m in doc["modes"]] == ["sensor"]
    assert doc["modes"][0]["end_drift_pct"] == pytest.approx(-1.0)
    assert doc["modes"][0]["within_limit"]  # 1 % < the sensor mode's 4 %
    assert modes_seen == ["sensor", "model"]  # the mode, then back to the boot default
    assert (tmp_path / "d.png").exists()


def test_manual_gauge_over_the_link_finds_the_gauge_by_the_fingers_stalling() -> None:
    _firmware_or_skip()
    import io

    from tfg.calib.gauges import ManualGauge
    from tfg.calib.link_procedure import LinkDevice, run_link
    from tfg.link.calib_record import decode_record

    rig, g, _ = _lockstep_with_cell()
    typed = ManualGauge(io.StringIO("1.5\n3.5\n8.5\n"), io.StringIO())
    geometry = decode_record(g.calib_get()[0])["geometry"]
    res = run_link(LinkDevice(g), typed, geometry, "typed", (10, 20, 45))
    assert res.raw == [(10, 1.5), (20, 3.5), (45, 8.5)]
    g.wait(1.0)
    assert rig.true_force_N() < 0.05  # the jaw opened afterwards: nothing left squeezed


def test_steps_stop_at_the_first_reading_of_45_N() -> None:
    # A strong unit reaches 45 N below the reference build's 45 N PWM: the gauge says so
    # and no higher step is driven (the third typed reading is never asked for).
    _firmware_or_skip()
    import io

    from tfg.calib.gauges import ManualGauge
    from tfg.calib.link_procedure import LinkDevice, run_link
    from tfg.link.calib_record import decode_record

    rig, g, _ = _lockstep_with_cell()
    typed = ManualGauge(io.StringIO("1.5\n45.5\n50.0\n"), io.StringIO())
    geometry = decode_record(g.calib_get()[0])["geometry"]
    res = run_link(LinkDevice(g), typed, geometry, "typed", (10, 200, 225))
    assert res.raw == [(10, 1.5), (200, 45.5)]
