# SPDX-License-Identifier: Apache-2.0
"""The everyday verbs on one gripper: ``tfg stop``, ``tfg set-force``, ``tfg mode``,
``tfg clear-faults``, ``tfg reboot``. Each sends one command, waits for its answer and
prints the state that follows (``--json``: the same as an object)."""

from __future__ import annotations

import argparse

from tfg.cli import device_cmd
from tfg.link import messages as msgs

#: Modes a user may switch to (teleop_follower is refused by today's firmware).
MODES = tuple(m.name.lower() for m in msgs.Mode)


def add_parser(sub: argparse._SubParsersAction) -> None:
    stop = sub.add_parser(
        "stop", help="stop the fingers: hold where they are, or go limp",
        description="Stop moving now. By default the grip is held where it is (never squeezing "
                    "harder); --limp sets zero PWM so the fingers can be back-driven.")
    device_cmd._port_args(stop)
    stop.add_argument("--limp", action="store_true", help="zero PWM instead of holding")
    stop.set_defaults(run=_run_stop)

    sf = sub.add_parser(
        "set-force", help="change the force of the grip being held",
        description="New target force for the grasp in progress (CLOSING, CONTACT, HOLDING or "
                    "SLIP), never above the grasp's ceiling.")
    device_cmd._port_args(sf)
    sf.add_argument("force", type=device_cmd.FORCE_N, help="grip force to hold, N")
    sf.set_defaults(run=_run_set_force)

    mode = sub.add_parser(
        "mode", help="show or switch the control mode (force, position, adaptive)",
        description="Without MODE: print the control mode. With MODE: switch to it (only while "
                    "IDLE; `tfg open` first if a part is held).")
    device_cmd._port_args(mode)
    mode.add_argument("mode", nargs="?", choices=MODES, help="mode to switch to")
    mode.set_defaults(run=_run_mode)

    cf = sub.add_parser(
        "clear-faults", help="clear latched faults whose cause is gone",
        description="Clear every latched fault whose cause is gone; refused, naming them, if "
                    "some are still present.")
    device_cmd._port_args(cf)
    cf.set_defaults(run=_run_clear_faults)

    rb = sub.add_parser(
        "reboot", help="open the grip and restart the firmware",
        description="Open the grip, then restart the firmware (--bootloader: into the ROM USB "
                    "DFU bootloader, for `tfg flash --tool dfu-util`). The port goes away.")
    device_cmd._port_args(rb)
    rb.add_argument("--bootloader", action="store_true", help="restart into the DFU bootloader")
    rb.set_defaults(run=_run_reboot)


def _after(args: argparse.Namespace, g, what: str) -> int:
    """Print the first state sample after the command (what it did, in one line)."""
    s, _ = device_cmd._wait_for(g, (), 0.2, until=lambda s: True)
    obj = {"port": args.port, "done": what, "mode": s.mode, "state": device_cmd._state_dict(s)}
    device_cmd._emit(args, obj, [f"{what}; mode {s.mode.lower()}, {device_cmd._state_line(s)}"])
    return 0


def _run_stop(args: argparse.Namespace) -> int:
    with device_cmd._session(args.port) as g:
        device_cmd._command(g.stop, hold=not args.limp)
        return _after(args, g, "limp" if args.limp else "stopped, holding")


def _run_set_force(args: argparse.Namespace) -> int:
    with device_cmd._session(args.port, moves=True) as g:
        device_cmd._command(g.set_force, args.force)
        return _after(args, g, f"target {args.force:g} N")


def _run_mode(args: argparse.Namespace) -> int:
    with device_cmd._session(args.port) as g:
        if args.mode is None:
            return _after(args, g, "mode shown")
        device_cmd._command(g.set_mode, args.mode)
        return _after(args, g, f"switched to {args.mode}")


def _run_clear_faults(args: argparse.Namespace) -> int:
    with device_cmd._session(args.port) as g:
        device_cmd._command(g.clear_faults)
        return _after(args, g, "faults cleared")


def _run_reboot(args: argparse.Namespace) -> int:
    with device_cmd._session(args.port) as g:
        device_cmd._command(g.reboot, bootloader=args.bootloader)
    obj = {"port": args.port, "done": "reboot", "bootloader": args.bootloader}
    device_cmd._emit(args, obj, ["restarting into the DFU bootloader" if args.bootloader
                                 else "restarting the firmware; the port comes back in ~1 s"])
    return 0
