# SPDX-License-Identifier: Apache-2.0
"""``tfg bench bus-faults --record``: the reliability results file.

Two tables, written by the benchmark itself: the bus fault campaign swept over fault
rates (``hil_sim.scenarios.fault_campaign``), and the hostile-input table of the command
line (``tfg.cli.hostile``: every numeric option, every file reader). JSON with the machine,
commit and command; the Markdown beside it is generated from that JSON alone.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path

from tfg._sim import require_hil_sim
from tfg.cli import hostile

SWEEP_P_FAULT = (0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5)
"""Fault rates of the sweep (probability of a fault per reply-bearing request)."""
FORMAT = "tfg-reliability/1"


def sweep(cycles: int, seed: int, each: Callable = lambda items, n: items) -> list[dict]:
    """One campaign per fault rate: what was injected and what the firmware missed."""
    campaign = require_hil_sim("hil_sim.scenarios.fault_campaign")
    rows = []
    for p in each(SWEEP_P_FAULT, len(SWEEP_P_FAULT)):
        r = campaign.run_fault_campaign(cycles=cycles, seed=seed, p_fault=p)
        rows.append({
            "p_fault": p, "cycles": r.cycles, "faults": r.faults,
            "faults_by_kind": dict(sorted(r.faults_by_kind.items())),
            "samples_checked": r.samples_checked,
            "undetected_corruptions": len(r.undetected_corruptions),
            "unreported_faults": len(r.unreported_faults),
            "unreported_by_kind": _by_kind(r.unreported_faults),
            "unobservable_missing_servo": len(r.unobservable_faults),
            "worst_recovery_cycles": r.worst_recovery_cycles,
            "slow_recoveries": len(r.slow_recoveries),
        })
    return rows


def _by_kind(faults) -> dict[str, int]:
    out: dict[str, int] = {}
    for f in faults:
        out[f.kind] = out.get(f.kind, 0) + 1
    return dict(sorted(out.items()))


def hostile_table() -> list[dict]:
    """Every hostile case run in this process: exit status, stderr lines, verdict."""
    with tempfile.TemporaryDirectory(prefix="tfg_hostile_") as tmp:
        cases = hostile.number_cases() + hostile.file_cases(Path(tmp))
        rows = []
        for case in cases:
            out = hostile.run(case)
            first = out.lines[0] if out.lines else ""
            rows.append({"command": case.command, "target": case.target, "value": case.value,
                         "exit": out.exit_code, "stderr_lines": len(out.lines), "ok": out.ok,
                         # The temporary path changes every run; the message is what counts.
                         "message": first.replace(tmp, "<tmp>")})
    return rows


def record(path: Path, command: str, rows: list[dict], cases: list[dict]) -> None:
    """Write the JSON and the Markdown generated from it (same name, .md)."""
    from tfg.cli.output import dumps
    from tfg.fileio import write_atomic

    machine = require_hil_sim("hil_sim.scenarios.force_bench").machine()
    body = {"format": FORMAT, "command": command, "machine": machine,
            "bus_faults": rows, "hostile_input": cases}
    write_atomic(path, dumps(body, indent=1) + "\n")
    write_atomic(path.with_suffix(".md"), markdown(body))


def markdown(body: dict) -> str:
    """The results page, from the JSON body alone."""
    m = body["machine"]
    lines = ["# Reliability", "",
             f"`{body['command']}` on {m['host']} ({m['cpus']} CPUs, commit {m['commit']}); "
             "written by the benchmark from the JSON beside this file.", "",
             "## Bus faults against the fault rate", "",
             "Firmware 1 kHz bus cycle in lockstep with two simulated XL430s while the wire "
             "drops bytes, flips bits, delivers late, loses a servo, adds garbage and "
             "corrupts requests (`hil_sim/src/hil_sim/faults.py`). *Unreported*: a fault "
             "that left no trace in the firmware (a missing servo must be charged to that "
             "servo's own lost replies). *Unobservable*: a servo off the bus only while the "
             "firmware asked the other one, which no firmware can see. *Slow*: recoveries "
             "longer than 3 cycles after the fault ended.", "",
             "| p_fault | cycles | faults | missing servo | undetected corruptions | "
             "unreported | unobservable | worst recovery (cycles) | slow |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in body["bus_faults"]:
        lines.append(f"| {r['p_fault']} | {r['cycles']} | {r['faults']} | "
                     f"{r['faults_by_kind'].get('missing_servo', 0)} | "
                     f"{r['undetected_corruptions']} | {r['unreported_faults']} | "
                     f"{r['unobservable_missing_servo']} | {r['worst_recovery_cycles']} | "
                     f"{r['slow_recoveries']} |")
    cases = body["hostile_input"]
    bad = [c for c in cases if not c["ok"]]
    lines += ["", "## Hostile input to the command line", "",
              f"{len(cases)} cases: every numeric option with "
              f"{', '.join(hostile.HOSTILE_NUMBERS)} (those outside its range), and every "
              f"file reader with a {', '.join(hostile.FILE_KINDS)} file. "
              f"Refused in one line with exit 2: {len(cases) - len(bad)} of {len(cases)}.", "",
              "| command | option / input | value | exit | lines | message |",
              "|---|---|---|---:|---:|---|"]
    for c in bad + [c for c in cases if c["target"] == "file"]:
        msg = c["message"].replace("|", "\\|")
        lines.append(f"| {c['command']} | {c['target']} | {c['value']} | {c['exit']} | "
                     f"{c['stderr_lines']} | {msg} |")
    per_option: dict[tuple[str, str], int] = {}
    for c in cases:
        if c["target"] != "file" and c["ok"]:
            key = (c["command"], c["target"])
            per_option[key] = per_option.get(key, 0) + 1
    lines += ["", f"Numeric options refused every hostile value ({len(per_option)} options): "
              + ", ".join(f"`{cmd} {opt}` ({n})" for (cmd, opt), n in sorted(per_option.items()))
              + ".", ""]
    return "\n".join(lines)
