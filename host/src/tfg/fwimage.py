# SPDX-License-Identifier: Apache-2.0
"""Firmware images as the flash will hold them, and their integrity trailer.

The build ends every STM32 image with 12 bytes (``firmware/core/image/image_check.h``):
the magic ``TFGI``, the length of everything before the trailer and the CRC-32 (IEEE, as
``zlib.crc32``) of those bytes, each little-endian. The board checks it at boot; ``tfg flash``
checks it before writing, and ``firmware/tools/image_stamp.py`` writes it. Only the standard
library is used: the build runs the stamp tool with the system Python.
"""

from __future__ import annotations

import struct
import zlib

FLASH_BASE = 0x08000000
"""Where the STM32F405 runs the image from (its internal flash)."""
FLASH_SIZE_B = 0x100000
"""The chip's flash (1 MB, RM0090 section 2.3)."""
ERASED = 0xFF
"""Value of erased flash: what lies in any gap an ELF or HEX image leaves unwritten."""
TRAILER = struct.Struct("<III")
"""magic, length of the bytes before the trailer (bytes), CRC-32 of those bytes."""
TRAILER_MAGIC = 0x49474654
"""``TFGI`` read little-endian."""


def trailer_for(body: bytes) -> bytes:
    """The 12 trailer bytes that certify body (the image up to the trailer)."""
    return TRAILER.pack(TRAILER_MAGIC, len(body), zlib.crc32(body))


def check_trailer(image: bytes) -> None:
    """Raise ValueError (one line) unless image ends with a trailer that matches it."""
    if len(image) < TRAILER.size:
        raise ValueError(f"truncated: {len(image)} bytes cannot hold the image trailer")
    magic, length_B, crc = TRAILER.unpack_from(image, len(image) - TRAILER.size)
    body = image[: len(image) - TRAILER.size]
    if magic != TRAILER_MAGIC:
        raise ValueError(
            "no integrity trailer at its end: truncated, or not stamped by the build "
            "(cmake --build build/stm32 runs firmware/tools/image_stamp.py)"
        )
    if length_B != len(body):
        raise ValueError(
            f"truncated or padded: the trailer certifies {length_B} bytes, the image has "
            f"{len(body)} before it"
        )
    actual = zlib.crc32(body)
    if actual != crc:
        raise ValueError(
            f"corrupted: CRC-32 of its {len(body)} bytes is 0x{actual:08X}, the trailer "
            f"says 0x{crc:08X} (copy or build it again)"
        )


def elf_segments(data: bytes) -> list[tuple[int, int, int]]:
    """(file offset, flash address, size in bytes) of each loaded segment of an ARM ELF32."""
    if data[4] != 1 or data[5] != 1:
        raise ValueError("not a 32-bit little-endian ELF (the STM32F405 image is ELF32 LSB)")
    (e_machine,) = struct.unpack_from("<H", data, 18)
    if e_machine != 40:
        raise ValueError(f"ELF for machine {e_machine}, not ARM (40): not a gripper image")
    (phoff,) = struct.unpack_from("<I", data, 28)
    phentsize, phnum = struct.unpack_from("<HH", data, 42)
    if phentsize < 32 or phoff + phnum * phentsize > len(data):
        raise ValueError(f"truncated: its program headers end past the file's {len(data)} bytes")
    segments = []
    for i in range(phnum):
        p_type, off, _vaddr, paddr, filesz = struct.unpack_from(
            "<IIIII", data, phoff + i * phentsize
        )
        if p_type != 1 or filesz == 0:  # only PT_LOAD bytes go into flash
            continue
        if off + filesz > len(data):
            # A cut-short download or copy: the tool would write whatever follows in memory.
            raise ValueError(
                f"truncated: segment {i} needs bytes up to {off + filesz}, the file has "
                f"{len(data)} (copy or build it again)"
            )
        if not FLASH_BASE <= paddr < FLASH_BASE + FLASH_SIZE_B:
            raise ValueError(f"loads at 0x{paddr:08X}, outside the flash at 0x{FLASH_BASE:08X}")
        segments.append((off, paddr, filesz))
    if not segments:
        raise ValueError("ELF has nothing to load")
    return segments


def elf_flash_image(data: bytes) -> tuple[bytes, int]:
    """(the bytes from the lowest loaded address to the highest, that address) of an ELF."""
    chunks = [(paddr, data[off : off + size]) for off, paddr, size in elf_segments(data)]
    return _assemble(chunks)


def hex_flash_image(text: str) -> tuple[bytes, int]:
    """(the bytes from the lowest written address to the highest, that address) of a HEX."""
    upper, ended, chunks = 0, False, []
    for n, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line:
            continue
        try:
            raw = bytes.fromhex(line[1:]) if line[0] == ":" else b""
        except ValueError:
            raw = b""
        if len(raw) < 5 or len(raw) != raw[0] + 5 or sum(raw) & 0xFF:
            raise ValueError(f"line {n} is not a valid Intel HEX record")
        count, addr, rtype = raw[0], (raw[1] << 8) | raw[2], raw[3]
        if rtype == 0 and count:
            chunks.append((upper + addr, raw[4 : 4 + count]))
        elif rtype == 4:
            upper = ((raw[4] << 8) | raw[5]) << 16
        elif rtype == 1:
            ended = True
            break
    if not chunks:
        raise ValueError("HEX file has no data records")
    if not ended:
        raise ValueError("truncated: no end-of-file record (copy or build it again)")
    return _assemble(chunks)


def _assemble(chunks: list[tuple[int, bytes]]) -> tuple[bytes, int]:
    """Lay (address, bytes) chunks out as flash: gaps read as erased flash."""
    low = min(a for a, _ in chunks)
    high = max(a + len(b) for a, b in chunks)
    if high - low > FLASH_SIZE_B:
        raise ValueError(f"spans {high - low} bytes, more than the {FLASH_SIZE_B} of flash")
    image = bytearray([ERASED]) * (high - low)
    for addr, part in chunks:
        image[addr - low : addr - low + len(part)] = part
    return bytes(image), low
