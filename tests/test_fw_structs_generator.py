# SPDX-License-Identifier: Apache-2.0
"""firmware/tools/gen_fw_structs.py: hil_sim's ctypes mirrors follow the C headers."""

from __future__ import annotations

import ctypes
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "firmware/tools"))

import gen_fw_structs  # noqa: E402


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """The headers the generator reads and its output, copied."""
    paths = {h for h, _, _ in gen_fw_structs.STRUCTS} | set(gen_fw_structs.CONSTANT_HEADERS)
    for rel in (*paths, str(gen_fw_structs.OUT)):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / rel, tmp_path / rel)
    return tmp_path


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def test_the_committed_mirrors_are_current(tree):
    assert gen_fw_structs.main(["--check"], root=tree) == 0


def test_a_field_added_in_c_makes_the_mirror_stale_until_regenerated(tree, capsys):
    h = tree / "firmware/core/grasp/grasp_sm.h"
    _edit(h, "    int32_t approach_zone_um;", "    int32_t approach_zone_um;\n    int32_t new_um;")
    assert gen_fw_structs.main(["--check"], root=tree) == 1
    assert "fw_structs.py" in capsys.readouterr().err
    assert gen_fw_structs.main([], root=tree) == 0
    assert "('new_um', ctypes.c_int32)" in (tree / gen_fw_structs.OUT).read_text()


def test_a_field_it_cannot_mirror_is_refused_with_its_place(tree, capsys):
    h = tree / "firmware/core/grasp/grasp_sm.h"
    _edit(h, "    int32_t approach_zone_um;", "    long approach_zone_um;")
    assert gen_fw_structs.main(["--check"], root=tree) == 2
    err = capsys.readouterr().err
    assert "grasp_cfg_t" in err and "long" in err


def test_the_mirrors_have_the_libraries_sizes(firmware_lib):
    from hil_sim import fw_structs
    from hil_sim.grip_lockstep import GripFirmware

    fw = GripFirmware()  # checks GripStatus, GripAppCfg and GraspEventC against the library
    lib = fw._lib
    for which, cls in enumerate((fw_structs.GripStatus, fw_structs.GripAppCfg,
                                 fw_structs.GraspEventC)):
        assert lib.tfg_fw_grip_sizeof(which) == ctypes.sizeof(cls)


def test_two_dimensional_arrays_and_derived_sizes_are_mirrored():
    # uint16_t raw[TACT_N_PADS][TACT_MAX_TAXELS_PER_PAD], the size a product of two #defines.
    from hil_sim import fw_structs

    raw = dict(fw_structs.TactFrame._fields_)["raw"]
    assert raw._length_ == 2 and raw._type_._length_ == 512  # [pad][taxel]
    assert raw._type_._type_ is ctypes.c_uint16
