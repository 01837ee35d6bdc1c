# SPDX-License-Identifier: Apache-2.0
"""`tfg flash` refuses an image cut short or corrupted, in every format: every ELF segment it
would load lies inside the file, a HEX file ends with its end record, a BIN's reset vector
points into the image, and the flash bytes end with the build's trailer (magic, length,
CRC-32) that matches them. The trailer here is made with zlib, not with tfg's own code."""

from __future__ import annotations

import struct
import subprocess
import sys
import zlib
from pathlib import Path

import pytest

from tfg.cli.main import main as tfg

ROOT = Path(__file__).resolve().parents[3]
FLASH = 0x08000000
CODE_B = 60 * 1024
MAGIC = 0x49474654


def _body(code_B: int = CODE_B) -> bytes:
    """Flash bytes before the trailer: a vector table, then varied code-like bytes."""
    vectors = struct.pack("<II", 0x20010000, FLASH | 0x199)
    return vectors + bytes((i * 7 + 3) & 0xFF for i in range(code_B - len(vectors)))


def _stamped(body: bytes) -> bytes:
    return body + struct.pack("<III", MAGIC, len(body), zlib.crc32(body))


def _elf(flash: bytes) -> bytes:
    """A minimal ARM ELF32 image: one PT_LOAD holding flash at the flash base."""
    ident = b"\x7fELF" + bytes([1, 1, 1]) + bytes(9)
    header = ident + struct.pack("<HHIIIIIHHHHHH", 2, 40, 1, FLASH | 1, 52, 0, 0, 52, 32, 1,
                                 40, 0, 0)
    seg_off = 52 + 32
    phdr = struct.pack("<IIIIIIII", 1, seg_off, FLASH, FLASH, len(flash), len(flash), 5, 4)
    return header + phdr + flash


def _hex(flash: bytes) -> str:
    """Intel HEX of flash at the flash base, 16 bytes a record, with its end record."""
    lines = [":020000040800F2"]
    for at in range(0, len(flash), 16):
        part = flash[at : at + 16]
        rec = bytes([len(part), at >> 8 & 0xFF, at & 0xFF, 0]) + part
        lines.append(":" + (rec + bytes([(-sum(rec)) & 0xFF])).hex().upper())
    return "\n".join(lines + [":00000001FF"]) + "\n"


def _write(tmp_path: Path, kind: str, flash: bytes) -> Path:
    img = tmp_path / f"fw.{kind}"
    if kind == "elf":
        img.write_bytes(_elf(flash))
    elif kind == "hex":
        img.write_text(_hex(flash))
    else:
        img.write_bytes(flash)
    return img


def _refusal(capsys) -> str:
    """The one stderr line of a refused image (nothing on stdout: no command printed)."""
    cap = capsys.readouterr()
    assert cap.out == ""
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


KINDS = ["elf", "bin", "hex"]


@pytest.mark.parametrize("kind", KINDS)
def test_a_stamped_image_passes(tmp_path: Path, capsys, kind: str):
    img = _write(tmp_path, kind, _stamped(_body(8 * 1024)))
    assert tfg(["flash", str(img), "--tool", "st-flash" if kind != "elf" else "openocd",
                "--dry-run"]) == 0
    assert str(img) in capsys.readouterr().out


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("at", [0x200, 5000, 8 * 1024 - 1])
def test_a_flipped_byte_is_refused(tmp_path: Path, capsys, kind: str, at: int):
    flash = bytearray(_stamped(_body(8 * 1024)))
    flash[at] ^= 0x04
    img = _write(tmp_path, kind, bytes(flash))
    assert tfg(["flash", str(img), "--dry-run"]) == 2
    line = _refusal(capsys)
    assert "corrupted: CRC-32" in line and "fw." + kind in line, line


@pytest.mark.parametrize("kind", KINDS)
def test_a_flipped_trailer_crc_is_refused(tmp_path: Path, capsys, kind: str):
    flash = bytearray(_stamped(_body(8 * 1024)))
    flash[-1] ^= 0x80
    assert tfg(["flash", str(_write(tmp_path, kind, bytes(flash))), "--dry-run"]) == 2
    assert "corrupted" in _refusal(capsys)


