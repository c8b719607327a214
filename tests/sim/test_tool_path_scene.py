"""Tests for the bolt-channel scene (graspds.sim.tool_path_scene) and its objects."""

import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.geometry import matrix_to_quat
from graspds.sim import BoltSlot, ToolOnBoard
from graspds.sim.kinematics import Kinematics, solve_ik
from graspds.sim.tool_path_scene import ToolPathConfig, ToolPathScene

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def tps():
    return ToolPathScene()


def test_scene_builds_with_tool_on_its_rests_and_bolts_on_both_sides(tps):
    p, R = tps.tool_pose()
    assert p == pytest.approx(tps.rest_tool_pose()[0], abs=1e-9)
    assert tps.bolt_geoms.size == len(tps.slot.bolt_positions()) > 20
    assert tps.tool_geoms.size == 2  # handle and fin
    tip = tps.tip_position()
    assert tip == pytest.approx(p + R @ tps.tool.tip_offset(), abs=1e-9)
    assert tip[2] - tps.tool.blade_half_size[2] > tps.config.board_top  # fin clears the board


def test_clearances_admit_the_correct_heading_and_refuse_a_wrong_one(tps):
    c = tps.clearances()
    assert c["straight_per_side"] == pytest.approx(0.012)
    assert c["arc_inner"] == pytest.approx(0.012 - 0.1 ** 2 / (8 * 0.25))
    assert np.rad2deg(c["jam_heading"]) == pytest.approx(14.06, abs=0.01)
    assert c["bolt_top_to_handle"] > 0.01


def test_task_poses_are_reachable_and_the_target_puts_the_tip_at_the_exit(tps):
    kin = Kinematics(tps.scene)
    for p, R in (tps.grasp_pose(), tps.via_pose(), tps.target_pose()):
        assert solve_ik(kin, p, matrix_to_quat(R)).success
    p_t, R_t = tps.tool_pose_at(tps.path.length)
    p_ee, R_ee = tps.target_pose()
    p_back, R_back = tps.ee_from_tool(p_t, R_t)
    assert p_back == pytest.approx(p_ee) and R_back == pytest.approx(R_ee)
    exit_world = tps.slot.to_world(tps.path.point(tps.path.length))
    assert tps.tip_at(tps.path.length)[:2] == pytest.approx(exit_world, abs=1e-9)
    assert R_ee[:, 2] == pytest.approx([0, 0, -1])  # top grasp: palm normal down


def test_slot_yaw_turns_the_target_about_the_slot_origin():
    base, turned = ToolPathConfig(), ToolPathConfig(slot_yaw=0.3)
    a = ToolPathScene(base).target_pose()[0]
    b = ToolPathScene(turned).target_pose()[0]
    o = np.array(base.slot_position)
    c, s = np.cos(0.3), np.sin(0.3)
    assert b[:2] - o == pytest.approx(np.array([[c, -s], [s, c]]) @ (a[:2] - o), abs=1e-9)
    assert b[2] == pytest.approx(a[2])


def test_object_parameters_are_checked():
    from graspds.sim import build_scene

    with pytest.raises(ParameterError, match="rest_height"):
        build_scene("panda", "panda_gripper",
                    objects=[ToolOnBoard("t", position=(0.4, 0, 0.02), rest_height=0.05)])
    with pytest.raises(ParameterError, match="into the board"):
        build_scene("panda", "panda_gripper",
                    objects=[ToolOnBoard("t", position=(0.4, 0, 0.02), blade_hangs=True,
                                         blade_half_size=(0.05, 0.005, 0.05), rest_height=0.02)])
    with pytest.raises(ParameterError, match="slot: slot path"):
        BoltSlot("slot", position=(0.5, 0, 0), path=((0, 0),)).bolt_positions()
