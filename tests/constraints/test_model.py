import warnings

import numpy as np
import pytest

import graspds
from graspds.constraints import ConstraintAwareDS
from graspds.data import ToolUseDemo, ToolUseDemoSet
from graspds.data.synthetic_tool_use import synthetic_tool_use
from graspds.errors import DemoError, NotFittedError, ParameterError
from graspds.geometry import pose_from_relative_state, relative_state, rotation_about_z, rotation_distance


def _transformed_paths(demos, r_tar, R_tar):
    """Every success demo mapped to a new target through T^-1 (own target) then T (new)."""
    P, Q = [], []
    for d in demos.successes:
        p = relative_state(d.robot_position, d.robot_rotation, d.robot_position[-1], d.robot_rotation[-1])
        r, R = pose_from_relative_state(p, r_tar, R_tar)
        P.append(r)
        Q.append(R)
    return np.concatenate(P), np.concatenate(Q)


@pytest.mark.parametrize("unseen", [False, True])
def test_rollout_from_the_via_point_follows_the_demonstrated_path_to_any_target(model, demos, unseen):
    r_tar, R_tar = model.target_from_demos_
    if unseen:
        r_tar, R_tar = r_tar + np.array([0.05, -0.08, 0.03]), rotation_about_z(0.3) @ R_tar
    ro = model.rollout_pose(*model.via_pose(r_tar, R_tar), r_tar, R_tar, dt=0.005, max_steps=4000)
    assert ro.converged and ro.active.mean() > 0.9
    np.testing.assert_allclose(ro.positions[-1], r_tar, atol=1e-3)
    assert rotation_distance(ro.rotations[-1], R_tar) < 1e-2
    P, Q = _transformed_paths(demos, r_tar, R_tar)
    dist = np.linalg.norm(ro.positions[:, None] - P[None], axis=2)
    nearest = dist.argmin(axis=1)
    angle = rotation_distance(ro.rotations, Q[nearest])
    # The CC starts on the end of the transit, where the demos differ by up to d_thrd (m + rad)
    # and the GP averages them; on the path itself (the last two thirds) they agree within mm.
    late = slice(len(ro.t) // 3, None)
    assert dist.min(axis=1).max() < 1.5 * model.d_thrd_
    assert dist.min(axis=1)[late].max() < 0.006 and angle[late].max() < 0.15


def test_grasp_pose_grasps_the_tool_where_the_demonstrations_did(model, demos):
    for d in demos.successes:
        k = 120  # the tool is held
        r, R = model.grasp_pose(d.tool_position[k], d.tool_rotation[k])  # as the tracker sees it
        assert np.linalg.norm(r - d.robot_position[k]) < 0.012, d.name
        assert rotation_distance(R, d.robot_rotation[k]) < 0.05, d.name


def test_fitted_attributes(model):
    assert model.d_bound_ is not None and model.d_thrd_ == model.d_thrd <= model.d_bound_
    assert model.c_act_ == model.c_act and model.cv_table_.shape == (0, 4)
    assert 0 < model.r_act_ < model.r_thrd_ and model.xi_act_ > 0
    assert len(model.capsules_) > 3 and np.all(model.capsules_[:, 6] > 0)


def test_save_load_round_trip(model, demos, tmp_path):
    path = graspds.save(model, tmp_path / "cads.npz")
    loaded = graspds.load(path)
    r_tar, R_tar = model.target_from_demos_
    d = demos.successes[0]
    for k in (100, 170, 250):
        a = model.step_pose(d.robot_position[k], d.robot_rotation[k], r_tar, R_tar)
        b = loaded.step_pose(d.robot_position[k], d.robot_rotation[k], r_tar, R_tar)
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])
        assert a[2] == b[2]
    np.testing.assert_allclose(loaded.critical_region(r_tar, R_tar).half_widths,
                               model.critical_region(r_tar, R_tar).half_widths)


def test_unfitted_model_raises():
    with pytest.raises(NotFittedError):
        ConstraintAwareDS().grasp_pose(np.zeros(3), np.eye(3))
    with pytest.raises(NotFittedError):
        ConstraintAwareDS().step_pose(np.zeros(3), np.eye(3), np.zeros(3), np.eye(3))


def _small(n_fail=2, seed=1):
    return synthetic_tool_use(np.random.default_rng(seed), 3, n_fail, n_approach=40, n_transit=40, n_path=60)


