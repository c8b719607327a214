import dataclasses

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.constraints.activation import _unit_step, desired_velocity_reference
from graspds.constraints.motion_gp import MotionGP
from graspds.geometry import exp_so3, log_so3, relative_state, rotation_distance

vec3 = st.tuples(*[st.floats(-1.0, 1.0)] * 3).map(np.array)


def _poses_near_path(demos, rng, n=60, scale=0.004):
    d = demos.successes[1]
    idx = rng.integers(140, d.n_samples, n)
    r = d.robot_position[idx] + rng.normal(0, scale, (n, 3))
    R = d.robot_rotation[idx] @ exp_so3(rng.normal(0, scale, (n, 3)))
    return r, R


def _compiled(model, r, R, r_tar, R_tar, reverse=False):
    out = [model.step_pose(r[i], R[i], r_tar, R_tar, reverse) for i in range(len(r))]
    return np.array([o[0] for o in out]), np.array([o[1] for o in out]), np.array([o[2] for o in out])


def test_compiled_step_matches_the_numpy_reference(model, demos):
    rng = np.random.default_rng(0)
    r_tar, R_tar = model.target_from_demos_
    near = _poses_near_path(demos, rng)
    far = (r_tar + rng.normal(0, 0.15, (60, 3)), R_tar @ exp_so3(rng.normal(0, 0.7, (60, 3))))
    for r, R in (near, far):
        for reverse in (False, True):
            v, w, a = model.desired_velocity(r, R, r_tar, R_tar, reverse)
            vc, wc, ac = _compiled(model, r, R, r_tar, R_tar, reverse)
            np.testing.assert_array_equal(a, ac)
            np.testing.assert_allclose(vc, v, atol=1e-10)
            np.testing.assert_allclose(wc, w, atol=1e-10)
    assert model.desired_velocity(*near, r_tar, R_tar)[2].mean() > 0.9  # near the CCT: active
    assert not model.desired_velocity(*far, r_tar, R_tar)[2].any()


def test_on_the_path_the_velocity_moves_forward_along_it(model, demos):
    # towards a CCT point ahead (the bounded step of Eqs. (13)-(14) looks ahead by
    # dr_max in distance to the target, which on the arc is a chord, not the tangent)
    d = demos.successes[2]
    r_tar, R_tar = d.robot_position[-1], d.robot_rotation[-1]
    idx = np.arange(170, d.n_samples - 20, 10)
    v, _, active = model.desired_velocity(d.robot_position[idx], d.robot_rotation[idx], r_tar, R_tar)
    tangent = d.robot_position[idx + 5] - d.robot_position[idx]
    cos = (v * tangent).sum(1) / np.linalg.norm(v, axis=1) / np.linalg.norm(tangent, axis=1)
    assert active.all() and cos.min() > 0.5


