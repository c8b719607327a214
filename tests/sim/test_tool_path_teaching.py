"""Tests for the scripted kinesthetic teaching of the bolt-channel task."""

import numpy as np
import pytest

from graspds.data.tool_use_files import load_tool_use_demos
from graspds.errors import ParameterError
from graspds.sim.tool_path_teaching import TrackerModel, record_tool_path_demos

pytestmark = pytest.mark.sim


def test_tracker_adds_a_constant_bias_and_noise_and_returns_rotations():
    tracker = TrackerModel(bias_shift=(0.01, -0.02, 0.0), position_noise=0.002,
                           rotation_noise=0.01)
    n = 4000
    p, R = tracker.observe(np.zeros((n, 3)), np.tile(np.eye(3), (n, 1, 1)),
                           np.random.default_rng(0))
    assert p.mean(axis=0) == pytest.approx([0.01, -0.02, 0.0], abs=2e-4)
    assert p.std(axis=0) == pytest.approx(np.full(3, 0.002), rel=0.05)
    assert np.abs(np.einsum("nji,njk->nik", R, R) - np.eye(3)).max() < 1e-12
    mean_yaw = np.arctan2(R[:, 1, 0], R[:, 0, 0]).mean()
    assert mean_yaw == pytest.approx(tracker.bias_rotation[2], abs=1e-3)


@pytest.mark.slow
def test_recorded_demos_are_saved_loaded_and_labelled_by_their_outcome(tmp_path):
    path = tmp_path / "demos.npz"
    demos = record_tool_path_demos(seed=5, n_success=1, n_fail=1, path=path)
    loaded = load_tool_use_demos(path)
    assert [d.success for d in loaded] == [True, False]
    assert [d.name for d in loaded] == ["success_0", "fail_0_wrong_heading"]
    for a, b in zip(demos, loaded):
        assert np.array_equal(a.robot_position, b.robot_position)
        assert np.allclose(a.tool_rotation, b.tool_rotation, rtol=0, atol=1e-12)
    ok, fail = loaded
    # the full demonstration: starts away from the board, grasps, ends at the exit
    start_height = ok.robot_position[0, 2]
    assert start_height > 0.2 and ok.robot_position[:, 2].min() < 0.11
    exit_ee = ok.robot_position[-1]
    assert fail.robot_position[-1, 1] < exit_ee[1] - 0.2  # the fail demo stopped early
    assert np.diff(ok.t) == pytest.approx(np.full(ok.n_samples - 1, 0.01))


def test_bad_counts_are_refused():
    with pytest.raises(ParameterError, match="not both 0"):
        record_tool_path_demos(seed=0, n_success=0, n_fail=0)
