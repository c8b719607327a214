"""Compiled (numba) velocity of :class:`graspds.ds.MeanTrajectoryDS`.

The model is packed into one float64 vector by :func:`pack_mean_trajectory`:
``[M, d, gain, metric (d), mean (M d), weighted mean (M d), weighted segments
((M-1) d), 1 / |segment|^2 (M-1), tangents ((M-1) d), speeds (M)]``. A query projects
the state on every segment of the mean trajectory once (``O(M d)``, no allocation
beyond the output) and keeps the nearest in the weighted metric; a projection that
falls on a segment's end is left to the next segment (which starts there), so a vertex
belongs to the segment that leaves it. The NumPy reference is
:meth:`graspds.ds.MeanTrajectoryDS._velocity_batch`, which the tests hold these kernels to.
"""

from __future__ import annotations

import numpy as np
from numba import njit


def pack_mean_trajectory(mean: np.ndarray, speeds: np.ndarray, metric: np.ndarray, gain: float) -> np.ndarray:
    """One flat vector from the mean trajectory ``(M, d)``, its speeds ``(M,)``, the
    per-coordinate metric weights ``(d,)`` and the gain (1/s)."""
    M, d = mean.shape
    Z = mean * metric
    seg = np.diff(Z, axis=0)
    len2 = np.einsum("mi,mi->m", seg, seg)
    tangents = np.diff(mean, axis=0) / np.sqrt(len2)[:, None]
    return np.concatenate([[M, d, gain], metric, mean.ravel(), Z.ravel(), seg.ravel(), 1.0 / len2,
                           tangents.ravel(), speeds]).astype(np.float64)


@njit(cache=True, nogil=True)
def _velocity_into(x, field, out):
    M = int(field[0])
    d = int(field[1])
    gain = field[2]
    o = 3
    metric = field[o:o + d]
    o += d
    mean = field[o:o + M * d]
    o += M * d
    Z = field[o:o + M * d]
    o += M * d
    seg = field[o:o + (M - 1) * d]
    o += (M - 1) * d
    inv_len2 = field[o:o + M - 1]
    o += M - 1
    tangents = field[o:o + (M - 1) * d]
    o += (M - 1) * d
    speeds = field[o:o + M]
    best = np.inf
    best_j = M - 2
    best_t = 1.0
    for j in range(M - 1):
        dot = 0.0
        for i in range(d):
            dot += (metric[i] * x[i] - Z[j * d + i]) * seg[j * d + i]
        t = dot * inv_len2[j]
        if t >= 1.0 and j < M - 2:
            continue  # the segment's end: the next segment starts there
        if t < 0.0:
            t = 0.0
        elif t > 1.0:
            t = 1.0
        s = 0.0
        for i in range(d):
            diff = Z[j * d + i] + t * seg[j * d + i] - metric[i] * x[i]
            s += diff * diff
        if s < best:
            best = s
            best_j = j
            best_t = t
    j = best_j
    t = best_t
    speed = speeds[j] + t * (speeds[j + 1] - speeds[j])
    for i in range(d):
        foot = (1.0 - t) * mean[j * d + i] + t * mean[(j + 1) * d + i]
        out[i] = speed * tangents[j * d + i] + gain * (foot - x[i])


@njit(cache=True, nogil=True)
def mean_trajectory_velocity_one(x, field):
    """Velocity at one state ``(d,) -> (d,)``."""
    out = np.empty(x.shape[0])
    _velocity_into(x, field, out)
    return out


@njit(cache=True, nogil=True)
def mean_trajectory_velocity_many(X, field):
    """Velocities at states ``(n, d) -> (n, d)``."""
    out = np.empty_like(X)
    for r in range(X.shape[0]):
        _velocity_into(X[r], field, out[r])
    return out
