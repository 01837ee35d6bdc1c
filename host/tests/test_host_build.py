# SPDX-License-Identifier: Apache-2.0
"""tfg finds the host build's shared libraries itself, with hil_sim absent."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from tfg.host_build import find_built
from tfg.nn import c_kernels, c_model


def test_the_kernel_and_model_libraries_are_found_without_hil_sim(monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "hil_sim", None)  # any import of it would now fail
    monkeypatch.delenv(c_kernels.LIB_ENV, raising=False)
    monkeypatch.delenv(c_model.LIB_ENV, raising=False)
    kernels = find_built(c_kernels.LIB_REL, c_kernels.LIB_ENV)
    if kernels is None:
        pytest.skip("no host build in this checkout (`make build`)")
    assert c_kernels.find_library() == kernels and kernels.name == "libtfg_nn.so"
    assert c_model.find_library().name == "libtfg_force_net.so"


def test_the_environment_variable_wins_and_a_missing_build_says_how_to_make_it(
        monkeypatch, tmp_path: Path) -> None:
    monkeypatch.setenv(c_kernels.LIB_ENV, str(tmp_path / "other.so"))
    assert c_kernels.find_library() == tmp_path / "other.so"
    assert find_built("no/such/lib.so", "TFG_NO_SUCH_LIB") is None