@settings(max_examples=60, deadline=None)
@given(vec3, st.floats(1e-4, 0.5))
def test_bounded_step_never_exceeds_its_bound(err, bound):
    step = _unit_step(err[None] * 0.3, bound)[0]
    n = np.linalg.norm(err * 0.3)
    assert np.linalg.norm(step) <= bound * (1 + 1e-12)
    np.testing.assert_allclose(np.linalg.norm(step), min(n, bound), atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(vec3, vec3, st.floats(1e-3, 0.5))
def test_rotation_step_goes_straight_to_the_target(a, b, dxi):
    # Eq. (13c): |log(R+^T R_tar)| = max(|xi~| - dxi_max, 0), what the compiled step uses
    R_cur, R_tar = exp_so3(2.0 * a), exp_so3(2.0 * b)
    xi = log_so3(R_cur.T @ R_tar)
    R_plus = R_cur @ exp_so3(_unit_step(xi[None], dxi)[0])
    np.testing.assert_allclose(rotation_distance(R_plus, R_tar), max(np.linalg.norm(xi) - dxi, 0.0), atol=1e-9)


def test_reversal_negates_the_gp_outputs_and_the_via_point(model, demos):
    law = model.law_
    gp = law.gp
    negated = dataclasses.replace(law, gp=MotionGP(gp.X, -gp.Y, -gp.alpha, gp.length_scale, gp.signal_variance,
                                                   gp.noise), via_rel=-law.via_rel)
    rng = np.random.default_rng(2)
    r_tar, R_tar = model.target_from_demos_
    r, R = _poses_near_path(demos, rng, 20, 0.02)
    rev = desired_velocity_reference(law, r, R, r_tar, R_tar, reverse=True)
    fwd_negated = desired_velocity_reference(negated, r, R, r_tar, R_tar)
    for x, y in zip(rev, fwd_negated):
        np.testing.assert_allclose(x, y, atol=1e-12)
    fwd = model.critical_region(r_tar, R_tar)
    back = model.critical_region(r_tar, R_tar, reverse=True)
    mirror = np.broadcast_to(2 * r_tar, fwd.positions.shape)
    np.testing.assert_allclose(fwd.positions + back.positions, mirror, atol=1e-12)
    np.testing.assert_allclose(back.half_widths, fwd.half_widths)


@settings(max_examples=40, deadline=None)
@given(shift=vec3, turn=vec3)
def test_via_point_round_trips_through_any_target(model, shift, turn):
    r_tar = model.target_position_ + 0.5 * shift
    R_tar = exp_so3(2.0 * turn) @ model.target_rotation_
    r_via, R_via = model.via_pose(r_tar, R_tar)
    p = relative_state(r_via, R_via, r_tar, R_tar)
    np.testing.assert_allclose(p[:3], model.via_rel_[:3], atol=1e-12)
    assert rotation_distance(exp_so3(p[3:]), exp_so3(model.via_rel_[3:])) < 1e-9


def test_position_only_inputs_compiled_matches_numpy_and_ignore_the_orientation(demos):
    """With orientation_input_weight = 0 the GP inputs are (|r - r_tar|, 0): the compiled
    step still equals the NumPy reference, and turning the tool about the target does not
    change the constraint state the GP predicts (only the position distance does)."""
    from graspds.constraints import ConstraintAwareDS
    from graspds.constraints.motion_gp import gp_inputs, gp_predict

    model = ConstraintAwareDS(d_thrd=0.03, c_act=1.5, orientation_input_weight=0.0).fit(demos)
    assert model._gp.input_weight == 0.0 and np.all(model.gp_X_[:, 1] == 0.0)
    rng = np.random.default_rng(1)
    r_tar, R_tar = model.target_from_demos_
    r, R = _poses_near_path(demos, rng)
    v, w, a = model.desired_velocity(r, R, r_tar, R_tar)
    vc, wc, ac = _compiled(model, r, R, r_tar, R_tar)
    np.testing.assert_array_equal(a, ac)
    np.testing.assert_allclose(vc, v, atol=1e-10)
    np.testing.assert_allclose(wc, w, atol=1e-10)
    p = relative_state(r[0], R[0], r_tar, R_tar)
    turned = p.copy()
    turned[3:] *= 0.5
    np.testing.assert_array_equal(gp_predict(model._gp, gp_inputs(p, 0.0)[None])[0],
                                  gp_predict(model._gp, gp_inputs(turned, 0.0)[None])[0])
    assert not np.array_equal(gp_inputs(p), gp_inputs(turned))


def test_retrace_leaves_along_the_route_to_the_via_point(model, demos):
    """The reversed task along the route: compiled step equals the NumPy reference, and a
    kinematic run from the target ends at the via point, staying near the forward CCT
    (where Eq. (7)'s mirror image goes the other way round the curve)."""
    rng = np.random.default_rng(2)
    r_tar, R_tar = model.target_from_demos_
    r, R = _poses_near_path(demos, rng)
    v, w = model.retrace_velocity(r, R, r_tar, R_tar)
    out = [model.retrace_step_pose(r[i], R[i], r_tar, R_tar) for i in range(len(r))]
    np.testing.assert_allclose(np.array([o[0] for o in out]), v, atol=1e-10)
    np.testing.assert_allclose(np.array([o[1] for o in out]), w, atol=1e-10)
    pts = np.concatenate([d.robot_position for d in demos.successes])

    def deviation(positions):
        return max(np.linalg.norm(pts - p, axis=1).min() for p in positions)

    rr, RR = r_tar.copy(), R_tar.copy()
    path = []
    for _ in range(3000):
        v, w = model.retrace_step_pose(rr, RR, r_tar, R_tar)
        rr, RR = rr + 0.01 * v, exp_so3(0.01 * w) @ RR
        path.append(rr)
    r_via, R_via = model.via_pose(r_tar, R_tar)
    assert np.linalg.norm(rr - r_via) < 0.01
    assert rotation_distance(RR, R_via) < 0.05
    forward = model.rollout_pose(r_via, R_via, r_tar, R_tar, 0.01, 3000)
    assert forward.converged
    # as close to the demonstrations as the forward law itself (3.8 cm on these demos)
    assert deviation(path) < deviation(forward.positions) + 0.005
