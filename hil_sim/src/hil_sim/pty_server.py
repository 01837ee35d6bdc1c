# SPDX-License-Identifier: Apache-2.0
"""Simulated XL430 servos behind a pseudo-terminal, for any Dynamixel client.

``python -m hil_sim.pty_server --ids 1,2`` prints the pty path (e.g.
``/dev/pts/7``) as the first line of stdout, then serves Protocol 2.0 on it
until SIGINT/SIGTERM. Open that path with DynamixelSDK, pyserial or ``tfg``.

A pty carries no bits, but it does carry the client's line settings: the speed
the client set (``termios`` on its end, read back on ours) is the rate it talks
at. A servo hears only a client at its own Baud Rate (register 8; 57600 from the
factory, XL430-W250-T e-manual); at any other rate it sees framing errors, drops
what it had and does not answer, as on a real TTL line (``hil_sim.xl430.bus``).
So a Baud Rate write takes effect: the old rate stops answering, the new one
answers. The line starts at the servos' rate, so a client that never sets a
speed is heard. Replies are timed at the servo's configured rate. With ``realtime`` the
servo physics follows the wall clock and each reply byte is written no
earlier than its simulated time; without it, replies go out at once and
simulated time is the later of the wall clock and the traffic (each chunk
advances it by its transfer time, each reply by its own), so a fast client
never waits for the simulated wire yet a reboot still ends.
"""

from __future__ import annotations

import argparse
import os
import select
import signal
import sys
import time
import tty
from collections import deque
from collections.abc import Sequence
from typing import TextIO

from hil_sim.line_speed import line_bps, set_line_bps
from hil_sim.xl430.bus import ServoBus, byte_end_ns
from hil_sim.xl430.params import XL430Params
from hil_sim.xl430.servo import XL430
from tfg.dxl.control_table import BAUD_BPS

#: Longest wait in the serve loop (s): physics and signal checks at least this often.
TICK_S = 0.005


def serve_pty(ids: Sequence[int] = (1, 2), baud_bps: int = 57600, realtime: bool = True, *,
              params: XL430Params | None = None, out: TextIO | None = None,
              max_seconds: float | None = None) -> int:
    """Serve simulated servos on a new pseudo-terminal until SIGINT/SIGTERM.

    ids: servo IDs; baud_bps: their initial Baud Rate; realtime: see the module
    docstring; params: servo parameters; out: where the pty path line goes
    (stdout); max_seconds: stop by itself after this long (tests). Returns 0."""
    out = sys.stdout if out is None else out
    servos = [XL430(i, params, baud_bps=baud_bps) for i in ids]
    bus = ServoBus(servos)
    master, slave = os.openpty()
    tty.setraw(slave)
    set_line_bps(slave, baud_bps)
    stop = {"flag": False}

    def on_signal(_signum, _frame) -> None:
        stop["flag"] = True

    old = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        print(os.ttyname(slave), file=out, flush=True)
        _loop(bus, master, realtime, stop, max_seconds)
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
        os.close(master)
        os.close(slave)
    return 0


def _loop(bus: ServoBus, master: int, realtime: bool, stop: dict, max_seconds: float | None):
    t0 = time.monotonic_ns()
    sim_ns = 0  # simulated time when not realtime
    pending: deque[tuple[int, int]] = deque()  # (t_ns, byte) still to write
    deadline = None if max_seconds is None else t0 + int(max_seconds * 1e9)
    while not stop["flag"]:
        wall = time.monotonic_ns()
        if deadline is not None and wall >= deadline:
            break
        if not realtime:
            sim_ns = max(sim_ns, wall - t0)
        now = wall - t0 if realtime else sim_ns
        timeout = TICK_S
        if pending and realtime:
            timeout = min(timeout, max(0.0, (pending[0][0] - now) * 1e-9))
        try:
            ready, _, _ = select.select([master], [], [], timeout)
        except InterruptedError:
            continue
        now = time.monotonic_ns() - t0 if realtime else sim_ns
        if ready:
            try:
                data = os.read(master, 4096)
            except OSError:
                data = b""  # EIO: no client has the pty open
            if data:
                baud = line_bps(master)
                if realtime:
                    times = [now] * len(data)
                else:
                    times = [byte_end_ns(now, k, baud) for k in range(len(data))]
                    sim_ns = times[-1]
                replies = bus.on_master_bytes(data, times, baud)
                pending.extend((t, b) for b, t in replies)
                if not realtime and replies:
                    sim_ns = max(sim_ns, replies[-1][1])
        bus.advance_to(now if realtime else sim_ns)
        _flush(master, pending, now if realtime else None)


def _flush(master: int, pending: deque[tuple[int, int]], now_ns: int | None) -> None:
    """Write every pending byte due by now_ns (all of them when now_ns is None)."""
    buf = bytearray()
    while pending and (now_ns is None or pending[0][0] <= now_ns):
        buf.append(pending.popleft()[1])
    if buf:
        try:
            os.write(master, bytes(buf))
        except OSError:
            pass  # nobody listening: bytes on an open line are simply lost


class _OneLineParser(argparse.ArgumentParser):
    def error(self, message: str):  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def _parse_ids(text: str) -> tuple[int, ...]:
    try:
        ids = tuple(int(part) for part in text.split(",") if part.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"IDs must be integers, got {text!r}") from None
    if not ids:
        raise argparse.ArgumentTypeError("at least one ID is needed")
    if any(not 0 <= i <= 252 for i in ids):
        raise argparse.ArgumentTypeError("IDs must be in 0..252")
    if len(set(ids)) != len(ids):
        raise argparse.ArgumentTypeError("IDs must be distinct")
    return ids


def _parse_baud(text: str) -> int:
    try:
        baud = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"baud must be an integer, got {text!r}") from None
    if baud not in BAUD_BPS.values():
        choices = ", ".join(str(b) for b in sorted(BAUD_BPS.values()))
        raise argparse.ArgumentTypeError(f"{baud} is not an XL430 baud rate ({choices})")
    return baud


def build_parser() -> argparse.ArgumentParser:
    ap = _OneLineParser(
        prog="python -m hil_sim.pty_server",
        description="Serve simulated XL430-W250-T servos (Dynamixel Protocol 2.0) on a "
                    "pseudo-terminal. Prints the pty path as the first line of stdout; "
                    "stop with Ctrl-C or SIGTERM.")
    ap.add_argument("--ids", type=_parse_ids, default=(1, 2),
                    help="comma-separated servo IDs (default: 1,2)")
    ap.add_argument("--baud", type=_parse_baud, default=57600,
                    help="initial Baud Rate of every servo in bit/s (default: 57600); a "
                         "client at another rate is not heard, as on a real line")
    ap.add_argument("--supply-volts", type=float, default=None,
                    help="servo supply voltage in V (default: 12.0)")
    ap.add_argument("--no-realtime", action="store_true",
                    help="advance simulated time with the traffic only and reply at once")
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    params = XL430Params()
    if args.supply_volts is not None:
        if not 0.0 <= args.supply_volts <= 30.0:
            print("hil_sim.pty_server: error: --supply-volts must be in 0..30", file=sys.stderr)
            return 2
        params = params.with_(supply_V=args.supply_volts)
    return serve_pty(args.ids, args.baud, not args.no_realtime, params=params)


if __name__ == "__main__":
    raise SystemExit(main())
