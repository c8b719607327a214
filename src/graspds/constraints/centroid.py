"""Weighted centroids of Eq. (5): the grasp point and the via point.

Constraint paper (seed 001, Sec. II-C). For the first elements ``lambda_n`` of the
``N`` demonstrations' GC or CC sets,

    lambda = sum_n W_n lambda_n / sum_n W_n,   W_n = 1 / sqrt(sum_{i != n} |lambda_n - lambda_i|^2),

computed separately for ``lambda = r`` (positions, m) and ``lambda = xi`` (orientations):
an element far from the others weighs less. Positions use this formula as written.
Orientations are rotations, not vectors, so their distances are geodesic angles
``|log(R_n^T R_i)|`` and their weighted mean is the weighted Karcher mean on SO(3)
(the weighted average of ``log(R_bar^T R_n)`` in the tangent space at ``R_bar``,
iterated); for rotation vectors far from pi this equals the vector formula to first
order, and it stays right where rotation vectors wrap at pi.

Degenerate weights: for ``N = 1`` the sum in ``W`` is empty, and when all elements
coincide every ``W`` is infinite; both return the (common) element.
"""

from __future__ import annotations

import numpy as np

from ..geometry import exp_so3, log_so3, relative_rotation, rotation_distance

KARCHER_TOL = 1e-12
"""Tangent-space step (rad) at which the Karcher mean iteration stops."""
KARCHER_MAX_ITER = 100


def centroid_weights(distances: np.ndarray) -> np.ndarray | None:
    """Normalised weights ``W_n / sum W`` (N,) of Eq. (5) from pairwise distances
    (N, N); None when they are degenerate (``N = 1`` or all elements coincide)."""
    spread = np.sqrt((np.asarray(distances) ** 2).sum(axis=1))
    if len(spread) < 2 or not np.all(spread > 0):
        return None
    w = 1.0 / spread
    return w / w.sum()


def weighted_position_centroid(points: np.ndarray) -> np.ndarray:
    """Eq. (5) for positions ``points`` (N, 3) m: the weighted centroid (3,)."""
    points = np.asarray(points, dtype=np.float64)
    w = centroid_weights(np.linalg.norm(points[:, None] - points[None], axis=2))
    return points.mean(axis=0) if w is None else w @ points


def karcher_mean(rotations: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """Weighted Karcher mean (3, 3) of rotations (N, 3, 3) (equal weights if None)."""
    R = np.asarray(rotations, dtype=np.float64)
    w = np.full(len(R), 1.0 / len(R)) if weights is None else np.asarray(weights, dtype=np.float64)
    mean = R[int(np.argmax(w))]
    for _ in range(KARCHER_MAX_ITER):
        step = w @ log_so3(relative_rotation(mean, R))
        mean = mean @ exp_so3(step)
        if np.linalg.norm(step) < KARCHER_TOL:
            break
    return mean


def weighted_rotation_centroid(rotations: np.ndarray) -> np.ndarray:
    """Eq. (5) for orientations (N, 3, 3): weights from geodesic distances, weighted
    Karcher mean (module docstring)."""
    R = np.asarray(rotations, dtype=np.float64)
    w = centroid_weights(rotation_distance(R[:, None], R[None]))
    return karcher_mean(R, w)


def weighted_state_centroid(states: np.ndarray) -> np.ndarray:
    """Eq. (5) for ``[r, xi]`` states (N, 6): ``[r_centroid, log(R_centroid)]`` (6,)."""
    states = np.asarray(states, dtype=np.float64)
    R = weighted_rotation_centroid(exp_so3(states[:, 3:]))
    return np.concatenate([weighted_position_centroid(states[:, :3]), log_so3(R)])


def mean_pose(positions: np.ndarray, rotations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unweighted mean pose: mean position (3,) and Karcher mean rotation (3, 3) of
    poses (N, 3) and (N, 3, 3)."""
    return np.asarray(positions, dtype=np.float64).mean(axis=0), karcher_mean(rotations)


__all__ = ["centroid_weights", "karcher_mean", "mean_pose", "weighted_position_centroid",
           "weighted_rotation_centroid", "weighted_state_centroid"]
