# SPDX-License-Identifier: Apache-2.0
"""``tfg sim``: simulated hardware (servos or a virtual gripper on a pseudo-terminal, the bus
demo)."""

from __future__ import annotations

import argparse

from tfg._sim import require_hil_sim
from tfg.cli import args as cli_args
from tfg.cli import output
from tfg.link.messages import HARD_CEILING_mN, MIN_FORCE_mN


def add_parser(sub: argparse._SubParsersAction) -> None:
    sim = sub.add_parser("sim", help="simulated hardware: servos or a gripper on a pty, bus demo",
                         description="Simulated TF-Gripper hardware.")
    sim_sub = sim.add_subparsers(dest="sim_command", metavar="WHAT", required=True)

    servos = sim_sub.add_parser(
        "servos", help="serve simulated XL430 servos on a pseudo-terminal",
        description="Serve simulated XL430-W250-T servos (Protocol 2.0) on a pseudo-terminal. "
                    "The first line printed is the pty path; open it with DynamixelSDK, "
                    "LeRobot or any Dynamixel client as if it were a U2D2. Ctrl-C stops.")
    servos.add_argument("--ids", type=cli_args.servo_ids, default=(1, 2),
                        help="servo IDs, comma separated (default 1,2)")
    servos.add_argument("--baud", type=cli_args.baud, default=57600,
                        help="Baud Rate register value the servos start with, bit/s; "
                             "they answer only a client set to their rate (default 57600)")
    servos.set_defaults(run=_run_servos)

    demo = sim_sub.add_parser(
        "bus-demo", help="firmware brings up and drives a simulated XL430 pair",
        description="Run the host-compiled firmware in lockstep with two simulated XL430s: "
                    "it scans for servos left at other baud rates, configures them, runs the "
                    "1 kHz bus cycle while the fingers move, survives an overload alert, and "
                    "prints what happened.")
    demo.add_argument("--baud", type=cli_args.baud, default=2_000_000,
                      help="bus rate after bring-up, bit/s (default 2M)")
    demo.add_argument("--seconds", type=cli_args.number(0.0, 3600.0, "s", above_lo=True),
                      default=3.0,
                      help="simulated seconds to run (default 3)")
    demo.add_argument("--no-overload", action="store_true",
                      help="skip the stalled-finger overload episode")
    demo.add_argument("--json", action="store_true", help="print the report as JSON")
    demo.set_defaults(run=_run_bus_demo)

    pick = sim_sub.add_parser(
        "pick", help="pick a simulated object with force control over the host link",
        description="The host talks to the host-compiled firmware over the framed link (as to "
                    "a board): handshake, grasp inside the object's force window, lift, hold, "
                    "put down, release. Prints the outcome (held / slipped / dropped / crushed), "
                    "peak force and tracking error, and saves a PNG of force over time.")
    pick.add_argument("--object", default="tomato",
                      choices=("tomato", "tofu", "chip", "dropper", "vine_tomato"),
                      help="object kind (default tomato: a cherry tomato)")
    pick.add_argument("--seed", type=cli_args.SEED, default=1,
                      help="object sample seed (default 1)")
    force_N = cli_args.number(MIN_FORCE_mN / 1000, HARD_CEILING_mN / 1000, "N")
    pick.add_argument("--force", type=force_N, default=None,
                      help="grip force in N (default: middle of the object's window)")
    pick.add_argument("--png", default="out/pick.png", help="plot path (default out/pick.png)")
    pick.add_argument("--json", action="store_true", help="print the report as JSON")
    pick.set_defaults(run=_run_pick)

    _add_gripper(sim_sub)


def _add_gripper(sim_sub: argparse._SubParsersAction) -> None:
    grip = sim_sub.add_parser(
        "gripper", help="serve a virtual gripper (firmware + servos + object) on a pty",
        description="Serve a virtual TF-Gripper on a pseudo-terminal: the host-compiled "
                    "firmware with simulated servos, fingers and an object between them, in "
                    "real time. The first line printed is the pty path; drive it with "
                    "`tfg info/grip/open --port PATH`. Ctrl-C stops.")
    # Options spelled here, not imported: `tfg` must start where hil_sim is not installed.
    grip.add_argument("--object", default="tomato", metavar="NAME",
                      help="object between the fingers: tofu, chip, tomato (or cherry_tomato), "
                           "dropper, vine_tomato, none (default tomato)")
    grip.add_argument("--seed", type=cli_args.SEED, default=0,
                      help="seed of the object's draw (size, stiffness; default 0)")
    grip.add_argument("--gap-mm", type=cli_args.number(0.0, 30.0, "mm"), default=4.0,
                      help="air between each finger and the object at start, mm (default 4)")
    grip.add_argument("--load-cell", action="store_true",
                      help="a simulated load cell (20 mm block) in the jaws instead of the "
                           "object, its HX711 board on a second pty (printed second)")
    grip.set_defaults(run=_run_gripper)


def _run_gripper(args: argparse.Namespace) -> int:
    def hint(path: str) -> None:
        print(f"virtual gripper ready: connect with `tfg info --port {path}` "
              "(then `tfg grip --port PATH --force 2`); Ctrl-C stops", flush=True)
        if args.load_cell:
            print("load cell in the jaws: its HX711 board is on the second path above "
                  "(`tfg calib force --port PATH --gauge serial --gauge-port BOARD "
                  "--unit NAME`)", flush=True)

    obj = None if args.object == "none" else args.object
    virtual = require_hil_sim("hil_sim.virtual_gripper")
    return virtual.serve_virtual_gripper(obj, args.seed, gap_mm=args.gap_mm, on_ready=hint,
                                         load_cell=args.load_cell)


def _run_servos(args: argparse.Namespace) -> int:
    require_hil_sim("hil_sim.pty_server").serve_pty(ids=args.ids, baud_bps=args.baud)
    return 0


def _run_bus_demo(args: argparse.Namespace) -> int:
    bus_demo = require_hil_sim("hil_sim.scenarios.bus_demo")
    report = bus_demo.run_bus_demo(run_baud_bps=args.baud, seconds=args.seconds,
                                   overload=not args.no_overload)
    if args.json:
        output.emit(report.as_dict(), indent=2)
    else:
        print(report.render())
    return 0 if report.ok else 1


def _run_pick(args: argparse.Namespace) -> int:
    from pathlib import Path

    pick = require_hil_sim("hil_sim.scenarios.pick")
    report = pick.run_pick(args.object, args.seed, args.force)
    Path(args.png).parent.mkdir(parents=True, exist_ok=True)
    pick.plot_pick(report, args.png)
    if args.json:
        output.emit(report.as_dict() | {"png": args.png}, indent=2)
    else:
        print(report.render())
        print(f"plot: {args.png}")
    return 0 if report.outcome == "held" else 1
