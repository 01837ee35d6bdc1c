# SPDX-License-Identifier: Apache-2.0
"""Byte image of the XL430 control table, laid out from the generated
``control_table`` module, with register lookup and indirect-address mapping.

No protocol rules live here (access, ranges, torque lock): see ``servo.py``.
"""

from __future__ import annotations

import re
import struct

from tfg.dxl import control_table as ct
from tfg.dxl.control_table import Register

#: Bytes in the image: one past the last register.
TABLE_SIZE = max(r.addr + r.size for r in ct.REGISTERS)

_INDIRECT = re.compile(r"INDIRECT_(ADDRESS|DATA)_(\d+)$")


def _indirect_pairs() -> dict[int, Register]:
    """Indirect Data byte address -> the Indirect Address register that points it."""
    addrs: dict[int, Register] = {}
    datas: dict[int, Register] = {}
    for r in ct.REGISTERS:
        m = _INDIRECT.match(r.name)
        if m:
            (addrs if m.group(1) == "ADDRESS" else datas)[int(m.group(2))] = r
    return {datas[n].addr: addrs[n] for n in datas if n in addrs}


def _unpacker(reg: Register):
    """unpack_from for the register's width and sign, little-endian as on the wire."""
    code = {1: "b", 2: "h", 4: "i"}[reg.size]
    return struct.Struct("<" + (code if reg.signed else code.upper())).unpack_from


# Every physics step and every status reads registers: a compiled struct per register is
# about twice as fast as slicing the bytes and converting them.
_UNPACK = {r: _unpacker(r) for r in ct.REGISTERS}
_BY_NAME = {r.name: (_UNPACK[r], r.addr) for r in ct.REGISTERS}


class ControlTable:
    """Register storage: raw little-endian bytes plus typed access by register."""

    #: Register covering each byte address, or None for a gap.
    reg_at: tuple[Register | None, ...]
    #: Indirect Data byte address -> its Indirect Address register.
    indirect_pointer: dict[int, Register]

    reg_at = tuple(
        next((r for r in ct.REGISTERS if r.addr <= a < r.addr + r.size), None)
        for a in range(TABLE_SIZE)
    )
    indirect_pointer = _indirect_pairs()

    def __init__(self) -> None:
        self.mem = bytearray(TABLE_SIZE)
        self.load_defaults("EEPROM")
        self.load_defaults("RAM")

    # -- typed access (no checks) ---------------------------------------------
    def get(self, reg: Register) -> int:
        return _UNPACK[reg](self.mem, reg.addr)[0]

    def set(self, reg: Register, value: int) -> None:
        """Store ``value`` (wrapped to the register's width)."""
        mask = (1 << (8 * reg.size)) - 1
        self.mem[reg.addr:reg.addr + reg.size] = (value & mask).to_bytes(reg.size, "little")

    def __getitem__(self, name: str) -> int:
        unpack, addr = _BY_NAME[name]
        return unpack(self.mem, addr)[0]

    def __setitem__(self, name: str, value: int) -> None:
        self.set(ct.BY_NAME[name], value)

    def load_defaults(self, area: str, keep: tuple[str, ...] = ()) -> None:
        """Reset every register of ``area`` ('EEPROM' or 'RAM') to its default,
        except the names in ``keep``."""
        for r in ct.REGISTERS:
            if r.area == area and r.name not in keep:
                self.set(r, r.default)

    # -- indirect mapping ---------------------------------------------------------
    def resolve(self, addr: int) -> int:
        """The byte address an access to ``addr`` really touches (indirect data
        bytes follow their Indirect Address; everything else is itself)."""
        pointer = self.indirect_pointer.get(addr)
        if pointer is None:
            return addr
        return self.get(pointer)

    @staticmethod
    def decode(reg: Register, raw: bytes) -> int:
        return int.from_bytes(raw, "little", signed=reg.signed)
