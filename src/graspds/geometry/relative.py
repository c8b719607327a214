"""Relative rotations and rotation distances.

For orientations ``R_a``, ``R_b`` (world frame) the rotation of ``b`` seen from ``a`` is
``R_a^T R_b`` and its rotation vector ``log(R_a^T R_b)`` is expressed in frame ``a``;
the distance ``||log(R_a^T R_b)||`` (rad, in [0, pi]) is the geodesic angle between
them (constraint paper, Eqs. (6), (9) and Algorithm 1). The same error expressed in
the world frame is ``R_a log(R_a^T R_b) = log(R_b R_a^T)``, the form a world-frame
angular velocity command needs.

Quaternion forms (w, x, y, z) compute ``q_a^* q_b`` and its logarithm, so no matrix is
built on the per-step path.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._batch import map_row_pairs
from .exponential import log_so3, quat_exp_into, quat_log_into
from .quaternion import normalize_quat_into, quat_multiply_into


@njit(cache=True)
def rotate_by_quat_into(q, v, out):
    """Write ``R(q) v`` (3,) for the unit quaternion ``q`` (4,) and ``v`` (3,) into ``out``."""
    if v[0] == 0 and v[1] == 0 and v[2] == 0:
        out[0], out[1], out[2] = 0.0, 0.0, 0.0
    elif q[0] == 1 and q[1] == 0 and q[2] == 0 and q[3] == 0:
        out[0], out[1], out[2] = v[0], v[1], v[2]
    else:
        # t = w v + q_xyz x v;  R(q) v = v + 2 q_xyz x t
        t0 = q[0] * v[0] + q[2] * v[2] - q[3] * v[1]
        t1 = q[0] * v[1] + q[3] * v[0] - q[1] * v[2]
        t2 = q[0] * v[2] + q[1] * v[1] - q[2] * v[0]
        out[0] = v[0] + 2 * (q[2] * t2 - q[3] * t1)
        out[1] = v[1] + 2 * (q[3] * t0 - q[1] * t2)
        out[2] = v[2] + 2 * (q[1] * t1 - q[2] * t0)


@njit(cache=True)
def relative_rotation_vector_into(qa, qb, out):
    """Write ``log(R(qa)^T R(qb))`` (3,) into ``out``."""
    conj = np.empty(4)
    conj[0], conj[1], conj[2], conj[3] = qa[0], -qa[1], -qa[2], -qa[3]
    d = np.empty(4)
    quat_multiply_into(conj, qb, d)
    quat_log_into(d, out)


@njit(cache=True)
def _relative_rotation_vector_rows(A, B, out):
    for i in range(A.shape[0]):
        relative_rotation_vector_into(A[i], B[i], out[i])


@njit(cache=True)
def world_rotation_error_into(target, q, out):
    """Write ``R(q) log(R(q)^T R(target))`` (3,) into ``out``."""
    local = np.empty(3)
    relative_rotation_vector_into(q, target, local)
    rotate_by_quat_into(q, local, out)


@njit(cache=True)
def rotate_quat_world_into(q, xi, out):
    """Write ``exp(xi) q`` (4,), normalised, into ``out``."""
    delta = np.empty(4)
    quat_exp_into(xi, delta)
    quat_multiply_into(delta, q, out)
    normalize_quat_into(out)


@njit(cache=True)
def _world_rotation_error_rows(T, Q, out):
    for i in range(T.shape[0]):
        world_rotation_error_into(T[i], Q[i], out[i])


@njit(cache=True)
def _rotate_quat_world_rows(Q, X, out):
    for i in range(Q.shape[0]):
        rotate_quat_world_into(Q[i], X[i], out[i])


@njit(cache=True)
def _rotate_by_quat_rows(Q, V, out):
    for i in range(Q.shape[0]):
        rotate_by_quat_into(Q[i], V[i], out[i])


def relative_rotation(R_a, R_b) -> np.ndarray:
    """``R_a^T R_b`` (..., 3, 3), the rotation ``b`` in the frame of ``a``; leading axes
    broadcast."""
    A = np.asarray(R_a, dtype=np.float64)
    B = np.asarray(R_b, dtype=np.float64)
    return np.swapaxes(A, -1, -2) @ B


def rotation_distance(R_a, R_b) -> np.ndarray:
    """Geodesic angles ``||log(R_a^T R_b)||`` (...,) rad in [0, pi] between rotation
    matrices (..., 3, 3)."""
    return np.linalg.norm(log_so3(relative_rotation(R_a, R_b)), axis=-1)


def relative_rotation_vector(quat_a, quat_b) -> np.ndarray:
    """``log(R(quat_a)^T R(quat_b))`` (..., 3) rad, frame ``a``, of unit quaternions
    (..., 4) (w, x, y, z); leading axes broadcast."""
    return map_row_pairs(relative_rotation_vector_into, _relative_rotation_vector_rows, quat_a,
                         (4,), "quat_a", quat_b, (4,), "quat_b", (3,))


def world_rotation_error(target_quat, quat) -> np.ndarray:
    """World-frame rotation vectors (..., 3) rad taking ``quat`` to ``target_quat``:
    ``R log(R^T R_target) = log(R_target R^T)`` (unit quaternions (..., 4), w, x, y, z)."""
    return map_row_pairs(world_rotation_error_into, _world_rotation_error_rows, target_quat,
                         (4,), "target_quat", quat, (4,), "quat", (3,))


def rotate_quat_world(quat, xi) -> np.ndarray:
    """``exp(xi) quat`` (..., 4), normalised: the orientations ``quat`` (..., 4) turned by
    the world-frame rotation vectors ``xi`` (..., 3) rad."""
    return map_row_pairs(rotate_quat_world_into, _rotate_quat_world_rows, quat, (4,), "quat",
                         xi, (3,), "xi", (4,))


def rotate_by_quat(quat, v) -> np.ndarray:
    """``R(quat) v`` (..., 3) for unit quaternions (..., 4) and vectors (..., 3)."""
    return map_row_pairs(rotate_by_quat_into, _rotate_by_quat_rows, quat, (4,), "quat", v,
                         (3,), "v", (3,))
