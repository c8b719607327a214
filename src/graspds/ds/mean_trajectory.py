"""Mean-trajectory DS ("MT"): a field built around the phase-aligned mean of the demonstrations.

The baseline of Jadav, Heidersberger, Ott & Lee (ICRA 2024, arXiv 2403.12720), as the
constraint-aware paper (seed 001, Sec. IV, Table III) compares against it. The paper
itself could not be read here (no network access to arXiv); this is a reimplementation
from the description in graspds issue 13: demonstrations aligned in phase by DTW, a
mean trajectory, and a velocity field that pulls the state towards the demonstration
state most consistent with the current configuration while moving along the mean
trajectory's tangent, converging to the target. Where the description leaves choices
open, the ones made are stated in :class:`MeanTrajectoryDS`.
"""

from __future__ import annotations

from numbers import Integral
from typing import Any

import numpy as np

from .. import metrics
from ..data import DemoSet
from ..errors import DemoError, ParameterError
from ..io import register_model
from ._mean_trajectory_kernels import (
    mean_trajectory_velocity_many,
    mean_trajectory_velocity_one,
    pack_mean_trajectory,
)
from .base import DynamicalSystem
from ..fitted_state import Array
from ..params import POSITIVE_INT, POSITIVE_REAL, Interval


def _resample_in_time(t: np.ndarray, x: np.ndarray, n: int) -> np.ndarray:
    """``x`` (T, d) at ``n`` equally spaced times between ``t[0]`` and ``t[-1]``."""
    grid = np.linspace(t[0], t[-1], n)
    return np.column_stack([np.interp(grid, t, x[:, i]) for i in range(x.shape[1])])


def _phase_means(path: np.ndarray, values: np.ndarray, n_phases: int) -> np.ndarray:
    """Mean of ``values[i]`` over the pairs ``(i, j)`` of a warping path, per phase ``j``: ``(M, d)``."""
    sums = np.zeros((n_phases, values.shape[1]))
    np.add.at(sums, path[:, 1], values[path[:, 0]])
    counts = np.bincount(path[:, 1], minlength=n_phases)
    return sums / counts[:, None]  # every phase is matched: DTW paths are continuous


