"""Planning problems: a bounded state space, a validity checker, a start and a goal.

Every planner of :mod:`graspds.planning` takes a :class:`PlanningProblem`, so they share
one validity checker and one termination rule (goal test on every new node, time and
node limits). A problem's validity checker is any object with ``is_free(x)`` and
``motion_is_free(x0, x1)`` (the robot protocol of DESIGN.md for joint-space problems,
:class:`BoxWorld` for the 2-D toy problems).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ..errors import ParameterError


class ValidityChecker(Protocol):
    """What a planner needs to know about obstacles."""

    def is_free(self, x: np.ndarray) -> bool: ...

    def motion_is_free(self, x0: np.ndarray, x1: np.ndarray) -> bool: ...


@dataclass(frozen=True)
class PointGoal:
    """Reached within ``tol`` (state units) of ``point``."""

    point: np.ndarray
    tol: float

    def reached(self, x: np.ndarray) -> bool:
        return bool(np.linalg.norm(x - self.point) <= self.tol)

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """A state in the goal (for goal-biased sampling)."""
        return np.asarray(self.point, dtype=float)


@dataclass(frozen=True)
class RegionGoal:
    """A goal region given by a membership test and a sampler of its states.

    ``contains(x) -> bool``; ``sampler(rng) -> (d,)`` draws a state of the region.
    """

    contains: Callable[[np.ndarray], bool]
    sampler: Callable[[np.random.Generator], np.ndarray]

    def reached(self, x: np.ndarray) -> bool:
        return bool(self.contains(x))

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        return np.asarray(self.sampler(rng), dtype=float)


@dataclass(frozen=True)
class SegmentGoal:
    """A goal region made of segments: reached within ``tol`` of one of them.

    The continuous goal regions of thesis Sec. 5.7.3 (graspable patches of an object),
    e.g. the demonstrations' end segments of
    :data:`graspds.data.synthetic_planning.PATCHES`.

    Parameters
    ----------
    segments : ndarray (k, 2, d)
        End points (a, b) of each segment.
    tol : float
        Distance (state units) within which a state reaches a segment.
    """

    segments: np.ndarray
    tol: float

    def __post_init__(self) -> None:
        seg = np.asarray(self.segments, dtype=float)
        if seg.ndim != 3 or seg.shape[1] != 2 or len(seg) == 0:
            raise ParameterError(f"segments must have shape (k, 2, d) with k >= 1, got {seg.shape}")
        if not self.tol > 0:
            raise ParameterError(f"tol must be > 0, got {self.tol}")
        object.__setattr__(self, "segments", seg)

    def distances(self, x: np.ndarray) -> np.ndarray:
        """Distance from ``x`` (d,) to each segment, shape (k,)."""
        a, b = self.segments[:, 0], self.segments[:, 1]
        ab = b - a
        u = np.clip(np.einsum("kd,kd->k", x - a, ab) / np.maximum(np.einsum("kd,kd->k", ab, ab), 1e-300), 0.0, 1.0)
        return np.linalg.norm(a + u[:, None] * ab - x, axis=1)

    def which(self, x: np.ndarray) -> int:
        """Index of the segment ``x`` reaches, or -1."""
        d = self.distances(np.asarray(x, dtype=float))
        k = int(np.argmin(d))
        return k if d[k] <= self.tol else -1

    def reached(self, x: np.ndarray) -> bool:
        return self.which(x) >= 0

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """A uniform point of a uniformly chosen segment."""
        a, b = self.segments[rng.integers(len(self.segments))]
        return a + rng.uniform() * (b - a)


@dataclass(frozen=True)
class BoxWorld:
    """Axis-aligned box obstacles in a bounded space (validity checker).

    Parameters
    ----------
    lower, upper : ndarray (d,)
        The space's bounds; states outside are not free.
    boxes : sequence of (lo, hi) pairs of (d,) arrays
        Obstacles; a state strictly inside one is in collision.
    resolution : float
        Spacing of the states checked along a motion (state units).
    """

    lower: np.ndarray
    upper: np.ndarray
    boxes: tuple = ()
    resolution: float = 0.005

    def __post_init__(self) -> None:
        lo = np.array([b[0] for b in self.boxes], dtype=float).reshape(-1, len(self.lower))
        hi = np.array([b[1] for b in self.boxes], dtype=float).reshape(-1, len(self.lower))
        object.__setattr__(self, "_box_lo", lo)
        object.__setattr__(self, "_box_hi", hi)

    def _free(self, X: np.ndarray) -> np.ndarray:
        """Validity of states (n, d) -> (n,) bool."""
        inside = np.all((X >= self.lower) & (X <= self.upper), axis=1)
        if len(self._box_lo):
            hit = np.all((X[:, None, :] > self._box_lo) & (X[:, None, :] < self._box_hi), axis=2)
            inside &= ~hit.any(axis=1)
        return inside

    def is_free(self, x: np.ndarray) -> bool:
        return bool(self._free(np.asarray(x, dtype=float)[None, :])[0])

    def motion_is_free(self, x0: np.ndarray, x1: np.ndarray) -> bool:
        n = max(1, int(np.ceil(np.linalg.norm(x1 - x0) / self.resolution)))
        s = (np.arange(1, n + 1) / n)[:, None]
        return bool(np.all(self._free(x0 + s * (x1 - x0))))


@dataclass(frozen=True)
class PlanningProblem:
    """One planning query.

    Parameters
    ----------
    start : ndarray (d,)
    goal : PointGoal, RegionGoal or SegmentGoal
    lower, upper : ndarray (d,)
        Sampling bounds of the state space.
    checker : ValidityChecker
    step : float
        Extension length of every planner (state units).
    time_limit : float
        Seconds of planning before giving up.
    max_nodes : int
        Tree size before giving up.
    """

    start: np.ndarray
    goal: PointGoal | RegionGoal | SegmentGoal
    lower: np.ndarray
    upper: np.ndarray
    checker: ValidityChecker
    step: float
    time_limit: float = 10.0
    max_nodes: int = 100_000
    name: str = field(default="")

    def __post_init__(self) -> None:
        for key in ("start", "lower", "upper"):
            object.__setattr__(self, key, np.asarray(getattr(self, key), dtype=float))
        d = self.start.shape
        if self.start.ndim != 1 or self.lower.shape != d or self.upper.shape != d:
            raise ParameterError(f"start, lower and upper must be vectors of one length, got "
                                 f"{self.start.shape}, {self.lower.shape}, {self.upper.shape}")
        if not np.all(self.upper > self.lower):
            raise ParameterError("upper must exceed lower in every dimension")
        if not (self.step > 0 and self.time_limit > 0 and self.max_nodes >= 1):
            raise ParameterError("step and time_limit must be > 0 and max_nodes >= 1")

    @property
    def dim(self) -> int:
        return self.start.shape[0]

    def random_state(self, rng: np.random.Generator) -> np.ndarray:
        """A uniform sample of the bounds."""
        return rng.uniform(self.lower, self.upper)
