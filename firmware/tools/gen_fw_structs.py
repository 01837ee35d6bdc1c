#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Generate hil_sim's ctypes mirrors of the firmware structs it passes across the lockstep ABI.

Input: the C headers named in STRUCTS (their ``typedef struct { ... } name_t;`` blocks and
the ``#define`` constants their array sizes use). Output: hil_sim/src/hil_sim/fw_structs.py,
one ctypes.Structure per struct, fields in the header's order. The bindings subclass these
(adding methods only), and check sizeof against the library at load, so a layout change in
C shows up as a stale file here (``--check``) long before it shows up as a wrong number.

    python3 firmware/tools/gen_fw_structs.py           # write the output
    python3 firmware/tools/gen_fw_structs.py --check   # exit 1 if it is stale

Python 3.11 standard library only.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OUT = Path("hil_sim/src/hil_sim/fw_structs.py")
COMMAND = "python3 firmware/tools/gen_fw_structs.py"

#: (header, C type, Python class), dependencies first.
STRUCTS = (
    ("firmware/core/force/force_ctrl.h", "force_ctrl_cfg_t", "ForceCtrlCfg"),
    ("firmware/core/grasp/grasp_sm.h", "grasp_cfg_t", "GraspCfg"),
    ("firmware/core/grasp/grasp_sm.h", "grasp_event_t", "GraspEventC"),
    ("firmware/core/force/force_thermal.h", "force_thermal_cfg_t", "ThermalCfg"),
    ("firmware/app/grip_app.h", "grip_app_cfg_t", "GripAppCfg"),
    ("firmware/app/grip_app.h", "grip_status_t", "GripStatus"),
    ("firmware/app/bus_app.h", "bus_app_cfg_t", "BusAppCfg"),
    ("firmware/app/bus_app.h", "bus_feedback_t", "BusFeedback"),
    ("firmware/app/bus_app.h", "bus_stats_t", "BusStats"),
    ("firmware/app/bus_app.h", "bus_event_t", "BusEvent"),
    ("firmware/core/tactile/tact_cfg.h", "tact_scan_cfg_t", "TactScanCfg"),
    ("firmware/core/tactile/tact_cfg.h", "tact_steps_t", "TactSteps"),
    ("firmware/core/tactile/tact_cfg.h", "tact_proc_cfg_t", "TactProcCfg"),
    ("firmware/app/tactile_app.h", "tactile_app_cfg_t", "TactileAppCfg"),
    ("firmware/core/tactile/tact_scan.h", "tact_frame_t", "TactFrame"),
    ("firmware/core/tactile/tact_feat.h", "tact_pad_features_t", "TactFeatures"),
    ("firmware/core/tactile/tact_event.h", "tact_event_t", "TactEvent"),
    ("firmware/core/tactile/tact_fault.h", "tact_pad_faults_t", "TactFaults"),
    ("firmware/core/tactile/tact_scan.h", "tact_scan_stats_t", "TactScanStats"),
    ("firmware/ports/host/tfg_fw_tactile.h", "tfg_fw_tact_record_t", "TactRecord"),
    ("firmware/app/tactile_bridge.h", "tactile_bridge_stats_t", "TactileBridgeStats"),
    ("firmware/app/force_net_app.h", "force_net_app_stats_t", "ForceNetStats"),
    ("firmware/app/force_net_app.h", "force_net_app_cfg_t", "ForceNetCfg"),
)
#: Headers whose #defines array sizes may use (besides the struct's own header).
CONSTANT_HEADERS = ("firmware/core/force/force_calib.h", "firmware/core/tfg_limits.h",
                    "firmware/app/bus_app.h", "firmware/core/tactile/tact_cfg.h")

CTYPES = {
    "bool": "ctypes.c_bool", "float": "ctypes.c_float", "char": "ctypes.c_char",
    "int8_t": "ctypes.c_int8", "uint8_t": "ctypes.c_uint8",
    "int16_t": "ctypes.c_int16", "uint16_t": "ctypes.c_uint16",
    "int32_t": "ctypes.c_int32", "uint32_t": "ctypes.c_uint32",
    "int64_t": "ctypes.c_int64", "uint64_t": "ctypes.c_uint64",
}
_STRUCT = re.compile(r"typedef struct(?:\s+\w+)?\s*\{(?P<body>.*?)\}\s*(?P<name>\w+)\s*;", re.S)
_FIELD = re.compile(r"^\s*(?:const\s+)?(?P<type>\w+)\s+(?P<names>[^;]+);")
_DEFINE = re.compile(r"^#define\s+(?P<name>\w+)\s+\(?(?P<value>\d+)u?\)?\s*(?:///.*|//.*)?$",
                     re.M)
_DECL = re.compile(r"^(?P<name>\w+)(?P<dims>(?:\s*\[\s*\w+\s*\])*)$")


class GenError(ValueError):
    """A header this generator cannot mirror; the message names it."""


def _constants(root: Path, headers) -> dict[str, int]:
    """The integer #defines of headers: numbers (2u), other names, and products or sums of
    them in parentheses ((TACT_MAX_ROWS * TACT_MAX_COLS))."""
    raw: dict[str, str] = {}
    for h in headers:
        for m in re.finditer(r"^#define\s+(\w+)\s+([^/\n]+?)\s*(?://.*)?$",
                             (root / h).read_text(encoding="utf-8"), re.M):
            raw.setdefault(m[1], m[2])
    out: dict[str, int] = {}

    def value(name: str, depth: int = 0) -> int | None:
        if name in out:
            return out[name]
        expr = raw.get(name)
        if expr is None or depth > 8:
            return None
        tokens = re.findall(r"\d+u?|\w+|[()*+-]", expr)
        if "".join(tokens) != expr.replace(" ", ""):
            return None  # something this reader does not evaluate (casts, shifts)
        parts = []
        for t in tokens:
            if re.fullmatch(r"\d+u?", t):
                parts.append(t.rstrip("u"))
            elif re.fullmatch(r"\w+", t):
                v = value(t, depth + 1)
                if v is None:
                    return None
                parts.append(str(v))
            else:
                parts.append(t)
        out[name] = int(eval("".join(parts), {"__builtins__": {}}))  # digits and * + - ( )
        return out[name]

    for name in raw:
        value(name)
    return out


def _fields(body: str, known: dict[str, str], consts: dict[str, int], where: str):
    body = re.sub(r"/\*.*?\*/", "", body, flags=re.S)
    for line in body.splitlines():
        line = line.split("//", 1)[0].strip()
        if not line:
            continue
        m = _FIELD.match(line)
        if m is None:
            raise GenError(f"{where}: cannot read the field line {line!r}")
        ctype = CTYPES.get(m["type"]) or known.get(m["type"])
        if ctype is None:
            raise GenError(f"{where}: field type {m['type']} is not a fixed-width integer, "
                           "bool, float or a struct generated before it")
        for decl in (d.strip() for d in m["names"].split(",")):
            d = _DECL.match(decl)
            if d is None:
                raise GenError(f"{where}: cannot read the declarator {decl!r}")
            dims = re.findall(r"\[\s*(\w+)\s*\]", d["dims"])
            t = ctype
            for dim in reversed(dims):  # a[P][N] is P arrays of N
                n = int(dim) if dim.isdigit() else consts.get(dim)
                if n is None:
                    raise GenError(f"{where}: array size {dim} is not a #define this tool reads")
                t = f"({t} * {n})" if "*" in t else f"{t} * {n}"
            yield d["name"], t


def render(root: Path = ROOT) -> str:
    """The output module's text."""
    known: dict[str, str] = {}
    lines = [
        "# SPDX-License-Identifier: Apache-2.0",
        f"# GENERATED by `{COMMAND}` from the firmware headers it names. Do not",
        "# edit: change the C struct and regenerate.",
        '"""ctypes mirrors of the firmware structs the lockstep bindings pass (same field order',
        'and types as the C; the bindings subclass them and check sizeof at load)."""',
        "",
        "from __future__ import annotations",
        "",
        "import ctypes",
    ]
    for header, cname, pyname in STRUCTS:
        text = (root / header).read_text(encoding="utf-8")
        consts = _constants(root, (header, *CONSTANT_HEADERS))
        block = next((m for m in _STRUCT.finditer(text) if m["name"] == cname), None)
        if block is None:
            raise GenError(f"{header}: no typedef struct {{ ... }} {cname};")
        fields = list(_fields(block["body"], known, consts, f"{header} {cname}"))
        lines += ["", "", f"class {pyname}(ctypes.Structure):",
                  f'    """{cname} ({header})."""', "", "    _fields_ = ["]
        lines += [f"        ({name!r}, {ctype})," for name, ctype in fields]
        lines += ["    ]"]
        known[cname] = pyname
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None, root: Path = ROOT) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="do not write; exit 1 if the committed output differs")
    args = ap.parse_args(argv)
    try:
        text = render(root)
    except (GenError, OSError) as exc:
        print(f"gen_fw_structs: {exc}", file=sys.stderr)
        return 2
    path = root / OUT
    current = path.read_text(encoding="utf-8") if path.exists() else None
    if args.check:
        if current != text:
            print(f"gen_fw_structs: stale generated file {OUT}; run {COMMAND}", file=sys.stderr)
            return 1
        return 0
    if current != text:
        path.write_text(text, encoding="utf-8", newline="\n")
        print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