def align_demonstrations(demos: DemoSet, n_phases: int, n_iter: int, metric: np.ndarray
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """DTW barycentre averaging of the demonstrations (Petitjean et al. 2011).

    The reference starts as the demonstration of median length, resampled to
    ``n_phases`` equally spaced times; each iteration aligns every demonstration to it
    with :func:`graspds.metrics.dtw_path` (distances in the weighted coordinates
    ``metric * x``) and replaces it by the mean of the aligned states.

    Returns
    -------
    states : (S, M, d) ndarray
        Each demonstration's state at each phase (mean of its samples matched to it).
    velocities : (S, M, d) ndarray
        Each demonstration's velocity at each phase, matched the same way.
    mean : (M, d) ndarray
        The mean trajectory (``states.mean(axis=0)``).
    """
    lengths = [d.n_samples for d in demos]
    seed = demos[int(np.argsort(lengths)[len(lengths) // 2])]
    mean = _resample_in_time(seed.t, seed.x, n_phases)
    for _ in range(max(1, n_iter)):
        paths = [metrics.dtw_path(d.x * metric, mean * metric) for d in demos]
        states = np.stack([_phase_means(p, d.x, n_phases) for p, d in zip(paths, demos)])
        mean = states.mean(axis=0)
    velocities = np.stack([_phase_means(p, d.xdot, n_phases) for p, d in zip(paths, demos)])
    return states, velocities, mean


def phase_speeds(mean: np.ndarray, velocities: np.ndarray, gain: float, metric: np.ndarray,
                 floor: float = 0.05) -> np.ndarray:
    """Speed along the mean trajectory per phase, ``(M,)`` (weighted metric).

    The mean demonstrated speed ``|D xdot|`` at each phase, raised to at least
    ``floor`` times its largest value (demonstrations start at rest, and a zero speed
    at the first phase would hold a state that reaches it there) and capped at
    ``gain / 2`` times the arc length left to the target, so it falls to 0 at the
    target and the state cannot be carried past it (where the onward tangent and the
    pull back would balance short of the target).
    """
    steps = np.linalg.norm(np.diff(mean * metric, axis=0), axis=1)
    remaining = np.concatenate([np.cumsum(steps[::-1])[::-1], [0.0]])
    speed = np.linalg.norm(velocities * metric, axis=2).mean(axis=0)
    speed = np.maximum(speed, floor * speed.max())
    return np.minimum(speed, 0.5 * gain * remaining)


@register_model
class MeanTrajectoryDS(DynamicalSystem):
    """Mean-trajectory dynamical system ``f(x) = sigma(s*) u(s*) + k (m(s*) - x)``.

    Fitting (:func:`align_demonstrations`): the demonstrations are aligned in phase by
    DTW barycentre averaging into ``M`` phases, which gives the mean trajectory ``m``
    (a polyline through the phase means, ending at the target ``x*``) and the mean
    demonstrated speed ``sigma`` at each phase (:func:`phase_speeds`).

    Query: the demonstration state most consistent with the configuration ``x`` is
    taken to be its projection ``m(s*)`` on the mean trajectory (nearest point of the
    polyline in the weighted metric ``D``, which weighs orientation against position
    coordinates); the velocity moves along the trajectory's unit tangent ``u(s*)`` at
    the interpolated speed ``sigma(s*)`` and pulls towards ``m(s*)`` with gain ``k``
    (1/s). Inside a segment the pull is orthogonal to the tangent (``m(s*)`` is the
    foot of the perpendicular), so the state approaches the trajectory while its
    phase ``s*`` advances at ``sigma > 0``; the speed vanishes only at the target,
    where ``f(x) = k (x* - x)``. Where the projection is a vertex, the tangent is the
    one of the segment that leaves it, so a state outside a corner is carried onto the
    next segment rather than held against the pull. This is the argument for
    convergence; unlike SEDS and the LPV-DS there is no Lyapunov certificate (at the
    vertices the projection jumps), and the property tests check convergence from
    random starts.

    States may hold a position and an orientation, ``[r, xi]`` (seed 001 Eq. (2): ``xi``
    the exponential coordinates of the rotation, relative to the target so that
    ``xi* = 0``): pass ``n_position`` (the length of ``r``); the remaining coordinates
    are weighted by ``orientation_weight`` (position units per radian) in the DTW
    alignment and in the projection, and handled as a vector (a first-order
    approximation of the rotation error, accurate near the target).

    Parameters
    ----------
    gain : float
        ``k`` in 1/s.
    n_phases : int
        ``M``, the vertices of the mean trajectory.
    n_align_iter : int
        Iterations of DTW barycentre averaging.
    n_position : int or None
        Length of the position block ``r``; None: the whole state is a position.
    orientation_weight : float
        Weight of the orientation coordinates in the alignment and the projection.

    Attributes
    ----------
    mean_ : (M', d) ndarray
        Mean trajectory (data units; consecutive repeated vertices removed, ``M' <= M``).
    speeds_ : (M',) ndarray
        Speed along it at each vertex (weighted metric units per second).
    metric_ : (d,) ndarray
        Per-coordinate weights ``D``.
    attractor_ : (d,) ndarray

    Notes
    -----
    Memory and query time grow as ``M d`` (one compiled pass over the segments).
    """

    _fitted_attributes = ("mean_", "speeds_", "metric_", "attractor_")
    _parameter_constraints = {
        "gain": POSITIVE_REAL,
        "n_phases": [Interval(Integral, 2, None)],
        "n_align_iter": POSITIVE_INT,
        "n_position": [None, *POSITIVE_INT],
        "orientation_weight": POSITIVE_REAL,
    }
    _state_spec = {
        "mean_": Array(("M", "d")),
        "speeds_": Array(("M",)),
        "metric_": Array(("d",)),
        "attractor_": Array(("d",)),
    }

    @classmethod
    def _check_state_relations(cls, params: dict[str, Any], state: dict[str, Any], dims: dict[str, int]) -> None:
        if dims["M"] < 2:
            raise ParameterError(f"the mean trajectory has {dims['M']} vertices; at least 2 are needed")
        n = params["n_position"]
        if n is not None and not (n < dims["d"] and dims["d"] - n in (1, 3)):
            raise ParameterError(f"n_position={n} does not split the {dims['d']}-D state into [r, xi]")

    def __init__(self, gain: float = 5.0, *, n_phases: int = 200, n_align_iter: int = 3,
                 n_position: int | None = None, orientation_weight: float = 1.0) -> None:
        self.gain = gain
        self.n_phases = n_phases
        self.n_align_iter = n_align_iter
        self.n_position = n_position
        self.orientation_weight = orientation_weight

    def _check_params(self, dim: int) -> None:
        self._validate_params()
        if self.n_position is not None and not (self.n_position < dim and dim - self.n_position in (1, 3)):
            raise ParameterError(f"MeanTrajectoryDS: n_position={self.n_position} leaves {dim - self.n_position} "
                                 f"orientation coordinates of the {dim}-D state; [r, xi] needs 1 (planar) or 3 "
                                 "(so(3)) after the position, or n_position=None for positions only")

    def fit(self, demos: Any, y: Any = None) -> MeanTrajectoryDS:
        """Fit on a :class:`graspds.data.DemoSet` (the phase alignment needs whole
        demonstrations, so bare arrays are refused); returns ``self``.

        Raises
        ------
        DemoError
            Not a DemoSet, or demonstrations that do not move.
        ParameterError
            A bad hyper-parameter.
        """
        if not isinstance(demos, DemoSet):
            raise DemoError(f"MeanTrajectoryDS.fit takes a DemoSet (whole demonstrations to align in phase), "
                            f"got {type(demos).__name__}")
        if y is not None:
            raise ParameterError("MeanTrajectoryDS.fit takes a DemoSet only (no velocities argument)")
        d = demos.dim
        self._check_params(d)
        for i, demo in enumerate(demos):
            if not np.any(np.abs(demo.xdot) > 0):
                raise DemoError(f"MeanTrajectoryDS.fit: demo {i} (0-based index) has zero velocity throughout")
        metric = np.ones(d)
        if self.n_position is not None:
            metric[self.n_position:] = float(self.orientation_weight)
        _, velocities, mean = align_demonstrations(demos, int(self.n_phases), int(self.n_align_iter), metric)
        attractor = np.asarray(demos.attractor, dtype=np.float64)
        mean[-1] = attractor
        keep = np.concatenate([np.linalg.norm(np.diff(mean * metric, axis=0), axis=1) > 0, [True]])
        keep[-2] = keep[-2] or not keep[:-1].any()
        if keep.sum() < 2:
            raise DemoError("MeanTrajectoryDS.fit: the mean trajectory does not move (all phases at the target)")
        mean, velocities = mean[keep], velocities[:, keep]
        self.mean_ = mean
        self.speeds_ = phase_speeds(mean, velocities, float(self.gain), metric)
        self.metric_, self.attractor_ = metric, attractor.copy()
        self._on_loaded()
        return self

    def _on_loaded(self) -> None:
        for name in self._fitted_attributes:
            setattr(self, name, np.ascontiguousarray(getattr(self, name), dtype=np.float64))
        M, d = self.mean_.shape
        if self.speeds_.shape != (M,) or self.metric_.shape != (d,) or self.attractor_.shape != (d,) or M < 2:
            raise ValueError(f"MeanTrajectoryDS arrays disagree: mean {self.mean_.shape}, speeds "
                             f"{self.speeds_.shape}, metric {self.metric_.shape}")
        self._field = pack_mean_trajectory(self.mean_, self.speeds_, self.metric_, float(self.gain))
        mean_trajectory_velocity_one(self.attractor_, self._field)
        mean_trajectory_velocity_many(self.attractor_[None, :], self._field)

    def projections(self, x: Any) -> tuple[np.ndarray, np.ndarray]:
        """Segment index ``j*`` ``(n,)`` and position ``t*`` in ``[0, 1]`` ``(n,)`` of the
        nearest point ``(1 - t) m_j + t m_{j+1}`` of the mean trajectory (weighted metric;
        a projection on a segment's end goes to the next segment, ``t = 0``)."""
        X = np.atleast_2d(self._checked_states(x))
        Z = X * self.metric_
        A = self.mean_[:-1] * self.metric_
        seg = np.diff(self.mean_ * self.metric_, axis=0)
        inv_len2 = 1.0 / np.einsum("mi,mi->m", seg, seg)
        best_j = np.empty(X.shape[0], dtype=np.int64)
        best_t = np.empty(X.shape[0])
        for start in range(0, X.shape[0], 256):  # (256, M, d) scratch at a time
            block = Z[start:start + 256]
            t = np.einsum("nmi,mi->nm", block[:, None, :] - A[None], seg) * inv_len2
            ends = t >= 1.0
            ends[:, -1] = False
            t = np.clip(t, 0.0, 1.0)
            d2 = ((A[None] + t[:, :, None] * seg[None] - block[:, None, :]) ** 2).sum(axis=2)
            d2[ends] = np.inf
            j = d2.argmin(axis=1)
            best_j[start:start + 256] = j
            best_t[start:start + 256] = t[np.arange(len(j)), j]
        return best_j, best_t

    def _velocity_batch(self, X: np.ndarray) -> np.ndarray:
        j, t = self.projections(X)
        a, b = self.mean_[j], self.mean_[j + 1]
        tangent = (b - a) / np.linalg.norm((b - a) * self.metric_, axis=1)[:, None]
        speed = self.speeds_[j] + t * (self.speeds_[j + 1] - self.speeds_[j])
        return speed[:, None] * tangent + float(self.gain) * ((1.0 - t)[:, None] * a + t[:, None] * b - X)

    def _velocity_one(self, x: np.ndarray) -> np.ndarray:
        try:
            return mean_trajectory_velocity_one(x, self._field)
        except AttributeError:
            self.check_fitted()
            raise

    def _velocity_many(self, X: np.ndarray) -> np.ndarray:
        return mean_trajectory_velocity_many(X, self._field)

    def step(self, state: np.ndarray, dt: float) -> np.ndarray:
        """Closed-loop policy step (see :meth:`DynamicalSystem.step`): the compiled
        velocity at ``state`` (contiguous float64, shape ``(d,)``); ``dt`` is unused."""
        return mean_trajectory_velocity_one(state, self._step_field(state))
