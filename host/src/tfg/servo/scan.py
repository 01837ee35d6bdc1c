# SPDX-License-Identifier: Apache-2.0
"""Find servos on a port whatever baud rate they were left at."""

from __future__ import annotations

import logging
from dataclasses import dataclass

from tfg.servo.client import DxlClient, ServoLinkError

log = logging.getLogger(__name__)

#: XL430 baud rates, most likely first: factory default, then our run rates.
SCAN_ORDER_BPS = (57600, 2_000_000, 1_000_000, 4_000_000, 3_000_000, 115200, 9600, 4_500_000)


@dataclass(frozen=True)
class FoundServo:
    """A servo that answered PING: ID, baud rate (bit/s), model number, firmware version."""

    id: int
    baud_bps: int
    model: int
    firmware: int


def scan(port: str, bauds_bps: tuple[int, ...] = SCAN_ORDER_BPS,
         timeout_s: float = 0.25, each=None) -> list[FoundServo]:
    """Broadcast-PING at each baud rate; raises ServoLinkError naming what was tried if none.

    each(bauds, n), if given, wraps the stream of rates tried (a progress display)."""
    found: list[FoundServo] = []
    wrap = each or (lambda it, n: it)
    with DxlClient(port, bauds_bps[0], timeout_s) as client:
        for baud in wrap(bauds_bps, len(bauds_bps)):
            client.set_baud(baud)
            replies = client.broadcast_ping()
            log.info("%d bit/s: %d servo(s) answered", baud, len(replies))
            for reply in replies:
                found.append(FoundServo(reply.id, baud, reply.model, reply.firmware))
    if not found:
        tried = ", ".join(str(b) for b in bauds_bps)
        raise ServoLinkError(
            f"no servo answered a broadcast PING on {port} at any of {tried} bit/s; check "
            f"servo power (XL430: 6.5-12 V), the data and ground wires, and the adapter"
        )
    return found
