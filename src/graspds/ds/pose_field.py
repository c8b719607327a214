"""A DS learned on the relative state ``[r_rel, xi_rel]`` driving an end-effector pose.

The baselines of the constraint paper (seed 001, Sec. III-B: SEDS and MT on
``[r, xi]``, LPV-DS on ``[r_x, r_y]``) are dynamical systems learned on demonstrations
expressed relative to their target (Sec. II-B):

    r_rel = r_tar - r,     xi_rel = log(R^T R_tar)

so every demonstration converges to 0. :class:`RelativePoseField` turns such a DS into
the twist a robot controller needs, for any target pose. With ``R_rel = R^T R_tar`` and a
body angular velocity ``w_b`` (``dR/dt = R [w_b]x``), ``dR_rel/dt = -[w_b]x R_rel``, and
the left Jacobian of SO(3) gives ``J_l(xi_rel) dxi_rel/dt = -w_b``. Hence

    v = -f_r(p_rel),   w = R w_b = -R J_l(xi_rel) f_xi(p_rel)     (world frame)

Models of the position only (``layout="position"``, 3-D; ``"planar"``, the x-y part)
leave the rest to the linear attractor that Algorithm 1 of the paper uses away from its
constraints: ``dz/dt = k (z_tar - z)`` and ``w_b = k log(R^T R_tar)``.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..geometry import left_jacobian, log_so3
from .base import DynamicalSystem

LAYOUTS = {"pose": 6, "position": 3, "planar": 2}
"""State layouts and the DS dimension each needs."""


class RelativePoseField:
    """Twist of a pose-space policy from a DS on the relative state.

    Parameters
    ----------
    ds : DynamicalSystem
        Fitted, of dimension ``LAYOUTS[layout]``, learned on relative states (m, rad).
    layout : {"pose", "position", "planar"}
        What the DS state holds: ``[r_rel, xi_rel]`` (6), ``r_rel`` (3) or
        ``r_rel[:2]`` (2).
    rest_gain : float
        Gain ``k`` (1/s) of the linear attractor for the components the DS does not
        model (module docstring).
    """

    def __init__(self, ds: DynamicalSystem, layout: str = "pose", rest_gain: float = 1.0) -> None:
        if layout not in LAYOUTS:
            raise ParameterError(f"layout={layout!r} must be one of {sorted(LAYOUTS)}")
        ds.check_fitted()
        if ds.dim != LAYOUTS[layout]:
            raise ParameterError(f"layout {layout!r} needs a {LAYOUTS[layout]}-D DS; "
                                 f"{type(ds).__name__} has dim {ds.dim}")
        if not rest_gain > 0:
            raise ParameterError(f"rest_gain={rest_gain} must be > 0 (1/s)")
        self.ds, self.layout, self.rest_gain = ds, layout, float(rest_gain)
        self._state = np.zeros(LAYOUTS[layout])

    def relative_state(self, r: np.ndarray, R: np.ndarray, r_target: np.ndarray,
                       R_target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``r_rel`` (3,) m and ``xi_rel`` (3,) rad of the pose ``(r, R)``."""
        return r_target - r, log_so3(R.T @ R_target)

    def twist(self, r: np.ndarray, R: np.ndarray, r_target: np.ndarray,
              R_target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World-frame linear (3,) m/s and angular (3,) rad/s velocity at the pose
        ``(r (3,), R (3, 3))`` for the target ``(r_target, R_target)``."""
        r_rel, xi_rel = self.relative_state(r, R, r_target, R_target)
        k = self.rest_gain
        if self.layout == "pose":
            self._state[:3], self._state[3:] = r_rel, xi_rel
            f = self.ds.step(self._state, 0.0)
            return -f[:3], -(R @ (left_jacobian(xi_rel) @ f[3:]))
        if self.layout == "position":
            f = self.ds.step(np.ascontiguousarray(r_rel), 0.0)
            v = -f
        else:
            f = self.ds.step(np.ascontiguousarray(r_rel[:2]), 0.0)
            v = np.array([-f[0], -f[1], k * r_rel[2]])
        return v, R @ (k * xi_rel)


__all__ = ["LAYOUTS", "RelativePoseField"]
