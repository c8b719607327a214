import numpy as np
import pytest

from graspds.data.synthetic_tool_use import GRIPPER_DOWN, ToolPath, synthetic_tool_use
from graspds.errors import ParameterError
from graspds.geometry import rotation_distance


def test_demos_are_seeded_and_labelled():
    a = synthetic_tool_use(np.random.default_rng(5), 2, 1)
    b = synthetic_tool_use(np.random.default_rng(5), 2, 1)
    assert [d.name for d in a] == ["success_0", "success_1", "fail_0"]
    assert [d.success for d in a] == [True, True, False]
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x.robot_position, y.robot_position)
        np.testing.assert_array_equal(x.tool_rotation, y.tool_rotation)


def test_success_demos_end_at_the_path_end_and_fail_demos_jam_early():
    demos = synthetic_tool_use(np.random.default_rng(0), 3, 2, path_end=(0.5, 0.0, 0.2))
    goal = np.array([0.5, 0.0, 0.2 + 0.02])  # grasp offset above the tool
    for d in demos.successes:
        np.testing.assert_allclose(d.robot_position[-1], goal, atol=1e-12)
    for d in demos.failures:
        assert np.linalg.norm(d.robot_position[-1] - goal) > 0.05


def test_tool_is_held_rigidly_after_the_grasp_up_to_the_tracker():
    demos = synthetic_tool_use(np.random.default_rng(1), 1, 0, tracker_bias=(0.0, 0.0, 0.0), tracker_noise=0.0)
    d = demos[0]
    held = slice(80, None)
    R_rel = np.swapaxes(d.tool_rotation[held], 1, 2) @ d.robot_rotation[held]
    assert rotation_distance(R_rel, GRIPPER_DOWN).max() < 1e-9
    r_rel = np.einsum("nji,nj->ni", d.tool_rotation[held], d.robot_position[held] - d.tool_position[held])
    np.testing.assert_allclose(r_rel, np.broadcast_to([0.0, 0.0, 0.02], r_rel.shape), atol=1e-12)


def test_path_yaw_follows_the_tangent():
    path = ToolPath(np.array([0.0, 0.0, 0.0]), 0.3, 0.2, np.pi / 2, 0.05)
    s = np.linspace(0, path.length, 200)
    pts, yaw = path.pose(s)
    np.testing.assert_allclose(pts[-1], [0.0, 0.0, 0.0], atol=1e-12)
    tangent = np.gradient(pts, s, axis=0)
    np.testing.assert_allclose(np.arctan2(tangent[1:-1, 1], tangent[1:-1, 0]), yaw[1:-1], atol=2e-2)


def test_bad_arguments():
    with pytest.raises(ParameterError):
        synthetic_tool_use(np.random.default_rng(0), 0, 1)
    with pytest.raises(ParameterError):
        synthetic_tool_use(np.random.default_rng(0), 1, 1, fail_stop=0.0)
