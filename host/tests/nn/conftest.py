# SPDX-License-Identifier: Apache-2.0
"""Fixtures of the int8 kernel tests: the C kernels need `make build` first."""

from __future__ import annotations

import pytest

from tfg.nn.c_kernels import CKernels, KernelLibraryError


@pytest.fixture(scope="session")
def c_kernels() -> CKernels:
    """libtfg_nn from the host build ($TFG_NN_LIB to use another)."""
    try:
        return CKernels()
    except KernelLibraryError as exc:
        pytest.fail(str(exc))


@pytest.fixture()
def tiny_arm_elf() -> bytes:
    """The smallest image the benches accept before booting it: ELF32 LSB for ARM with one
    4-byte PT_LOAD segment in the STM32's flash (the tests fake QEMU; nothing of it runs)."""
    import struct

    flash = 0x0800_0000
    ident = b"\x7fELF" + bytes([1, 1, 1]) + bytes(9)  # ELF32, little endian, version 1
    header = ident + struct.pack("<HHIIIIIHHHHHH", 2, 40, 1, flash, 52, 0, 0, 52, 32, 1, 40,
                                 0, 0)
    load = struct.pack("<IIIIIIII", 1, 84, flash, flash, 4, 4, 5, 4)
    return header + load + bytes(4)
