# SPDX-License-Identifier: Apache-2.0
"""``tfg tactile``: view and record tactile frames (simulated device, FlexiTac, recording)."""

from __future__ import annotations

import argparse

from tfg.cli import args as cli_args

#: Default run over the host link (s): the grasp it starts reaches contact and settles.
LINK_SECONDS = 2.5


def add_parser(sub: argparse._SubParsersAction) -> None:
    tac = sub.add_parser("tactile", help="tactile pads: live view, snapshot, record",
                         description="Tactile frames of both pads, from the simulated device "
                                     "(host-compiled firmware + simulated pads), a FlexiTac "
                                     "board, or a recording.")
    tsub = tac.add_subparsers(dest="tactile_command", metavar="WHAT", required=True)
    for name, helptext in (("view", "heatmap of both pads with the features"),
                           ("record", "record frames, features and events to .npz")):
        p = tsub.add_parser(name, help=helptext, description=helptext)
        src = p.add_mutually_exclusive_group()
        src.add_argument("--sim", action="store_true", help="the simulated device (default)")
        src.add_argument("--flexitac", metavar="PORT", help="a FlexiTac board on PORT (2 Mbit/s)")
        src.add_argument("--replay", metavar="FILE", help="a recording (.npz)")
        src.add_argument("--gripper", action="store_true",
                         help="the virtual gripper in this process, grasping a tomato "
                              "(frames over the host link)")
        src.add_argument("--port", metavar="PORT",
                         help="a TF-Gripper over the host link (or `tfg sim gripper`'s pty)")
        p.add_argument("--rows", type=cli_args.number(1, 64, integer=True), default=None,
                       help="FlexiTac rows (default: read off the stream's frame length)")
        p.add_argument("--cols", type=cli_args.number(2, 128, integer=True), default=None,
                       help="FlexiTac columns, split into two pads (default 32, or read off "
                            "the stream when --rows is given)")
        p.add_argument("--seconds", type=cli_args.SECONDS, default=None,
                       help="how long to run, s (default 1; with --gripper or --port "
                            f"{LINK_SECONDS:g}: its grasp touches the tomato after ~1.2 s)")
        if name == "view":
            p.add_argument("--snapshot", metavar="PNG",
                           help="write the last frame to PNG instead of a window (headless)")
            p.add_argument("--text", action="store_true",
                           help="draw the heatmap in this terminal (the default without a "
                                "display); piped: the last frame as plain text")
            p.add_argument("--vmax", type=cli_args.number(0.0, 4095.0, "counts", above_lo=True),
                           default=1500.0,
                           help="top of the colour scale, counts (fixed, default 1500)")
            p.set_defaults(run=_run_view)
        else:
            p.add_argument("--out", required=True, metavar="NPZ", help="output file (.npz)")
            p.set_defaults(run=_run_record)


def _source(args: argparse.Namespace):
    from tfg.tactile import sources

    if args.flexitac:
        return sources.FlexiTacDevice(args.flexitac, args.rows, args.cols)
    if args.replay:
        return sources.ReplaySource(args.replay)
    if args.gripper or args.port:
        return sources.LinkDevice(args.port)
    return sources.SimDevice()


def _seconds(args: argparse.Namespace) -> float:
    if args.seconds is not None:
        return args.seconds
    return LINK_SECONDS if args.gripper or args.port else 1.0


def _run_view(args: argparse.Namespace) -> int:
    from tfg.tactile import term_view, view
    from tfg.tactile.stream import TactileStream

    src = _source(args)
    stream = TactileStream(src.pads, src.rows, src.cols, src.name)
    args.seconds = _seconds(args)
    frames = src.frames(args.seconds, stream)
    if args.snapshot:
        last = None
        for frame in frames:
            last = frame
        if last is None:
            raise RuntimeError(f"no frame from {src.name} in {args.seconds} s")
        path = view.snapshot(last, args.snapshot, args.vmax, f"{src.name}: frame {last.seq}")
        kinds = ", ".join(sorted({e[2] for e in stream.events})) or "none"
        print(f"{path}: frame {last.seq} at {last.t_us / 1e6:.3f} s; events: {kinds}")
        return 0
    if args.text or not view.has_display():
        n = term_view.show(frames, args.vmax)
    else:
        n = view.live(frames, args.vmax)
    print(f"shown {n} frames from {src.name}")
    return 0


def _run_record(args: argparse.Namespace) -> int:
    from tfg.tactile.stream import TactileStream

    src = _source(args)
    stream = TactileStream(src.pads, src.rows, src.cols, src.name)
    for f in src.frames(_seconds(args), stream):
        stream.add(f)
    path = stream.save(args.out)
    print(f"{path}: {len(stream.frames)} frames, {len(stream.events)} events, "
          f"{stream.frames_lost} frames lost, {stream.malformed} malformed dropped")
    return 0
