"""Property tests of graspds.geometry against scipy.spatial.transform.Rotation."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from graspds import geometry as g
from graspds.errors import ParameterError

finite = st.floats(-1.0, 1.0, allow_nan=False)
axes = arrays(np.float64, 3, elements=finite).filter(lambda v: np.linalg.norm(v) > 1e-3)
angles = st.floats(0.0, np.pi, allow_nan=False)
# angles within 1e-9 of 0 and of pi, where naive formulas lose digits
edge_angles = st.one_of(st.floats(0.0, 1e-9), st.floats(np.pi - 1e-9, np.pi))


def rotvec(axis, angle):
    return axis / np.linalg.norm(axis) * angle


def same_rotation_vector(a, b, atol=1e-12):
    """Rotation vectors equal, or both of angle pi about opposite axis signs."""
    if np.allclose(a, b, atol=atol):
        return True
    return np.isclose(np.linalg.norm(a), np.pi, atol=1e-8) and np.allclose(a, -b, atol=atol)


@settings(max_examples=200, deadline=None)
@given(axes, st.one_of(angles, edge_angles))
def test_exp_and_log_match_scipy_and_round_trip(axis, angle):
    xi = rotvec(axis, angle)
    ref = Rotation.from_rotvec(xi)
    np.testing.assert_allclose(g.exp_so3(xi), ref.as_matrix(), atol=1e-14)
    q = g.quat_exp(xi)
    assert q[0] >= 0.0
    np.testing.assert_allclose(g.quat_to_matrix(q), ref.as_matrix(), atol=1e-14)
    assert same_rotation_vector(g.log_so3(ref.as_matrix()), xi, atol=1e-9)
    assert same_rotation_vector(g.quat_log(q), xi, atol=1e-12)
    assert same_rotation_vector(g.quat_log(-q), xi, atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(axes, st.one_of(st.just(0.0), st.floats(1e-300, 1e-6)))
def test_log_keeps_relative_precision_near_zero(axis, angle):
    xi = rotvec(axis, angle)
    for out in (g.log_so3(g.exp_so3(xi)), g.quat_log(g.quat_exp(xi))):
        assert np.linalg.norm(out - xi) <= 1e-8 * angle


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_quaternion_matrix_conversions_match_scipy(seed):
    r = Rotation.random(8, random_state=seed)
    q = r.as_quat(scalar_first=True)  # graspds is scalar first (w, x, y, z)
    np.testing.assert_allclose(g.quat_to_matrix(q), r.as_matrix(), atol=1e-14)
    back = g.matrix_to_quat(r.as_matrix())
    signs = np.sign(np.sum(back * q, axis=1))[:, None]
    np.testing.assert_allclose(back * signs, q, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(back, axis=1), 1.0, atol=1e-15)


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_composition_relative_rotation_and_distance(seed):
    a, b = Rotation.random(2, random_state=seed)
    qa, qb = a.as_quat(scalar_first=True), b.as_quat(scalar_first=True)
    np.testing.assert_allclose(g.quat_to_matrix(g.quat_multiply(qa, qb)), (a * b).as_matrix(),
                               atol=1e-14)
    np.testing.assert_allclose(g.exp_so3(a.as_rotvec()) @ g.exp_so3(b.as_rotvec()),
                               (a * b).as_matrix(), atol=1e-13)
    rel = (a.inv() * b)
    np.testing.assert_allclose(g.relative_rotation(a.as_matrix(), b.as_matrix()),
                               rel.as_matrix(), atol=1e-14)
    assert same_rotation_vector(g.relative_rotation_vector(qa, qb), rel.as_rotvec(), 1e-12)
    assert g.rotation_distance(a.as_matrix(), b.as_matrix()) == pytest.approx(
        rel.magnitude(), abs=1e-12)
    # world-frame error: R_a log(R_a^T R_b) = log(R_b R_a^T)
    np.testing.assert_allclose(g.world_rotation_error(qb, qa), (b * a.inv()).as_rotvec(),
                               atol=1e-12)
    np.testing.assert_allclose(g.rotate_by_quat(qa, [0.3, -0.2, 0.5]),
                               a.apply([0.3, -0.2, 0.5]), atol=1e-15)
    xi = 0.1 * b.as_rotvec()
    np.testing.assert_allclose(g.quat_to_matrix(g.rotate_quat_world(qa, xi)),
                               (Rotation.from_rotvec(xi) * a).as_matrix(), atol=1e-14)


@settings(max_examples=100, deadline=None)
@given(axes, st.one_of(angles, edge_angles))
def test_exp_of_negated_vector_is_transpose(axis, angle):
    xi = rotvec(axis, angle)
    np.testing.assert_allclose(g.exp_so3(-xi), g.exp_so3(xi).T, atol=1e-15)


@settings(max_examples=100, deadline=None)
@given(arrays(np.float64, 3, elements=finite), arrays(np.float64, 3, elements=finite))
def test_hat_vee_and_cross_product(v, w):
    np.testing.assert_allclose(g.hat(v) @ w, np.cross(v, w), atol=1e-15)
    np.testing.assert_allclose(g.vee(g.hat(v)), v)
    np.testing.assert_allclose(g.hat(v), -g.hat(v).T)


@settings(max_examples=100, deadline=None)
@given(axes, st.one_of(st.floats(0.0, 3.0), st.floats(0.0, 2e-2)),
       arrays(np.float64, 3, elements=finite))
def test_left_jacobian_maps_rotation_vector_rates_to_angular_velocity(axis, angle, rate):
    phi = rotvec(axis, angle)
    h = 1e-6
    dR = (g.exp_so3(phi + h * rate) - g.exp_so3(phi - h * rate)) / (2 * h)
    omega = g.vee(dR @ g.exp_so3(phi).T)
    np.testing.assert_allclose(g.left_jacobian(phi) @ rate, omega, atol=1e-8)


def test_stacks_broadcast_and_single_elements_agree():
    r = Rotation.random((4, 3), random_state=0) if False else Rotation.random(12, random_state=0)
    q = r.as_quat(scalar_first=True).reshape(4, 3, 4)
    stacked = g.quat_log(q)
    assert stacked.shape == (4, 3, 3)
    for i in range(4):
        for j in range(3):
            np.testing.assert_array_equal(stacked[i, j], g.quat_log(q[i, j]))
    one = q[0, 0]
    assert g.relative_rotation_vector(one, q).shape == (4, 3, 3)
    np.testing.assert_array_equal(g.relative_rotation_vector(one, q)[1, 2],
                                  g.relative_rotation_vector(one, q[1, 2]))
    assert g.left_jacobian(np.zeros((2, 5, 3))).shape == (2, 5, 3, 3)
    np.testing.assert_allclose(g.rotation_about_z(np.pi / 2) @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0],
                               atol=1e-16)
    np.testing.assert_allclose(g.rotation_about_z(0.3),
                               Rotation.from_euler("z", 0.3).as_matrix(), atol=1e-16)


def test_quat_from_axes_builds_the_frame():
    q = g.quat_from_axes((0.0, -1.0, 0.0), (-1.0, 0.0, 0.0))
    R = g.quat_to_matrix(q)
    np.testing.assert_allclose(R[:, 0], [0.0, -1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(R[:, 2], [-1.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(g.quat_conjugate(q), q * [1, -1, -1, -1])


def test_bad_shapes_raise_parameter_error():
    with pytest.raises(ParameterError, match=r"q must have shape \(\.\.\., 4\)"):
        g.quat_to_matrix(np.zeros(3))
    with pytest.raises(ParameterError, match="do not broadcast"):
        g.relative_rotation_vector(np.zeros((2, 4)), np.zeros((3, 4)))
    with pytest.raises(ParameterError, match=r"R must have shape"):
        g.log_so3(np.eye(4))