@pytest.mark.parametrize("kind", ["bin", "hex"])
@pytest.mark.parametrize("cut_B", [1, 12, 100, 4 * 1024])
def test_an_image_cut_short_is_refused(tmp_path: Path, capsys, kind: str, cut_B: int):
    """A BIN cut anywhere, or a HEX missing records but keeping its end: no trailer at the end."""
    flash = _stamped(_body(8 * 1024))[:-cut_B]
    assert tfg(["flash", str(_write(tmp_path, kind, flash)), "--dry-run"]) == 2
    assert "no integrity trailer" in _refusal(capsys)


def test_a_bin_padded_after_its_trailer_is_refused(tmp_path: Path, capsys):
    flash = _stamped(_body(8 * 1024))
    padded = flash[:-12] + bytes(16) + flash[-12:]  # same trailer, 16 bytes more before it
    assert tfg(["flash", str(_write(tmp_path, "bin", padded)), "--dry-run"]) == 2
    assert "truncated or padded" in _refusal(capsys)


@pytest.mark.parametrize("kind", KINDS)
def test_an_unstamped_image_is_refused(tmp_path: Path, capsys, kind: str):
    assert tfg(["flash", str(_write(tmp_path, kind, _body(8 * 1024))), "--dry-run"]) == 2
    assert "not stamped by the build" in _refusal(capsys)


@pytest.mark.parametrize("keep_B", [3 * 1024, 50 * 1024, 60])
def test_a_truncated_elf_is_one_line_exit_2(tmp_path: Path, capsys, keep_B: int):
    img = tmp_path / "fw.elf"
    img.write_bytes(_elf(_stamped(_body()))[:keep_B])
    assert tfg(["flash", str(img), "--dry-run"]) == 2
    line = _refusal(capsys)
    assert "truncated" in line and "fw.elf" in line, line


def test_a_hex_without_its_end_record_is_refused(tmp_path: Path, capsys):
    text = _hex(_stamped(_body(64))).replace(":00000001FF\n", "")
    hexf = tmp_path / "fw.hex"
    hexf.write_text(text)
    assert tfg(["flash", str(hexf), "--tool", "st-flash", "--dry-run"]) == 2
    assert "no end-of-file record" in _refusal(capsys)


def test_a_bin_whose_reset_vector_lies_past_its_end_is_refused(tmp_path: Path, capsys):
    img = tmp_path / "fw.bin"
    img.write_bytes(_stamped(struct.pack("<II", 0x20010000, FLASH | 0x8001) + bytes(3 * 1024)))
    assert tfg(["flash", str(img), "--tool", "st-flash", "--dry-run"]) == 2
    assert "reset vector" in _refusal(capsys)


def test_the_stamp_tool_fills_the_placeholder_and_flash_accepts_the_result(tmp_path: Path,
                                                                           capsys):
    """firmware/tools/image_stamp.py on an ELF ending with the linker's placeholder."""
    placeholder = struct.pack("<III", MAGIC, 0, 0)
    img = tmp_path / "fw.elf"
    img.write_bytes(_elf(_body(4 * 1024) + placeholder))
    assert tfg(["flash", str(img), "--dry-run"]) == 2  # the placeholder certifies nothing
    assert "truncated or padded" in _refusal(capsys)
    tool = ROOT / "firmware" / "tools" / "image_stamp.py"
    done = subprocess.run([sys.executable, str(tool), "--elf", str(img)], capture_output=True,
                          text=True, check=False)
    assert done.returncode == 0, done.stderr
    body = _body(4 * 1024)
    assert img.read_bytes()[-12:] == struct.pack("<III", MAGIC, len(body), zlib.crc32(body))
    assert tfg(["flash", str(img), "--dry-run"]) == 0


def test_the_stamp_tool_refuses_an_elf_without_the_placeholder(tmp_path: Path):
    img = tmp_path / "fw.elf"
    img.write_bytes(_elf(_body(4 * 1024)))
    tool = ROOT / "firmware" / "tools" / "image_stamp.py"
    done = subprocess.run([sys.executable, str(tool), "--elf", str(img)], capture_output=True,
                          text=True, check=False)
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and "placeholder" in done.stderr


@pytest.mark.parametrize("suffix", ["elf", "bin", "hex"])
def test_the_built_images_carry_a_trailer_that_matches(suffix: str, capsys):
    found = sorted(ROOT.glob(f"build/*stm32*/ports/stm32f405/tfg_fw.{suffix}"))
    if not found:
        pytest.skip("no STM32 build here")
    tool = "openocd" if suffix == "elf" else "st-flash"
    assert tfg(["flash", str(found[0]), "--tool", tool, "--dry-run"]) == 0
    capsys.readouterr()
