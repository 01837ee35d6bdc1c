# SPDX-License-Identifier: Apache-2.0
"""`tfg sim servos` serves a pty that `tfg servo` (and any Dynamixel client) can use."""

from __future__ import annotations

import json
import signal
import subprocess
import sys

import pytest


@pytest.fixture
def sim_servos():
    proc = subprocess.Popen([sys.executable, "-m", "tfg.cli.main", "sim", "servos", "--ids",
                             "3,7"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        path = proc.stdout.readline().strip()
        assert path.startswith("/dev/"), path
        yield path
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=10)
    assert proc.returncode == 0
    assert "Traceback" not in proc.stderr.read()


def run_tfg(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "tfg.cli.main", *argv], capture_output=True,
                          text=True, timeout=60)


def test_scan_finds_the_simulated_servos(sim_servos):
    result = run_tfg("servo", "scan", "--port", sim_servos, "--bauds", "57600", "--json")
    assert result.returncode == 0, result.stderr
    found = json.loads(result.stdout)
    assert [(f["id"], f["baud_bps"], f["model"]) for f in found] == [(3, 57600, 1060),
                                                                     (7, 57600, 1060)]
    assert "baud rates" not in result.stderr  # --json: no progress


def test_piped_scan_shows_a_line_per_rate_tried(sim_servos):
    result = run_tfg("servo", "scan", "--port", sim_servos, "--bauds", "57600,1000000")
    assert result.returncode == 0, result.stderr
    lines = result.stderr.splitlines()
    assert lines == ["tfg: baud rates: 1/2", "tfg: baud rates: 2/2"], result.stderr


def test_ping_of_a_simulated_servo(sim_servos):
    result = run_tfg("servo", "ping", "--port", sim_servos, "--id", "7")
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("id 7  model 1060")


def test_register_write_then_read_by_name(sim_servos):
    assert run_tfg("servo", "write", "--port", sim_servos, "--id", "3", "LED", "1").returncode == 0
    result = run_tfg("servo", "read", "--port", sim_servos, "--id", "3", "led", "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == {"LED": 1}


def test_eeprom_write_with_torque_on_is_refused_in_one_line(sim_servos):
    on = run_tfg("servo", "write", "--port", sim_servos, "--id", "7", "TORQUE_ENABLE", "1")
    assert on.returncode == 0, on.stderr
    result = run_tfg("servo", "write", "--port", sim_servos, "--id", "7", "OPERATING_MODE", "16")
    assert result.returncode == 1
    assert "Traceback" not in result.stderr
    assert "access error" in result.stderr.strip().splitlines()[-1]


def test_dump_reads_the_whole_table(sim_servos):
    result = run_tfg("servo", "dump", "--port", sim_servos, "--id", "3", "--json")
    assert result.returncode == 0, result.stderr
    table = json.loads(result.stdout)
    assert table["MODEL_NUMBER"] == 1060 and table["ID"] == 3
    assert table["RETURN_DELAY_TIME"] == 250 and "PRESENT_TEMPERATURE" in table


def test_unknown_register_suggests_close_names():
    result = run_tfg("servo", "read", "--port", "/dev/null", "--id", "1", "TEMPERATURE")
    assert result.returncode == 2
    assert "PRESENT_TEMPERATURE" in result.stderr


def test_writing_the_id_verifies_at_the_new_id(sim_servos):
    # The servo answers at its new ID at once: reading back at the old one timed out.
    result = run_tfg("servo", "write", "--port", sim_servos, "--id", "3", "ID", "9", "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout) == {"ID": 9}
    assert run_tfg("servo", "ping", "--port", sim_servos, "--id", "9").returncode == 0


def test_verbose_scan_says_each_rate_tried(sim_servos):
    result = run_tfg("-v", "servo", "scan", "--port", sim_servos, "--bauds", "57600,1000000")
    assert result.returncode == 0, result.stderr
    assert "57600 bit/s: 2 servo(s) answered" in result.stderr
    assert "tfg: 1000000 bit/s: " in result.stderr  # (the pty serves every rate alike)
