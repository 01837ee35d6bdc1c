#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Boot a firmware ELF in QEMU's netduinoplus2 (STM32F405) and look for text.

Two output channels are watched: semihosting (QEMU's stdout/stderr) and the
debug console USART2 (second -serial, captured to a file). USART1, the servo
bus, goes to a file too; its size is reported. Every --expect regex must show
up on every channel named by --channels, and no --reject regex anywhere
(a fault line, say). Without --expect-exit QEMU is killed
as soon as everything was seen; with it, the firmware must also end the run
itself (semihosting SYS_EXIT) and QEMU's exit status must be 0. Gives up after
--timeout seconds. Exit status: 0 pass, 1 fail, 77 QEMU not installed (skip).
"""

import argparse
import pathlib
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import threading
import time

SKIP = 77
FLASH_BASE = 0x08000000


def corrupted_copy(elf: str, flash_offset: int, out: pathlib.Path) -> pathlib.Path:
    """A copy of elf with one bit flipped in the byte flash_offset bytes into its image."""
    data = bytearray(pathlib.Path(elf).read_bytes())
    (phoff,) = struct.unpack_from("<I", data, 28)
    phentsize, phnum = struct.unpack_from("<HH", data, 42)
    for i in range(phnum):
        p_type, off, _vaddr, paddr, filesz = struct.unpack_from("<IIIII", data,
                                                                phoff + i * phentsize)
        if p_type == 1 and paddr <= FLASH_BASE + flash_offset < paddr + filesz:
            data[off + FLASH_BASE + flash_offset - paddr] ^= 0x01
            out.write_bytes(bytes(data))
            return out
    raise SystemExit(f"qemu_smoke: flash offset {flash_offset} lies in no loaded segment of {elf}")


def build_command(qemu: str, elf: str, usart1: pathlib.Path, usart2: pathlib.Path,
                  semihosting: bool, icount: bool) -> list[str]:
    """QEMU command line: no display, no monitor, semihosting (if on) to our stdout."""
    cmd = [qemu, "-M", "netduinoplus2", "-nographic", "-monitor", "none"]
    if icount:
        # 1 ns of virtual time per instruction, no real-time catch-up while
        # idle: the same image gives the same run, byte for byte.
        cmd += ["-icount", "shift=0,sleep=off"]
    if semihosting:
        cmd += ["-semihosting-config", "enable=on,target=native"]
    return cmd + [
        "-serial", f"file:{usart1}",   # USART1: Dynamixel bus
        "-serial", f"file:{usart2}",   # USART2: debug console
        "-kernel", elf,
    ]


def read_text(path: pathlib.Path) -> str:
    try:
        return path.read_bytes().decode("utf-8", "replace")
    except FileNotFoundError:
        return ""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--elf", required=True)
    ap.add_argument("--expect", action="append", required=True, help="regex (repeatable)")
    ap.add_argument("--reject", action="append", default=[],
                    help="regex that must not appear on any channel (repeatable)")
    ap.add_argument("--channels", default="semihost,usart2",
                    help="comma list of semihost, usart2: where each regex must appear")
    ap.add_argument("--expect-exit", action="store_true",
                    help="require QEMU to exit by itself with status 0")
    ap.add_argument("--no-semihosting", action="store_true",
                    help="leave semihosting off, as on a board without a debugger")
    ap.add_argument("--icount", action="store_true", help="deterministic virtual time")
    ap.add_argument("--timeout", type=float, default=10.0, help="seconds")
    ap.add_argument("--corrupt-at", type=int, default=None,
                    help="boot a copy with one bit flipped this many bytes into the flash image")
    args = ap.parse_args()

    qemu = shutil.which(args.qemu)
    if qemu is None:
        print(f"qemu_smoke: {args.qemu} not found: skipped")
        return SKIP
    channels = [c for c in args.channels.split(",") if c]
    patterns = [re.compile(p) for p in args.expect]
    rejects = [re.compile(p) for p in args.reject]

    with tempfile.TemporaryDirectory(prefix="tfg_qemu_") as tmp:
        usart1 = pathlib.Path(tmp) / "usart1.bin"
        usart2 = pathlib.Path(tmp) / "usart2.txt"
        elf = args.elf
        if args.corrupt_at is not None:
            elf = str(corrupted_copy(args.elf, args.corrupt_at, pathlib.Path(tmp) / "bad.elf"))
        cmd = build_command(qemu, elf, usart1, usart2, not args.no_semihosting,
                            args.icount)
        print("qemu_smoke: " + " ".join(cmd))
        proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT)
        chunks: list[bytes] = []
        reader = threading.Thread(target=lambda: chunks.extend(iter(lambda: proc.stdout.read1(4096), b"")),
                                  daemon=True)
        reader.start()

        def texts() -> dict[str, str]:
            return {"semihost": b"".join(chunks).decode("utf-8", "replace"),
                    "usart2": read_text(usart2)}

        def all_seen() -> bool:
            t = texts()
            return all(p.search(t[c]) for p in patterns for c in channels)

        deadline = time.monotonic() + args.timeout
        exited = None
        while time.monotonic() < deadline:
            exited = proc.poll()
            if exited is not None:
                break
            if not args.expect_exit and all_seen():
                break
            time.sleep(0.05)
        killed = proc.poll() is None
        if killed:
            proc.kill()
        proc.wait()
        reader.join(timeout=2)
        seen = all_seen()
        t = texts()
        bus_bytes = len(usart1.read_bytes()) if usart1.exists() else 0

    for name in ("semihost", "usart2"):
        print(f"--- {name} ---")
        print(t[name].rstrip())
    print(f"--- usart1 (bus): {bus_bytes} bytes sent ---")

    problems = []
    for p in patterns:
        for c in channels:
            if not p.search(t[c]):
                problems.append(f"/{p.pattern}/ not seen on {c}")
    for p in rejects:
        for c in ("semihost", "usart2"):
            if p.search(t[c]):
                problems.append(f"/{p.pattern}/ seen on {c}")
    if args.expect_exit:
        if killed:
            problems.append(f"QEMU did not exit within {args.timeout:g} s")
        elif exited != 0:
            problems.append(f"QEMU exit status {exited} (firmware reported failure)")
    elif not seen and not killed:
        problems.append(f"QEMU exited early with status {exited}")
    if problems:
        for msg in problems:
            print("qemu_smoke: FAIL: " + msg)
        return 1
    print("qemu_smoke: PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
