"""Exponential and logarithm maps of SO(3) in rotation-vector coordinates.

A rotation vector (exponential coordinates) ``xi = theta u`` (3,) rad is the rotation
by ``theta = |xi|`` about the unit axis ``u``; ``exp(xi) = R`` and ``log(R) = xi`` are
inverse for ``|xi| < pi`` (constraint paper, footnote 2 of Sec. II-A: the local
diffeomorphism between SO(3) and its Lie algebra so(3) = R^3). ``log`` returns
``|xi| <= pi``; at exactly pi both ``xi`` and ``-xi`` are the same rotation.

Quaternion forms (w, x, y, z; see :mod:`graspds.geometry.quaternion`)::

    exp(xi) = (cos(theta / 2), sin(theta / 2) u)
    log(q)  = 2 atan2(|v|, w) v / |v|,   q = (w, v), wrapped to an angle in [-pi, pi]

The ``atan2`` form keeps full precision near 0 (where ``acos(w)`` loses half the
digits) and near pi (where ``asin |v|`` does); the exponential uses the series of
``sin(theta / 2) / theta`` below ``theta = 1e-4``. The matrix forms go through the
quaternion ones (``log(R) = log(q(R))`` with Shepperd's conversion, robust at pi).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._batch import map_rows
from .quaternion import MIN_NORM, matrix_to_quat_into, quat_to_matrix_into

SMALL_ANGLE = 1e-4
"""Angle (rad) below which ``sin(theta / 2) / theta`` is taken from its series."""
PI_ROUNDOFF = math.pi * (1.0 + 1e-12)
"""Angles up to this are pi up to rounding (their quaternion keeps w >= 0)."""


@njit(cache=True)
def quat_log_into(q, out):
    """Write the rotation vector (3,) of the unit quaternion ``q`` (4,) into ``out``."""
    x, y, z = q[1], q[2], q[3]
    s = math.sqrt(x * x + y * y + z * z)
    if s < MIN_NORM:  # first order: angle 2 s / w about v / s
        k = 2.0 / q[0]
        out[0], out[1], out[2] = x * k, y * k, z * k
        return
    inv = 1.0 / s
    x, y, z = x * inv, y * inv, z * inv
    angle = 2 * math.atan2(s, q[0])
    if angle > math.pi:
        angle -= 2 * math.pi
    out[0] = x * angle
    out[1] = y * angle
    out[2] = z * angle


@njit(cache=True)
def quat_exp_into(xi, out):
    """Write the unit quaternion (4,) of the rotation vector ``xi`` (3,) into ``out``."""
    theta = math.sqrt(xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2])
    if theta < SMALL_ANGLE:
        t2 = theta * theta
        out[0] = 1.0 - t2 / 8.0 + t2 * t2 / 384.0
        k = 0.5 - t2 / 48.0
        out[1] = xi[0] * k
        out[2] = xi[1] * k
        out[3] = xi[2] * k
    else:
        s = math.sin(theta * 0.5)
        c = math.cos(theta * 0.5)
        if c < 0.0 and theta <= PI_ROUNDOFF:
            c = 0.0  # |xi| = pi up to rounding: keep the promised w >= 0
        out[0] = c
        out[1] = xi[0] / theta * s
        out[2] = xi[1] / theta * s
        out[3] = xi[2] / theta * s


@njit(cache=True)
def _quat_log_rows(Q, out):
    for i in range(Q.shape[0]):
        quat_log_into(Q[i], out[i])


@njit(cache=True)
def _quat_exp_rows(X, out):
    for i in range(X.shape[0]):
        quat_exp_into(X[i], out[i])


@njit(cache=True)
def log_so3_into(m, out):
    """Write ``log(m)`` (3,) of the rotation ``m`` (3, 3) into ``out``."""
    q = np.empty(4)
    matrix_to_quat_into(m, q)
    quat_log_into(q, out)


@njit(cache=True)
def exp_so3_into(xi, out):
    """Write ``exp(xi)`` (3, 3) of the rotation vector ``xi`` (3,) into ``out``."""
    q = np.empty(4)
    quat_exp_into(xi, q)
    quat_to_matrix_into(q, out)


@njit(cache=True)
def _log_rows(M, out):
    for i in range(M.shape[0]):
        log_so3_into(M[i], out[i])


@njit(cache=True)
def _exp_rows(X, out):
    for i in range(X.shape[0]):
        exp_so3_into(X[i], out[i])


def quat_log(q) -> np.ndarray:
    """Rotation vectors (..., 3) rad, ``|xi| <= pi``, of unit quaternions ``q`` (..., 4)
    (w, x, y, z; either sign gives the same vector)."""
    return map_rows(quat_log_into, _quat_log_rows, q, (4,), (3,), "q")


def quat_exp(xi) -> np.ndarray:
    """Unit quaternions (..., 4) (w, x, y, z; ``w >= 0`` for ``|xi| <= pi``) of rotation
    vectors ``xi`` (..., 3) rad."""
    return map_rows(quat_exp_into, _quat_exp_rows, xi, (3,), (4,), "xi")


def log_so3(R) -> np.ndarray:
    """Rotation vectors ``log(R)`` (..., 3) rad, ``|xi| <= pi``, of rotation matrices
    ``R`` (..., 3, 3)."""
    return map_rows(log_so3_into, _log_rows, R, (3, 3), (3,), "R")


def exp_so3(xi) -> np.ndarray:
    """Rotation matrices ``exp(xi)`` (..., 3, 3) of rotation vectors ``xi`` (..., 3) rad
    (Rodrigues' formula, evaluated through the quaternion)."""
    return map_rows(exp_so3_into, _exp_rows, xi, (3,), (3, 3), "xi")
