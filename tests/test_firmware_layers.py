# SPDX-License-Identifier: Apache-2.0
"""The firmware's layers include downward only (ARCHITECTURE.md): core/ is portable (no
application, port or hardware header but hal_time.h's arithmetic), app/ never reaches into a
port."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FW = ROOT / "firmware"
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)
HAL_HEADERS = {p.name for p in (FW / "hal").glob("*.h")}
APP_HEADERS = {p.name for p in (FW / "app").glob("*.h")}
PORT_HEADERS = {p.name for d in (FW / "ports").iterdir() if d.is_dir() for p in d.glob("*.h")}


def _includes(folder: Path):
    for path in sorted(folder.rglob("*.[ch]")):
        for name in INCLUDE.findall(path.read_text(encoding="utf-8")):
            yield path.relative_to(ROOT), name


def _core_violations(pairs):
    bad = []
    for path, name in pairs:
        base = Path(name).name
        if base in APP_HEADERS or base in PORT_HEADERS:
            bad.append(f"{path}: {name}")
        elif base in HAL_HEADERS and base != "hal_time.h":
            bad.append(f"{path}: {name}")
    return bad


def test_core_includes_no_application_port_or_hardware_header():
    assert _core_violations(_includes(FW / "core")) == []


def test_app_includes_no_port_header():
    bad = [f"{p}: {n}" for p, n in _includes(FW / "app") if Path(n).name in PORT_HEADERS]
    assert bad == []


def test_the_check_finds_a_core_module_reaching_up():
    pairs = [(Path("firmware/core/force/x.c"), "grip_app.h"),
             (Path("firmware/core/force/x.c"), "hal_uart.h"),
             (Path("firmware/core/force/x.c"), "hal_time.h"),
             (Path("firmware/core/force/x.c"), "force/force_calib.h")]
    assert _core_violations(pairs) == ["firmware/core/force/x.c: grip_app.h",
                                       "firmware/core/force/x.c: hal_uart.h"]
