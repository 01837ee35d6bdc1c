# SPDX-License-Identifier: Apache-2.0
"""Position mode end to end: Gripper.set_mode / move_to / wait_move over the link, the real
firmware in lockstep with the simulated servos (libtfg_fw, `make build`).

Tolerances: arrival within 0.3 mm of the target (the firmware's arrive tolerance is 0.2 mm, plus
the encoder's 13 um per count per finger). A move blocked by a part presses at most the ceiling
x 1.10 at the impact (the grasp's own overshoot target): the drive never exceeds the ceiling's
PWM and the closing speed is limited to 3/4 of that PWM's terminal speed, so the motor's
torque-speed slope damps the contact (firmware/core/force/pos_ctrl.h). Checked on a 3 N/mm part
with a 2 N ceiling (generic XL430 friction) and, with the reference build's friction, on a 50 N/mm
part at 2 N and 45 N and a 1 N/mm part at 0.5 N (the grid's corners; the whole grid is
`python -m hil_sim.scenarios.position_moves --grid`). It holds at most 2.05 N once it has let go
and pressed again from below."""

from __future__ import annotations

import pytest

from hil_sim.lockstep_transport import LockstepTransport
from tfg.gripper import CommandRefused, Gripper
from tfg.link.messages import Err

ARRIVE_TOL_MM = 0.3
CEILING_N = 2.0
PEAK_RATIO_MAX = 1.10
HOLD_TOL_N = 0.05


def _reference_build_rig():
    """Two servos with the reference build's friction (the one the datasheet calibration
    assumes), no plant."""
    from hil_sim.lockstep import FirmwareNotBuilt
    from hil_sim.plant.params import GripperParams
    from hil_sim.scenarios.grip_rig import GripRig

    try:
        return GripRig(params=GripperParams().servo_params())
    except FirmwareNotBuilt as exc:
        pytest.fail(str(exc))


def _gripper(rig, on_advance=None) -> Gripper:
    g = Gripper(LockstepTransport(rig, on_advance=on_advance))
    g.connect()
    return g


def test_move_to_40_then_20_mm_arrives_within_the_tolerance(rig):
    g = _gripper(rig)
    g.set_mode("position")
    for target in (40.0, 20.0):
        g.move_to(target, speed_mm_s=20.0)
        r = g.wait_move(5.0)
        assert r.arrived, f"move to {target} mm ended blocked at {r.width_mm} mm"
        assert abs(r.width_mm - target) <= ARRIVE_TOL_MM
        assert abs(rig.true_width_um() / 1000 - target) <= ARRIVE_TOL_MM
        assert g.state().force_N < 0.5  # nothing between the fingers: no squeeze


def test_move_onto_an_object_is_blocked_and_presses_at_most_the_ceiling():
    # The reference build's friction, which the datasheet calibration assumes: with the
    # XL430 model's generic gear friction (1.2 N, not 0.45 N) it would hold ~1 N, not 2 N.
    rig = _reference_build_rig()
    peak = {"N": 0.0}

    def probe(r) -> None:
        peak["N"] = max(peak["N"], r.true_force_N())

    g = _gripper(rig, probe)
    g.set_mode("position")
    g.move_to(32.0, speed_mm_s=20.0)  # near the part first: a 2 N approach is slow
    assert g.wait_move(10.0).arrived
    rig.spring_object(30000, 3000.0)  # 30 mm, 3 N/mm per side: a firm fruit
    g.move_to(10.0, speed_mm_s=10.0, ceiling_N=CEILING_N)  # limited to ~0.9 mm/s
    r = g.wait_move(20.0)
    assert not r.arrived
    assert 28.0 < r.width_mm < 30.5
    g.wait(1.0)  # let go, then press again from below
    assert peak["N"] <= CEILING_N * PEAK_RATIO_MAX
    held = rig.mean_force_N(100)
    assert 0.5 * CEILING_N <= held <= CEILING_N + HOLD_TOL_N  # holds, not harder
    blocked = [e for e in g.events() if e.code == Err.GRASP_BLOCKED]
    assert not blocked  # wait_move took the one MOVE_DONE event, none left over


