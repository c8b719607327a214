"""Unit quaternions ``q = (w, x, y, z)``, scalar first: conversions and products.

Convention: **scalar first, (w, x, y, z)**, the order MuJoCo uses (``qpos``, ``xquat``,
MJCF ``quat``). SciPy's ``Rotation.from_quat``/``as_quat`` default to scalar *last*,
``(x, y, z, w)``; pass ``scalar_first=True`` there. ``q`` and ``-q`` are the same
rotation; no function here picks a sign unless it says so. A unit quaternion maps to
the rotation matrix

    R(q) = [[1 - 2(y^2 + z^2), 2(xy - wz),        2(xz + wy)],
            [2(xy + wz),        1 - 2(x^2 + z^2), 2(yz - wx)],
            [2(xz - wy),        2(yz + wx),        1 - 2(x^2 + y^2)]]

and the Hamilton product ``a b`` is the rotation ``R(a) R(b)`` (``b`` first). Every
function works on one quaternion ``(4,)`` or a stack ``(..., 4)``; the kernels are
compiled (numba) so one call on a single rotation costs about a microsecond.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._batch import as_rows, map_row_pairs, map_rows

MIN_NORM = 1e-15
"""Norm below which a vector counts as zero (MuJoCo's ``mjMINVAL``)."""


@njit(cache=True)
def quat_to_matrix_into(q, out):
    """Write ``R(q)`` (3, 3) of the unit quaternion ``q`` (4,) into ``out``."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    out[0, 0] = 1 - 2 * (y * y + z * z)
    out[0, 1] = 2 * (x * y - w * z)
    out[0, 2] = 2 * (x * z + w * y)
    out[1, 0] = 2 * (x * y + w * z)
    out[1, 1] = 1 - 2 * (x * x + z * z)
    out[1, 2] = 2 * (y * z - w * x)
    out[2, 0] = 2 * (x * z - w * y)
    out[2, 1] = 2 * (y * z + w * x)
    out[2, 2] = 1 - 2 * (x * x + y * y)


@njit(cache=True)
def normalize_quat_into(q):
    """Scale ``q`` (4,) to unit norm in place (left as it is within 1e-15 of unit; the
    identity if it is zero)."""
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if norm < MIN_NORM:
        q[0], q[1], q[2], q[3] = 1.0, 0.0, 0.0, 0.0
    elif abs(norm - 1.0) > MIN_NORM:
        inv = 1.0 / norm
        q[0] *= inv
        q[1] *= inv
        q[2] *= inv
        q[3] *= inv


@njit(cache=True)
def matrix_to_quat_into(m, out):
    """Write the unit quaternion of the rotation ``m`` (3, 3) into ``out`` (4,).

    The largest of ``w, |x|, |y|, |z|`` is taken from the trace or a diagonal element
    and the others from off-diagonal sums (Shepperd's method, MuJoCo's branch order),
    so the result is accurate for every rotation, angle pi included.
    """
    if m[0, 0] + m[1, 1] + m[2, 2] > 0:
        out[0] = 0.5 * math.sqrt(1 + m[0, 0] + m[1, 1] + m[2, 2])
        out[1] = 0.25 * (m[2, 1] - m[1, 2]) / out[0]
        out[2] = 0.25 * (m[0, 2] - m[2, 0]) / out[0]
        out[3] = 0.25 * (m[1, 0] - m[0, 1]) / out[0]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        out[1] = 0.5 * math.sqrt(1 + m[0, 0] - m[1, 1] - m[2, 2])
        out[0] = 0.25 * (m[2, 1] - m[1, 2]) / out[1]
        out[2] = 0.25 * (m[0, 1] + m[1, 0]) / out[1]
        out[3] = 0.25 * (m[0, 2] + m[2, 0]) / out[1]
    elif m[1, 1] > m[2, 2]:
        out[2] = 0.5 * math.sqrt(1 - m[0, 0] + m[1, 1] - m[2, 2])
        out[0] = 0.25 * (m[0, 2] - m[2, 0]) / out[2]
        out[1] = 0.25 * (m[0, 1] + m[1, 0]) / out[2]
        out[3] = 0.25 * (m[1, 2] + m[2, 1]) / out[2]
    else:
        out[3] = 0.5 * math.sqrt(1 - m[0, 0] - m[1, 1] + m[2, 2])
        out[0] = 0.25 * (m[1, 0] - m[0, 1]) / out[3]
        out[1] = 0.25 * (m[0, 2] + m[2, 0]) / out[3]
        out[2] = 0.25 * (m[1, 2] + m[2, 1]) / out[3]
    normalize_quat_into(out)


@njit(cache=True)
def quat_multiply_into(a, b, out):
    """Write the Hamilton product ``a b`` (4,) into ``out`` (``out`` may not alias)."""
    out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3]
    out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2]
    out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1]
    out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]


@njit(cache=True)
def _quat_to_matrix_rows(Q, out):
    for i in range(Q.shape[0]):
        quat_to_matrix_into(Q[i], out[i])


@njit(cache=True)
def _matrix_to_quat_rows(M, out):
    for i in range(M.shape[0]):
        matrix_to_quat_into(M[i], out[i])


@njit(cache=True)
def _quat_multiply_rows(A, B, out):
    for i in range(A.shape[0]):
        quat_multiply_into(A[i], B[i], out[i])


def quat_to_matrix(q) -> np.ndarray:
    """Rotation matrices of unit quaternions.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions (w, x, y, z); not normalised here.

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    return map_rows(quat_to_matrix_into, _quat_to_matrix_rows, q, (4,), (3, 3), "q")


def matrix_to_quat(R) -> np.ndarray:
    """Unit quaternions (w, x, y, z) of rotation matrices (see :func:`matrix_to_quat_into`).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices.

    Returns
    -------
    ndarray, shape (..., 4)
        Either sign may come out (the sign of the largest component is positive).
    """
    return map_rows(matrix_to_quat_into, _matrix_to_quat_rows, R, (3, 3), (4,), "R")


def quat_multiply(a, b) -> np.ndarray:
    """Hamilton products ``a b`` (..., 4): the rotation ``b`` followed by ``a``
    (``R(a b) = R(a) R(b)``); leading axes broadcast."""
    return map_row_pairs(quat_multiply_into, _quat_multiply_rows, a, (4,), "a", b, (4,), "b",
                         (4,))


def quat_conjugate(q) -> np.ndarray:
    """Conjugates ``(w, -x, -y, -z)`` (..., 4), the inverse rotations of unit quaternions."""
    Q, lead = as_rows(q, (4,), "q")
    out = Q * np.array([1.0, -1.0, -1.0, -1.0])
    return out.reshape(lead + (4,))


def quat_from_axes(x, z) -> np.ndarray:
    """Quaternion (4,) of the frame whose x and z axes are the orthonormal vectors ``x``
    and ``z`` (3,) (its y axis is ``z cross x``)."""
    xa = np.asarray(x, dtype=np.float64)
    za = np.asarray(z, dtype=np.float64)
    return matrix_to_quat(np.column_stack([xa, np.cross(za, xa), za]))