def test_bad_demonstrations_raise_demo_errors():
    with pytest.raises(DemoError, match="ToolUseDemoSet"):
        ConstraintAwareDS().fit([1, 2, 3])
    no_fail = _small(0)
    with pytest.raises(DemoError, match="no fail demonstration"):
        ConstraintAwareDS().fit(no_fail)
    with pytest.raises(DemoError, match="at least 2"):
        ConstraintAwareDS(d_thrd=0.03, c_act=1.5).fit(ToolUseDemoSet(no_fail[:1]))
    good = list(_small(1))
    d = good[0]
    rng = np.random.default_rng(0)
    loose = ToolUseDemo(d.t, d.robot_position, d.robot_rotation, d.tool_position + rng.normal(0, 0.3, (d.n_samples, 3)),
                        d.tool_rotation, name="slipping")
    with pytest.raises(DemoError, match="'slipping'.*no stable grasp"):
        ConstraintAwareDS(d_thrd=0.03, c_act=1.5).fit(ToolUseDemoSet([loose, *good[1:]]))


def test_without_fail_demonstrations_a_given_d_thrd_is_used_unbounded():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = ConstraintAwareDS(d_thrd=0.03, c_act=1.5).fit(_small(0))
    assert model.d_bound_ is None and model.d_thrd_ == 0.03
    assert any("without the bound d_bound" in str(w.message) for w in caught)


def test_d_thrd_above_d_bound_warns_and_bad_parameters_raise():
    demos = _small()
    with pytest.warns(UserWarning, match="exceeds d_bound"):
        model = ConstraintAwareDS(d_thrd=10.0, c_act=1.5).fit(demos)
    assert model.d_thrd_ == 10.0 > model.d_bound_
    with pytest.raises(ParameterError, match="window"):
        ConstraintAwareDS(window=0).fit(demos)
    with pytest.raises(ParameterError, match="c_act"):
        ConstraintAwareDS(c_act=-1.0).fit(demos)


def test_queries_check_their_poses(model):
    with pytest.raises(ParameterError, match="not a rotation"):
        model.via_pose(np.zeros(3), 2 * np.eye(3))
    with pytest.raises(ParameterError, match="shape"):
        model.grasp_pose(np.zeros(2), np.eye(3))


def test_region_obstacles_are_plain_world_capsules_along_the_cct(model):
    r_tar, R_tar = model.target_from_demos_
    shift = np.array([0.1, 0.0, -0.05])
    caps = model.region_obstacles(r_tar + shift)
    base = model.region_obstacles(r_tar)
    assert len(caps) == len(model.capsules_)
    np.testing.assert_allclose(caps[0].start - base[0].start, shift, atol=1e-12)
    region = model.critical_region(r_tar, R_tar)
    for cap in base:
        assert np.linalg.norm(region.positions - cap.start, axis=1).min() < 1e-9
    assert set(base[0].as_dict()) == {"start", "end", "radius"}
    via, _ = model.via_pose(r_tar, R_tar)
    assert all(np.linalg.norm(via - c.start) > c.radius for c in base)  # the via point is reachable
    assert np.all(region.half_widths > 0) and region.rotations.shape == (len(region.positions), 3, 3)


def test_reversed_task_retraces_a_straight_path():
    # Eq. (7) mirrors the CCT through the midpoint of entrance and target, which is the
    # path itself when it is straight (curved paths are not retraced, see activation.py)
    demos = synthetic_tool_use(np.random.default_rng(0), path_turn=0.0, path_straight=0.2)
    model = ConstraintAwareDS(d_thrd=0.02, c_act=1.5).fit(demos)
    r_tar, R_tar = model.target_from_demos_
    r_via, R_via = model.via_pose(r_tar, R_tar)
    forward = model.rollout_pose(r_via, R_via, r_tar, R_tar, 0.005, 4000)
    back = model.rollout_pose(r_tar, R_tar, r_via, R_via, 0.005, 4000, reverse=True)  # exit to the via point
    assert forward.converged and back.converged and back.active.mean() > 0.9
    np.testing.assert_allclose(model.via_pose(r_via, R_via, reverse=True)[0], r_tar, atol=1e-12)
    dist = np.linalg.norm(back.positions[:, None] - forward.positions[None], axis=2)
    assert dist.min(axis=1).max() < 0.015
    assert rotation_distance(back.rotations, forward.rotations[dist.argmin(axis=1)]).max() < 0.02


def test_learned_hyperparameters_differ_per_dof_and_still_reach_the_target(demos, model):
    learned = ConstraintAwareDS(**{**model.get_params(), "learn_hyperparameters": True, "max_gp_points": 120,
                                   "random_state": np.random.default_rng(0)})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scikit-learn's warnings on kernel parameters at their bounds
        learned.fit(demos)
    assert len(set(learned.gp_length_scale_.round(6))) > 1
    r_tar, R_tar = learned.target_from_demos_
    ro = learned.rollout_pose(*learned.via_pose(r_tar, R_tar), r_tar, R_tar, 0.005, 4000)
    assert ro.converged
