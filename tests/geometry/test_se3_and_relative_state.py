"""SE(3) helpers and the relative state [r, xi] with the map T of Eq. (2) (constraint paper)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from graspds import geometry as g
from graspds.errors import ParameterError

seeds = st.integers(0, 2**32 - 1)


def random_pose(seed, n=None):
    rng = np.random.default_rng(seed)
    R = Rotation.random(n, random_state=rng).as_matrix()
    p = rng.uniform(-1.0, 1.0, (3,) if n is None else (n, 3))
    return R, p


@settings(max_examples=100, deadline=None)
@given(seeds)
def test_pose_inverse_and_relative_pose(seed):
    (Ra, pa), (Rb, pb) = random_pose(seed), random_pose(seed + 1)
    Ta, Tb = g.homogeneous(Ra, pa), g.homogeneous(Rb, pb)
    np.testing.assert_allclose(g.pose_inverse(Ta) @ Ta, np.eye(4), atol=1e-14)
    np.testing.assert_allclose(g.pose_inverse(Ta), np.linalg.inv(Ta), atol=1e-13)
    rel = g.relative_pose(Ta, Tb)
    np.testing.assert_allclose(rel[:3, :3], Ra.T @ Rb, atol=1e-14)
    np.testing.assert_allclose(rel[:3, 3], Ra.T @ (pb - pa), atol=1e-14)
    np.testing.assert_allclose(Ta @ rel, Tb, atol=1e-14)
    x = np.array([0.1, -0.4, 0.2])
    np.testing.assert_allclose(g.transform_points(Ta, x), Ra @ x + pa, atol=1e-15)


@settings(max_examples=100, deadline=None)
@given(seeds)
def test_relative_state_definition_and_round_trips(seed):
    R, r = random_pose(seed, 20)
    R_tar, r_tar = random_pose(seed + 1)
    p_rel = g.relative_state(r, R, r_tar, R_tar)
    assert p_rel.shape == (20, 6)
    np.testing.assert_allclose(p_rel[:, :3], r_tar - r)
    ref = (Rotation.from_matrix(R).inv() * Rotation.from_matrix(R_tar)).as_rotvec()
    np.testing.assert_allclose(p_rel[:, 3:], ref, atol=1e-12)
    # T(p_rel) gives back the world state [r, log R] (Eq. (2))
    p = g.world_state(p_rel, r_tar, R_tar)
    np.testing.assert_allclose(p[:, :3], r, atol=1e-15)
    np.testing.assert_allclose(g.exp_so3(p[:, 3:]), R, atol=1e-13)
    r_back, R_back = g.pose_from_relative_state(p_rel, r_tar, R_tar)
    np.testing.assert_allclose(R_back, R, atol=1e-13)
    np.testing.assert_allclose(r_back, r, atol=1e-15)
    # and T^-1 undoes T
    np.testing.assert_allclose(g.relative_from_world_state(p, r_tar, R_tar), p_rel, atol=1e-11)


def test_target_maps_to_zero_and_per_sample_targets_broadcast():
    R, r = random_pose(3, 5)
    np.testing.assert_allclose(g.relative_state(r, R, r, R), 0.0, atol=1e-15)
    R_tar, r_tar = random_pose(4, 5)
    per_sample = g.relative_state(r, R, r_tar, R_tar)
    for i in range(5):
        np.testing.assert_allclose(per_sample[i], g.relative_state(r[i], R[i], r_tar[i], R_tar[i]))


@settings(max_examples=100, deadline=None)
@given(seeds, st.one_of(st.floats(0.0, 1e-9), st.floats(np.pi - 1e-9, np.pi),
                        st.floats(0.0, np.pi)))
def test_relative_state_near_zero_and_pi_and_reversal(seed, angle):
    R_tar, r_tar = random_pose(seed)
    axis = np.random.default_rng(seed).normal(size=3)
    xi_rel = axis / np.linalg.norm(axis) * angle
    p_rel = np.concatenate([[0.2, 0.0, -0.1], xi_rel])
    r, R = g.pose_from_relative_state(p_rel, r_tar, R_tar)
    # R^T R_tar = exp(xi_rel), at any angle up to pi
    np.testing.assert_allclose(R.T @ R_tar, g.exp_so3(xi_rel), atol=1e-14)
    back = g.relative_state(r, R, r_tar, R_tar)
    np.testing.assert_allclose(back[:3], p_rel[:3], atol=1e-15)
    if angle < np.pi - 1e-6:
        np.testing.assert_allclose(back[3:], xi_rel, atol=1e-9)
    else:  # at pi, xi and -xi are the same rotation
        assert np.allclose(back[3:], xi_rel, atol=1e-7) or np.allclose(back[3:], -xi_rel,
                                                                        atol=1e-7)
    # reversibility (Sec. II-C): exp(-xi) = exp(xi)^T
    np.testing.assert_allclose(g.exp_so3(-xi_rel), g.exp_so3(xi_rel).T, atol=1e-15)


def test_bad_shapes_raise_parameter_error():
    with pytest.raises(ParameterError, match=r"\[r, xi\]"):
        g.world_state(np.zeros(5), np.zeros(3), np.eye(3))
    with pytest.raises(ParameterError, match="homogeneous"):
        g.homogeneous(np.eye(3), np.zeros(2))
    with pytest.raises(ParameterError, match="4, 4"):
        g.pose_inverse(np.eye(3))
