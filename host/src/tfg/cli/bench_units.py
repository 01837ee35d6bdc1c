# SPDX-License-Identifier: Apache-2.0
"""``tfg bench units``: sampled gripper units, each calibrated on its own, judged by grasps.

Lockstep simulation (hil_sim.scenarios.unit_campaign): each unit is a different build
(friction, motor, pulley, belts, pads, horns), calibrated with its own noisy load cell by
`tfg calib force --sim`; grasps at the window's middle with that table and with the
firmware's default table, and for the first --sweep-units a sweep of the target across and
beyond each object's window (success against target, failures by cause).
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from tfg._sim import require_hil_sim
from tfg.cli import args as cli_args
from tfg.cli import output

KINDS = ("tofu", "chip", "tomato", "dropper", "vine_tomato")


def add_parser(bench_sub: argparse._SubParsersAction) -> None:
    p = bench_sub.add_parser(
        "units", help="sampled units, own calibration vs default table, target sweeps",
        description=__doc__.splitlines()[0].split(": ", 1)[1] + " --record writes the "
                    "results with the machine and commit, and a PNG per object.")
    p.add_argument("--units", type=cli_args.number(1, 1000, integer=True), default=50,
                   help="sampled units (default 50)")
    p.add_argument("--sweep-units", type=cli_args.number(0, 1000, integer=True), default=10,
                   help="of those, how many also sweep the target (default 10)")
    p.add_argument("--kinds", nargs="+", choices=KINDS, default=list(KINDS),
                   help="object types (default all five)")
    p.add_argument("--seed", type=cli_args.SEED, default=0, help="unit and object seed")
    p.add_argument("--jobs", type=cli_args.number(1, 64, integer=True), default=1,
                   help="worker processes (default 1)")
    p.add_argument("--record", type=Path, default=None,
                   help="write JSON results here, a .md table beside, PNGs in its folder")
    p.add_argument("--json", action="store_true", help="print the summaries as JSON")
    p.set_defaults(run=_run)


def _run(args: argparse.Namespace) -> int:
    camp = require_hil_sim("hil_sim.scenarios.unit_campaign")
    from tfg.cli import progress

    def each(items, n):
        return progress.steps(items, n, "units", enabled=not (args.json or args.quiet))

    results = camp.run(args.units, args.sweep_units, args.seed, tuple(args.kinds),
                       jobs=args.jobs, each=each)
    if args.record is not None:
        command = "tfg " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        camp.record(args.record, results, command)
    if args.json:
        doc = camp.to_doc(results)
        output.emit({"middle": doc["middle"], "sweep": doc["sweep"]}, indent=2)
    else:
        print("\n".join(camp.table_lines(results)))
    return 0
