# SPDX-License-Identifier: Apache-2.0
"""hil_sim.load_cell_pty: the load cell in a virtual gripper's jaws, its board on a pty."""

from __future__ import annotations

import io
import os
import select

import pytest

from hil_sim.lockstep import FirmwareNotBuilt, find_library


@pytest.fixture(scope="module", autouse=True)
def _firmware():
    try:
        find_library()
    except FirmwareNotBuilt as exc:
        pytest.fail(str(exc))


def test_serve_with_a_load_cell_prints_the_board_pty_second():
    from hil_sim.virtual_gripper import serve_virtual_gripper

    out = io.StringIO()
    rc = serve_virtual_gripper(None, 1, realtime=False, out=out, max_seconds=0.3, load_cell=True)
    lines = out.getvalue().splitlines()
    assert rc == 0 and len(lines) == 2
    assert lines[0] != lines[1] and all(p.startswith("/dev/") for p in lines)


def test_board_lines_reach_the_pty_as_the_plant_steps():
    from hil_sim.load_cell_pty import LoadCellPty
    from hil_sim.scenarios.grip_rig import PlantRig

    rig = PlantRig(jaw_width_m=0.026, tactile=False)
    cell = LoadCellPty(rig)
    fd = os.open(cell.path, os.O_RDONLY | os.O_NONBLOCK)
    try:
        assert cell.block_width_mm == pytest.approx(20.0)
        assert rig.plant.body is not None  # the cell's block is in the jaws
        rig.start()
        rig.run_ms(1500)
        data = b""
        while select.select([fd], [], [], 0.05)[0]:
            data += os.read(fd, 4096)
        readings = [float(x) for x in data.split()]
        assert len(readings) >= 5  # 10 per second once it has tared (5 conversions)
        assert all(abs(f) < 0.5 for f in readings[-5:])  # tared, nothing squeezes it
    finally:
        os.close(fd)
        cell.close()
