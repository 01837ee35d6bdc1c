# SPDX-License-Identifier: Apache-2.0
"""``tfg bench grasps``: the grasp campaign, sampled objects of each task grasped, held and
carried in lockstep (hil_sim.scenarios.grasp_campaign), with the held / in-band / failure
tally per object type."""

from __future__ import annotations

import argparse
from pathlib import Path

from tfg._sim import require_hil_sim
from tfg.cli import args as cli_args
from tfg.cli.bench_units import KINDS


def add_parser(bench_sub: argparse._SubParsersAction) -> None:
    p = bench_sub.add_parser(
        "grasps", help="the grasp campaign: sampled objects grasped, held and carried",
        description=__doc__.splitlines()[0].split(": ", 1)[1] + " with the held / in-band / "
                    "failure tally per object type.")
    p.add_argument("--calib", default="calib/sim_unit.json",
                   help="a calib/<unit>.json file (default calib/sim_unit.json), 'default' "
                        "(the firmware's table) or 'rig' (the rig's quick calibration)")
    p.add_argument("--n", type=cli_args.number(1, 100_000, integer=True), default=100,
                   help="objects per type (default 100)")
    p.add_argument("--kinds", nargs="+", choices=KINDS, default=list(KINDS),
                   help="object types (default all five)")
    p.add_argument("--seed", type=cli_args.SEED, default=0, help="object seed")
    p.add_argument("--chip-n", type=cli_args.number(0, 100_000, integer=True), default=20,
                   help="chips closed on at their break force (default 20; 0: none)")
    p.add_argument("--jobs", type=cli_args.number(1, 64, integer=True), default=2,
                   help="worker processes (default 2)")
    p.add_argument("--tactile", action="store_true", help="simulate the tactile pads too")
    p.add_argument("--json", type=Path, default=None, help="write every trial here (JSON)")
    p.set_defaults(run=_run)


def _run(args: argparse.Namespace) -> int:
    campaign = require_hil_sim("hil_sim.scenarios.grasp_campaign")
    argv = ["--calib", args.calib, "--n", str(args.n), "--kinds", ",".join(args.kinds),
            "--seed", str(args.seed), "--chip-n", str(args.chip_n), "--jobs", str(args.jobs)]
    argv += ["--tactile"] * args.tactile + ["-q"] * bool(args.quiet)
    if args.json is not None:
        argv += ["--json", str(args.json)]
    return campaign.main(argv)
