# SPDX-License-Identifier: Apache-2.0
"""The host-link commands, registered in one place: ``tfg devices``, ``tfg monitor``,
``tfg flash``, ``tfg calib push/pull`` (added to ``tfg calib``) and ``tfg bench link`` (added
to ``tfg bench``)."""

from __future__ import annotations

import argparse


def _subcommands(sub: argparse._SubParsersAction, name: str) -> argparse._SubParsersAction:
    """The subcommand group of the existing ``tfg NAME`` parser (to add to it)."""
    parser = sub.choices[name]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action
    raise RuntimeError(f"tfg {name} has no subcommands to extend")


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Register every host-link command (after calib_cmd and bench_cmd have registered)."""
    from tfg.cli import bench_link, calib_link_cmd, devices_cmd, flash_cmd, monitor_cmd

    devices_cmd.add_parser(sub)
    monitor_cmd.add_parser(sub)
    flash_cmd.add_parser(sub)
    calib_link_cmd.add_parsers(_subcommands(sub, "calib"))
    bench_link.add_parser(_subcommands(sub, "bench"))
