#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Generate the host-link messages for C (firmware) and Python (tfg) from one schema.

Inputs:  firmware/link/tfg_link.schema.toml, firmware/core/tfg_err.h (error codes)
Outputs: firmware/core/link/link_msgs.{h,c}, host/src/tfg/link/messages.py,
         firmware/core/tfg_limits.h (the schema's [limits] for code outside the link)

    python3 firmware/tools/gen_link.py           # write the outputs
    python3 firmware/tools/gen_link.py --check   # exit 1 if a committed output is stale
    python3 firmware/tools/gen_link.py --hash    # print the schema hash

Exit status: 0 fine, 1 stale output (--check), 2 schema or tfg_err.h error.
Python 3.11 standard library only.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import link_gen_c  # noqa: E402
import link_gen_py  # noqa: E402
import link_schema  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = Path("firmware/link/tfg_link.schema.toml")
OUT_H = Path("firmware/core/link/link_msgs.h")
OUT_C = Path("firmware/core/link/link_msgs.c")
OUT_PY = Path("host/src/tfg/link/messages.py")
OUT_LIMITS = Path("firmware/core/tfg_limits.h")
COMMAND = "python3 firmware/tools/gen_link.py"


def render_all(root: Path = ROOT) -> dict[Path, str]:
    """Every output (path relative to root) and its text."""
    s = link_schema.load(root / SCHEMA, root)
    return {OUT_H: link_gen_c.render_h(s, COMMAND), OUT_C: link_gen_c.render_c(s, COMMAND),
            OUT_PY: link_gen_py.render_py(s, COMMAND),
            OUT_LIMITS: link_gen_c.render_limits_h(s, COMMAND)}


def stale(outputs: dict[Path, str], root: Path = ROOT) -> list[Path]:
    """Outputs whose file under root is missing or differs."""
    return [p for p, text in outputs.items()
            if not (root / p).exists() or (root / p).read_text(encoding="utf-8") != text]


def main(argv: list[str] | None = None, root: Path = ROOT) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="do not write; exit 1 if a committed output differs")
    ap.add_argument("--hash", action="store_true", help="print the schema hash and exit")
    args = ap.parse_args(argv)
    try:
        if args.hash:
            s = link_schema.load(root / SCHEMA, root)
            print(f"0x{s.hash32:08X} sha256:{s.sha256}")
            return 0
        outputs = render_all(root)
    except link_schema.SchemaError as exc:
        print(f"gen_link: {exc}", file=sys.stderr)
        return 2
    if args.check:
        bad = stale(outputs, root)
        if bad:
            names = ", ".join(str(p) for p in bad)
            print(f"gen_link: stale generated file(s): {names}; run {COMMAND}", file=sys.stderr)
            return 1
        return 0
    for rel, text in outputs.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        if not path.exists() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8", newline="\n")
            print(f"wrote {rel}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
