# SPDX-License-Identifier: Apache-2.0
"""`tfg calib push/pull`, `tfg devices`, `tfg monitor`, `tfg flash`, `tfg bench link`: in
process, against the virtual gripper on a pty (libtfg_fw) where a device is needed."""

from __future__ import annotations

import json
import re
import struct
import zlib
from pathlib import Path

import pytest

from tfg.cli.main import main as tfg
from tfg.link.calib_record import decode_record, encode_record
from tfg.link.usb_ids import USB_PID, USB_VID

ROOT = Path(__file__).resolve().parents[3]


def _last_line(err: str) -> str:
    return err.strip().splitlines()[-1]


def test_calib_pull_then_push_round_trips_through_the_firmware(vg, tmp_path, capsys):
    pulled = tmp_path / "pulled.json"
    assert tfg(["calib", "pull", "--port", vg.link, "--out", str(pulled), "--unit", "u1"]) == 0
    doc = json.loads(pulled.read_text())
    assert doc["unit"] == "u1" and doc["calib_id"] == 0 and "default" in doc["note"]
    doc["calib_id"] = 4242
    doc["table"][-1]["force_N"] += 0.25
    mine = tmp_path / "u1.json"
    mine.write_text(json.dumps(doc))
    capsys.readouterr()
    assert tfg(["calib", "push", str(mine), "--port", vg.link, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["verified"] and out["calib_id"] == 4242
    assert tfg(["calib", "pull", "--port", vg.link]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["calib_id"] == 4242
    assert again["table"] == doc["table"]


def test_calib_push_refused_by_host_or_firmware_is_one_line_exit_2(vg, tmp_path, capsys):
    assert tfg(["calib", "pull", "--port", vg.link, "--out", str(tmp_path / "d.json")]) == 0
    doc = json.loads((tmp_path / "d.json").read_text())
    doc["table"][0]["force_N"] = 50.0  # the host's own check refuses this, nothing is sent
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    capsys.readouterr()
    assert tfg(["calib", "push", str(tmp_path / "bad.json"), "--port", vg.link]) == 2
    assert "bad.json" in _last_line(capsys.readouterr().err)
    doc = json.loads((tmp_path / "d.json").read_text())
    from tfg.calib.record import unit_id_for

    doc["unit"], doc["unit_id"], doc["calib_id"] = "ua", unit_id_for("ua"), 1
    (tmp_path / "a.json").write_text(json.dumps(doc))
    assert tfg(["calib", "push", str(tmp_path / "a.json"), "--port", vg.link]) == 0
    # Another unit's file, consistent in itself: the host passes it, the firmware says no.
    doc["unit"], doc["unit_id"], doc["calib_id"] = "ub", unit_id_for("ub"), 2
    (tmp_path / "b.json").write_text(json.dumps(doc))
    capsys.readouterr()
    assert tfg(["calib", "push", str(tmp_path / "b.json"), "--port", vg.link]) == 2
    line = _last_line(capsys.readouterr().err)
    assert "CAL_UNIT" in line and "b.json" in line


def test_the_record_tfg_encodes_is_the_one_the_firmware_stores():
    from hil_sim.grip_lockstep import GripFirmware

    doc = json.loads((ROOT / "calib/default_reference.json").read_text())
    rec = encode_record(doc)
    fw = GripFirmware()
    # Back to the built-in table first: a unit's own calibration (another test may have
    # stored one) is only ever replaced by one for the same unit, and this one is generic.
    assert fw.calib_erase() == 0
    assert fw.calib_put(rec) == 0  # the firmware's own checks accept tfg's layout
    assert fw.calib_get() == rec  # and it keeps it byte for byte
    assert decode_record(rec)["table"] == [
        {"pwm_counts": p["pwm_counts"], "force_N": round(p["force_N"] * 1000) / 1000}
        for p in doc["table"]
    ]


def test_devices_lists_only_our_usb_id_and_confirms_by_handshake(vg, monkeypatch, capsys):
    from serial.tools import list_ports, list_ports_common

    ours = list_ports_common.ListPortInfo(vg.link, skip_link_detection=True)
    ours.vid, ours.pid, ours.serial_number = USB_VID, USB_PID, "ABC"
    other = list_ports_common.ListPortInfo("/dev/null", skip_link_detection=True)
    other.vid, other.pid = 0x0403, 0x6014  # an FTDI adapter: not listed
    monkeypatch.setattr(list_ports, "comports", lambda: [ours, other])
    assert tfg(["devices", "--json"]) == 0
    found = json.loads(capsys.readouterr().out)
    assert [d["port"] for d in found] == [vg.link]
    assert found[0]["ok"] and found[0]["unit_serial"] == "TFG-SIM-0001"


def test_devices_with_none_plugged_in_says_so(monkeypatch, capsys):
    from serial.tools import list_ports

    monkeypatch.setattr(list_ports, "comports", lambda: [])
    assert tfg(["devices"]) == 1
    assert "no TF-Gripper found" in capsys.readouterr().out


def test_usb_ids_are_the_firmware_descriptor_values():
    h = (ROOT / "firmware/core/usb/usb_desc.h").read_text()
    vid = int(re.search(r"#define USB_DESC_VID (0x[0-9a-fA-F]+)u", h).group(1), 16)
    pid = int(re.search(r"#define USB_DESC_PID (0x[0-9a-fA-F]+)u", h).group(1), 16)
    assert (vid, pid) == (USB_VID, USB_PID)


def test_monitor_count_prints_that_many_json_samples_with_link_counters(vg, capsys):
    assert tfg(["monitor", "--port", vg.link, "--count", "14", "--json", "--rate", "20"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 14
    samples = [json.loads(x) for x in lines]
    assert all(s["grasp_state"] == "IDLE" and "width_mm" in s for s in samples)
    assert samples[-1]["link"]["rx_frames"] >= 2  # link_status arrives every 500 ms


def test_monitor_once_draws_the_screen(vg, capsys):
    assert tfg(["monitor", "--port", vg.link, "--once"]) == 0
    out = capsys.readouterr().out
    assert "TF-Gripper TFG-SIM-0001" in out and "force" in out and "servos" in out
    assert "\x1b[" not in out  # not a terminal: no escapes


def _bin_image(tmp_path: Path, size: int) -> Path:
    """A BIN of size bytes: vector table, zeros, and the build's length + CRC-32 trailer."""
    p = tmp_path / "fw.bin"
    body = struct.pack("<II", 0x20010000, 0x08000199) + bytes(size - 8 - 12)
    p.write_bytes(body + struct.pack("<III", 0x49474654, len(body), zlib.crc32(body)))
    return p


def test_flash_dry_run_prints_the_exact_command_per_tool(tmp_path, capsys):
    img = _bin_image(tmp_path, 4096)
    assert tfg(["flash", str(img), "--tool", "st-flash", "--dry-run"]) == 0
    assert capsys.readouterr().out.strip() == f"st-flash --reset write {img} 0x08000000"
    assert tfg(["flash", str(img), "--tool", "dfu-util", "--dry-run"]) == 0
    assert capsys.readouterr().out.strip() == f"dfu-util -a 0 -s 0x08000000:leave -D {img}"
    assert tfg(["flash", str(img), "--dry-run"]) == 0
    assert "program " + str(img) + " 0x08000000 verify reset exit" in capsys.readouterr().out


def test_flash_checks_hex_and_refuses_what_does_not_fit(tmp_path, capsys):
    hexf = tmp_path / "fw.hex"
    body = bytes([1, 2, 3, 4])
    rec = bytes([16, 0x00, 0x00, 0x00]) + body + struct.pack(
        "<III", 0x49474654, len(body), zlib.crc32(body)
    )
    lines = [
        ":020000040800F2",
        ":" + (rec + bytes([(-sum(rec)) & 0xFF])).hex().upper(),
        ":00000001FF",
    ]
    hexf.write_text("\n".join(lines) + "\n")
    assert tfg(["flash", str(hexf), "--tool", "st-flash", "--dry-run"]) == 0
    assert "--format ihex" in capsys.readouterr().out
    big = _bin_image(tmp_path, 300 * 1024)
    assert tfg(["flash", str(big), "--dry-run"]) == 2
    assert "do not fit the 256 KB flash budget" in _last_line(capsys.readouterr().err)
    junk = tmp_path / "junk.bin"
    junk.write_bytes(b"hello world, not firmware")
    assert tfg(["flash", str(junk), "--dry-run"]) == 2
    assert "vector table" in _last_line(capsys.readouterr().err)


def test_flash_with_a_missing_tool_is_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("PATH", str(tmp_path))
    assert tfg(["flash", str(_bin_image(tmp_path, 1024)), "--tool", "dfu-util"]) == 1
    assert "dfu-util not found on PATH" in _last_line(capsys.readouterr().err)


def test_flash_accepts_the_built_elf_when_there_is_one(capsys):
    elfs = sorted(ROOT.glob("build/*stm32*/ports/stm32f405/tfg_fw.elf"))
    if not elfs:
        pytest.skip("no STM32 build here")
    assert tfg(["flash", str(elfs[0]), "--dry-run"]) == 0
    assert "target/stm32f4x.cfg" in capsys.readouterr().out


def test_bench_link_says_the_telemetry_mix_fits(capsys):
    assert tfg(["bench", "link", "--seconds", "0.2", "--no-lockstep", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["mix"]["fits"] and r["mix"]["dropped"] == 0
    assert r["overhead"]["per_frame_B_payload_le_241"] == 15
    assert r["capacity_state"]["carried_Bps"] <= 19 * 64 * 1000
