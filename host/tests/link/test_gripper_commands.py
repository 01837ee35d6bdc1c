# SPDX-License-Identifier: Apache-2.0
"""The newer link commands against the real firmware in lockstep (libtfg_fw, `make build`):
calibration read/write, reboot/bootloader, move_to, clear_faults, the handshake's identity."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tfg.gripper import CommandRefused
from tfg.link.calib_record import RECORD_BYTES, decode_record, encode_record
from tfg.link.messages import Err

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture
def g(gripper):
    return gripper


def _model_hash_from_header() -> int:
    text = (ROOT / "models/force_net/force_net_model.h").read_text()
    return int(re.search(r"FORCE_NET_MODEL_HASH_U32 (0x[0-9a-fA-F]+)u", text).group(1), 16)


def test_handshake_names_the_linked_model_and_the_host_serial(g):
    from tfg.link.messages import Capability

    assert g.info.model_hash == _model_hash_from_header()
    assert g.info.unit_serial == "TFG-SIM-0001"
    caps = Capability(g.info.capabilities)
    assert Capability.FORCE_NET in caps and Capability.BOOTLOADER in caps
    assert Capability.USB not in caps and Capability.UART_LINK not in caps  # the simulator


def test_calib_get_reads_the_default_record_as_calib_0(g):
    rec, calib_id = g.calib_get()
    assert calib_id == 0  # the datasheet default: nothing stored
    assert len(rec) == RECORD_BYTES
    doc = decode_record(rec)
    assert len(doc["table"]) >= 2


def _doc_from_default(g, calib_id: int) -> dict:
    doc = decode_record(g.calib_get()[0])
    doc["calib_id"] = calib_id
    doc["table"][-1]["force_N"] += 0.5  # a different table than the default
    return doc


def test_python_record_encoder_matches_the_firmware_byte_for_byte(g):
    doc = _doc_from_default(g, 1234)
    rec = encode_record(doc)
    g.calib_put(rec, 1234)
    back, back_id = g.calib_get()  # force_calib_encode of what the firmware now uses
    assert back_id == 1234
    assert back == rec
    assert g.connect().calib_id == 1234  # and the handshake reports it


def test_calib_put_whose_commit_names_another_calib_id_is_refused(g):
    rec = encode_record(_doc_from_default(g, 77))
    with pytest.raises(CommandRefused) as exc:
        g.calib_put(rec, 78)
    assert exc.value.err == Err.CAL_STAGE_ID
    assert g.calib_get()[1] == 0  # nothing changed


def test_calib_put_of_a_non_monotone_table_is_refused_with_the_firmware_reason(g):
    doc = _doc_from_default(g, 5)
    doc["table"][1]["force_N"] = doc["table"][0]["force_N"] - 0.1
    with pytest.raises(CommandRefused) as exc:
        g.calib_put(encode_record(doc), 5)
    assert exc.value.err == Err.CAL_NOT_MONOTONE
    assert "\n" not in str(exc.value)


def test_move_to_is_refused_in_force_mode_with_a_readable_reason(g):
    with pytest.raises(CommandRefused) as exc:
        g.move_to(40.0)
    assert exc.value.err == Err.GRASP_MODE
    assert "FORCE mode" in str(exc.value)


def test_clear_faults_with_no_fault_present_is_accepted_and_changes_nothing(g):
    before = g.state()
    assert before.fault_flags == 0
    g.clear_faults()  # a refusal raises CommandRefused
    g.wait(0.05)
    after = g.state()
    assert after.fault_flags == 0
    assert after.grasp_state == before.grasp_state
    # The device applied it: its last applied command is this one, not an earlier one.
    assert after.last_cmd_seq != before.last_cmd_seq


def test_reboot_opens_the_grip_then_asks_the_port_to_restart(rig, g):
    from hil_sim.link_lockstep import RESTART_BOOTLOADER, RESTART_FIRMWARE

    rig.spring_object(88000, 3000.0)
    g.grasp(5.0)
    g.wait(1.0)
    assert g.state().grasp_state in ("CONTACT", "HOLDING", "SLIP")  # squeezing
    port = g.t.port
    g.reboot()
    assert port.restart_request == 0  # not before the grip has let go
    g.wait(2.5)
    assert port.restart_request == RESTART_FIRMWARE
    assert g.state().grasp_state not in ("HOLDING", "SLIP", "CONTACT")
    g.reboot(bootloader=True)
    g.wait(2.5)
    assert port.restart_request == RESTART_BOOTLOADER


def test_binary_unit_id_is_shown_as_hex_and_ascii_serials_as_text():
    from tfg.gripper import _serial_text

    uid = bytes([0x32, 0x00, 0x1F, 0x00, 0x0B, 0x47, 0x33, 0x30, 0x36, 0x35, 0x38, 0x31])
    assert _serial_text(uid) == "32001F000B47333036353831"
    assert _serial_text(b"TFG-SIM-0001") == "TFG-SIM-0001"


def test_a_calibration_drive_is_reported_as_calibrating_not_idle(g):
    # The grasp state machine was CALIBRATING all along; the link's enum did not carry it,
    # so telemetry said IDLE while the host drove the motors.
    assert g.state().grasp_state == "IDLE"
    g.calib_drive(20, 20)
    g.wait(0.05)
    assert g.state().grasp_state == "CALIBRATING"
    g.stop()
    g.wait(0.05)
    assert g.state().grasp_state != "CALIBRATING"
