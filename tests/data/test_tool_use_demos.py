"""ToolUseDemo checks and the tool-use NPZ files: round trips and named errors."""

import numpy as np
import pytest

from graspds.data import ToolUseDemo, ToolUseDemoSet, load_tool_use_demos, save_tool_use_demos
from graspds.errors import DemoError
from graspds.geometry import exp_so3


def _demo(n=20, success=True, name="d0", seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, n)
    r = np.cumsum(rng.normal(0, 0.01, (n, 3)), axis=0)
    R = exp_so3(rng.normal(0, 0.5, (n, 3)))
    return ToolUseDemo(t, r, R, r + 0.1, R, success=success, name=name)


def test_state_is_position_and_rotation_vector():
    d = _demo()
    p = d.robot_state()
    assert p.shape == (20, 6)
    np.testing.assert_allclose(exp_so3(p[:, 3:]), d.robot_rotation, atol=1e-12)
    assert not d.t.flags.writeable


def test_file_round_trip(tmp_path):
    demos = ToolUseDemoSet([_demo(name="a"), _demo(n=15, success=False, name="b", seed=1)], "task")
    path = save_tool_use_demos(demos, tmp_path / "demos.npz")
    back = load_tool_use_demos(path)
    assert back.name == "task" and [d.name for d in back] == ["a", "b"]
    assert [d.success for d in back] == [True, False]
    assert len(back.successes) == 1 and back.failures[0].name == "b"
    for d0, d1 in zip(demos, back):
        np.testing.assert_allclose(d1.robot_position, d0.robot_position)
        np.testing.assert_allclose(d1.tool_rotation, d0.tool_rotation, atol=1e-12)


def test_different_lengths_name_the_demo():
    t = np.linspace(0, 1, 10)
    R = np.repeat(np.eye(3)[None], 10, axis=0)
    with pytest.raises(DemoError, match="'x'.*tool_position has 9 samples.*one clock"):
        ToolUseDemo(t, np.zeros((10, 3)), R, np.zeros((9, 3)), R, name="x")


def test_different_clocks_are_rejected():
    t = np.linspace(0, 1, 10)
    R = np.repeat(np.eye(3)[None], 10, axis=0)
    with pytest.raises(DemoError, match="clocks differ from sample 3"):
        ToolUseDemo(t, np.zeros((10, 3)), R, np.zeros((10, 3)), R,
                    tool_t=np.where(np.arange(10) >= 3, t + 0.01, t))


def test_non_rotation_is_rejected():
    t = np.linspace(0, 1, 10)
    R = np.repeat(np.eye(3)[None], 10, axis=0)
    bad = R.copy()
    bad[4] *= 1.1
    with pytest.raises(DemoError, match="tool_rotation at sample 4 is not a rotation"):
        ToolUseDemo(t, np.zeros((10, 3)), R, np.zeros((10, 3)), bad)
    mirror = R.copy()
    mirror[2, 0, 0] = -1
    with pytest.raises(DemoError, match="robot_rotation at sample 2"):
        ToolUseDemo(t, np.zeros((10, 3)), mirror, np.zeros((10, 3)), R)


def test_file_with_non_unit_quaternion(tmp_path):
    path = save_tool_use_demos(ToolUseDemoSet([_demo()]), tmp_path / "d.npz")
    with np.load(path) as f:
        arrays = dict(f)
    arrays["tool_quat"][5] *= 2
    np.savez(tmp_path / "bad.npz", **arrays)
    with pytest.raises(DemoError, match="'tool_quat' at row 5 is not a unit quaternion"):
        load_tool_use_demos(tmp_path / "bad.npz")


def test_file_unknown_and_missing_fields(tmp_path):
    path = save_tool_use_demos(ToolUseDemoSet([_demo()]), tmp_path / "d.npz")
    with np.load(path) as f:
        arrays = dict(f)
    np.savez(tmp_path / "extra.npz", **arrays, surprise=np.zeros(3))
    with pytest.raises(DemoError, match="unknown field 'surprise'"):
        load_tool_use_demos(tmp_path / "extra.npz")
    del arrays["success"]
    np.savez(tmp_path / "missing.npz", **arrays)
    with pytest.raises(DemoError, match="'success' is missing"):
        load_tool_use_demos(tmp_path / "missing.npz")


def test_duplicate_names_and_empty_set():
    with pytest.raises(DemoError, match="two demos are named 'a'"):
        ToolUseDemoSet([_demo(name="a"), _demo(name="a")])
    with pytest.raises(DemoError, match="empty"):
        ToolUseDemoSet([])


def test_relative_demo_set_converges_to_zero():
    from graspds.data.tool_use_demos import relative_demo_set

    demos = [_demo(name="a"), _demo(name="b", seed=3)]
    full = relative_demo_set(demos)
    assert full.dim == 6 and full.frame == "target"
    for d in full:
        np.testing.assert_allclose(d.x[-1], 0.0, atol=1e-12)
    keep = np.zeros(20, bool)
    keep[12:] = True
    planar = relative_demo_set(demos, "planar", masks=[keep, keep])
    assert planar.dim == 2 and planar[0].n_samples == 8
    np.testing.assert_allclose(planar[0].x, demos[0].relative_states()[12:, :2])
    early = np.zeros(20, bool)
    early[:10] = True
    with pytest.raises(DemoError, match="'a'.*drops the last one"):
        relative_demo_set(demos, masks=[early, keep])
    with pytest.raises(DemoError, match="layout='xyz'"):
        relative_demo_set(demos, "xyz")
