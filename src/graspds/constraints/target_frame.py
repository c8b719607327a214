"""The constraint-aware DS with relative positions in the target's frame.

Eq. (2) of the constraint paper takes the relative position in the world frame {s}
(``r = r_tar - r_rel``) and only the relative orientation in the target frame {t}
(Table II). A new target pose therefore *translates* the learned route but does not turn
it: for a target turned by an angle ``a`` about the vertical, a route of length ``L``
ends up ``~ a L`` off the turned task (0.2 rad over the 0.5 m bolt channel: 10 cm, every
such trial jams). :class:`TargetFrameDS` runs a fitted :class:`ConstraintAwareDS` in the
frame that carries the demonstrated target onto the current one,

    A = (R_A, t_A),   R_A = R_tar R_demo^T,   t_A = r_tar - R_A r_demo,

so the whole route moves rigidly with the target: a pose ``(r, R)`` is queried as
``(R_A^T (r - t_A), R_A^T R)`` towards ``(r_demo, R_demo)`` (the mean demonstrated
target, :attr:`ConstraintAwareDS.target_from_demos_`) and the answer is turned back,
``v = R_A v'``, ``omega = R_A omega'`` (world frame). For a target that differs from
the demonstrated one by a translation only, ``R_A = I`` and it is the paper's law. The
relative orientation and the GP inputs (distances) are unchanged by ``A``.
"""

from __future__ import annotations

import numpy as np

from .model import ConstraintAwareDS, CriticalRegion


class TargetFrameDS:
    """A fitted :class:`ConstraintAwareDS` whose routes turn with the target (module
    docstring). Same per-step interface: :meth:`step_pose`, :meth:`retrace_step_pose`,
    :meth:`via_pose`, :meth:`grasp_pose`, :meth:`critical_region`."""

    def __init__(self, model: ConstraintAwareDS) -> None:
        model.check_fitted()
        self.model = model
        r, R = model.target_from_demos_
        self.r_demo, self.R_demo = np.ascontiguousarray(r), np.ascontiguousarray(R)

    def frame(self, r_tar: np.ndarray, R_tar: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(R_A (3, 3), t_A (3,))`` carrying the demonstrated target onto ``(r_tar, R_tar)``."""
        R_A = np.asarray(R_tar, dtype=np.float64) @ self.R_demo.T
        return R_A, np.asarray(r_tar, dtype=np.float64) - R_A @ self.r_demo

    def step_pose(self, r_cur, R_cur, r_tar, R_tar, reverse: bool = False
                  ) -> tuple[np.ndarray, np.ndarray, bool]:
        """:meth:`ConstraintAwareDS.step_pose` in the target's frame: ``(v, omega, active)``."""
        R_A, t_A = self.frame(r_tar, R_tar)
        v, w, active = self.model.step_pose(R_A.T @ (r_cur - t_A), R_A.T @ R_cur, self.r_demo, self.R_demo,
                                            reverse)
        return R_A @ v, R_A @ w, active

    def retrace_step_pose(self, r_cur, R_cur, r_tar, R_tar) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`ConstraintAwareDS.retrace_step_pose` in the target's frame."""
        R_A, t_A = self.frame(r_tar, R_tar)
        v, w = self.model.retrace_step_pose(R_A.T @ (r_cur - t_A), R_A.T @ R_cur, self.r_demo, self.R_demo)
        return R_A @ v, R_A @ w

    def via_pose(self, r_tar, R_tar, reverse: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """The via pose (Eq. (5)) moved with the target."""
        R_A, t_A = self.frame(r_tar, R_tar)
        r, R = self.model.via_pose(self.r_demo, self.R_demo, reverse)
        return R_A @ r + t_A, R_A @ R

    def grasp_pose(self, tool_position, tool_rotation) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`ConstraintAwareDS.grasp_pose` (already in the tool's frame)."""
        return self.model.grasp_pose(tool_position, tool_rotation)

    def critical_region(self, r_tar, R_tar, z: float | None = None, reverse: bool = False) -> CriticalRegion:
        """The CCT and its band moved with the target (the positional half-widths stay
        per world axis of the demonstrated frame)."""
        R_A, t_A = self.frame(r_tar, R_tar)
        region = self.model.critical_region(self.r_demo, self.R_demo, z, reverse)
        return CriticalRegion(region.positions @ R_A.T + t_A, region.half_widths, R_A @ region.rotations,
                              region.angle_half_widths)


__all__ = ["TargetFrameDS"]
