# SPDX-License-Identifier: Apache-2.0
"""Progress of a long job on stderr: a bar with an ETA on a terminal (tqdm), a plain line
every tenth of the way when piped, nothing when asked for quiet or machine output."""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

T = TypeVar("T")


class Meter:
    """How far a job of total units (steps, samples) called what has got; to(done) moves it.

    Disabled, or with nothing to do, it shows nothing."""

    def __init__(self, total: int, what: str, enabled: bool = True, unit: str = "step") -> None:
        self.total = total
        self.what = what
        self._on = enabled and total > 0
        self._shown_tenth = 0
        self._bar = None
        if self._on and sys.stderr.isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=total, desc=what, unit=unit, leave=False, file=sys.stderr)

    def to(self, done: int) -> None:
        """done units of total are finished (a count that only grows)."""
        if not self._on:
            return
        done = min(done, self.total)
        if self._bar is not None:
            self._bar.update(done - self._bar.n)
            if done == self.total:
                self.close()  # what the job prints next gets a clean line
            return
        tenth = done * 10 // self.total
        if tenth > self._shown_tenth:
            self._shown_tenth = tenth
            print(f"tfg: {self.what}: {done}/{self.total}", file=sys.stderr)

    def close(self) -> None:
        """Take the bar off the terminal (the piped lines stay)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def steps(items: Iterable[T], total: int, what: str, enabled: bool = True) -> Iterator[T]:
    """Yield items (total of them), showing how far along the job called what is."""
    meter = Meter(total, what, enabled)
    try:
        for k, item in enumerate(items, 1):
            yield item
            meter.to(k)
    finally:
        meter.close()
