# SPDX-License-Identifier: Apache-2.0
"""The two finger servos of a TF-Gripper on one simulated wire."""

from __future__ import annotations

from hil_sim.xl430.bus import ServoBus
from hil_sim.xl430.params import XL430Params
from hil_sim.xl430.servo import XL430


def make_servo_pair(ids: tuple[int, int] = (1, 2),
                    bauds_bps: tuple[int, int] = (57600, 57600),
                    params: XL430Params | None = None) -> ServoBus:
    """Two XL430s with the given IDs, left at the given baud rates (factory: 57600)."""
    pairs = zip(ids, bauds_bps, strict=True)
    return ServoBus([XL430(servo_id, params, baud_bps=baud) for servo_id, baud in pairs])


def touchy_overload_params() -> XL430Params:
    """A servo whose overload protection trips at 15 % of stall current after 3 s.

    The firmware never drives harder than its 45 N clamp (26 % PWM with a unit's own
    table, 19 % without one), so the default 90 % threshold cannot trip from a
    command; units vary (an XM430 user reported trips near 40 %), and this one lets
    tests and the demo exercise the real trip -> alert -> recovery path through the
    physics, with or without a calibration stored.
    """
    return XL430Params().with_(overload_threshold_frac=0.15)


def run_cfg(fw, run_baud_bps: int, cycle_period_us: int = 1000, max_retries: int = 2):
    """The firmware's default bus configuration with a given run rate and period."""
    cfg = fw.default_cfg()
    cfg.run_baud_bps = run_baud_bps
    cfg.cycle_period_us = cycle_period_us
    cfg.max_retries = max_retries
    return cfg


def wire_limit_us(baud_bps: int, n_servos: int = 2, feedback_bytes: int = 13) -> float:
    """Byte-count floor of one cycle: SYNC_WRITE Goal PWM + SYNC_READ + replies, RDT 0 (us)."""
    sync_write = 14 + n_servos * 3          # header..INST, addr, len, CRC + (ID + 2 B) each
    sync_read = 14 + n_servos               # header..INST, addr, len, CRC + IDs
    replies = n_servos * (11 + feedback_bytes)  # header, INST, ERR, data, CRC
    return (sync_write + sync_read + replies) * 10 / baud_bps * 1e6
