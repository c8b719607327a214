"""SE(3) poses as homogeneous matrices ``T = [[R, p], [0, 1]]`` (4, 4).

``T`` maps points of its frame to the world, ``x_world = R x + p``; the inverse is
``[[R^T, -R^T p], [0, 1]]`` and the pose of ``b`` in the frame of ``a`` is
``T_a^-1 T_b = [[R_a^T R_b, R_a^T (p_b - p_a)], [0, 1]]``. Every function works on one
pose or a stack (..., 4, 4).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError


def homogeneous(R, p) -> np.ndarray:
    """Homogeneous matrices (..., 4, 4) of rotations ``R`` (..., 3, 3) and positions
    ``p`` (..., 3) m; leading axes broadcast."""
    R = np.asarray(R, dtype=np.float64)
    p = np.asarray(p, dtype=np.float64)
    if R.shape[-2:] != (3, 3) or p.shape[-1:] != (3,):
        raise ParameterError(f"homogeneous: R must be (..., 3, 3) and p (..., 3), got "
                             f"{R.shape} and {p.shape}")
    lead = np.broadcast_shapes(R.shape[:-2], p.shape[:-1])
    T = np.zeros(lead + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def _check(T) -> np.ndarray:
    T = np.asarray(T, dtype=np.float64)
    if T.shape[-2:] != (4, 4):
        raise ParameterError(f"a pose must be a (..., 4, 4) homogeneous matrix, got {T.shape}")
    return T


def pose_inverse(T) -> np.ndarray:
    """Inverses ``T^-1`` (..., 4, 4) of homogeneous poses."""
    T = _check(T)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    return homogeneous(Rt, -(Rt @ T[..., :3, 3, None])[..., 0])


def relative_pose(T_a, T_b) -> np.ndarray:
    """Poses ``T_a^-1 T_b`` (..., 4, 4) of ``b`` in the frame of ``a``."""
    return pose_inverse(T_a) @ _check(T_b)


def transform_points(T, x) -> np.ndarray:
    """Points ``R x + p`` (..., 3) m of points ``x`` (..., 3) given in the frame of ``T``."""
    T = _check(T)
    x = np.asarray(x, dtype=np.float64)
    return (T[..., :3, :3] @ x[..., None])[..., 0] + T[..., :3, 3]
