# SPDX-License-Identifier: Apache-2.0
"""``tfg calib force --port P``: the calibration of a gripper over the host link, with a
load-cell board on a serial port (``--gauge serial --gauge-port G``) or a gauge read by a
person (``--gauge manual``). The procedure is tfg.calib.link_procedure."""

from __future__ import annotations

import argparse
import logging

log = logging.getLogger(__name__)

RESIDUAL_LIMIT_N = 0.2


def _drivable(pwms: tuple[int, ...], active: dict) -> tuple[int, ...]:
    """The steps the firmware drives as asked under the stored record ``active``."""
    from tfg.calib.clamp import clamp_counts, drivable_steps, left_out_note

    points = [(e["pwm_counts"], int(round(e["force_N"] * 1000))) for e in active["table"]]
    clamp = clamp_counts(active["calib_id"], points)
    kept, dropped = drivable_steps(tuple(pwms), clamp)
    if dropped:
        log.warning(left_out_note(dropped, clamp))
    return kept


def run(args: argparse.Namespace) -> int:
    from tfg.calib.gauges import ManualGauge, SerialGauge
    from tfg.calib.link_procedure import TOUCH_N, LinkDevice, run_link
    from tfg.calib.plot import plot_calibration
    from tfg.calib.procedure import DEFAULT_PWMS, document
    from tfg.calib.record import save_calibration
    from tfg.cli import device_cmd, progress
    from tfg.link.calib_record import RecordError, decode_record, encode_record

    gauge = "manual" if args.gauge == "interactive" else args.gauge
    with device_cmd._session(args.port) as g:
        try:
            active = decode_record(g.calib_get()[0])
        except RecordError as exc:
            raise RuntimeError(
                f"{args.port}: the gripper's calibration record is unusable "
                f"({exc}): the jaw geometry comes from it"
            ) from None
        geometry = active["geometry"]
        pwms = _drivable(args.pwm or DEFAULT_PWMS, active)
        dev = LinkDevice(g)
        reader = None
        try:
            if gauge == "serial":
                reader = SerialGauge(
                    args.gauge_port, args.gauge_baud, wait=dev.wait, unit=args.gauge_unit
                )
                reader.readings()  # what the board printed before the run is stale

                def touched() -> bool:
                    return any(f > TOUCH_N for f in reader.readings())
            else:
                reader = ManualGauge(idle=dev.wait)
                touched = None  # the fingers stalling on the gauge
            res = run_link(
                dev,
                reader,
                geometry,
                args.unit,
                pwms,
                gauge_width_mm=args.gauge_width_mm,
                hold_ms=args.hold_ms,
                touched=touched,
                # A person typing each reading sees how far they are; a bar would garble
                # the prompts.
                each=lambda items, n: progress.steps(
                    items, n, "calibration steps", enabled=gauge == "serial" and not args.quiet
                ),
            )
        finally:
            if isinstance(reader, SerialGauge):
                reader.close()
            dev.close()
        doc = document(args.unit, res.table, res.fit, source=f"link/{gauge}", sim_s=None)
        doc["procedure"] = {
            "duration_s": round(res.duration_s, 3),
            "hold_ms": args.hold_ms,
            "gauge_width_mm": args.gauge_width_mm,
            "breakaway_measured_counts": res.breakaway_measured,
        }
        out = save_calibration(doc, args.out or f"calib/{args.unit}.json")
        _print_fit(res.fit, doc)
        print(f"procedure time: {res.duration_s:.1f} s")
        print(f"saved {out}")
        if args.plot:
            print(f"plot {plot_calibration(doc, args.plot)}")
        if not args.push:
            print(
                f"not stored on the gripper: `tfg calib push {out} --port {args.port}` "
                "(or run with --push)"
            )
            return 0
        rec = encode_record(doc)
        g.calib_put(rec, doc["calib_id"])
        back, back_id = g.calib_get()
    if back != rec or back_id != doc["calib_id"]:
        raise RuntimeError(
            f"{args.port}: the gripper reads back other bytes than were pushed: push again"
        )
    print(f"pushed calibration {doc['calib_id']} to {args.port}, read back identical")
    return 0


def _print_fit(fit, doc: dict) -> None:
    for p in fit.points:
        res_txt = "" if p.residual_N is None else f"  residual {p.residual_N:+.3f} N"
        flag = f"  FLAGGED: {', '.join(p.flags)} (not used)" if p.flags else ""
        print(f"PWM {p.pwm_counts:4d}  {p.force_N:8.3f} N{res_txt}{flag}")
    fr = doc["friction"]
    print(
        f"friction floor: breakaway {fr['pwm_breakaway_counts']} counts, running "
        f"{fr['pwm_running_counts']} counts"
    )
    print(
        f"fit residual: {fit.residual_rms_N:.3f} N RMS over {doc['fit']['n_used']} of "
        f"{len(fit.points)} steps"
    )
    if fit.residual_rms_N > RESIDUAL_LIMIT_N:
        print(
            f"warning: residual above {RESIDUAL_LIMIT_N} N RMS: check the gauge and its "
            "placement, then run again"
        )
