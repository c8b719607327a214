import numpy as np
import pytest

from graspds.constraints.graspable import (grasp_interval, graspable_configurations, longest_run,
                                           tool_relative_poses, windowed_spread)
from graspds.data import ToolUseDemo
from graspds.errors import DemoError
from graspds.geometry import exp_so3, rotation_about_z


def _demo(robot_r, robot_R, tool_r, tool_R, name="d"):
    return ToolUseDemo(np.arange(len(robot_r)) * 0.01, robot_r, robot_R, tool_r, tool_R, name=name)


def test_spread_is_zero_for_a_rigid_grasp_and_truncated_windows_are_never_gc():
    n = 30
    tool_r = np.column_stack([np.linspace(0, 0.3, n), np.zeros(n), np.zeros(n)])
    tool_R = rotation_about_z(np.linspace(0, 1, n))
    offset = np.array([0.0, 0.0, 0.05])
    demo = _demo(tool_r + tool_R @ offset, tool_R, tool_r, tool_R)
    spread = windowed_spread(*tool_relative_poses(demo), 5)
    np.testing.assert_allclose(spread[:-5], 0.0, atol=1e-12)
    assert np.all(np.isinf(spread[-5:]))  # truncated windows
    gc, start = graspable_configurations(demo, 5, 1e-6)
    assert start == 0 and len(gc) == n - 5
    np.testing.assert_allclose(gc[:, :3], np.broadcast_to(-offset, gc[:, :3].shape), atol=1e-12)


def test_spread_follows_eq1_for_a_steady_relative_motion():
    n, step = 20, 0.002
    tool_r = np.zeros((n, 3))
    tool_R = np.repeat(np.eye(3)[None], n, 0)
    robot_r = np.column_stack([np.arange(n) * step, np.zeros(n), np.zeros(n)])
    demo = _demo(robot_r, tool_R, tool_r, tool_R)
    spread = windowed_spread(*tool_relative_poses(demo), 4)
    # |Delta_k| = k step for k = 1..4: D = 3 step
    np.testing.assert_allclose(spread[:n - 4], 3 * step, atol=1e-12)


def test_grasp_orientation_at_half_turn_does_not_break_the_spread():
    # gripper pointing down at a flat tool: a half turn about x, where log(R) wraps
    n = 25
    tool_R = np.repeat(np.eye(3)[None], n, 0)
    wobble = exp_so3(np.column_stack([np.pi + 1e-4 * np.sin(np.arange(n)), np.zeros(n), np.zeros(n)]))
    demo = _demo(np.zeros((n, 3)), wobble, np.zeros((n, 3)), tool_R)
    assert windowed_spread(*tool_relative_poses(demo), 5)[:-5].max() < 1e-3


def test_longest_run():
    assert longest_run(np.array([1, 0, 1, 1, 0, 1], bool)) == (2, 4)
    assert longest_run(np.zeros(4, bool)) is None


def test_synthetic_grasp_starts_near_the_end_of_the_approach(demos):
    for demo in demos:
        start, stop = grasp_interval(demo, 20, 0.015, 21)
        assert 55 <= start <= 80 and stop == demo.n_samples - 20, demo.name


def test_no_stable_grasp_raises_naming_the_demo():
    rng = np.random.default_rng(0)
    n = 40
    robot_r = rng.normal(size=(n, 3))
    robot_R = exp_so3(rng.normal(size=(n, 3)))
    demo = _demo(robot_r, robot_R, np.zeros((n, 3)), np.repeat(np.eye(3)[None], n, 0), name="shaky")
    with pytest.raises(DemoError, match="'shaky'.*no stable grasp found"):
        graspable_configurations(demo, 5, 1e-3)
