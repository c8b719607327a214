"""The relative state ``[r, xi]`` of the constraint-aware DS and its map T (Eq. (2)).

Constraint paper (seed 001, Sec. II-B): a robot state ``p = [r, xi]`` (6,) is a position
``r`` (m, world frame {s}) and the rotation vector ``xi = log(R)`` (rad) of its
orientation ``R``. Relative to a target ``(r_tar, R_tar)`` (e.g. the last sample of a
demonstration) the state is

    r_rel = r_tar - r,       R_rel = R^T R_tar,   xi_rel = log(R_rel)

(position in {s}, orientation in the frame of the current state), so every
demonstration converges to ``(0, I)``. The map T of Eq. (2) takes it back::

    T(r_rel, xi_rel):   r = r_tar - r_rel,   xi = log(R_tar exp(xi_rel)^T)

and ``T^-1([r, xi]) = [r_tar - r, log(exp(xi)^T R_tar)]``. Negating ``xi_rel`` keeps the
rotation axis and reverses the rotation, ``exp(-xi) = exp(xi)^T`` (the reversibility
argument of Sec. II-C). Every function broadcasts over leading axes: one target for a
whole trajectory, or one target per sample.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from .exponential import exp_so3, log_so3
from .relative import relative_rotation


def _split(p, name: str) -> tuple[np.ndarray, np.ndarray]:
    p = np.asarray(p, dtype=np.float64)
    if p.shape[-1:] != (6,):
        raise ParameterError(f"{name} must be a (..., 6) state [r, xi], got {p.shape}")
    return p[..., :3], p[..., 3:]


def relative_state(r, R, r_target, R_target) -> np.ndarray:
    """``[r_tar - r, log(R^T R_tar)]`` (..., 6) of positions ``r`` (..., 3) m and
    orientations ``R`` (..., 3, 3) relative to the target ``(r_target, R_target)``
    (Sec. II-B of the constraint paper)."""
    r = np.asarray(r, dtype=np.float64)
    r_rel = np.asarray(r_target, dtype=np.float64) - r
    xi_rel = log_so3(relative_rotation(R, R_target))
    r_rel, xi_rel = np.broadcast_arrays(r_rel, xi_rel)
    return np.concatenate([r_rel, xi_rel], axis=-1)


def pose_from_relative_state(p_rel, r_target, R_target) -> tuple[np.ndarray, np.ndarray]:
    """World positions (..., 3) m and orientations ``R_tar exp(xi_rel)^T`` (..., 3, 3)
    of relative states ``p_rel`` (..., 6)."""
    r_rel, xi_rel = _split(p_rel, "p_rel")
    R = np.asarray(R_target, dtype=np.float64) @ np.swapaxes(exp_so3(xi_rel), -1, -2)
    return np.asarray(r_target, dtype=np.float64) - r_rel, R


def world_state(p_rel, r_target, R_target) -> np.ndarray:
    """The map T of Eq. (2): world states ``[r, xi]`` (..., 6) of relative states
    ``p_rel`` (..., 6) for the target ``(r_target (..., 3), R_target (..., 3, 3))``."""
    r, R = pose_from_relative_state(p_rel, r_target, R_target)
    r, xi = np.broadcast_arrays(r, log_so3(R))
    return np.concatenate([r, xi], axis=-1)


def relative_from_world_state(p, r_target, R_target) -> np.ndarray:
    """``T^-1`` of Eq. (2): relative states (..., 6) of world states ``p = [r, xi]``
    (..., 6)."""
    r, xi = _split(p, "p")
    return relative_state(r, exp_so3(xi), r_target, R_target)
