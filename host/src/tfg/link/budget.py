# SPDX-License-Identifier: Apache-2.0
"""``python -m tfg.link.budget``: an alias of ``tfg bench link --model-only``.

The size arithmetic (overhead per frame, COBS worst case, state and tactile frame sizes) and the
capacity on full-speed USB live in tfg.link.usb_model; this module only keeps the old command
name working, with the same options (--state-hz, --tactile-hz, --seconds, --json) and exit code
(1 when the mix does not fit).
"""

from __future__ import annotations

import sys


def main(argv: list[str] | None = None) -> int:
    """Run ``tfg bench link --model-only`` with argv (None: the command line); its exit code."""
    from tfg.cli.main import main as tfg_main

    args = sys.argv[1:] if argv is None else argv
    return tfg_main(["bench", "link", "--model-only", *args])


if __name__ == "__main__":
    sys.exit(main())
