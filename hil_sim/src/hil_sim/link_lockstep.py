# SPDX-License-Identifier: Apache-2.0
"""ctypes binding of the host link in libtfg_fw (ABI: firmware/ports/host/tfg_fw_link.h).

``LinkPort(fw)`` is the host end of the firmware's ``hal_link``: bytes put here are what the
firmware reads, bytes taken are what it wrote. It binds to the library an existing
``lockstep.Firmware`` (or ``GripFirmware``) already loaded, so the two share one firmware.
"""

from __future__ import annotations

import ctypes

from hil_sim.lockstep import Firmware, FirmwareNotBuilt

LINK_ABI_VERSION = 2
#: Oldest link ABI still accepted (1 lacks tfg_fw_link_restart_request: no restarts reported).
LINK_ABI_MIN = 1
#: tfg_fw_link_restart_request values (hal_sys_restart_t).
RESTART_NONE, RESTART_FIRMWARE, RESTART_BOOTLOADER = 0, 1, 2


class LinkPort:
    """The simulator's end of the firmware's host link."""

    _TAKE_MAX = 16384

    def __init__(self, fw: Firmware) -> None:
        lib = fw._lib
        u8p = ctypes.POINTER(ctypes.c_uint8)
        try:
            sigs = {
                "tfg_fw_link_abi_version": (ctypes.c_uint32, []),
                "tfg_fw_link_reset": (None, [ctypes.c_int]),
                "tfg_fw_link_put": (ctypes.c_size_t, [u8p, ctypes.c_size_t]),
                "tfg_fw_link_take": (ctypes.c_size_t, [u8p, ctypes.c_size_t]),
                "tfg_fw_link_tx_refused": (ctypes.c_uint32, []),
            }
            for name, (restype, argtypes) in sigs.items():
                fn = getattr(lib, name)
                fn.restype, fn.argtypes = restype, argtypes
        except AttributeError as exc:
            raise FirmwareNotBuilt(f"{fw.path} has no link ABI ({exc}): run `make build`") from exc
        got = lib.tfg_fw_link_abi_version()
        if not LINK_ABI_MIN <= got <= LINK_ABI_VERSION:
            raise FirmwareNotBuilt(
                f"{fw.path} has link ABI {got}, hil_sim expects {LINK_ABI_VERSION}: "
                "run `make build`")
        self._restart = None
        if got >= 2:
            self._restart = lib.tfg_fw_link_restart_request
            self._restart.restype, self._restart.argtypes = ctypes.c_uint32, []
        self._lib = lib
        self._buf = (ctypes.c_uint8 * self._TAKE_MAX)()

    def reset(self, attached: bool = True) -> None:
        """Empty both directions; attached: whether the firmware sees a host."""
        self._lib.tfg_fw_link_reset(1 if attached else 0)

    def put(self, data: bytes) -> int:
        """Queue bytes from the host; returns how many fitted."""
        if not data:
            return 0
        buf = (ctypes.c_uint8 * len(data)).from_buffer_copy(data)
        return self._lib.tfg_fw_link_put(buf, len(data))

    def take(self) -> bytes:
        """Everything the firmware sent since the last call."""
        out = bytearray()
        while True:
            n = self._lib.tfg_fw_link_take(self._buf, self._TAKE_MAX)
            out += bytes(self._buf[:n])
            if n < self._TAKE_MAX:
                return bytes(out)

    @property
    def tx_refused(self) -> int:
        """Bytes the firmware offered while the buffer was full (count)."""
        return self._lib.tfg_fw_link_tx_refused()

    @property
    def restart_request(self) -> int:
        """Restart the firmware asked for since the last reset: RESTART_NONE, RESTART_FIRMWARE
        (a `reboot` command) or RESTART_BOOTLOADER (`bootloader`). The firmware keeps running;
        the simulator decides what a restart means."""
        return int(self._restart()) if self._restart is not None else RESTART_NONE
