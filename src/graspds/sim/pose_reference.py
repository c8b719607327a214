"""Time-parameterised grasp-frame reference poses and the twist that tracks them.

A :class:`PoseReference` is a chain of segments, each a function ``u -> (p, R)`` of a
phase ``u`` in [0, 1] run over ``duration`` s with minimum-jerk timing
``u = 10 tau^3 - 15 tau^4 + 6 tau^5`` (``tau = t / duration``), so every segment starts
and ends at rest. :func:`line_segment` moves on a straight line while turning about one
axis (geodesic interpolation of the rotation); any other function of ``u`` (e.g. a pose
sliding along a channel) is a segment too.

:meth:`PoseReference.desired_twist` is the tracking law a demonstrator's hand (or a
scripted executor) applies: the reference twist (central differences of the reference
pose) plus proportional feedback on the pose error, world frame::

    v = pdot*(t) + k_p (p*(t) - p),   omega = omega*(t) + k_R log(R*(t) R^T).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..errors import ParameterError
from ..geometry import exp_so3, log_so3

Pose = tuple[np.ndarray, np.ndarray]
PoseFunction = Callable[[float], Pose]
_DIFF_STEP = 1e-3  # s, central-difference step of the reference twist


def minimum_jerk(tau: float) -> float:
    """Minimum-jerk phase ``10 tau^3 - 15 tau^4 + 6 tau^5`` of ``tau`` clipped to [0, 1]."""
    tau = min(max(tau, 0.0), 1.0)
    return tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau * tau)


def cruise(ramp: float) -> Callable[[float], float]:
    """Timing ``tau -> u`` that accelerates over the first ``ramp`` fraction of the
    segment (with zero initial acceleration: ``u'`` rises as a cubic smoothstep),
    cruises at constant speed and decelerates symmetrically over the last ``ramp``."""
    if not 0 < ramp <= 0.5:
        raise ParameterError(f"cruise: ramp={ramp!r} must be in (0, 0.5]")
    # speed profile v(tau) = v_max * smoothstep(tau / ramp) on the ramps; its integral over
    # a ramp is ramp / 2 (smoothstep is antisymmetric about its midpoint).
    v_max = 1.0 / (1.0 - ramp)

    def ramp_up(x: float) -> float:  # integral of 3 x^2 - 2 x^3 from 0 to x
        return x ** 3 - 0.5 * x ** 4

    def timing(tau: float) -> float:
        tau = min(max(tau, 0.0), 1.0)
        if tau < ramp:
            return v_max * ramp * ramp_up(tau / ramp)
        if tau > 1.0 - ramp:
            return 1.0 - v_max * ramp * ramp_up((1.0 - tau) / ramp)
        return v_max * (ramp / 2.0 + (tau - ramp))

    return timing


def line_segment(start: Pose, end: Pose) -> PoseFunction:
    """Straight line from ``start`` to ``end`` ((p (3,), R (3, 3)) each), rotating along
    the geodesic ``R(u) = exp(u log(R1 R0^T)) R0``."""
    p0, R0 = np.asarray(start[0], float), np.asarray(start[1], float)
    p1, R1 = np.asarray(end[0], float), np.asarray(end[1], float)
    xi = log_so3(R1 @ R0.T)

    def pose(u: float) -> Pose:
        return p0 + u * (p1 - p0), exp_so3(u * xi) @ R0

    return pose


class PoseReference:
    """A chain of timed pose segments (see the module docstring).

    Parameters
    ----------
    segments : sequence of (PoseFunction, float, str) or (..., Callable)
        ``(pose_of_phase, duration s, label)``, durations > 0, optionally with a fourth
        entry: the timing ``tau -> u`` on [0, 1] (default :func:`minimum_jerk`, e.g.
        :func:`cruise` for a long constant-speed segment).
    gains : (float, float)
        Feedback gains k_p (1/s) and k_R (1/s) of :meth:`desired_twist`.

    Attributes
    ----------
    starts : ndarray (m,)
        Start time (s) of each segment; :attr:`duration` is the total.
    labels : tuple of str
    """

    def __init__(self, segments: Sequence[tuple[PoseFunction, float, str]],
                 gains: tuple[float, float] = (5.0, 5.0)) -> None:
        if not segments:
            raise ParameterError("PoseReference needs at least one segment")
        durations = np.array([float(seg[1]) for seg in segments])
        if np.any(~(durations > 0)):
            raise ParameterError(f"segment durations must be > 0 s, got {durations.tolist()}")
        self._poses = [seg[0] for seg in segments]
        self.labels = tuple(seg[2] for seg in segments)
        self._timing = [seg[3] if len(seg) > 3 else minimum_jerk for seg in segments]
        self.durations = durations
        self.starts = np.concatenate([[0.0], np.cumsum(durations)[:-1]])
        self.duration = float(durations.sum())
        self.kp, self.kr = float(gains[0]), float(gains[1])

    def segment_at(self, t: float) -> int:
        """Index of the segment running at time ``t`` (s)."""
        return int(np.clip(np.searchsorted(self.starts, t, side="right") - 1, 0,
                           len(self.starts) - 1))

    def label_at(self, t: float) -> str:
        """Label of the segment running at ``t``."""
        return self.labels[self.segment_at(t)]

    def pose(self, t: float) -> Pose:
        """Reference pose (p (3,), R (3, 3)) at time ``t`` (s), held after the end."""
        k = self.segment_at(t)
        tau = min(max((t - self.starts[k]) / self.durations[k], 0.0), 1.0)
        return self._poses[k](self._timing[k](tau))

    def twist(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Reference twist (v (3,) m/s, omega (3,) rad/s, world) at ``t``."""
        pa, Ra = self.pose(t - _DIFF_STEP)
        pb, Rb = self.pose(t + _DIFF_STEP)
        return (pb - pa) / (2 * _DIFF_STEP), log_so3(Rb @ Ra.T) / (2 * _DIFF_STEP)

    def desired_twist(self, r: np.ndarray, R: np.ndarray,
                      t: float) -> tuple[np.ndarray, np.ndarray]:
        """Tracking twist (world frame) for the current grasp-frame pose ``(r, R)`` at
        time ``t`` s: feed-forward plus proportional feedback (module docstring)."""
        p_ref, R_ref = self.pose(t)
        v_ref, w_ref = self.twist(t)
        return (v_ref + self.kp * (p_ref - r),
                w_ref + self.kr * log_so3(R_ref @ np.asarray(R).T))


__all__ = ["PoseReference", "cruise", "line_segment", "minimum_jerk"]
