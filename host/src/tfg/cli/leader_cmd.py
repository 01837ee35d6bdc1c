# SPDX-License-Identifier: Apache-2.0
"""``tfg leader``: make a unit the teleoperation finger-ring leader, with the spring its rings
render (Gripper.set_leader_spring, then mode teleop_leader)."""

from __future__ import annotations

import argparse

from tfg.cli import args as cli_args
from tfg.cli import device_cmd
from tfg.link import messages as msgs

PUSH_MAX_N = msgs.LIMITS["teleop_push_max_mN"] / 1000


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "leader", help="the finger-ring leader of teleoperation: set its spring and switch to it",
        description="Set the spring the finger rings render (force = preload + stiffness x "
                    "squeeze past the rest width + damping x ring speed, never pushing a finger "
                    f"past --push-max, at most {PUSH_MAX_N:g} N), then switch the unit to "
                    "mode teleop_leader (only while IDLE). The spring is not stored: a reboot "
                    "starts from the firmware's default one.")
    device_cmd._port_args(p)
    p.add_argument("--k", type=cli_args.number(0.0, 5.0, "N/mm"), default=0.2,
                   help="stiffness per ring, N/mm (default 0.2)")
    p.add_argument("--rest-mm", type=cli_args.number(0.0, 200.0, "mm"), required=True,
                   help="ring opening where the spring starts, mm")
    p.add_argument("--preload", type=cli_args.number(0.0, PUSH_MAX_N, "N"), default=0.0,
                   help="force as soon as a ring is squeezed past rest, N (default 0)")
    p.add_argument("--damping", type=cli_args.number(0.0, 0.2, "N/(mm/s)"), default=0.0,
                   help="force per mm/s of ring speed, N/(mm/s) (default 0)")
    p.add_argument("--push-max", type=cli_args.number(0.0, PUSH_MAX_N, "N"),
                   default=PUSH_MAX_N, help=f"most a ring pushes a finger, N (default "
                                            f"{PUSH_MAX_N:g})")
    p.set_defaults(run=_run)


def _run(args: argparse.Namespace) -> int:
    from tfg.cli import verbs_cmd

    with device_cmd._session(args.port) as g:
        device_cmd._command(g.set_leader_spring, args.k, args.rest_mm, preload_N=args.preload,
                            damping_N_per_mm_s=args.damping, push_max_N=args.push_max)
        device_cmd._command(g.set_mode, "teleop_leader")
        return verbs_cmd._after(args, g, f"leader: {args.k:g} N/mm from {args.rest_mm:g} mm")
