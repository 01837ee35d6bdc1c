# SPDX-License-Identifier: Apache-2.0
"""``tfg move WIDTH_MM --port P``: position mode, one move (a board or `tfg sim gripper`)."""

from __future__ import annotations

import argparse

from tfg.cli import args as cli_args
from tfg.cli import device_cmd


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "move",
        help="move the fingers to a width (position mode)",
        description="Switch the gripper to position mode (it must be idle) and move the jaw to "
        "WIDTH_MM, never pressing harder than --ceiling; waits for the move to end "
        "and prints whether it arrived or was blocked (something in the way: the "
        "gripper then holds, pressing at most the ceiling). Exit 0 arrived, 1 "
        "blocked or not ended in time.",
    )
    p.add_argument(
        "width", type=device_cmd.WIDTH_MM, metavar="WIDTH_MM",
        help="jaw opening to move to, mm, within the jaw's travel (0 up to the fully-open "
        "width of the unit's calibration)"
    )
    cli_args.gripper_port(
        p, "serial port of the gripper (/dev/ttyACM0, or the pty `tfg sim gripper` prints)"
    )
    p.add_argument(
        "--speed",
        type=device_cmd.SPEED_MM_S,
        default=None,
        help="jaw speed, mm/s (default: the gripper's, 20 mm/s)",
    )
    p.add_argument(
        "--ceiling",
        type=device_cmd.CEILING_N,
        default=None,
        help="most force to press with if blocked, N (default 45 N)",
    )
    p.add_argument(
        "--timeout",
        type=cli_args.SECONDS,
        default=15.0,
        help="give up waiting for the move after this long, s (default 15)",
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(run=_run_move)


def _run_move(args: argparse.Namespace) -> int:
    from tfg.gripper import LinkTimeout

    with device_cmd._session(args.port, moves=True) as g:
        device_cmd.check_width(g, args.width)
        device_cmd._command(g.set_mode, "position")
        device_cmd._command(g.move_to, args.width, args.speed or 0.0, args.ceiling or 0.0)
        try:
            r = g.wait_move(args.timeout)
        except LinkTimeout:
            r = None
        # Blocked: the press rings and creeps on for about a second; report it settled.
        s = g.state() if r is None or r.arrived else g.wait_still()
        outcome = "timeout" if r is None else ("arrived" if r.arrived else "blocked")
        obj = {
            "port": args.port,
            "target_mm": args.width,
            "outcome": outcome,
            "width_mm": s.width_mm if r is None else r.width_mm,
            "force_N": s.force_N,
            "state": device_cmd._state_dict(s),
        }
        if r is None:
            line = f"move to {args.width:g} mm: not ended after {args.timeout:g} s"
        elif r.arrived:
            line = f"move to {args.width:g} mm: arrived at {r.width_mm:.2f} mm"
        else:
            line = (
                f"move to {args.width:g} mm: blocked at {r.width_mm:.2f} mm, holding "
                f"{s.force_N:.2f} N"
            )
        device_cmd._emit(args, obj, [line])
    return 0 if outcome == "arrived" else 1
