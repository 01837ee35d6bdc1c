# SPDX-License-Identifier: Apache-2.0
"""Help text names only files that exist: every repository path a command's help or
description cites (models/..., firmware/..., calib/...) is in the tree."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from tfg.cli.main import build_parser

ROOT = Path(__file__).resolve().parents[2]
#: A path into one of the project's top folders, ending in a file name with an extension.
#: design/ and shared/ live outside the project: a path there is always stale.
PATH = re.compile(r"\b((?:firmware|host|hil_sim|calib|models|tests|results|design|shared)/"
                  r"[\w./-]*\w\.\w+)")


def _texts(parser: argparse.ArgumentParser, where: str = "tfg"):
    yield where, parser.description or ""
    for action in parser._actions:
        if action.help and action.help != argparse.SUPPRESS:
            yield where, action.help
        if isinstance(action, argparse._SubParsersAction):
            for choice in action._choices_actions:
                yield f"{where} {choice.dest}", choice.help or ""
            for name, sub in action.choices.items():
                yield from _texts(sub, f"{where} {name}")


def test_every_file_the_help_cites_exists():
    missing = []
    for where, text in _texts(build_parser()):
        for path in PATH.findall(text):
            if "<" in path or "*" in path:
                continue  # a pattern, not a file
            if not (ROOT / path).exists() and not path.startswith("results/"):
                missing.append(f"{where}: {path}")
    assert not missing, missing


def test_the_check_finds_a_missing_file():
    assert PATH.findall("see design/int8.md or models/force_net/NOPE.md") == [
        "design/int8.md", "models/force_net/NOPE.md"]
    assert not (ROOT / "design/int8.md").exists()


def test_every_option_and_argument_of_every_command_says_what_it_is():
    import argparse

    from tfg.cli.main import build_parser

    missing = []

    def walk(parser: argparse.ArgumentParser, path: str) -> None:
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    walk(sub, f"{path} {name}")
            elif action.help is None:
                missing.append(f"{path} {'/'.join(action.option_strings) or action.dest}")

    walk(build_parser(), "tfg")
    assert missing == []
