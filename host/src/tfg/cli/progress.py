# SPDX-License-Identifier: Apache-2.0
"""Progress of a long job on stderr: a bar with an ETA on a terminal (tqdm), a plain line
every tenth of the way when piped, nothing when asked for quiet or machine output."""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

T = TypeVar("T")


def steps(items: Iterable[T], total: int, what: str, enabled: bool = True) -> Iterator[T]:
    """Yield items (total of them), showing how far along the job called what is."""
    if not enabled or total <= 0:
        yield from items
        return
    if sys.stderr.isatty():
        from tqdm import tqdm

        yield from tqdm(items, total=total, desc=what, unit="step", leave=False,
                        file=sys.stderr)
        return
    shown = 0
    for k, item in enumerate(items, 1):
        yield item
        tenth = k * 10 // total
        if tenth > shown:
            shown = tenth
            print(f"tfg: {what}: {k}/{total}", file=sys.stderr)
