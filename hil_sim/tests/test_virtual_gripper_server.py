# SPDX-License-Identifier: Apache-2.0
"""hil_sim.virtual_gripper in-process: the pty line comes first and the loop ends on time."""

from __future__ import annotations

import io
import os

import pytest

from hil_sim.lockstep import FirmwareNotBuilt, find_library
from hil_sim.plant import sample_object
from hil_sim.virtual_gripper import build_rig, main, serve_virtual_gripper


@pytest.fixture(scope="module", autouse=True)
def _firmware():
    try:
        find_library()
    except FirmwareNotBuilt as exc:
        pytest.fail(str(exc))


def test_serve_prints_the_pty_path_first_and_returns_0():
    out = io.StringIO()
    seen: list[str] = []
    rc = serve_virtual_gripper("cherry_tomato", 1, realtime=False, out=out, max_seconds=0.3,
                               on_ready=seen.append)
    assert rc == 0
    path = out.getvalue().splitlines()[0]
    assert path.startswith("/dev/") and seen == [path]


def test_rig_places_the_object_between_the_fingers_with_the_gap():
    rig = build_rig("cherry_tomato", seed=3, gap_mm=5.0)
    w_obj = sample_object("tomato", 3).width_m
    assert rig.plant.jaw_width_m == pytest.approx(w_obj + 0.010, abs=1e-6)


def test_unknown_object_is_refused_before_any_pty_opens():
    with pytest.raises(ValueError, match="unknown object kind"):
        serve_virtual_gripper("banana", out=io.StringIO(), max_seconds=0.1)


def test_module_cli_rejects_a_bad_gap():
    assert main(["--gap-mm", "-1"]) == 2


def test_a_silent_host_gets_the_simulation_in_batches_not_millisecond_slices(monkeypatch):
    """After IDLE_AFTER_NS without host bytes the loop advances many milliseconds per call
    (the CPU it saves is measured by hand, never asserted); before that, 1 ms slices."""
    from hil_sim import virtual_gripper as vg

    calls: list[int] = []  # simulated ns each run_until call advanced
    real_build = vg.build_rig

    def counting_rig(*args, **kwargs):
        rig = real_build(*args, **kwargs)
        run_until = rig.rig.run_until

        def counted(t_ns: int) -> None:
            t0 = rig.now_ns
            run_until(t_ns)
            calls.append(rig.now_ns - t0)

        rig.rig.run_until = counted
        return rig

    monkeypatch.setattr(vg, "build_rig", counting_rig)
    monkeypatch.setattr(vg, "IDLE_AFTER_NS", 100_000_000)
    client: list[int] = []  # a program holding the pty, silent
    assert serve_virtual_gripper("tomato", 0, realtime=True, out=io.StringIO(),
                                 max_seconds=0.6, on_ready=lambda p: client.append(
                                     os.open(p, os.O_RDWR | os.O_NOCTTY))) == 0
    os.close(client[0])
    slices = [dt for dt in calls if dt > 0]
    assert max(slices[:20]) <= vg.STEP_NS  # busy at first: never more than a step per call
    assert max(slices) >= 10 * vg.STEP_NS  # idle: batches of many steps


def test_with_no_program_on_the_pty_the_simulated_clock_stands_still(monkeypatch):
    """Nobody has the pty open: nothing is simulated (no CPU spent); once a program opens
    it the clock goes on from where it stood."""
    import threading
    import time

    from hil_sim import virtual_gripper as vg

    rigs = []
    real_build = vg.build_rig
    monkeypatch.setattr(vg, "build_rig", lambda *a, **k: rigs.append(real_build(*a, **k))
                        or rigs[-1])
    seen: dict[str, int] = {}

    def visitor(path: str) -> None:  # the server runs in this thread: its signals
        seen["ready"] = rigs[0].now_ns
        time.sleep(0.5)
        seen["unobserved"] = rigs[0].now_ns
        fd = os.open(path, os.O_RDWR | os.O_NOCTTY)
        time.sleep(0.4)
        seen["observed"] = rigs[0].now_ns
        os.close(fd)

    threads: list[threading.Thread] = []

    def on_ready(path: str) -> None:
        threads.append(threading.Thread(target=visitor, args=(path,)))
        threads[0].start()

    assert serve_virtual_gripper("tomato", 0, out=io.StringIO(), max_seconds=1.2,
                                 on_ready=on_ready) == 0
    threads[0].join()
    assert seen["unobserved"] - seen["ready"] <= vg.STEP_NS  # 0.5 s wall: at most a step
    assert seen["observed"] - seen["unobserved"] >= 100_000_000  # with a client it runs
