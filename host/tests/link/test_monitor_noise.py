# SPDX-License-Identifier: Apache-2.0
"""`tfg monitor` rides out line noise toward the firmware (80 KB, spread over seconds, as a
bad cable or a motor's interference puts it on the wire) and keeps printing after it."""

from __future__ import annotations

import contextlib
import io
import json
import os
import random
import threading

from tfg.cli.main import main as tfg

NOISE_BYTES = 80_000
BURST_BYTES = 500  # then a 10 ms pause: the noise lasts well past a ping's four tries


class _Lines(io.StringIO):
    """stdout that says when the monitor has printed its first samples."""

    def __init__(self) -> None:
        super().__init__()
        self.started = threading.Event()

    def write(self, text: str) -> int:
        n = super().write(text)
        if self.getvalue().count("\n") >= 5:
            self.started.set()
        return n


def _noise_into(path: str, out: _Lines, done: dict) -> None:
    """Once the monitor runs, write the noise toward the firmware; note how many lines the
    monitor had printed when the noise ended."""
    if not out.started.wait(30):
        return
    noise = random.Random(7).randbytes(NOISE_BYTES).replace(b"\0", b"\xa5")  # never a delimiter
    fd = os.open(path, os.O_WRONLY | os.O_NOCTTY)
    try:
        for at in range(0, NOISE_BYTES, BURST_BYTES):
            os.write(fd, noise[at:at + BURST_BYTES])
            threading.Event().wait(0.01)
    finally:
        os.close(fd)
    done["lines"] = out.getvalue().count("\n")


def test_monitor_keeps_reporting_through_line_noise(vg, capsys):
    out, done = _Lines(), {}
    noise = threading.Thread(target=_noise_into, args=(vg.path, out, done), daemon=True)
    noise.start()
    with contextlib.redirect_stdout(out):
        rc = tfg(["monitor", "--port", vg.link, "--json", "--rate", "20", "--count", "140"])
    noise.join(30)
    assert rc == 0, capsys.readouterr().err
    samples = [json.loads(line) for line in out.getvalue().splitlines()]
    assert len(samples) == 140 and "lines" in done
    after = samples[done["lines"]:]
    assert len(after) >= 20  # samples printed after the noise ended
    # The firmware reads the host's frames again after the noise: its counter moved on.
    frames = [s["link"]["rx_frames"] for s in after if s["link"] is not None]
    assert frames[-1] > frames[0]
