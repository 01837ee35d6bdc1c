# SPDX-License-Identifier: Apache-2.0
"""gen_link.py: committed outputs are current, staleness and schema errors are reported in one
line, the hash follows the wire content (not the docs), and error codes follow tfg_err.h."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
TOOLS = ROOT / "firmware" / "tools"
sys.path.insert(0, str(TOOLS))

import gen_link  # noqa: E402
import link_schema  # noqa: E402

from tfg.link import messages  # noqa: E402


@pytest.fixture()
def tree(tmp_path: Path) -> Path:
    """A copy of the generator's inputs and outputs, to break safely."""
    for rel in (gen_link.SCHEMA, Path("firmware/core/tfg_err.h"), gen_link.OUT_H,
                gen_link.OUT_C, gen_link.OUT_PY):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / rel, tmp_path / rel)
    return tmp_path


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert old in text, old
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


def test_committed_outputs_are_current() -> None:
    result = subprocess.run([sys.executable, str(TOOLS / "gen_link.py"), "--check"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_check_names_the_stale_file_in_one_line(tree: Path, capsys) -> None:
    edit(tree / gen_link.SCHEMA, "hard_ceiling_mN = { value = 45000,",
         "hard_ceiling_mN = { value = 40000,")
    assert gen_link.main(["--check"], root=tree) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "link_msgs.h" in err and "messages.py" in err and "gen_link.py" in err
    assert "tfg_limits.h" in err  # the limit's C home follows its one source
    assert gen_link.main([], root=tree) == 0
    assert gen_link.main(["--check"], root=tree) == 0


def test_new_error_code_in_tfg_err_makes_outputs_stale(tree: Path, capsys) -> None:
    edit(tree / "firmware/core/tfg_err.h", "    TFG_ERR_LINK_STALE = 132,",
         "    TFG_ERR_LINK_STALE = 132,\n    TFG_ERR_LINK_NEW = 199, ///< test code")
    assert gen_link.main(["--check"], root=tree) == 1
    assert gen_link.main([], root=tree) == 0
    assert "LINK_NEW = 199" in (tree / gen_link.OUT_PY).read_text()
    assert '_Static_assert((int)TFG_ERR_LINK_NEW == 199' in (tree / gen_link.OUT_C).read_text()


def test_duplicate_error_number_is_refused(tree: Path, capsys) -> None:
    edit(tree / "firmware/core/tfg_err.h", "    TFG_ERR_LINK_STALE = 132,",
         "    TFG_ERR_LINK_STALE = 132,\n    TFG_ERR_LINK_TWIN = 121, ///< clash")
    assert gen_link.main(["--check"], root=tree) == 2
    err = capsys.readouterr().err
    assert "TFG_ERR_LINK_TWIN" in err and "TFG_ERR_LINK_CRC" in err and "121" in err


GRASP_FORCE = ('name = "force_mN", type = "i32", unit = "mN", min = 0, max = "hard_ceiling_mN", '
               'doc = "target grip')


@pytest.mark.parametrize("old, new, fragment", [
    (GRASP_FORCE, GRASP_FORCE.replace('"force_mN"', '"force"'), "_mN"),
    (GRASP_FORCE, GRASP_FORCE.replace("hard_ceiling_mN", "hard_ceilign_mN"),
     "names no entry of [limits]"),
    (GRASP_FORCE, GRASP_FORCE.replace("hard_ceiling_mN", "pwm_abs_max"), "is in count"),
    ("id = 0x04", "id = 0x03", "already used"),
    ('{ name = "tokens", type = "i8", max_count = 256,',
     '{ name = "tokens", type = "i8", max_count = 257,', "at most 256"),
    ('type = "u8", enum = "stop_mode"', 'type = "u16", enum = "stop_mode"', "differs"),
    ("id = 0x80", "id = 0x20", "0x80..0xBF"),
])
def test_schema_mistakes_are_refused_with_a_reason(tree: Path, capsys, old, new,
                                                   fragment) -> None:
    edit(tree / gen_link.SCHEMA, old, new)
    assert gen_link.main(["--check"], root=tree) == 2
    err = capsys.readouterr().err
    assert fragment in err and len(err.strip().splitlines()) == 1


def test_hash_ignores_docs_but_follows_the_wire(tree: Path) -> None:
    base = link_schema.load(tree / gen_link.SCHEMA, tree).hash32
    assert base == messages.SCHEMA_HASH
    edit(tree / gen_link.SCHEMA, 'doc = "Round-trip check; the reply echoes nonce."',
         'doc = "Round trip: the reply echoes the nonce."')
    assert link_schema.load(tree / gen_link.SCHEMA, tree).hash32 == base
    edit(tree / gen_link.SCHEMA, 'name = "nonce", type = "u32", doc = "echoed in pong"',
         'name = "nonce", type = "i32", doc = "echoed in pong"')
    assert link_schema.load(tree / gen_link.SCHEMA, tree).hash32 != base


def test_generated_errors_equal_tfg_err_h() -> None:
    text = (ROOT / "firmware/core/tfg_err.h").read_text()
    codes = {m.group(1): int(m.group(2))
             for m in re.finditer(r"^\s*TFG_([A-Z0-9_]+)\s*=\s*(\d+)\s*,", text, re.M)}
    py = {("ERR_" + e.name if e.name != "OK" else "OK"): e.value for e in messages.Err}
    assert py == codes
    c = (ROOT / gen_link.OUT_C).read_text()
    for name, value in codes.items():
        assert f"_Static_assert((int)TFG_{name} == {value}," in c


def test_outputs_start_with_a_do_not_edit_banner() -> None:
    for rel in (gen_link.OUT_H, gen_link.OUT_C, gen_link.OUT_PY):
        head = (ROOT / rel).read_text().splitlines()[:3]
        assert head[0].endswith("SPDX-License-Identifier: Apache-2.0")
        assert "GENERATED by `python3 firmware/tools/gen_link.py`" in head[1]
        assert "Do not edit" in head[2]
