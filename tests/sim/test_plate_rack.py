"""Tests for the second everyday task, a plate lowered into a rack with leaning pins
(graspds.sim.plate_rack_scene), run through the shared trial runner, monitor and
scripted teacher."""

import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.geometry import matrix_to_quat
from graspds.sim import BoltSlot, PlateRackConfig, PlateRackScene, ScriptedToolPathPolicy, run_tool_path_trial
from graspds.sim.kinematics import Kinematics, solve_ik
from graspds.sim.tool_path_scene import ToolPathScene

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def prs():
    return PlateRackScene()


def test_pins_lean_by_the_configured_angle_and_keep_the_gap_perpendicular_to_them(prs):
    m, d = prs.scene.model, prs.scene.data
    assert prs.bolt_geoms.size == 2 * 7 and prs.tool_geoms.size == 2
    lean = prs.config.lean
    for g in prs.bolt_geoms:
        axis = prs.rack_rotation.T @ d.geom_xmat[g].reshape(3, 3)[:, 2]
        assert abs(axis @ prs.pin_axis) == pytest.approx(1.0, abs=1e-9)
    across = prs.slot.bolt_positions()[:, 1]
    half = (prs.config.gap / 2 + prs.config.bolt_radius) / np.cos(lean)
    assert sorted(set(np.round(across, 9))) == pytest.approx([-half, half])
    # an upright slot (lean 0) stands its bolts where it always did
    upright = BoltSlot("s", position=(0, 0, 0), path=((0.0, 0.0), (0.1, 0.0)), gap=0.02, spacing=0.05)
    assert upright.bolt_positions() == pytest.approx(np.array([[0, -0.016], [0.05, -0.016], [0.1, -0.016],
                                                               [0, 0.016], [0.05, 0.016], [0.1, 0.016]]))
    assert upright.bolt_axes() == pytest.approx(np.tile([0.0, 0.0, 1.0], (6, 1)))


def test_clearances_couple_descent_and_tilt(prs):
    c = prs.clearances()
    assert c["per_side"] == pytest.approx(0.008)
    assert np.rad2deg(c["jam_tilt"]) == pytest.approx(11.66, abs=0.01)
    assert c["upright_jam_depth"] == pytest.approx((0.024 - 0.008 * np.cos(np.deg2rad(25))) / np.sin(np.deg2rad(25)))
    assert c["straight_down_jam_drop"] == pytest.approx(0.008 / np.sin(np.deg2rad(25)))
    assert c["pin_top_to_rim"] > 0.01


def test_task_poses_are_reachable_and_the_tip_descends_along_the_pins(prs):
    kin = Kinematics(prs.scene)
    for p, R in (prs.grasp_pose(), prs.via_pose(), prs.target_pose()):
        assert solve_ik(kin, p, matrix_to_quat(R)).success
    entry, target = prs.tip_at(0.0), prs.tip_at(prs.path.length)
    step = prs.rack_rotation.T @ (entry - target)
    assert step / np.linalg.norm(step) == pytest.approx(prs.pin_axis, abs=1e-9)
    assert np.linalg.norm(step) == pytest.approx(prs.config.depth)
    # the plate is tilted by the lean about the rows' direction
    _, R_t = prs.tool_pose_at(prs.path.length)
    assert (prs.rack_rotation.T @ R_t)[:, 2] == pytest.approx(prs.pin_axis, abs=1e-9)
    assert (prs.rack_rotation.T @ R_t)[:, 0] == pytest.approx([1.0, 0.0, 0.0], abs=1e-9)
    with pytest.raises(ParameterError, match="lean"):
        PlateRackScene(PlateRackConfig(lean=np.deg2rad(70.0)))


@pytest.mark.parametrize("kind, error, reasons", [
    ("correct", 0.0, {"success"}),
    ("wrong_heading", -np.deg2rad(25.0), {"jam_force", "jam_penetration", "stalled"}),  # held upright
    ("off_path", 0.0, {"jam_force", "jam_penetration", "stalled"}),  # tilted right, straight down
])
def test_scripted_runs_pass_only_with_the_tilt_and_the_descent_along_the_pins(prs, kind, error, reasons):
    policy = ScriptedToolPathPolicy(prs, kind, error)
    result = run_tool_path_trial(prs, policy, initial_pose=prs.via_pose(), max_time=15.0)
    assert result.reason in reasons
    if kind == "correct":
        assert result.max_contact_force < 5.0
        assert prs.tip_progress()[0] > prs.path.length - 0.011  # the monitor's 1 cm exit tolerance
    else:  # jammed in or at the slot, well short of the target
        assert prs.tip_progress()[0] < 0.5 * prs.path.length


def test_the_channel_keeps_its_off_path_fail_over_the_bolts():
    tps = ToolPathScene()
    (p0, R0), (p1, _) = tps.off_path_tool_poses()
    bottom = p0 + R0 @ (tps.tool.tip_offset() - [0.0, 0.0, tps.tool.blade_half_size[2]])
    assert bottom[2] == pytest.approx(tps.config.bolt_height + 0.005)
    assert p1[2] == pytest.approx(p0[2])


@pytest.mark.slow
def test_plate_rack_demos_are_recorded_by_the_same_teacher(tmp_path):
    from graspds.data import load_tool_use_demos
    from graspds.sim import record_tool_path_demos

    config = PlateRackConfig()
    demos = record_tool_path_demos(3, n_success=2, n_fail=1, path=tmp_path / "d.npz", config=config,
                                   carry_spread=0.05)
    assert demos.name == "plate_rack_seed3"
    back = load_tool_use_demos(tmp_path / "d.npz")
    assert [d.success for d in back] == [True, True, False]
    prs = PlateRackScene(config)
    via = prs.via_pose()[0]
    fail = back.failures[0]
    # the fail demo is kept from the via pose on: it starts near the slot, not at the board
    assert np.linalg.norm(fail.robot_position[0] - via) < 0.03
    # a success ends when the tip is within the monitor's 1 cm of the target (plus one 10 ms sample)
    assert np.linalg.norm(back.successes[0].robot_position[-1] - prs.target_pose()[0]) < 0.015


def test_the_carry_waypoint_moves_with_the_carry_shift(prs):
    from graspds.sim.tool_path_teaching import path_reference

    start = prs.grasp_pose()
    transform = prs.grasp_transform()
    shift = np.array([0.03, -0.02, 0.01])
    plain, shifted = (path_reference(prs, start, transform, carry_shift=c) for c in (np.zeros(3), shift))
    assert plain.labels[:2] == shifted.labels[:2] == ("carry", "lower")
    high_plain, high_shifted = (ref.pose(ref.durations[0])[0] for ref in (plain, shifted))  # end of the carry
    assert high_shifted - high_plain == pytest.approx(shift)
    assert shifted.pose(shifted.duration)[0] == pytest.approx(plain.pose(plain.duration)[0])