@pytest.mark.parametrize(
    ("k_N_per_mm", "ceiling_N"),
    [(50.0, 2.0), (50.0, 45.0), (1.0, 0.5)],
    ids=["stiff-2N", "stiff-45N", "soft-0.5N"],
)
def test_fastest_move_onto_a_part_peaks_within_ten_percent_of_the_ceiling(k_N_per_mm, ceiling_N):
    from hil_sim.lockstep import FirmwareNotBuilt
    from hil_sim.scenarios import position_moves

    try:
        b = position_moves.blocked(60.0, k_N_per_mm * 1000, ceiling_N, 25.0, True)
    except FirmwareNotBuilt as exc:
        pytest.fail(str(exc))
    assert b["blocked"]
    assert b["peak_N"] >= 0.5 * ceiling_N  # it did press
    assert b["peak_N"] <= ceiling_N * PEAK_RATIO_MAX


def test_move_to_is_refused_in_force_mode_and_grasp_in_position_mode(rig):
    g = _gripper(rig)
    with pytest.raises(CommandRefused) as exc:
        g.move_to(40.0)
    assert exc.value.err == Err.GRASP_MODE
    g.set_mode("position")
    with pytest.raises(CommandRefused) as exc:
        g.grasp(2.0)
    assert exc.value.err == Err.GRASP_MODE
    assert "POSITION" not in str(exc.value) or "\n" not in str(exc.value)


def test_back_to_force_mode_ends_the_move(rig):
    g = _gripper(rig)
    g.set_mode("position")
    g.move_to(10.0, speed_mm_s=10.0)
    g.wait(0.5)
    w = g.state().width_mm
    g.set_mode("force")
    g.wait(1.0)
    assert abs(g.state().width_mm - w) < 8.0  # coasted to a stop, nowhere near 10 mm
    assert g.state().goal_pwm == (0, 0)
    g.grasp(2.0)  # force commands work again


def test_teleop_follower_is_refused_as_not_offered_and_the_mode_is_kept(rig):
    g = _gripper(rig)
    with pytest.raises(CommandRefused) as exc:
        g.set_mode("teleop_follower")
    assert exc.value.err == Err.LINK_UNSUPPORTED
    g.set_mode("position")  # the refusal changed nothing: other modes still switch
    g.set_mode("force")


def test_teleop_leader_springs_the_open_rings_to_the_rest_width():
    # The default leader spring rests 10 mm inside the open width: opened past rest, it
    # pulls the rings in until friction holds them (the reference build's 0.45 N of friction
    # on a 0.2 N/mm spring is 2.3 mm per ring at most), then leaves them; grasps are refused
    # in this mode. The quarter of the back-EMF left as damping (~0.8 N per mm/s) against
    # 0.2 N/mm makes that a ~4 s approach.
    rig = _reference_build_rig()
    g = _gripper(rig)
    open_mm = g.state().width_mm
    g.set_mode("teleop_leader")
    g.wait(8.0)
    st = g.state()
    assert st.mode == "TELEOP_LEADER"
    assert abs(st.width_mm - (open_mm - 10.0)) < 4.6
    assert abs(rig.true_width_um() / 1000 - st.width_mm) < 0.2
    with pytest.raises(CommandRefused) as exc:
        g.grasp(2.0)
    assert exc.value.err == Err.GRASP_MODE
    g.set_mode("force")
    g.wait(0.5)
    assert g.state().goal_pwm == (0, 0)


