# SPDX-License-Identifier: Apache-2.0
"""A simulated load cell clamped in a virtual gripper's jaws, its HX711 board on a pty.

What a bench has for `tfg calib force --port P --gauge serial --gauge-port G`: the cell's
block sits between the fingers (``hil_sim.plant.LoadCell``), the board prints one reading
per line (``hil_sim.plant.HX711Board``), and here those lines go out on a pseudo-terminal
as a board's USB serial port would carry them. The lines are sent from a plant observer
every ``pump_ms`` of simulated time, so they keep pace with whatever thread steps the plant.
"""

from __future__ import annotations

import os
import tty

#: Unread bytes kept for a reader that is not polling (a port driver's buffer).
KEEP_BYTES = 2048


class LoadCellPty:
    """Put a load cell in rig's jaws (a PlantRig, before or after start) and serve its board.

    seed: the cell's noise draw; unit: what the board prints, "N" or "g"."""

    def __init__(self, rig, seed: int = 1, unit: str = "N", pump_ms: float = 10.0) -> None:
        from hil_sim.plant import HX711Board, LoadCell

        self.cell = LoadCell(rng=seed)
        self.cell.attach(rig.plant)
        rig.plant.set_object(self.cell.block)
        self.board = HX711Board(self.cell, tare_samples=5, unit=unit)
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        os.set_blocking(self.master, False)
        self.path = os.ttyname(self.slave)
        self._pump_ns = int(pump_ms * 1e6)
        self._next_ns = 0
        self._open = True
        rig.plant.add_observer(self._observe)

    @property
    def block_width_mm(self) -> float:
        """Width of the clamped block (mm): the gauge width the procedure approaches."""
        return self.cell.block.width_m * 1e3

    def _observe(self, plant, _step_s: float) -> None:
        if plant.now_ns >= self._next_ns:
            self._next_ns = plant.now_ns + self._pump_ns
            self.pump()

    def pump(self) -> None:
        """Send what the board printed since the last call."""
        data = self.board.read()
        if not self._open or not data:
            return
        if len(data) > KEEP_BYTES:
            cut = data.find(b"\n", len(data) - KEEP_BYTES)
            data = data[cut + 1 :] if cut >= 0 else b""
        try:
            os.write(self.master, data)
        except OSError:
            pass  # nobody draining the port: the lines are lost, as on a UART

    def close(self) -> None:
        if self._open:
            self._open = False
            os.close(self.master)
            os.close(self.slave)
