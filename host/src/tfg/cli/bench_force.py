# SPDX-License-Identifier: Apache-2.0
"""``tfg bench force``: the force loop on the five task objects against the physical bound.

Lockstep simulation of the firmware's own grasp (hil_sim.scenarios.force_bench); prints
per object type the p95 over the sampled objects of rise, settle, overshoot, time to
HOLDING, the reported force's error, the +-20 % step response and the 10 Hz tracking
error, beside the fastest contact-to-target time the model's parameters allow.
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
        "force", help="force loop: rise, overshoot, steps, tracking vs the physical bound",
        description=__doc__.splitlines()[0].split(": ", 1)[1] + " Results are for the "
                    "machine-independent simulated time; --record writes them with the "
                    "machine and commit.")
    p.add_argument("--samples", type=cli_args.number(1, 100, integer=True), default=5,
                   help="sampled objects per type (default 5)")
    p.add_argument("--kinds", nargs="+", choices=KINDS, default=list(KINDS),
                   help="object types (default all five)")
    p.add_argument("--calib", default="calib/sim_unit.json",
                   help="calibration stored before boot: a calib/<unit>.json path, 'default' "
                        "(the firmware's own table) or 'rig' (default calib/sim_unit.json)")
    p.add_argument("--record-s", type=cli_args.number(0.5, 30.0, "s"), default=3.0,
                   help="simulated time recorded after the first touch (default 3 s)")
    p.add_argument("--jobs", type=cli_args.number(1, 64, integer=True), default=1,
                   help="worker processes (default 1)")
    p.add_argument("--record", type=Path, default=None,
                   help="write JSON results (and a .md table beside) to this path")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(run=_run)


def _run(args: argparse.Namespace) -> int:
    bench = require_hil_sim("hil_sim.scenarios.force_bench")
    rig = require_hil_sim("hil_sim.scenarios.grip_rig")
    calib = rig.load_calib(args.calib)
    from tfg.cli import progress

    def each(items, n):
        return progress.steps(items, n, "grasps", enabled=not (args.json or args.quiet))

    protocol = bench.Protocol(record_s=args.record_s)
    grasps = bench.run(tuple(args.kinds), args.samples, calib, protocol, jobs=args.jobs,
                       each=each)
    summary = bench.summarise(grasps)
    if args.record is not None:
        command = "tfg " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        bench.record(args.record, grasps, summary, command)
    if args.json:
        output.emit(summary, indent=2)
    else:
        print("\n".join(bench.table_lines(summary)))
    return 0
