# SPDX-License-Identifier: Apache-2.0
"""``tfg monitor --port P``: a live view of one gripper (state, force, width, temperatures,
faults, link counters), redrawn in place with plain ANSI escapes; ``--once``/``--count N`` and
``--json`` (one object per line) for scripts and tests."""

from __future__ import annotations

import argparse
import sys

from tfg.cli import args as cli_args
from tfg.cli import device_cmd, output

#: Link counters shown (LinkStatus fields), most telling first.
COUNTERS = (
    "rx_frames",
    "tx_frames",
    "tx_tlm_dropped",
    "rx_err_crc",
    "rx_err_cobs",
    "rx_lost",
    "rx_dup",
    "tx_prio_refused",
)
#: ANSI: cursor home + clear screen (no curses needed).
CLEAR = "\x1b[H\x1b[2J"


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "monitor",
        help="live view of a gripper: state, force, width, temperatures, faults",
        description="Stream the gripper's state telemetry and link counters and redraw them "
        "in place (Ctrl-C to stop).",
    )
    cli_args.gripper_port(p)
    p.add_argument(
        "--rate",
        type=cli_args.number(0.0, 1000.0, "Hz", above_lo=True),
        default=10.0,
        help="samples shown per second, Hz (default 10)",
    )
    n = p.add_mutually_exclusive_group()
    n.add_argument("--once", action="store_true", help="print one sample and exit")
    n.add_argument("--count", type=cli_args.COUNT, default=None, help="print N samples and exit")
    p.add_argument("--json", action="store_true", help="one JSON object per sample, per line")
    p.set_defaults(run=_run)


def sample_dict(state, link_status) -> dict:
    """One monitor sample as plain data (state fields, fault names, link counters)."""
    d = device_cmd._state_dict(state)
    d["link"] = {k: getattr(link_status, k) for k in COUNTERS} if link_status is not None else None
    return d


def render(port: str, info, state, link_status) -> str:
    """The screen for one sample (no escapes)."""
    faults = (
        ",".join(f.name for f in type(state.fault_flags) if f in state.fault_flags and f.name)
        or "none"
    )
    lines = [
        f"TF-Gripper {info.unit_serial} on {port}  firmware {info.fw_version}  "
        f"calibration {info.calib_id}",
        f"  state        {state.grasp_state}",
        f"  force        {state.force_N:7.2f} N   target {state.target_force_N:.2f} N   "
        f"ceiling {state.ceiling_N:.1f} N",
        f"  width        {state.width_mm:7.2f} mm  finger speed {state.finger_vel_mm_s[0]:+.1f} "
        f"/ {state.finger_vel_mm_s[1]:+.1f} mm/s",
        f"  servos       {state.servo_temp_C[0]:5.1f} / {state.servo_temp_C[1]:5.1f} degC   "
        f"PWM {state.goal_pwm[0]} / {state.goal_pwm[1]}",
        f"  faults       {faults}",
        f"  slip         {state.slip_score:.3f}   telemetry dropped {state.tlm_dropped}",
    ]
    if link_status is not None:
        lines.append(
            "  link         " + "  ".join(f"{k} {getattr(link_status, k)}" for k in COUNTERS)
        )
    return "\n".join(lines)


def _run(args: argparse.Namespace) -> int:
    count = 1 if args.once else args.count
    if count is not None and count <= 0:
        raise ValueError(f"--count must be at least 1 (got {count})")
    live = count is None and not args.json and sys.stdout.isatty()
    # An unplug does not end the view: the port is re-opened when it comes back (30 s);
    # nor does noise that swallows the link's frames: it handshakes until answered.
    with device_cmd._session(args.port, reconnect=True) as g:
        g.configure_telemetry(state_hz=max(args.rate, 1.0), link_status_period_ms=500)
        shown = 0
        period_s = 1.0 / args.rate
        next_t = g.t.clock()
        for s in g.telemetry():
            if g.t.clock() < next_t:
                continue
            next_t += period_s
            if args.json:
                print(output.dumps(sample_dict(s, g.link_status)), flush=True)
            else:
                screen = render(args.port, g.info, s, g.link_status)
                print((CLEAR if live else "") + screen, flush=True)
            shown += 1
            if count is not None and shown >= count:
                break
    return 0
