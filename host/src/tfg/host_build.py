# SPDX-License-Identifier: Apache-2.0
"""Where a repository checkout's host build of the firmware keeps its shared libraries.

``make build`` writes them under ``build/host-lib`` at the repository root; an
environment variable points at another build. tfg finds them itself, so the
commands that load them (``tfg nn check``, the C model cross-check) work without
hil_sim installed.
"""

from __future__ import annotations

import os
from pathlib import Path


def find_built(rel: str, env: str) -> Path | None:
    """$env if set, else ``rel`` under the nearest parent of this file that has it (a
    checkout's build), else None."""
    if os.environ.get(env):
        return Path(os.environ[env])
    for parent in Path(__file__).resolve().parents:
        if (parent / rel).exists():
            return parent / rel
    return None
