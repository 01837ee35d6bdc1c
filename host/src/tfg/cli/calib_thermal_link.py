# SPDX-License-Identifier: Apache-2.0
"""``tfg calib thermal --port P --gauge serial|manual``: the drift test of a gripper over the
host link (tfg.calib.thermal_link), the gauge clamped between its fingers."""

from __future__ import annotations

import argparse

from tfg.cli import output


def _checks(args: argparse.Namespace) -> None:
    if args.gauge is None:
        raise ValueError(
            "a gripper on a port needs a gauge between its fingers: --gauge "
            "serial --gauge-port G (a load-cell board) or --gauge manual"
        )
    if args.gauge == "serial" and not args.gauge_port:
        raise ValueError(
            "--gauge serial needs --gauge-port PORT (the load-cell board's "
            "serial port, e.g. /dev/ttyUSB1)"
        )
    if args.gauge != "serial" and args.gauge_port:
        raise ValueError("--gauge-port is for --gauge serial")
    if not 0.5 <= args.sample_s <= 600:
        raise ValueError(f"--sample-s must be 0.5..600 s (got {args.sample_s:g})")
    if not 0 <= args.cool_minutes <= 600:
        raise ValueError(f"--cool-minutes must be 0..600 (got {args.cool_minutes:g})")


def run(args: argparse.Namespace) -> int:
    from tfg.calib.gauges import ManualGauge, SerialGauge
    from tfg.calib.thermal import plot_thermal, report_lines
    from tfg.calib.thermal_link import run_link
    from tfg.cli import device_cmd
    from tfg.link.calib_record import RecordError, decode_record

    _checks(args)
    with device_cmd._session(args.port) as g:
        rec, _ = g.calib_get()
        try:
            table = decode_record(rec)["table"]
        except RecordError as exc:
            raise RuntimeError(
                f"{args.port}: the gripper's calibration record is unusable ({exc})"
            ) from None
        reader = (
            SerialGauge(args.gauge_port, args.gauge_baud, wait=g.wait, unit=args.gauge_unit)
            if args.gauge == "serial"
            else ManualGauge(idle=g.wait)
        )
        try:
            results = run_link(
                g, reader, table, args.modes, args.minutes, args.sample_s, args.cool_minutes * 60.0
            )
        finally:
            if isinstance(reader, SerialGauge):
                reader.close()
    title = f"thermal drift at 20 % PWM, {args.minutes:g} min ({args.port}, {args.gauge} gauge)"
    png = plot_thermal(results, args.png, title)
    if args.json:
        print(
            output.dumps(
                {
                    "minutes": args.minutes,
                    "port": args.port,
                    "gauge": args.gauge,
                    "sample_s": args.sample_s,
                    "png": str(png),
                    "modes": [r.as_dict() for r in results],
                },
                indent=1,
            )
        )
    else:
        print(
            f"thermal drift test: {args.minutes:g} min at 20 % PWM per mode on {args.port} "
            f"({args.gauge} gauge every {args.sample_s:g} s)"
        )
        for line in report_lines(results):
            print(line)
        print(f"plot {png}")
    return 0
