# SPDX-License-Identifier: Apache-2.0
"""The bit rate a client set on a pseudo-terminal, read and written from our end.

The two ends of a pty share one set of line settings, so whatever speed a client sets on
the slave (pyserial, DynamixelSDK, ``stty``) reads back on the master. Linux keeps the
speed in bit/s in ``struct termios2`` (``TCGETS2``/``TCSETS2``, also for rates that have no
``B`` constant, such as the XL430's 4.5 Mbit/s); elsewhere the ``termios`` constants are
used, and a rate without one reads as 0.
"""

from __future__ import annotations

import fcntl
import struct
import sys
import termios

# struct termios2 (asm-generic/termbits.h): 4 flag words, c_line, c_cc[19], c_ispeed,
# c_ospeed. The ioctl numbers and BOTHER are those of x86 and ARM Linux.
_TERMIOS2 = struct.Struct("=IIIIB19sII")
_TCGETS2 = 0x802C542A
_TCSETS2 = 0x402C542B
_BOTHER = 0o010000
_CBAUD = 0o010017
_LINUX = sys.platform.startswith("linux")

_TERMIOS_BPS = {getattr(termios, name): int(name[1:]) for name in dir(termios)
                if name[:1] == "B" and name[1:].isdigit()}
"""termios speed constant -> bit/s, for every rate this platform's termios names."""


def line_bps(fd: int) -> int:
    """The output speed set on the tty behind fd (bit/s; 0 when it cannot be told)."""
    if _LINUX:
        raw = fcntl.ioctl(fd, _TCGETS2, bytes(_TERMIOS2.size))
        return _TERMIOS2.unpack(raw)[-1]
    return _TERMIOS_BPS.get(termios.tcgetattr(fd)[5], 0)


def set_line_bps(fd: int, bps: int) -> None:
    """Set the tty behind fd to bps in both directions; ValueError if it cannot be."""
    speed = next((k for k, v in _TERMIOS_BPS.items() if v == bps), None)
    if speed is None and _LINUX:  # a rate without a B constant: BOTHER and the number
        fields = list(_TERMIOS2.unpack(fcntl.ioctl(fd, _TCGETS2, bytes(_TERMIOS2.size))))
        fields[2] = (fields[2] & ~_CBAUD) | _BOTHER
        fields[-2] = fields[-1] = bps
        fcntl.ioctl(fd, _TCSETS2, _TERMIOS2.pack(*fields))
        return
    if speed is None:
        raise ValueError(f"{bps} bit/s has no termios speed on this platform")
    attrs = termios.tcgetattr(fd)
    attrs[4] = attrs[5] = speed
    termios.tcsetattr(fd, termios.TCSANOW, attrs)
