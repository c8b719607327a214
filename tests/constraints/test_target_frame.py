"""TargetFrameDS: the learned route moves rigidly with the target."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.constraints import TargetFrameDS
from graspds.geometry import exp_so3


@settings(max_examples=25, deadline=None)
@given(st.floats(-np.pi, np.pi), st.lists(st.floats(-0.3, 0.3), min_size=3, max_size=3),
       st.lists(st.floats(-0.05, 0.05), min_size=3, max_size=3))
def test_the_law_turns_with_the_target(model, demos, yaw, shift, offset):
    turning = TargetFrameDS(model)
    r_demo, R_demo = model.target_from_demos_
    d = demos.successes[0]
    r0, R0 = d.robot_position[200] + np.array(offset), d.robot_rotation[200]
    R_A = exp_so3(np.array([0.0, 0.0, yaw]))
    t_A = np.array(shift)
    r_tar, R_tar = R_A @ r_demo + t_A, R_A @ R_demo
    v0, w0, a0 = model.step_pose(r0, R0, r_demo, R_demo)
    v, w, a = turning.step_pose(R_A @ r0 + t_A, R_A @ R0, r_tar, R_tar)
    assert a == a0
    np.testing.assert_allclose(v, R_A @ v0, atol=1e-9)
    np.testing.assert_allclose(w, R_A @ w0, atol=1e-9)
    r_via0, R_via0 = model.via_pose(r_demo, R_demo)
    r_via, R_via = turning.via_pose(r_tar, R_tar)
    np.testing.assert_allclose(r_via, R_A @ r_via0 + t_A, atol=1e-12)
    np.testing.assert_allclose(R_via, R_A @ R_via0, atol=1e-12)
    region = turning.critical_region(r_tar, R_tar)
    np.testing.assert_allclose(region.positions, model.critical_region(r_demo, R_demo).positions @ R_A.T + t_A,
                               atol=1e-12)


def test_a_translated_target_is_the_papers_law(model, demos):
    """Without rotation the frame change is a translation, and Eq. (2)'s law is
    translation invariant: both answer the same."""
    turning = TargetFrameDS(model)
    r_demo, R_demo = model.target_from_demos_
    d = demos.successes[1]
    shift = np.array([0.05, -0.08, 0.02])
    for k in (150, 220, 280):
        r, R = d.robot_position[k] + shift, d.robot_rotation[k]
        a = turning.step_pose(r, R, r_demo + shift, R_demo)
        b = model.step_pose(r, R, r_demo + shift, R_demo)
        np.testing.assert_allclose(a[0], b[0], atol=1e-12)
        np.testing.assert_allclose(a[1], b[1], atol=1e-12)
        assert a[2] == b[2]
