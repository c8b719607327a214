"""graspds.geometry against MuJoCo's own quaternion functions and hand-written references
(moved here with the helpers from ``graspds.sim.coupled_policy`` and
``graspds.sim.kinematics``)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.geometry import (left_jacobian, matrix_to_quat, relative_rotation_vector,
                              rotate_quat_world, world_rotation_error)

mujoco = pytest.importorskip("mujoco")


def rotvec_matrix(phi):
    t = np.linalg.norm(phi)
    if t < 1e-12:
        return np.eye(3)
    k = phi / t
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K


def matrix_quat(R):
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R).ravel())
    return q


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-2.5, 2.5), min_size=3, max_size=3),
       st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3))
def test_left_jacobian_maps_rotation_vector_rates_to_angular_velocity(phi, rate):
    phi, rate = np.array(phi), np.array(rate)
    h = 1e-6
    Rdot = (rotvec_matrix(phi + h * rate) - rotvec_matrix(phi - h * rate)) / (2 * h)
    W = Rdot @ rotvec_matrix(phi).T
    omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
    np.testing.assert_allclose(left_jacobian(phi) @ rate, omega, atol=1e-6)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3),
       st.lists(st.floats(-1.5, 1.5), min_size=3, max_size=3))
def test_relative_rotation_vector_is_log_of_grasp_transpose_times_hand(g, phi):
    Rg = rotvec_matrix(np.array(g))
    R = Rg @ rotvec_matrix(np.array(phi))
    o = relative_rotation_vector(matrix_quat(Rg), matrix_quat(R))
    np.testing.assert_allclose(o, phi, atol=1e-7)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3),
       st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3))
def test_quaternion_helpers_agree_with_mujoco(a, b):
    Ra, Rb = rotvec_matrix(np.array(a)), rotvec_matrix(np.array(b))
    qa, qb = matrix_quat(Ra), matrix_quat(Rb)
    np.testing.assert_allclose(matrix_to_quat(Ra), qa, atol=1e-15)  # same branch order and sign
    local = np.empty(3)
    mujoco.mju_subQuat(local, qb, qa)
    np.testing.assert_allclose(relative_rotation_vector(qa, qb), local, atol=1e-14)
    world = np.empty(3)
    mujoco.mju_rotVecQuat(world, local, qa)
    np.testing.assert_allclose(world_rotation_error(qb, qa), world, atol=1e-14)
    xi = 0.01 * np.array(b)
    angle = np.linalg.norm(xi)
    if angle > 0:
        delta, out = np.empty(4), np.empty(4)
        mujoco.mju_axisAngle2Quat(delta, xi / angle, angle)
        mujoco.mju_mulQuat(out, delta, qa)
        np.testing.assert_allclose(rotate_quat_world(qa, xi), out / np.linalg.norm(out),
                                   atol=1e-15)


def test_orientation_error_is_a_world_frame_rotation_vector():
    q_from = np.array([np.cos(0.3), np.sin(0.3), 0.0, 0.0])  # 0.6 rad about x
    q_to = np.array([1.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(world_rotation_error(q_to, q_from), [-0.6, 0, 0], atol=1e-12)
    # a rotation about world z seen from a frame rotated about x is still about world z
    rz = np.array([np.cos(0.1), 0, 0, np.sin(0.1)])
    composed = np.empty(4)
    mujoco.mju_mulQuat(composed, rz, q_from)
    np.testing.assert_allclose(world_rotation_error(composed, q_from), [0, 0, 0.2], atol=1e-9)
