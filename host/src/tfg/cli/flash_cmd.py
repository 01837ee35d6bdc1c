# SPDX-License-Identifier: Apache-2.0
"""``tfg flash IMAGE``: check a firmware image (ELF, BIN or Intel HEX; its size against the
flash budget, its integrity trailer's length and CRC-32), then run openocd, st-flash or
dfu-util to write it (``--dry-run`` prints the command instead). With ``--port`` and
dfu-util, the running firmware is first asked to restart into its ROM bootloader."""

from __future__ import annotations

import argparse
import shlex
import shutil
import struct
import subprocess
from dataclasses import dataclass
from pathlib import Path

from tfg import fwimage

FLASH_BASE = fwimage.FLASH_BASE
"""Where the STM32F405 runs the image from (its internal flash)."""
FLASH_BUDGET_B = 256 * 1024
"""Flash the image may use: TFG_FLASH_BUDGET_KB of firmware/ports/stm32f405/CMakeLists.txt."""
TOOLS = ("openocd", "st-flash", "dfu-util")
INSTALL = {
    "openocd": "apt install openocd",
    "st-flash": "apt install stlink-tools",
    "dfu-util": "apt install dfu-util",
}


@dataclass(frozen=True)
class Image:
    """A checked firmware image."""

    path: Path
    kind: str  # "elf", "bin" or "hex"
    size_B: int  # bytes that go into flash
    base: int  # lowest flash address written


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "flash",
        help="write a firmware image to the gripper (openocd / st-flash / dfu-util)",
        description="Check IMAGE (ELF, BIN or HEX; it must fit the flash budget, start at "
        f"0x{FLASH_BASE:08X} and end with the build's length + CRC-32 trailer), then write "
        "it with the chosen tool.",
    )
    p.add_argument("image", help="tfg_fw.elf, tfg_fw.bin or tfg_fw.hex (build/stm32/ports/...)")
    p.add_argument(
        "--tool",
        choices=TOOLS,
        default="openocd",
        help="openocd (ST-LINK, default), st-flash (ST-LINK), dfu-util (USB DFU)",
    )
    p.add_argument(
        "--port",
        default=None,
        help="with dfu-util: ask the firmware on this port to enter its bootloader",
    )
    p.add_argument("--dry-run", action="store_true", help="print the command, do not run it")
    p.set_defaults(run=_run)


def _check_vector_table(data: bytes) -> None:
    """Refuse a BIN that does not start with an STM32F405 vector table."""
    if len(data) < 8:
        raise ValueError("too short to hold a vector table")
    sp, reset = struct.unpack_from("<II", data, 0)
    in_flash = FLASH_BASE <= reset < FLASH_BASE + fwimage.FLASH_SIZE_B
    if not 0x20000000 <= sp <= 0x20020000 or not in_flash:
        raise ValueError(
            f"does not start with an STM32F405 vector table (SP "
            f"0x{sp:08X}, reset 0x{reset:08X})"
        )
    if not reset & 1 or reset - FLASH_BASE >= len(data):
        # Thumb code runs from odd addresses; the reset handler lies inside the image.
        raise ValueError(
            f"truncated or damaged: reset vector 0x{reset:08X} is not Thumb code "
            f"inside its {len(data)} bytes"
        )


def check_image(path: str | Path) -> Image:
    """Read and check an image; ValueError (one line) if it is not one we can flash."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file (build it: cmake --build build/stm32)")
    data = path.read_bytes()
    suffix = path.suffix.lower()
    try:
        if data[:4] == b"\x7fELF":
            kind, (flash, base) = "elf", fwimage.elf_flash_image(data)
        elif suffix == ".hex" or data[:1] == b":":
            kind, (flash, base) = "hex", fwimage.hex_flash_image(data.decode("ascii"))
        elif suffix == ".bin":
            _check_vector_table(data)
            kind, flash, base = "bin", data, FLASH_BASE
        else:
            raise ValueError("not an ELF, a .bin or an Intel .hex image")
        size = len(flash)
        if size <= FLASH_BUDGET_B and base == FLASH_BASE:
            fwimage.check_trailer(flash)
    except (struct.error, IndexError, UnicodeDecodeError):
        raise ValueError(f"{path}: truncated or damaged image") from None
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    if size > FLASH_BUDGET_B:
        raise ValueError(
            f"{path}: {size} bytes do not fit the {FLASH_BUDGET_B // 1024} KB flash budget"
        )
    if base != FLASH_BASE:
        raise ValueError(
            f"{path}: starts at 0x{base:08X}, the firmware runs from 0x{FLASH_BASE:08X}"
        )
    return Image(path, kind, size, base)


def flash_command(img: Image, tool: str) -> list[str]:
    """The exact command line that writes img with tool."""
    p = str(img.path)
    if tool == "openocd":
        where = "" if img.kind != "bin" else f" 0x{FLASH_BASE:08X}"
        return [
            "openocd",
            "-f",
            "interface/stlink.cfg",
            "-f",
            "target/stm32f4x.cfg",
            "-c",
            f"program {p}{where} verify reset exit",
        ]
    if tool == "st-flash":
        if img.kind == "elf":
            raise ValueError(
                "st-flash writes .bin or .hex, not ELF: use "
                f"{img.path.with_suffix('.bin')} or --tool openocd"
            )
        if img.kind == "hex":
            return ["st-flash", "--reset", "--format", "ihex", "write", p]
        return ["st-flash", "--reset", "write", p, f"0x{FLASH_BASE:08X}"]
    if img.kind != "bin":
        raise ValueError(
            f"dfu-util writes .bin images, not {img.kind.upper()}: use "
            f"{img.path.with_suffix('.bin')}"
        )
    return ["dfu-util", "-a", "0", "-s", f"0x{FLASH_BASE:08X}:leave", "-D", p]


def _enter_bootloader(port: str) -> None:
    from tfg.cli import device_cmd
    from tfg.gripper import CommandRefused

    with device_cmd._session(port) as g:
        try:
            g.reboot(bootloader=True)
        except CommandRefused as exc:
            raise RuntimeError(f"{port}: {exc}") from None


def _run(args: argparse.Namespace) -> int:
    img = check_image(args.image)
    cmd = flash_command(img, args.tool)
    if args.port is not None and args.tool != "dfu-util":
        raise ValueError("--port is for --tool dfu-util (ST-LINK tools do not need the link)")
    if args.dry_run:
        if args.port:
            print(f"# first: bootloader command to the firmware on {args.port}")
        print(shlex.join(cmd))
        return 0
    if shutil.which(cmd[0]) is None:
        raise RuntimeError(
            f"{cmd[0]} not found on PATH: install it ({INSTALL[cmd[0]]}) or pick another --tool"
        )
    print(
        f"{img.path}: {img.kind.upper()}, {img.size_B} bytes of "
        f"{FLASH_BUDGET_B // 1024} KB; running: {shlex.join(cmd)}"
    )
    if args.port:
        _enter_bootloader(args.port)
    done = subprocess.run(cmd, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"{cmd[0]} failed (exit {done.returncode}): see its output above")
    return 0
