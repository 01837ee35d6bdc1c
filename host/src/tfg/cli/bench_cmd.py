# SPDX-License-Identifier: Apache-2.0
"""``tfg bench``: benchmarks with recorded results (never asserted as tests)."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from tfg._sim import require_hil_sim
from tfg.cli import args as cli_args
from tfg.cli import bench_force, bench_grasps, bench_nn, bench_units, output, train_cmd


def add_parser(sub: argparse._SubParsersAction) -> None:
    bench = sub.add_parser("bench", help="benchmarks (bus cycle, decoder throughput, force loop)",
                           description="Benchmarks; record their output with the machine.")
    bench_sub = bench.add_subparsers(dest="bench_command", metavar="WHAT", required=True)
    bus = bench_sub.add_parser(
        "bus", help="bus cycle at 1/2/4 Mbps on the simulated wire + decoder MB/s",
        description="Bus cycle (SYNC_WRITE Goal PWM + SYNC_READ feedback, 2 servos) measured "
                    "on the simulated wire in lockstep with the firmware at 1, 2 and 4 Mbps, "
                    "beside the byte-count limit; then the C decoder's throughput on this host.")
    bus.add_argument("--cycles", type=cli_args.number(1, 10**7, integer=True), default=2000,
                     help="cycles per rate (default 2000)")
    bus.add_argument("--json", action="store_true", help="print results as JSON")
    bus.set_defaults(run=_run_bus)
    bench_nn.add_parser(bench_sub)
    bench_force.add_parser(bench_sub)
    bench_units.add_parser(bench_sub)
    bench_grasps.add_parser(bench_sub)
    train_cmd.add_bench_parser(bench_sub)
    faults = bench_sub.add_parser(
        "bus-faults", help="bus cycles with injected wire faults, checked against the truth",
        description="Run the firmware's 1 kHz bus cycle for N cycles while the simulated wire "
                    "drops bytes, flips bits, delivers late, loses a servo, adds garbage and "
                    "corrupts requests; report undetected corruptions, unreported faults and "
                    "the worst recovery in cycles.")
    faults.add_argument("--cycles", type=cli_args.number(1, 10**8, integer=True), default=10_000,
                        help="cycles (default 10000)")
    faults.add_argument("--seed", type=cli_args.SEED, default=1, help="fault RNG seed (default 1)")
    faults.add_argument("--p-fault", type=cli_args.number(0.0, 1.0), default=0.05,
                        help="probability of a fault per request (default 0.05)")
    faults.add_argument("--record", type=Path, default=None,
                        help="instead: sweep p-fault 0.01..0.5 (--cycles each) and run the "
                             "command line's hostile-input table; write JSON (and a .md "
                             "beside) to this path, e.g. results/reliability.json")
    faults.set_defaults(run=_run_bus_faults)


def _run_bus(args: argparse.Namespace) -> int:
    bus_bench = require_hil_sim("hil_sim.scenarios.bus_bench")
    result = bus_bench.run_bus_bench(cycles=args.cycles)
    if args.json:
        output.emit(result.as_dict(), indent=2)
    else:
        print(result.render())
    return 0


def _run_bus_faults(args: argparse.Namespace) -> int:
    if args.cycles <= 0 or not 0.0 <= args.p_fault <= 1.0:
        raise ValueError("--cycles must be positive and --p-fault within 0..1")
    if args.record is not None:
        return _record_reliability(args)
    campaign = require_hil_sim("hil_sim.scenarios.fault_campaign")
    report = campaign.run_fault_campaign(cycles=args.cycles, seed=args.seed, p_fault=args.p_fault)
    print(report.render())
    clean = not (report.undetected_corruptions or report.unreported_faults
                 or report.slow_recoveries)
    return 0 if clean else 1


def _record_reliability(args: argparse.Namespace) -> int:
    from tfg.cli import bench_reliability, progress

    def each(items, n):
        return progress.steps(items, n, "fault rates", enabled=not args.quiet)

    rows = bench_reliability.sweep(args.cycles, args.seed, each)
    cases = bench_reliability.hostile_table()
    command = "tfg " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    bench_reliability.record(args.record, command, rows, cases)
    for r in rows:
        print(f"p_fault {r['p_fault']:<5} faults {r['faults']:>5}  unreported "
              f"{r['unreported_faults']}  unobservable {r['unobservable_missing_servo']}  "
              f"undetected {r['undetected_corruptions']}  worst recovery "
              f"{r['worst_recovery_cycles']} cycles")
    bad = sum(not c["ok"] for c in cases)
    print(f"hostile input: {len(cases) - bad} of {len(cases)} refused in one line, exit 2")
    print(f"wrote {args.record} and {args.record.with_suffix('.md')}")
    return 0 if bad == 0 else 1
