"""Synthetic demonstrations for multi-attractor problems (thesis Sec. 3.5.1, Fig. 3.6).

:func:`synthetic_four_attractors` draws trajectories of four closed-form linear
spirals ``xdot = A_m (x - x*_m)``, one per quadrant of the plane, sampled exactly (no
noise: the velocities are the closed-form ones). The spirals turn (alternately
clockwise and anticlockwise), so a plain classifier partition with switching between
them sends starts near the quadrant boundaries across (thesis Fig. 3.2).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .demo import Demo
from .demoset import DemoSet

QUADRANT_SIGNS = np.array([[-1.0, -1.0], [-1.0, 1.0], [1.0, -1.0], [1.0, 1.0]])
"""Class order of the thesis' Fig. 3.6: lower left, upper left, lower right, upper right."""


def spiral_matrix(rate: float, turn: float) -> np.ndarray:
    """``A = rate [[-1, -turn], [turn, -1]]``: a stable spiral (``A + A^T = -2 rate I``)."""
    return rate * np.array([[-1.0, -turn], [turn, -1.0]])


def _spiral_positions(A: np.ndarray, x0: np.ndarray, t: np.ndarray) -> np.ndarray:
    rate, turn = -A[0, 0], A[1, 0] / -A[0, 0]
    c, s = np.cos(rate * turn * t), np.sin(rate * turn * t)
    decay = np.exp(-rate * t)
    return np.stack([decay * (c * x0[0] - s * x0[1]), decay * (s * x0[0] + c * x0[1])], axis=1)


def synthetic_four_attractors(
    n_trajectories: int = 10,
    points_per_trajectory: int = 16,
    attractor_offset: float = 1.0,
    start_radius: float = 1.0,
    start_spread_deg: float = 60.0,
    rate: float = 1.0,
    turn: float = 1.0,
    duration: float = 3.0,
    random_state: Any = None,
) -> tuple[list[DemoSet], np.ndarray]:
    """Four motion classes, one per quadrant, each from its closed-form spiral.

    Class m has its attractor at ``attractor_offset * QUADRANT_SIGNS[m]`` and its
    trajectories start at ``start_radius`` from it, at angles spread uniformly over
    ``start_spread_deg`` degrees around the outward diagonal of its quadrant. Class
    m turns with sign ``(-1)^m``. Each trajectory is sampled at
    ``points_per_trajectory`` times evenly spaced over ``[0, duration]`` s, so a
    class has ``n_trajectories * points_per_trajectory`` points (thesis: 160).

    Returns
    -------
    demosets : list of 4 DemoSet
        Positions and exact velocities; the attractors are given (not estimated).
    matrices : (4, 2, 2) ndarray
        The ``A_m`` that generated each class (for ``graspds.ds.LinearDS``).
    """
    rng = np.random.default_rng(random_state)
    t = np.linspace(0.0, duration, points_per_trajectory)
    sets, mats = [], []
    for m, sign in enumerate(QUADRANT_SIGNS):
        A = spiral_matrix(rate, turn * (-1.0) ** m)
        attractor = attractor_offset * sign
        centre = np.arctan2(sign[1], sign[0])
        half = np.deg2rad(start_spread_deg) / 2.0
        angles = centre + rng.uniform(-half, half, n_trajectories)
        demos = []
        for a in angles:
            x0 = start_radius * np.array([np.cos(a), np.sin(a)])
            rel = _spiral_positions(A, x0, t)
            demos.append(Demo(t, attractor + rel, rel @ A.T))
        sets.append(DemoSet(tuple(demos), attractor=attractor, name=f"spiral {m}", end_atol=start_radius))
        mats.append(A)
    return sets, np.array(mats)
