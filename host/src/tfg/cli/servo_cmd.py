# SPDX-License-Identifier: Apache-2.0
"""``tfg servo``: talk to Dynamixel servos directly (bench bring-up with a U2D2 or a pty)."""

from __future__ import annotations

import argparse
from dataclasses import asdict

from tfg.cli import args as cli_args
from tfg.cli import output

SERVO_ID = cli_args.number(0, 252, integer=True)
_PORT_HINT = "is the U2D2 plugged in? `tfg sim servos` serves simulated ones"


def add_parser(sub: argparse._SubParsersAction) -> None:
    servo = sub.add_parser("servo", help="direct Dynamixel access: scan, ping, read, write, dump",
                           description="Direct Dynamixel Protocol 2.0 access through a USB "
                                       "adapter (U2D2) or a simulated pty (`tfg sim servos`).")
    servo_sub = servo.add_subparsers(dest="servo_command", metavar="WHAT", required=True)

    scan = servo_sub.add_parser("scan", help="find servos at every baud rate",
                                description="Broadcast-PING at each XL430 baud rate and list "
                                            "every servo that answers.")
    scan.add_argument("--port", required=True, help="serial port or pty path")
    scan.add_argument("--bauds", type=_baud_list, default=None,
                      help="comma-separated rates to try, bit/s (default: all XL430 rates)")
    scan.add_argument("--json", action="store_true", help="print results as JSON")
    scan.set_defaults(run=_run_scan)

    ping = servo_sub.add_parser("ping", help="PING one servo",
                                description="PING one servo ID at one baud rate.")
    ping.add_argument("--port", required=True, help="serial port or pty path")
    ping.add_argument("--id", type=SERVO_ID, required=True, help="servo ID (0..252)")
    ping.add_argument("--baud", type=cli_args.baud, default=57600, help="bit/s (default 57600)")
    ping.set_defaults(run=_run_ping)

    for verb, helptext in (("read", "read a register by name"),
                           ("write", "write a register by name (EEPROM needs torque off)"),
                           ("dump", "read the whole control table")):
        p = servo_sub.add_parser(verb, help=helptext, description=helptext.capitalize() + ".")
        p.add_argument("--port", required=True, help="serial port or pty path")
        p.add_argument("--id", type=SERVO_ID, required=True, help="servo ID (0..252)")
        p.add_argument("--baud", type=cli_args.baud, default=57600,
                       help="bit/s (default 57600)")
        if verb != "dump":
            p.add_argument("register", help="register name, e.g. PRESENT_TEMPERATURE")
        if verb == "write":
            p.add_argument("value", type=cli_args.number(-(2**31), 2**32 - 1, integer=True),
                           help="raw register value")
        p.add_argument("--json", action="store_true", help="print JSON")
        p.set_defaults(run=_run_register)


def _baud_list(text: str) -> tuple[int, ...]:
    return tuple(cli_args.baud(part) for part in text.split(","))


def _run_scan(args: argparse.Namespace) -> int:
    from tfg.cli import progress
    from tfg.servo.scan import SCAN_ORDER_BPS, scan

    cli_args.check_port(args.port, _PORT_HINT)

    def each(bauds, n):
        return progress.steps(bauds, n, "baud rates", enabled=not (args.json or args.quiet))

    found = scan(args.port, args.bauds or SCAN_ORDER_BPS, each=each)
    if args.json:
        output.emit([asdict(f) for f in found])
    else:
        for f in found:
            print(f"id {f.id:3d}  {f.baud_bps:>7d} bit/s  model {f.model}  firmware {f.firmware}")
    return 0


def _run_ping(args: argparse.Namespace) -> int:
    from tfg.servo.client import DxlClient, ServoLinkError

    cli_args.check_port(args.port, _PORT_HINT)
    with DxlClient(args.port, args.baud) as client:
        reply = client.ping(args.id)
    if reply is None:
        raise ServoLinkError(f"servo {args.id} did not answer PING on {args.port} at "
                             f"{args.baud} bit/s; try `tfg servo scan --port {args.port}`")
    print(f"id {reply.id}  model {reply.model}  firmware {reply.firmware}")
    return 0


def _run_register(args: argparse.Namespace) -> int:
    from tfg.servo import registers
    from tfg.servo.client import DxlClient

    cli_args.check_port(args.port, _PORT_HINT)
    if args.servo_command != "dump":
        reg = registers.register(args.register)  # a bad name fails before the port opens
    if args.servo_command == "write":
        rows = _write_and_verify(args, reg)
        return _print_rows(args, rows)
    with DxlClient(args.port, args.baud) as client:
        if args.servo_command == "read":
            rows = [(reg, registers.read_register(client, args.id, reg.name))]
        else:
            rows = registers.dump(client, args.id)
    return _print_rows(args, rows)


def _write_and_verify(args: argparse.Namespace, reg) -> list:
    """WRITE, then read the register back where the servo now answers: a new ID answers at
    that ID, a new BAUD_RATE at that rate."""
    from tfg.dxl.control_table import BAUD_BPS
    from tfg.servo import registers
    from tfg.servo.client import DxlClient

    with DxlClient(args.port, args.baud) as client:
        registers.write_register(client, args.id, reg.name, args.value)
        if reg.name not in ("ID", "BAUD_RATE"):
            return [(reg, registers.read_register(client, args.id, reg.name))]
    at_id = args.value if reg.name == "ID" else args.id
    at_baud = BAUD_BPS[args.value] if reg.name == "BAUD_RATE" else args.baud
    with DxlClient(args.port, at_baud) as client:
        return [(reg, registers.read_register(client, at_id, reg.name))]


def _print_rows(args: argparse.Namespace, rows) -> int:
    if args.json:
        output.emit({r.name: v for r, v in rows})
    else:
        for r, v in rows:
            print(f"{r.addr:4d} {r.name:<24s} {v:>11d} {r.unit}".rstrip())
    return 0
