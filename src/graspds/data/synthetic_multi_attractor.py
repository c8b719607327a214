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


def lasa_on_circle(
    shapes: tuple[str, ...],
    radius: float = 1.0,
    extent: float = 0.45,
    n_demos: int = 3,
    points_per_demo: int = 40,
) -> list[DemoSet]:
    """LASA shapes placed around a circle, one attractor each (thesis Fig. 3.1).

    Shape k (of K) gets its attractor at ``radius (cos 2 pi k / K, sin 2 pi k / K)``;
    its first ``n_demos`` demonstrations are rotated so that their mean start points
    radially outward, scaled so that the farthest sample is ``extent`` from the
    attractor, and subsampled to ``points_per_demo`` evenly spaced samples (velocities
    rotated and scaled with them; times unchanged).
    """
    from .lasa import load_lasa

    sets = []
    for k, name in enumerate(shapes):
        lasa = load_lasa(name)
        theta = 2.0 * np.pi * k / len(shapes)
        centre = radius * np.array([np.cos(theta), np.sin(theta)])
        chosen = [lasa[i] for i in range(min(n_demos, len(lasa)))]
        u = np.mean([d.start - lasa.attractor for d in chosen], axis=0)
        a = theta - np.arctan2(u[1], u[0])
        R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
        scale = extent / max(float(np.abs(np.linalg.norm(d.x - lasa.attractor, axis=1)).max()) for d in chosen)
        demos = []
        for d in chosen:
            idx = np.linspace(0, d.n_samples - 1, points_per_demo).round().astype(int)
            x = centre + scale * (d.x[idx] - lasa.attractor) @ R.T
            demos.append(Demo(d.t[idx], x, scale * d.xdot[idx] @ R.T))
        sets.append(DemoSet(tuple(demos), attractor=centre, name=name, end_atol=extent))
    return sets


def funnel_matrix(normal: np.ndarray, tangential_rate: float, normal_rate: float) -> np.ndarray:
    """``A = -(a_t (I - n n^T) + a_n n n^T)``: sideways error decays at ``a_t``, the
    distance along the approach direction n at ``a_n`` (a reach that lines up first)."""
    n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    P = np.outer(n, n)
    return -(tangential_rate * (np.eye(n.size) - P) + normal_rate * P)


def synthetic_grasp_approaches(
    grasp_points: np.ndarray,
    approach_directions: np.ndarray,
    n_trajectories: int = 5,
    points_per_trajectory: int = 15,
    start_distance: tuple[float, float] = (0.25, 0.35),
    cone_deg: float = 30.0,
    tangential_rate: float = 3.0,
    normal_rate: float = 1.5,
    duration: float = 3.0,
    random_state: Any = None,
) -> tuple[list[DemoSet], np.ndarray]:
    """Reach-to-grasp approaches toward several grasp points of an object (Fig. 3.9a).

    Class m starts ``start_distance`` (m) away from ``grasp_points[m]`` inside a cone
    of half-angle ``cone_deg`` around its outward ``approach_directions[m]`` and
    follows the closed-form funnel ``xdot = A_m (x - x*_m)``
    (:func:`funnel_matrix`), sampled at ``points_per_trajectory`` times over
    ``[0, duration]`` s (exact velocities).

    Returns
    -------
    demosets : list of DemoSet (object frame)
    matrices : (M, d, d) ndarray
    """
    from scipy.linalg import expm

    rng = np.random.default_rng(random_state)
    P = np.asarray(grasp_points, dtype=float)
    N = np.asarray(approach_directions, dtype=float)
    t = np.linspace(0.0, duration, points_per_trajectory)
    sets, mats = [], []
    for m, (p, n) in enumerate(zip(P, N)):
        n = n / np.linalg.norm(n)
        A = funnel_matrix(n, tangential_rate, normal_rate)
        demos = []
        for _ in range(n_trajectories):
            while True:
                u = rng.normal(size=n.size)
                u /= np.linalg.norm(u)
                if np.degrees(np.arccos(np.clip(u @ n, -1, 1))) <= cone_deg:
                    break
            r0 = rng.uniform(*start_distance) * u
            rel = np.array([expm(A * s) @ r0 for s in t])
            demos.append(Demo(t, p + rel, rel @ A.T))
        sets.append(DemoSet(tuple(demos), attractor=p, name=f"grasp {m}", end_atol=start_distance[1]))
        mats.append(A)
    return sets, np.array(mats)