def test_leader_spring_set_over_the_link_sets_where_the_rings_rest():
    # A 1 N/mm spring resting at 70 mm, set before the mode: the open rings are pulled in to
    # 70 mm, within the friction band (0.35 N of breakaway left over the made-up running
    # friction on 1 N/mm: 0.35 mm per ring).
    rig = _reference_build_rig()
    g = _gripper(rig)
    g.set_leader_spring(1.0, 70.0)
    g.set_mode("teleop_leader")
    g.wait(4.0)
    assert abs(g.state().width_mm - 70.0) < 1.0
    with pytest.raises(ValueError, match="push_max_N is 0..10 N"):
        g.set_leader_spring(1.0, 70.0, push_max_N=45.0)


def test_unknown_mode_name_is_one_clear_line(rig):
    g = _gripper(rig)
    with pytest.raises(ValueError, match="unknown mode 'speed'"):
        g.set_mode("speed")


def test_tfg_move_cli_reports_arrival_and_json(vg, capsys):
    import json

    from tfg.cli.main import main as tfg

    assert tfg(["move", "80", "--port", vg.link, "--speed", "25", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["outcome"] == "arrived"
    assert abs(out["width_mm"] - 80.0) <= ARRIVE_TOL_MM


def test_tfg_move_cli_bad_width_is_one_line_exit_2(vg, capsys):
    from tfg.cli.main import main as tfg

    with pytest.raises(SystemExit) as exc:
        tfg(["move", "250", "--port", vg.link])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "0..200 mm" in err[0] and "'250'" in err[0]


@pytest.mark.parametrize("width", ["200", "95.5"])
def test_tfg_move_outside_the_travel_is_refused_not_reported_arrived(vg, capsys, width):
    from tfg.cli.main import main as tfg

    assert tfg(["move", width, "--port", vg.link]) == 2
    cap = capsys.readouterr()
    assert "arrived" not in cap.out
    err = cap.err.strip().splitlines()
    assert len(err) == 1 and "outside the jaw's travel (0..95 mm" in err[0], err


def test_tfg_move_reports_a_blocked_press_once_it_has_settled(monkeypatch, capsys):
    # At the block the press still rings and creeps (the true force dips to ~2 N and climbs
    # back over ~1.5 s); reported then, the force was 0.6 N off the truth.
    import contextlib

    from hil_sim.plant import rigid_block
    from hil_sim.scenarios.grip_rig import PlantRig
    from tfg.cli import device_cmd
    from tfg.cli.main import main

    rig = PlantRig(rigid_block(0.030, 2e5), jaw_width_m=0.036, tactile=False)
    rig.start()
    g = _gripper(rig)
    monkeypatch.setattr(device_cmd, "_session", lambda *a, **k: contextlib.nullcontext(g))
    assert main(["move", "10", "--port", "virtual", "--ceiling", "10"]) == 1  # blocked
    line = capsys.readouterr().out.strip()
    assert line.startswith("move to 10 mm: blocked at 2")
    reported_N = float(line.split("holding ")[1].split(" N")[0])
    true_N = rig.true_force_N()
    assert abs(reported_N - true_N) <= max(0.2, 0.02 * true_N), (reported_N, true_N)
    assert 9.0 < true_N <= 10.0 * PEAK_RATIO_MAX


def test_tfg_leader_sets_the_spring_and_the_mode(monkeypatch, capsys):
    # The same 1 N/mm spring at 70 mm as above, from the command line.
    import contextlib

    from tfg.cli import device_cmd
    from tfg.cli.main import main

    g = _gripper(_reference_build_rig())
    monkeypatch.setattr(device_cmd, "_session", lambda *a, **k: contextlib.nullcontext(g))
    assert main(["leader", "--port", "virtual", "--k", "1", "--rest-mm", "70"]) == 0
    assert "leader: 1 N/mm from 70 mm; mode teleop_leader" in capsys.readouterr().out
    g.wait(4.0)
    assert g.state().mode == "TELEOP_LEADER"
    assert abs(g.state().width_mm - 70.0) < 1.0
    with pytest.raises(SystemExit) as exc:  # the firmware's 10 N ceiling, refused up front
        main(["leader", "--port", "virtual", "--rest-mm", "70", "--push-max", "45"])
    assert exc.value.code == 2
