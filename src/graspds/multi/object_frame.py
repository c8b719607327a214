"""Attractors that move with an object: learn in the object frame, query with its pose.

A multi-attractor DS fitted on demonstrations expressed in an object's frame (grasp
points fixed on the object) is queried in the world as::

    x_o    = R^T (x - p)                                  (state in the object frame)
    xdot   = R f(x_o) + v_obj + omega x (x - p)           (world velocity)

with the object's position p (3,), rotation R (3, 3), and optionally its linear and
angular velocities, so the commanded motion also follows the object's own motion
(a falling or moving object needs no re-learning, thesis Sec. 3.5.4).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ParameterError


def _pose(position: Any, rotation: Any, d: int) -> tuple[np.ndarray, np.ndarray]:
    p = np.asarray(position, dtype=float)
    R = np.asarray(rotation, dtype=float)
    if p.shape != (d,) or R.shape != (d, d):
        raise ParameterError(f"object pose: position must be ({d},) and rotation ({d}, {d}); "
                             f"got {p.shape} and {R.shape}")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(R))):
        raise ParameterError("object pose: position and rotation must be finite")
    if not np.allclose(R.T @ R, np.eye(d), atol=1e-6):
        raise ParameterError("object pose: rotation is not orthonormal (R^T R != I within 1e-6)")
    return p, R


def to_object_frame(x: Any, position: Any, rotation: Any) -> np.ndarray:
    """World state(s) (d,) or (n, d) in the object frame: ``R^T (x - p)``."""
    X = np.asarray(x, dtype=float)
    p, R = _pose(position, rotation, X.shape[-1])
    return (X - p) @ R


def world_velocity(field: Any, x: Any, position: Any, rotation: Any,
                   linear_velocity: Any = None, angular_velocity: Any = None) -> np.ndarray:
    """World velocity of ``field`` (a DS learned in the object frame) at world state(s) x.

    Parameters
    ----------
    field : DynamicalSystem
        Any DS with ``velocity``; its states are object-frame positions.
    x : (d,) or (n, d)
        World positions.
    position, rotation : (d,), (d, d)
        Object pose in the world.
    linear_velocity : (d,), optional
        Object velocity (world), added so the motion follows the object.
    angular_velocity : (3,), optional
        Object angular velocity (world, rad/s; 3-D only): adds ``omega x (x - p)``.
    """
    X = np.asarray(x, dtype=float)
    p, R = _pose(position, rotation, X.shape[-1])
    out = field.velocity((X - p) @ R) @ R.T
    if linear_velocity is not None:
        out = out + np.asarray(linear_velocity, dtype=float)
    if angular_velocity is not None:
        if X.shape[-1] != 3:
            raise ParameterError("object pose: angular_velocity needs 3-D states")
        out = out + np.cross(np.asarray(angular_velocity, dtype=float), X - p)
    return out
