# SPDX-License-Identifier: Apache-2.0
"""``tfg calib``: measure a unit's force map (`force`), check a file (`show`), write the
reference build's default (`default`), run the thermal drift test (`thermal`)."""

from __future__ import annotations

import argparse
import re
import sys

from tfg.calib.record import load_calibration, save_calibration
from tfg.cli import args as cli_args
from tfg.cli import output

_UNIT_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")
PROC_LIMIT_S = 300.0
RESIDUAL_LIMIT_N = 0.2
#: A load-cell board's serial rate (bit/s): what UARTs and USB bridges offer.
GAUGE_BAUD = cli_args.number(300, 4_000_000, "bit/s", integer=True)


def unit_name(text: str) -> str:
    if not _UNIT_RE.match(text):
        raise argparse.ArgumentTypeError(
            f"unit names are 1-64 letters, digits, '_', '.', '-' (got {text!r})")
    return text


def pwm_list(text: str) -> tuple[int, ...]:
    try:
        pwms = tuple(int(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"PWM steps are comma-separated integers like 10,20,45 (got {text!r})") from None
    if len(pwms) < 2 or any(not 0 < p <= 300 for p in pwms) or list(pwms) != sorted(set(pwms)):
        raise argparse.ArgumentTypeError(
            f"PWM steps must be 2 or more, increasing, in 1..300 counts (got {text!r})")
    return pwms


def add_parser(sub: argparse._SubParsersAction) -> None:
    cal = sub.add_parser("calib",
                         help="force calibration: measure, show, default, thermal, push, pull",
                         description="Per-unit force calibration (PWM -> grip force).")
    csub = cal.add_subparsers(dest="calib_command", metavar="WHAT", required=True)
    f = csub.add_parser("force", help="measure the force map of a unit and store it",
                        description="Step the calibration drive through PWM, read a reference "
                                    "gauge at each settled step, fit a monotone map, detect "
                                    "the friction floor, save calib/<unit>.json, push it to "
                                    "the device, read it back, plot it.")
    f.add_argument("--sim", action="store_true",
                   help="the simulated gripper with a simulated load cell, in this process")
    f.add_argument("--port", metavar="PORT",
                   help="a gripper on this port, driven over the host link (or a virtual one: "
                        "`tfg sim gripper --load-cell`); with --gauge serial or manual")
    f.add_argument("--push", action="store_true",
                   help="with --port: store the result on the gripper and read it back "
                        "(--sim always does)")
    f.add_argument("--hold-ms", type=_hold_ms, default=200, metavar="MS",
                   help="with --port: least hold of each step before the gauge is read "
                        "(default 200)")
    f.add_argument("--gauge-width-mm", type=cli_args.number(0.0, 200.0, "mm", above_lo=True),
                   default=20.0, metavar="MM",
                   help="with --port: width of the gauge between the fingers; the jaw closes "
                        "fast to 3 mm outside it, then slowly (default 20)")
    f.add_argument("--unit", required=True, type=unit_name, help="unit name (file name, id)")
    f.add_argument("--out", metavar="JSON", help="output file (default calib/<unit>.json)")
    f.add_argument("--plot", metavar="PNG", help="also draw the PWM-force figure here")
    f.add_argument("--gauge", choices=("sim", "serial", "manual", "interactive"),
                   default="sim",
                   help="reference: the simulated HX711 load cell (default), an HX711-style "
                        "board streaming one reading per line on a serial port (with --sim: "
                        "the simulated board on a pseudo-terminal), or readings typed at a "
                        "prompt per step (manual = interactive)")
    f.add_argument("--gauge-port", metavar="PORT",
                   help="serial port of the gauge board (--gauge serial, real unit)")
    f.add_argument("--gauge-baud", type=GAUGE_BAUD, default=115200, metavar="BPS",
                   help="gauge board baud rate (default 115200)")
    f.add_argument("--gauge-unit", choices=("N", "g"), default="N",
                   help="what the board's lines count: newtons (default) or grams-force")
    f.add_argument("--pwm", type=pwm_list, help="PWM steps, counts (default: 16 steps 7..230)")
    f.set_defaults(run=_run_force)
    s = csub.add_parser("show", help="check a calibration file and print it",
                        description="Load a calibration file; refuse it if it is not usable.")
    s.add_argument("file", help="the calibration file (calib/<unit>.json)")
    s.add_argument("--unit", type=unit_name, help="refuse a file for any other unit")
    s.set_defaults(run=_run_show)
    d = csub.add_parser("default", help="write the reference build's default calibration",
                        description="The firmware's default table as a calibration file, "
                                    "written to --out (required: the repo's tracked "
                                    "calib/default_reference.json is only rewritten when named "
                                    "there).")
    d.add_argument("--out", required=True, metavar="JSON",
                   help="file to write, e.g. my_default.json (the repo's: "
                        "calib/default_reference.json)")
    d.set_defaults(run=_run_default)
    t = csub.add_parser("thermal", help="the 20 %% PWM / 20 min thermal drift test",
                        description="Hold at the force 20 % PWM gives at the calibration "
                                    "temperature for 20 min, once per thermal compensation "
                                    "mode (none, sensor, model); print each mode's drift, "
                                    "draw force against time.")
    t.add_argument("--sim", action="store_true", default=True,
                   help="the simulated unit (the default without --port)")
    t.add_argument("--port", metavar="PORT",
                   help="a gripper on this port, over the host link, with a gauge between the "
                        "fingers (--gauge serial --gauge-port G, or manual)")
    t.add_argument("--gauge", choices=("serial", "manual"), default=None,
                   help="with --port: the reference read during the hold")
    t.add_argument("--gauge-port", metavar="PORT", help="serial port of the gauge board")
    t.add_argument("--gauge-baud", type=GAUGE_BAUD, default=115200, metavar="BPS",
                   help="gauge board baud rate (default 115200)")
    t.add_argument("--gauge-unit", choices=("N", "g"), default="N",
                   help="what the board's lines count: newtons (default) or grams-force")
    t.add_argument("--sample-s", type=cli_args.number(0.0, 3600.0, "s", above_lo=True),
                   default=10.0, metavar="S",
                   help="with --port: read the gauge every S seconds (default 10)")
    t.add_argument("--cool-minutes", type=cli_args.number(0.0, 600.0, "min"), default=20.0,
                   metavar="MIN",
                   help="with --port: cool down this long between modes (default 20)")
    t.add_argument("--minutes", type=_positive_minutes, default=20.0,
                   help="hold length per mode, minutes (simulated ones without --port; "
                        "default 20, the paper's)")
    t.add_argument("--period-us", type=int, default=100_000, choices=(1000, 10_000, 100_000),
                   help="bus cycle during the hold (default 100000: nothing moves in a hold, "
                        "and 10 ms gives the same drift at the end to ~0.05 %%)")
    t.add_argument("--rig", choices=("servo", "plant"), default="servo",
                   help="servo: both shafts against rigid stops (the headline); plant: a "
                        "stiff block in the gripper plant (friction hides small drift)")
    t.add_argument("--modes", type=_modes, default=("none", "sensor", "model"),
                   help="comma-separated compensation modes (default none,sensor,model)")
    t.add_argument("--png", default="out/thermal_drift.png", metavar="PNG",
                   help="force against time (default out/thermal_drift.png)")
    t.add_argument("--json", action="store_true", help="print the figures as JSON")
    t.set_defaults(run=_run_thermal)


_hold_ms = cli_args.number(20, 10_000, "ms", integer=True)
_positive_minutes = cli_args.number(0.1, 600.0, "min")


def _modes(text: str) -> tuple[str, ...]:
    modes = tuple(m.strip() for m in text.split(",") if m.strip())
    if not modes or any(m not in ("none", "sensor", "model") for m in modes):
        raise argparse.ArgumentTypeError(
            f"modes are a comma-separated choice of none, sensor, model (got {text!r})")
    return modes


def _gauge_checks(args: argparse.Namespace) -> None:
    if args.sim and args.port:
        raise ValueError("--sim and --port exclude each other: the simulated rig in this "
                         "process, or a gripper on a port")
    if args.port and args.gauge == "sim":
        raise ValueError("a gripper on a port needs a real reference: --gauge serial "
                         "--gauge-port G (a load-cell board) or --gauge manual")
    if args.gauge != "serial" and args.gauge_port:
        raise ValueError("--gauge-port is for --gauge serial")
    if args.gauge == "serial" and args.sim and args.gauge_port:
        raise ValueError("with --sim the serial gauge is the simulated HX711 board on a "
                         "pseudo-terminal: drop --gauge-port (a board on a real port measures "
                         "the gripper on --port)")
    if args.gauge == "serial" and not args.sim and not args.gauge_port:
        raise ValueError("--gauge serial needs --gauge-port PORT (the load-cell board's "
                         "serial port, e.g. /dev/ttyUSB1)")


def _run_force(args: argparse.Namespace) -> int:
    from tfg.calib.gauges import ManualGauge
    from tfg.calib.plot import plot_calibration
    from tfg.calib.procedure import DEFAULT_PWMS, run_sim

    _gauge_checks(args)
    if args.port:
        from tfg.cli import calib_force_link

        return calib_force_link.run(args)
    if not args.sim:
        raise ValueError("say where the gripper is: --port PORT (over the host link) or --sim "
                         "(the simulated rig)")
    gauge = "manual" if args.gauge == "interactive" else args.gauge
    manual = ManualGauge() if gauge == "manual" else None
    res = run_sim(args.unit, args.pwm or DEFAULT_PWMS, gauge=gauge, manual=manual,
                  gauge_unit=args.gauge_unit)
    out = save_calibration(res.doc, args.out or f"calib/{args.unit}.json")
    for p in res.fit.points:
        res_txt = "" if p.residual_N is None else f"  residual {p.residual_N:+.3f} N"
        flag = f"  FLAGGED: {', '.join(p.flags)} (not used)" if p.flags else ""
        print(f"PWM {p.pwm_counts:4d}  {p.force_N:8.3f} N{res_txt}{flag}")
    fr = res.doc["friction"]
    print(f"friction floor: breakaway {fr['pwm_breakaway_counts']} counts, running "
          f"{fr['pwm_running_counts']} counts")
    print(f"fit residual: {res.fit.residual_rms_N:.3f} N RMS over "
          f"{res.doc['fit']['n_used']} of {len(res.fit.points)} steps")
    if res.fit.residual_rms_N > RESIDUAL_LIMIT_N:
        print(f"warning: residual above {RESIDUAL_LIMIT_N} N RMS: check the gauge and its "
              "placement, then run again")
    print(f"simulated time: {res.sim_duration_s:.1f} s"
          + ("" if res.sim_duration_s < PROC_LIMIT_S else " (over the 5 min budget)"))
    print(f"saved {out}")
    if args.plot:
        print(f"plot {plot_calibration(res.doc, args.plot)}")
    if res.put_rc != 0:
        raise RuntimeError(f"device refused the calibration (tfg_err {res.put_rc})")
    if not res.readback_ok:
        raise RuntimeError("device read-back differs from what was pushed")
    print("pushed to the device, read back identical")
    return 0


def _run_show(args: argparse.Namespace) -> int:
    doc = load_calibration(args.file, unit=args.unit)
    fr = doc["friction"]
    print(f"{args.file}: unit {doc['unit']} (id {doc['unit_id']}), schema {doc['schema']}, "
          f"{doc['temp_C']} degC, breakaway {fr['pwm_breakaway_counts']} / running "
          f"{fr['pwm_running_counts']} counts")
    for p in doc["table"]:
        print(f"  PWM {p['pwm_counts']:4d}  {p['force_N']:8.3f} N")
    if "fit" in doc:
        print(f"fit residual {doc['fit']['residual_rms_N']} N RMS")
    for p in doc.get("points", []):
        if p.get("flags"):
            print(f"  flagged: PWM {p['pwm_counts']} {p['force_N']} N: {', '.join(p['flags'])}",
                  file=sys.stdout)
    return 0


def _run_default(args: argparse.Namespace) -> int:
    from tfg.calib.procedure import default_reference_doc

    print(f"saved {save_calibration(default_reference_doc(), args.out)}")
    return 0


def _run_thermal(args: argparse.Namespace) -> int:

    from tfg.calib.thermal import plot_thermal, report_lines, run_sim

    if args.port:
        from tfg.cli import calib_thermal_link

        return calib_thermal_link.run(args)
    if args.gauge or args.gauge_port:
        # A gauge reads a real gripper: without --port this would run the simulation and
        # quietly ignore it.
        raise ValueError("--gauge and --gauge-port read a gripper on --port PORT; without "
                         "--port the test runs on the simulated unit and needs no gauge")
    from tfg.cli import progress

    def each(items, n):
        return progress.steps(items, n, "thermal modes", enabled=not (args.json or args.quiet))

    results = run_sim(args.minutes, args.period_us, args.rig, args.modes, each=each)
    title = (f"thermal drift at 20 % PWM, {args.minutes:g} min, 25 degC ambient "
             f"(simulated, {args.rig} rig)")
    png = plot_thermal(results, args.png, title)
    if args.json:
        print(output.dumps({"minutes": args.minutes, "period_us": args.period_us,
                          "rig": args.rig, "png": str(png),
                          "modes": [r.as_dict() for r in results]}, indent=1))
    else:
        print(f"thermal drift test: {args.minutes:g} min at 20 % PWM (simulated, {args.rig} "
              f"rig, bus every {args.period_us / 1000:g} ms)")
        for line in report_lines(results):
            print(line)
        print(f"plot {png}")
    return 0
