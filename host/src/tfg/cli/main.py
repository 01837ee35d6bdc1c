# SPDX-License-Identifier: Apache-2.0
# PYTHON_ARGCOMPLETE_OK  (argcomplete's global completion looks for this marker)
"""Entry point of ``tfg``: subcommands, one-line errors, exit codes.

Exit codes: 0 ok, 1 the operation failed (e.g. a servo never answered),
2 bad usage or bad input, 130 interrupted, 141 the reader of stdout went away (``| head``).
"""

from __future__ import annotations

import argparse
import logging
import os
import sys

from tfg import __version__
from tfg._sim import SimNotInstalled
from tfg.cli import (
    args as cli_args,
)
from tfg.cli import (
    bench_cmd,
    calib_cmd,
    device_cmd,
    leader_cmd,
    link_cmds,
    move_cmd,
    nn_cmd,
    servo_cmd,
    sim_cmd,
    tactile_cmd,
    train_cmd,
    verbs_cmd,
)


class UserError(Exception):
    """An error the user can fix; printed as one line, exit code 2."""


class Parser(argparse.ArgumentParser):
    """argparse with usage errors in one line (what was wrong, where the help is), exit 2;
    subcommand parsers are made of the same class."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (try `{self.prog} --help`)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="tfg", description="TF-Gripper host toolchain (real board or simulation)."
    )
    parser.add_argument("--version", action="version", version=f"tfg {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="say what is going on, on stderr (-v: steps, -vv: every exchange)")
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="only errors on stderr")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    sim_cmd.add_parser(sub)
    servo_cmd.add_parser(sub)
    bench_cmd.add_parser(sub)
    nn_cmd.add_parser(sub)
    train_cmd.add_parser(sub)
    tactile_cmd.add_parser(sub)
    calib_cmd.add_parser(sub)
    device_cmd.add_parser(sub)
    move_cmd.add_parser(sub)  # tfg move (position mode)
    verbs_cmd.add_parser(sub)  # tfg stop, set-force, mode, clear-faults, reboot
    leader_cmd.add_parser(sub)
    link_cmds.add_parsers(sub)  # devices, monitor, flash, calib push/pull, bench link
    return parser


def _setup_logging(verbose: int, quiet: bool) -> None:
    """The standard logging module on stderr: warnings by default, -v steps, -vv exchanges,
    -q errors only. Results stay on stdout."""
    level = logging.ERROR if quiet else (logging.WARNING, logging.INFO, logging.DEBUG)[
        min(verbose, 2)]
    root = logging.getLogger("tfg")
    root.handlers.clear()
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("tfg: %(message)s" if verbose < 2 else
                                           "tfg %(name)s: %(message)s"))
    root.addHandler(handler)
    root.setLevel(level)
    root.propagate = False


def complete(parser: argparse.ArgumentParser, exit_method=os._exit, output_stream=None) -> None:
    """Answer the shell's tab completion (argcomplete) and exit, when the shell asks for it;
    on an ordinary run return at once, argcomplete not even imported."""
    if "_ARGCOMPLETE" not in os.environ:
        return
    import argcomplete

    argcomplete.autocomplete(parser, exit_method=exit_method, output_stream=output_stream)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    complete(parser)
    args = parser.parse_args(argv)
    _setup_logging(args.verbose, args.quiet)
    try:
        cli_args.resolve_port(args)
        rc = int(args.run(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, not at exit as a traceback
        return rc
    except BrokenPipeError:
        _silence_stdout()
        return 141
    except KeyboardInterrupt as exc:
        print("tfg: interrupted" + (f": {exc}" if str(exc) else ""), file=sys.stderr)
        return 130
    except (UserError, ValueError, SimNotInstalled) as exc:
        print(f"tfg: error: {exc}", file=sys.stderr)
        return 2
    except (OSError, RuntimeError) as exc:
        print(f"tfg: error: {exc}", file=sys.stderr)
        return 1


def _silence_stdout() -> None:
    """Point stdout at /dev/null: the reader left, and Python's flush at exit must not fail
    again on the closed pipe."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):
        pass  # stdout is no real file (a test's capture): nothing is flushed to a pipe at exit


if __name__ == "__main__":
    sys.exit(main())
