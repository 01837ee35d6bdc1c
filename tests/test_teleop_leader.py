# SPDX-License-Identifier: Apache-2.0
"""The teleoperation leader end to end: the firmware in TELEOP_LEADER mode in lockstep with the
gripper plant as a leader device, the operator's fingers pushing the rings through their own
compliance (hil_sim.plant.operator). Simulated time only.

Bounds: the brief's targets (stiffness within 10 % of the set k, operator-force estimate within
0.3 N RMS at held squeezes), chatter at a held squeeze under 0.5 mm/s peak to peak (the
Present Velocity step is 0.2 mm/s), the estimate within 0.5 N while squeezing at 10 mm/s (it
is degraded there: inertia and the speed's steps), and the 10 N most push, measured as the
true force on the operator's fingers while the rings follow them open."""

from __future__ import annotations

import math

import pytest

from hil_sim.grip_lockstep import ERR
from hil_sim.scenarios.leader_rig import LeaderRig, Spring
from hil_sim.scenarios.leader_spring import squeeze_drag, squeeze_to, stiffness_run

K_TOL = 0.10
EST_RMS_N = 0.3
CHATTER_PP_MM_S = 0.5
PUSH_LIMIT_N = 10.0


def _rig(calib=None) -> LeaderRig:
    from hil_sim.lockstep import FirmwareNotBuilt

    try:
        return LeaderRig(calib=calib)
    except FirmwareNotBuilt as exc:
        pytest.fail(str(exc))


@pytest.mark.parametrize("k", [0.05, 0.5, 2.0])
def test_emulated_stiffness_is_the_set_k_without_chatter(k):
    _rig()  # fails clearly if the library is not built
    r = stiffness_run(k)
    assert abs(r["k_fit"] / k - 1) <= K_TOL, f"k {k} N/mm emulated as {r['k_fit']:.3f}"
    for h in r["holds"]:
        assert h.speed_pp_mm_s < CHATTER_PP_MM_S
    # The holds span the travel: a spring that did not rise would fit no slope at all.
    assert r["holds"][-1].force_N > 4 * r["holds"][0].force_N


def test_operator_force_estimate_at_held_squeezes():
    rig = _rig()
    spring = Spring(0.5)
    rig.start(spring)
    errors = []
    for f in (0.5, 2.0, 5.0, 9.0):
        h = squeeze_to(rig, spring, f)
        assert h.force_N > 0.6 * f  # the fingers really press about that hard
        errors.append(h.est_N - h.force_N)
        if f >= 2.0:  # clear of the breakaway band: at rest, settled
            assert h.quality == 2
    rms = math.sqrt(sum(e * e for e in errors) / len(errors))
    assert rms <= EST_RMS_N, f"estimate errors {errors}"


def test_estimate_while_squeezing_includes_the_drag_the_operator_pushes_through():
    # The drive makes up only part of the back-EMF, so a squeezing operator pushes more than
    # the spring; the estimate subtracts all of the back-EMF and must see that extra too.
    _rig()
    d = squeeze_drag()
    assert d["speed_mm_s"] > 5.0
    assert d["drag_N"] > 1.0  # resists the squeeze
    assert abs(d["est_err_N"]) < 0.5


def test_the_rings_never_push_harder_than_10N():
    rig = _rig()
    # A stiff spring asking 60 N at the squeeze below, and a host asking for 45 N of push:
    # the firmware clamps the setting and the drive.
    spring = Spring(2.0, push_max_N=45.0)
    assert rig.start(spring) == ERR["LIMIT_FORCE"]
    stop_m = rig.plant.params.transmission.travel_per_finger_m
    deep_m = stop_m - 2e-3
    rig.move_fingers(deep_m + 15.0 / rig.fingers.params.stiffness_N_per_m, 0.02)
    rig.run_ms(1000)
    assert rig.ring_travel_m(0) > deep_m - 1e-3  # overpowered: the rings went in
    # The fingers give way slowly; the rings follow them open, pushing with all they may.
    start = rig.fingers.target_m[0]
    peak = 0.0
    following = 0
    for n in range(1, 3001):
        x = start - 5e-3 * n * 1e-3
        for i in (0, 1):
            rig.fingers.command(i, x, -5e-3)
        rig.run_ms(1.0)
        for i in (0, 1):
            if rig.ring_speed_m_s(i) < -1e-3:
                following += 1
                peak = max(peak, rig.true_force_N(i))
    assert following > 1000
    assert 8.0 < peak <= PUSH_LIMIT_N, f"rings pushed {peak:.2f} N"
