#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Write the integrity trailer into a linked STM32 ELF, in place (a post-build step).

The linker script puts the 12-byte ``.image_trailer`` section last in flash, holding the
magic and zeros. This fills in the length of the flash bytes before it and their CRC-32
(``tfg.fwimage`` defines the format, shared with ``tfg flash``), so the .bin and .hex that
objcopy makes afterwards carry it too. The flash bytes must be contiguous: a gap would be
erased flash (0xFF) on the board but zeros in the .bin, and the two would disagree.

    image_stamp.py --elf build/stm32/ports/stm32f405/tfg_fw.elf
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "host" / "src"))

from tfg import fwimage  # noqa: E402  (the standard-library module beside tfg's CLI)


def stamp(elf: bytes) -> bytes:
    """The ELF with its trailer filled in; ValueError (one line) when it cannot be."""
    segments = sorted(fwimage.elf_segments(elf), key=lambda s: s[1])
    for (_, a, n), (_, b, _) in zip(segments, segments[1:], strict=False):
        if a + n != b:
            raise ValueError(f"flash gap between 0x{a + n:08X} and 0x{b:08X}: close it")
    flash, _base = fwimage.elf_flash_image(elf)
    end_off, end_addr, end_size = segments[-1]
    trailer_off = end_off + end_size - fwimage.TRAILER.size
    (magic, _, _) = fwimage.TRAILER.unpack_from(elf, trailer_off)
    if end_size < fwimage.TRAILER.size or magic != fwimage.TRAILER_MAGIC:
        raise ValueError(
            f"the last flash bytes (at 0x{end_addr + end_size - fwimage.TRAILER.size:08X}) "
            "are not the .image_trailer placeholder: is image_trailer.c linked in last?"
        )
    body = flash[: len(flash) - fwimage.TRAILER.size]
    out = bytearray(elf)
    out[trailer_off : trailer_off + fwimage.TRAILER.size] = fwimage.trailer_for(body)
    return bytes(out)


def main(argv: list[str] | None = None) -> int:
    """Stamp the ELF named by --elf; exit 2 with one line when it cannot be stamped."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--elf", required=True, type=Path)
    args = ap.parse_args(argv)
    try:
        stamped = stamp(args.elf.read_bytes())
    except (OSError, ValueError) as exc:
        print(f"image_stamp: {args.elf}: {exc}", file=sys.stderr)
        return 2
    args.elf.write_bytes(stamped)
    flash, _ = fwimage.elf_flash_image(stamped)
    print(f"image_stamp: {args.elf.name}: {len(flash)} bytes, CRC-32 trailer written")
    return 0


if __name__ == "__main__":
    sys.exit(main())
