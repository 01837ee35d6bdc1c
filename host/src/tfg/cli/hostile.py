# SPDX-License-Identifier: Apache-2.0
"""Hostile input for the command line: every numeric option with nan, inf, negative and
huge values, and every file reader with truncated, binary and wrong-typed files.

One table, two users: ``host/tests/test_cli_hostile.py`` asserts each case is refused with
one line and exit 2, and ``tfg bench bus-faults --record`` writes the same cases' outcomes
into ``results/reliability.json``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import logging
import math
import random
import struct
import zlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from tfg.cli.main import build_parser
from tfg.cli.main import main as tfg_main

HOSTILE_NUMBERS = ("nan", "inf", "-inf", "1e999", "-1e999", "1e308", "-1",
                   "99999999999999999999999")
"""Values tried on every numeric option (those inside an option's range are skipped)."""

ROOT = Path(__file__).resolve().parents[4]
"""The repository (for the sample files the file cases are cut from)."""


def commands(parser: argparse.ArgumentParser, path: tuple[str, ...] = ()
             ) -> Iterator[tuple[tuple[str, ...], argparse.ArgumentParser]]:
    """(command words, its parser) for every leaf command."""
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield path, parser
        return
    for name, child in subs[0].choices.items():
        yield from commands(child, path + (name,))


def numeric_options() -> list[tuple[tuple[str, ...], argparse.ArgumentParser, argparse.Action]]:
    """Every option or positional whose type states a range (``tfg.cli.args.number``)."""
    out = []
    for path, p in commands(build_parser()):
        for action in p._actions:
            if hasattr(action.type, "bounds"):
                out.append((path, p, action))
    return out


def option_name(action: argparse.Action) -> str:
    """How an option is spelled on the command line (a positional: its name)."""
    return action.option_strings[-1] if action.option_strings else action.dest


def number_argv(path: tuple[str, ...], p: argparse.ArgumentParser, action: argparse.Action,
                value: str) -> list[str]:
    """The command line that gives value to action and nothing else that could fail first."""
    if action.option_strings:
        return [*path, f"{action.option_strings[-1]}={value}"]
    positionals = [a for a in p._actions if not a.option_strings]
    before = ["X"] * positionals.index(action)  # placeholders for earlier positionals
    return [*path, "--", *before, value]


def out_of_range(value: str, lo: float, hi: float) -> bool:
    """Whether value must be refused by an option accepting lo..hi."""
    try:
        v = float(value)
    except ValueError:
        return True
    return not math.isfinite(v) or not lo <= v <= hi


@dataclass(frozen=True)
class Case:
    """One hostile command line: what it tries and the argv."""

    command: str
    target: str  # the option, or the file reader's argument
    value: str  # the hostile value, or the kind of hostile file
    argv: tuple[str, ...]


def number_cases() -> list[Case]:
    """Every out-of-range hostile number on every numeric option."""
    cases = []
    for path, p, action in numeric_options():
        lo, hi = action.type.bounds
        for value in HOSTILE_NUMBERS:
            if out_of_range(value, lo, hi):
                cases.append(Case(" ".join(path), option_name(action), value,
                                  tuple(number_argv(path, p, action, value))))
    return cases


def _stamped_bin() -> bytes:
    """A well-formed firmware .bin: vector table, code, the build's trailer."""
    body = (0x20010000).to_bytes(4, "little") + (0x08000199).to_bytes(4, "little")
    body += bytes((i * 7 + 3) & 0xFF for i in range(4096))
    tail = (0x49474654).to_bytes(4, "little") + len(body).to_bytes(4, "little")
    return body + tail + zlib.crc32(body).to_bytes(4, "little")


def _nn_vectors() -> bytes:
    """A well-formed int8 vector file, as ``tfg nn vectors`` writes it."""
    from tfg.nn import vectors

    return vectors.dumps(vectors.generate(6, 1)).encode()


def _arm_elf() -> bytes:
    """A well-formed ARM ELF32 image: one loaded segment holding a stamped .bin."""
    flash = _stamped_bin()
    ident = b"\x7fELF" + bytes([1, 1, 1]) + bytes(9)
    header = ident + struct.pack("<HHIIIIIHHHHHH", 2, 40, 1, 0x08000001, 52, 0, 0, 52, 32, 1,
                                 40, 0, 0)
    phdr = struct.pack("<IIIIIIII", 1, 84, 0x08000000, 0x08000000, len(flash), len(flash), 5, 4)
    return header + phdr + flash


def _wrong_json(sample: bytes) -> bytes:
    """The sample with every number turned into a string: valid JSON, wrong types."""
    def strings(v):
        if isinstance(v, bool) or v is None:
            return v
        if isinstance(v, (int, float)):
            return str(v)
        if isinstance(v, list):
            return [strings(x) for x in v]
        if isinstance(v, dict):
            return {k: strings(x) for k, x in v.items()}
        return v

    return json.dumps(strings(json.loads(sample))).encode()


def _wrong_bin(sample: bytes) -> bytes:
    """A file of the right name holding a calibration (JSON text) instead of an image."""
    return (ROOT / "calib" / "sim_unit.json").read_bytes()


@dataclass(frozen=True)
class FileReader:
    """A command that reads a file: its argv around the file, a good sample, a wrong type."""

    command: str
    argv: tuple[str, ...]  # "{file}" marks where the file's path goes
    suffix: str
    sample: Callable[[], bytes]
    wrong_typed: Callable[[bytes], bytes]
    in_dir: str | None = None  # the file is this name inside a directory passed instead


FILE_READERS = (
    FileReader("calib show", ("calib", "show", "{file}"), ".json",
               lambda: (ROOT / "calib" / "sim_unit.json").read_bytes(), _wrong_json),
    FileReader("calib push", ("calib", "push", "{file}", "--port", "/nonexistent/tty"), ".json",
               lambda: (ROOT / "calib" / "sim_unit.json").read_bytes(), _wrong_json),
    FileReader("flash", ("flash", "{file}", "--dry-run"), ".bin", _stamped_bin, _wrong_bin),
    FileReader("nn check", ("nn", "check", "{file}"), ".json", _nn_vectors, _wrong_json),
    FileReader("export", ("export", "--model", "{file}", "--check"), ".json",
               lambda: (ROOT / "models" / "force_net" / "quantized.json").read_bytes(),
               _wrong_json, in_dir="quantized.json"),
    FileReader("bench force", ("bench", "force", "--calib", "{file}", "--samples", "1"), ".json",
               lambda: (ROOT / "calib" / "sim_unit.json").read_bytes(), _wrong_json),
    FileReader("bench nn", ("bench", "nn", "--elf", "{file}"), ".elf", _arm_elf, _wrong_bin),
)
"""Every command that reads a file the user names."""

FILE_KINDS = ("truncated", "binary", "wrong-typed")


def file_cases(tmp: Path) -> list[Case]:
    """Write each reader's hostile files under tmp; the cases that feed them to it."""
    cases = []
    noise = random.Random(7).randbytes(3000)
    for n, reader in enumerate(FILE_READERS):
        sample = reader.sample()
        contents = {"truncated": sample[: len(sample) // 2], "binary": noise,
                    "wrong-typed": reader.wrong_typed(sample)}
        for kind in FILE_KINDS:
            where = tmp / f"{n}_{kind}{reader.suffix}"
            if reader.in_dir is not None:
                where = tmp / f"{n}_{kind}"
                where.mkdir(parents=True, exist_ok=True)
                (where / reader.in_dir).write_bytes(contents[kind])
            else:
                where.write_bytes(contents[kind])
            argv = tuple(str(where) if a == "{file}" else a for a in reader.argv)
            cases.append(Case(reader.command, "file", kind, argv))
    return cases


@dataclass(frozen=True)
class Outcome:
    """What a case did: exit status and stderr; ok when refused in one line with exit 2."""

    case: Case
    exit_code: int
    stderr: str

    @property
    def lines(self) -> list[str]:
        """The non-empty lines on stderr."""
        return [ln for ln in self.stderr.splitlines() if ln.strip()]

    @property
    def ok(self) -> bool:
        """Refused as the CLI promises: exit 2, one line, no traceback."""
        return self.exit_code == 2 and len(self.lines) == 1 and "Traceback" not in self.stderr


def run(case: Case) -> Outcome:
    """Run a case in this process, capturing stdout and stderr."""
    err, out = io.StringIO(), io.StringIO()
    # tfg's main points the "tfg" logger at the stderr of its call: give the caller's back.
    log = logging.getLogger("tfg")
    saved = (list(log.handlers), log.level, log.propagate)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            try:
                code = tfg_main(list(case.argv))
            except SystemExit as exc:  # argparse refuses before any command runs
                code = exc.code if isinstance(exc.code, int) else 1
    finally:
        log.handlers[:] = saved[0]
        log.setLevel(saved[1])
        log.propagate = saved[2]
    return Outcome(case, int(code), err.getvalue())
