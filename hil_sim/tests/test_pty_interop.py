# SPDX-License-Identifier: Apache-2.0
"""The pty server driven by the real ROBOTIS DynamixelSDK (skipped if not installed)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

SERVER = [sys.executable, "-m", "hil_sim.pty_server"]


def test_help_describes_the_options():
    res = subprocess.run([*SERVER, "--help"], capture_output=True, text=True, timeout=30)
    assert res.returncode == 0
    assert "--ids" in res.stdout and "--baud" in res.stdout and "--no-realtime" in res.stdout


@pytest.mark.parametrize("args", [["--ids", "1,x"], ["--ids", "300"], ["--baud", "12345"],
                                  ["--ids", "1,1"], ["--bogus"]])
def test_bad_arguments_give_one_line_error_and_exit_2(args):
    res = subprocess.run([*SERVER, *args], capture_output=True, text=True, timeout=30)
    assert res.returncode == 2
    assert res.stdout == ""
    assert len(res.stderr.strip().splitlines()) == 1
    assert "error" in res.stderr


@pytest.fixture
def server():
    proc = subprocess.Popen([*SERVER, "--ids", "1,2"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        path = proc.stdout.readline().strip()
        assert path.startswith("/dev/"), proc.stderr.read()
        yield proc, path
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def test_server_stops_cleanly_on_sigint(server):
    proc, path = server
    assert os.path.exists(path)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=10) == 0


def test_dynamixel_sdk_talks_to_the_simulated_servos(server):
    sdk = pytest.importorskip("dynamixel_sdk")
    _, path = server
    port = sdk.PortHandler(path)
    assert port.openPort()
    assert port.setBaudRate(57600)
    ph = sdk.PacketHandler(2.0)
    try:
        model, res, err = ph.ping(port, 1)
        assert (res, err, model) == (sdk.COMM_SUCCESS, 0, 1060)

        pos, res, err = ph.read4ByteTxRx(port, 2, 132)
        assert (res, err) == (sdk.COMM_SUCCESS, 0)

        assert ph.write1ByteTxRx(port, 1, 11, 16) == (sdk.COMM_SUCCESS, 0)  # PWM mode
        assert ph.write1ByteTxRx(port, 2, 11, 16) == (sdk.COMM_SUCCESS, 0)
        assert ph.write1ByteTxRx(port, 1, 64, 1) == (sdk.COMM_SUCCESS, 0)  # torque on
        res, err = ph.write1ByteTxRx(port, 1, 9, 0)  # EEPROM with torque on
        assert (res, err) == (sdk.COMM_SUCCESS, 7)

        gsw = sdk.GroupSyncWrite(port, ph, 100, 2)
        assert gsw.addParam(1, [0x2C, 0x01])  # 300
        assert gsw.addParam(2, [0x9C, 0xFF])  # -100
        assert gsw.txPacket() == sdk.COMM_SUCCESS

        gsr = sdk.GroupSyncRead(port, ph, 100, 2)
        assert gsr.addParam(1) and gsr.addParam(2)
        assert gsr.txRxPacket() == sdk.COMM_SUCCESS
        assert gsr.getData(1, 100, 2) == 300
        assert gsr.getData(2, 100, 2) == 0xFF9C

        pwm, res, err = ph.read2ByteTxRx(port, 1, 124)
        assert (res, err, pwm) == (sdk.COMM_SUCCESS, 0, 300)

        found, res = ph.broadcastPing(port)
        assert res == sdk.COMM_SUCCESS and sorted(found) == [1, 2]
    finally:
        port.closePort()


def test_no_realtime_server_answers_at_once_and_still_ends_a_reboot():
    sdk = pytest.importorskip("dynamixel_sdk")
    proc = subprocess.Popen([*SERVER, "--ids", "4", "--baud", "1000000", "--no-realtime"],
                            stdout=subprocess.PIPE, text=True)
    try:
        path = proc.stdout.readline().strip()
        port = sdk.PortHandler(path)
        assert port.openPort() and port.setBaudRate(1_000_000)
        ph = sdk.PacketHandler(2.0)
        try:
            assert ph.ping(port, 4)[1:] == (sdk.COMM_SUCCESS, 0)
            assert ph.reboot(port, 4) == (sdk.COMM_SUCCESS, 0)
            assert ph.ping(port, 4)[1] == sdk.COMM_RX_TIMEOUT  # rebooting
            time.sleep(0.5)
            assert ph.ping(port, 4)[1:] == (sdk.COMM_SUCCESS, 0)
        finally:
            port.closePort()
    finally:
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=10) == 0


def test_a_baud_rate_write_takes_effect_on_the_line(server):
    """The servo hears only a client at its own Baud Rate: after BAUD_RATE (address 8) is
    set to 3 (1 Mbit/s), 57600 stops answering for that servo and 1 Mbit/s answers."""
    sdk = pytest.importorskip("dynamixel_sdk")
    _, path = server
    port = sdk.PortHandler(path)
    assert port.openPort() and port.setBaudRate(57600)
    ph = sdk.PacketHandler(2.0)
    try:
        assert ph.ping(port, 1)[1:] == (sdk.COMM_SUCCESS, 0)
        assert ph.write1ByteTxRx(port, 1, 8, 3) == (sdk.COMM_SUCCESS, 0)  # reply at 57600
        assert ph.ping(port, 1)[1] == sdk.COMM_RX_TIMEOUT  # now at 1 Mbit/s: garbage to it
        assert ph.ping(port, 2)[1:] == (sdk.COMM_SUCCESS, 0)  # the other one stayed
        assert port.setBaudRate(1_000_000)
        assert ph.ping(port, 1)[1:] == (sdk.COMM_SUCCESS, 0)
        assert ph.read1ByteTxRx(port, 1, 8) == (3, sdk.COMM_SUCCESS, 0)
        assert ph.ping(port, 2)[1] == sdk.COMM_RX_TIMEOUT
        found, res = ph.broadcastPing(port)
        assert res == sdk.COMM_SUCCESS and sorted(found) == [1]
    finally:
        port.closePort()


def test_a_client_at_another_rate_than_the_servos_gets_no_answer():
    sdk = pytest.importorskip("dynamixel_sdk")
    proc = subprocess.Popen([*SERVER, "--ids", "5", "--baud", "115200"], stdout=subprocess.PIPE,
                            text=True)
    try:
        port = sdk.PortHandler(proc.stdout.readline().strip())
        ph = sdk.PacketHandler(2.0)
        try:
            for bps, answered in [(57600, False), (1_000_000, False), (115200, True)]:
                assert port.openPort() and port.setBaudRate(bps)
                assert (ph.ping(port, 5)[1] == sdk.COMM_SUCCESS) == answered, bps
                port.closePort()
        finally:
            port.closePort()
    finally:
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=10) == 0
