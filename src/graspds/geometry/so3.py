"""SO(3) matrix helpers: the hat (cross-product) map and its inverse, the left Jacobian,
and the rotation about the z axis.

``hat(v) = [v]_x`` is the skew-symmetric matrix with ``[v]_x w = v x w`` and
``vee([v]_x) = v``. The left Jacobian of SO(3) at the rotation vector ``phi``
(``t = |phi|``, ``K = [phi]_x``)::

    J_l(phi) = I + (1 - cos t) / t^2 K + (t - sin t) / t^3 K^2

maps rates of the rotation vector to the angular velocity in the fixed frame: for
``R(s) = exp(phi(s))``, ``omega = J_l(phi) dphi/ds`` (Barfoot, *State Estimation for
Robotics*, Eq. (7.86)). Its coefficients are taken from their Taylor series below
``t = 1e-2`` (``1/2 - t^2/24 + t^4/720`` and ``1/6 - t^2/120 + t^4/5040``, truncation
error < 1e-16), where the closed forms lose digits to cancellation.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._batch import as_rows, map_rows

SERIES_ANGLE = 1e-2
"""Angle (rad) below which the left-Jacobian coefficients come from their series."""


@njit(cache=True)
def hat_into(v, out):
    """Write ``[v]_x`` (3, 3) of ``v`` (3,) into ``out``."""
    out[0, 0], out[0, 1], out[0, 2] = 0.0, -v[2], v[1]
    out[1, 0], out[1, 1], out[1, 2] = v[2], 0.0, -v[0]
    out[2, 0], out[2, 1], out[2, 2] = -v[1], v[0], 0.0


@njit(cache=True)
def left_jacobian_into(phi, out):
    """Write ``J_l(phi)`` (3, 3) of the rotation vector ``phi`` (3,) into ``out``."""
    t2 = phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2]
    t = math.sqrt(t2)
    if t < SERIES_ANGLE:
        a = 0.5 - t2 / 24.0 + t2 * t2 / 720.0
        b = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0
    else:
        h = math.sin(0.5 * t)
        a = 2.0 * h * h / t2
        b = (t - math.sin(t)) / (t2 * t)
    K = np.empty((3, 3))
    hat_into(phi, K)
    for i in range(3):
        for j in range(3):
            kk = K[i, 0] * K[0, j] + K[i, 1] * K[1, j] + K[i, 2] * K[2, j]
            out[i, j] = (1.0 if i == j else 0.0) + a * K[i, j] + b * kk


@njit(cache=True)
def _hat_rows(V, out):
    for i in range(V.shape[0]):
        hat_into(V[i], out[i])


@njit(cache=True)
def _left_jacobian_rows(P, out):
    for i in range(P.shape[0]):
        left_jacobian_into(P[i], out[i])


def hat(v) -> np.ndarray:
    """Cross-product matrices ``[v]_x`` (..., 3, 3) of vectors ``v`` (..., 3)."""
    return map_rows(hat_into, _hat_rows, v, (3,), (3, 3), "v")


def vee(S) -> np.ndarray:
    """Vectors (..., 3) of skew-symmetric matrices ``S`` (..., 3, 3), the inverse of
    :func:`hat` (the antisymmetric part is read, ``(S - S^T) / 2``)."""
    M, lead = as_rows(S, (3, 3), "S")
    out = 0.5 * np.stack([M[:, 2, 1] - M[:, 1, 2], M[:, 0, 2] - M[:, 2, 0],
                          M[:, 1, 0] - M[:, 0, 1]], axis=-1)
    return out.reshape(lead + (3,))


def left_jacobian(phi) -> np.ndarray:
    """Left Jacobians ``J_l(phi)`` (..., 3, 3) of SO(3) at rotation vectors ``phi``
    (..., 3) rad (module docstring)."""
    return map_rows(left_jacobian_into, _left_jacobian_rows, phi, (3,), (3, 3), "phi")


def rotation_about_z(angle) -> np.ndarray:
    """Rotations (..., 3, 3) by ``angle`` (...,) rad about the z axis."""
    a = np.asarray(angle, dtype=np.float64)
    c, s = np.cos(a), np.sin(a)
    zero, one = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, -s, zero], -1), np.stack([s, c, zero], -1),
                     np.stack([zero, zero, one], -1)], -2)
