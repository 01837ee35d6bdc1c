# SPDX-License-Identifier: Apache-2.0
"""Argument parsers shared by subcommands; each rejects bad input with a clear message."""

from __future__ import annotations

import argparse
import logging
import math
import os

log = logging.getLogger(__name__)

VALID_BAUDS_BPS = (9600, 57600, 115200, 1_000_000, 2_000_000, 3_000_000, 4_000_000, 4_500_000)


def servo_ids(text: str) -> tuple[int, ...]:
    """Parse '1,2' into (1, 2); IDs must be 0..252 and distinct."""
    try:
        ids = tuple(int(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"servo IDs must be comma-separated integers like 1,2 (got {text!r})"
        ) from None
    bad = [i for i in ids if not 0 <= i <= 252]
    if bad:
        raise argparse.ArgumentTypeError(f"servo IDs must be 0..252 (got {bad[0]})")
    if len(set(ids)) != len(ids):
        raise argparse.ArgumentTypeError(f"servo IDs must be distinct (got {text!r})")
    return ids


def baud(text: str) -> int:
    """Parse a Dynamixel baud rate in bit/s, e.g. 2000000 or 2M."""
    value_text = text.strip().upper()
    scale = 1
    if value_text.endswith("M"):
        scale, value_text = 1_000_000, value_text[:-1]
    elif value_text.endswith("K"):
        scale, value_text = 1_000, value_text[:-1]
    try:
        value = int(float(value_text) * scale)
    except ValueError:
        raise argparse.ArgumentTypeError(f"baud rate must be a number like 2000000 or 2M "
                                         f"(got {text!r})") from None
    if value not in VALID_BAUDS_BPS:
        rates = ", ".join(str(b) for b in VALID_BAUDS_BPS)
        raise argparse.ArgumentTypeError(f"{value} bit/s is not an XL430 baud rate; use one "
                                         f"of {rates}")
    return value


def number(lo: float, hi: float, unit: str = "", *, above_lo: bool = False,
           integer: bool = False):
    """An argparse type: a finite number in lo..hi (unit; lo itself refused if above_lo),
    an integer if integer; anything else (nan, inf, huge, text) is a one-line usage error."""
    what = "an integer" if integer else "a number"
    span = f"above {_num(lo)} and at most {_num(hi)}" if above_lo else f"in {_num(lo)}..{_num(hi)}"
    wanted = f"{what} {span}" + (f" {unit}" if unit else "")

    def parse(text: str) -> float | int:
        try:
            value = int(text, 10) if integer else float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {wanted} (got {text!r})") from None
        if not math.isfinite(value) or not lo <= value <= hi or (above_lo and value == lo):
            raise argparse.ArgumentTypeError(f"expected {wanted} (got {text!r})")
        return value

    parse.__name__ = wanted  # argparse names the type by it in its own messages
    parse.bounds = (lo, hi)  # what the hostile-input test probes around
    return parse


def _num(v: float) -> str:
    """v as a person writes it: 1000000000, not 1e+09."""
    return str(int(v)) if float(v).is_integer() and abs(v) < 1e15 else f"{v:g}"


def link_field(msg, field: str, scale: float, unit: str, *, above_lo: bool = False):
    """An argparse type bounded by a host-link field's range in the schema, given in the user's
    unit (wire value / scale: N for mN fields with scale 1000, mm for um fields)."""
    spec = next(f for f in msg.SPEC.fixed if f.name == field)
    lo = 0.0 if spec.lo is None else spec.lo / scale
    return number(max(lo, 0.0), spec.hi / scale, unit, above_lo=above_lo)


#: Bounds of options that are not wire fields (one place, so every command agrees).
SECONDS = number(0.0, 86_400.0, "s", above_lo=True)
SEED = number(0, 2**32 - 1, integer=True)
COUNT = number(1, 10**9, integer=True)


#: Environment variable naming the gripper's port when --port is not given.
PORT_ENV = "TFG_PORT"


def gripper_port(p: argparse.ArgumentParser, help: str = "serial port of the gripper") -> None:
    """Add --port: else $TFG_PORT, else the one gripper plugged in (``resolve_port``)."""
    env = os.environ.get(PORT_ENV) or None
    p.add_argument("--port", default=env,
                   help=f"{help} (default: ${PORT_ENV}"
                        + (f", now {env}" if env else ", not set")
                        + "; else the one TF-Gripper plugged in)")
    p.set_defaults(port_auto=True)


def resolve_port(args: argparse.Namespace) -> None:
    """Give a command that takes --port the one gripper plugged in (by its USB ID) when
    neither --port nor $TFG_PORT named one; ValueError (one line) if none or several."""
    if not getattr(args, "port_auto", False) or args.port is not None:
        return
    from tfg.cli.devices_cmd import candidate_ports
    from tfg.link.usb_ids import USB_PID, USB_VID

    found = [c["port"] for c in candidate_ports()]
    if len(found) == 1:
        args.port = found[0]
        log.info("port: %s, the one TF-Gripper plugged in", args.port)
        return
    if not found:
        raise ValueError(f"no --port given, ${PORT_ENV} not set and no TF-Gripper plugged in "
                         f"(USB {USB_VID:04x}:{USB_PID:04x}): plug one in or give --port "
                         "(`tfg sim gripper` starts a virtual one)")
    raise ValueError(f"{len(found)} TF-Grippers plugged in ({', '.join(found)}): choose one "
                     f"with --port or ${PORT_ENV}")


def check_port(port: str, hint: str) -> None:
    """Refuse (ValueError: bad input, exit 2) a serial port path that names nothing; URLs
    (socket://, loop://) are left to pyserial."""
    if "://" not in port and not os.path.exists(port):
        raise ValueError(f"{port}: no such port ({hint})")


def positive_float(text: str) -> float:
    """A finite number above 0 (unit given by the option); inf, nan and 1e999 refused."""
    return number(0.0, 1e9, above_lo=True)(text)
