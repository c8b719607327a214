"""Accuracy metrics for learned dynamical systems and their reproductions.

Notation: ``v`` are demonstrated and ``v_hat`` predicted velocities at the same
``N`` points, ``a`` (n, d) and ``b`` (m, d) two curves (a demonstration and a
rollout), ``x*`` the attractor. All functions take plain arrays and return floats;
inputs are checked and a malformed argument raises
:class:`graspds.errors.ParameterError`.

These are the measures of the LASA benchmark literature (Khansari-Zadeh & Billard
2011, "SEDS"; Figueroa & Billard 2018, "LPV-DS" / ``ds-opt``): velocity RMSE,
cosine error e-dot, DTW distance (DTWD), swept error area (SEA), plus the final-point
error and time to converge used as success criteria, and the dimensionless jerk as a
smoothness measure (and the constraint paper's :func:`acceleration_smoothness`); for reach-to-grasp, :func:`premature_closure` (thesis Sec. 2.4.3,
Fig. 2.8: fingers that close before the hand has arrived), and the measures of a
reach perturbed at ``T_p`` (thesis Sec. 2.5.3, Figs. 2.11, 2.13, 2.14, Table 2.1): the
fingers' :func:`reopening`, the finger rejoin time :func:`finger_rejoin_time`, the
reaction time :func:`reaction_time`, the hand's :func:`reach_time` and the recovery
time :func:`recovery_time` (``dT_adapt``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from .errors import ParameterError

__all__ = [
    "cosine_error",
    "dimensionless_jerk",
    "dtw_distance",
    "dtw_path",
    "final_point_error",
    "finger_rejoin_time",
    "premature_closure",
    "reach_time",
    "reaction_time",
    "recovery_time",
    "Reopening",
    "reopening",
    "swept_error_area",
    "time_to_converge",
    "velocity_rmse",
]

CLOCK_TOL = 1e-9
"""s: a sample this close to a perturbation time ``T_p`` counts as taken at ``T_p``
(simulation clocks accumulate rounding error)."""


def _points(value: ArrayLike, name: str, min_rows: int = 1) -> np.ndarray:
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        raise ParameterError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] < 1:
        raise ParameterError(f"{name} must have shape (n, d), got {arr.shape}")
    if arr.shape[0] < min_rows:
        raise ParameterError(f"{name} needs at least {min_rows} rows, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        row = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise ParameterError(f"{name} contains NaN or inf (first at row {row})")
    return arr


def _same_shape(v_true: ArrayLike, v_pred: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    a = _points(v_true, "v_true")
    b = _points(v_pred, "v_pred")
    if a.shape != b.shape:
        raise ParameterError(
            f"v_true has shape {a.shape} but v_pred has shape {b.shape}; "
            "they must be velocities at the same points"
        )
    return a, b


def _same_dim(a: ArrayLike, b: ArrayLike, min_rows: int = 1) -> tuple[np.ndarray, np.ndarray]:
    a_arr = _points(a, "a", min_rows)
    b_arr = _points(b, "b", min_rows)
    if a_arr.shape[1] != b_arr.shape[1]:
        raise ParameterError(
            f"a has dimension {a_arr.shape[1]} but b has {b_arr.shape[1]}; "
            "curves must live in the same space"
        )
    return a_arr, b_arr


def velocity_rmse(v_true: ArrayLike, v_pred: ArrayLike) -> float:
    r"""Velocity RMSE: mean over points of the per-point RMS error over dimensions.

    .. math::
        \mathrm{RMSE} = \frac{1}{N} \sum_{i=1}^{N}
            \sqrt{\frac{1}{d} \sum_{j=1}^{d} (\hat v_{ij} - v_{ij})^2}

    Parameters
    ----------
    v_true, v_pred : array_like, shape (N, d)
        Demonstrated and predicted velocities at the same ``N`` points.

    Returns
    -------
    float
        In the velocities' units (mm/s for LASA).
    """
    a, b = _same_shape(v_true, v_pred)
    return float(np.mean(np.sqrt(np.mean((b - a) ** 2, axis=1))))


def cosine_error(v_true: ArrayLike, v_pred: ArrayLike, zero_tol: float = 1e-12) -> float:
    r"""Cosine error e-dot: mean over points of :math:`|1 - \cos\theta_i|`.

    .. math::
        \dot e = \frac{1}{N} \sum_{i=1}^{N}
            \left| 1 - \frac{v_i^\top \hat v_i}{\|v_i\| \, \|\hat v_i\|} \right|

    A point where either velocity has norm below ``zero_tol`` contributes 0 (and still
    counts in ``N``). The value lies in [0, 2]: 0 for aligned directions, 1 for
    orthogonal, 2 for opposite ones.

    Parameters
    ----------
    v_true, v_pred : array_like, shape (N, d)
        Demonstrated and predicted velocities at the same ``N`` points.
    zero_tol : float, default 1e-12
        Norm below which a velocity counts as zero (absolute, velocity units).

    Returns
    -------
    float
    """
    a, b = _same_shape(v_true, v_pred)
    na = np.linalg.norm(a, axis=1)
    nb = np.linalg.norm(b, axis=1)
    valid = (na >= zero_tol) & (nb >= zero_tol)
    cos = np.zeros(a.shape[0])
    cos[valid] = np.einsum("ij,ij->i", a[valid], b[valid]) / (na[valid] * nb[valid])
    err = np.where(valid, np.abs(1.0 - np.clip(cos, -1.0, 1.0)), 0.0)
    return float(np.mean(err))


@njit(cache=True, inline="always")
def _dtw_cell(a, b, i, j, diag, up, left, diag_len, up_len, left_len):  # pragma: no cover - compiled
    """One cell of the DTW recurrence: ``(cost, path length, move)`` for pair ``(i, j)``
    (1-based), ``move`` 0 = diagonal, 1 = from ``(i - 1, j)``, 2 = from ``(i, j - 1)``;
    among equal costs the shorter path wins."""
    s = 0.0
    for k in range(a.shape[1]):
        diff = a[i - 1, k] - b[j - 1, k]
        s += diff * diff
    best, best_len, move = diag, diag_len, 0
    if up < best or (up == best and up_len < best_len):
        best, best_len, move = up, up_len, 1
    if left < best or (left == best and left_len < best_len):
        best, best_len, move = left, left_len, 2
    return math.sqrt(s) + best, best_len + 1, move


@njit(cache=True)
def _dtw_kernel(a: np.ndarray, b: np.ndarray) -> tuple[float, int]:  # pragma: no cover - compiled
    n = a.shape[0]
    m = b.shape[0]
    prev = np.full(m + 1, np.inf)
    cur = np.full(m + 1, np.inf)
    prev_len = np.zeros(m + 1, dtype=np.int64)
    cur_len = np.zeros(m + 1, dtype=np.int64)
    prev[0] = 0.0
    for i in range(1, n + 1):
        cur[0] = np.inf
        for j in range(1, m + 1):
            cur[j], cur_len[j], _ = _dtw_cell(a, b, i, j, prev[j - 1], prev[j], cur[j - 1],
                                              prev_len[j - 1], prev_len[j], cur_len[j - 1])
        prev, cur = cur, prev
        prev_len, cur_len = cur_len, prev_len
    return prev[m], prev_len[m]


@njit(cache=True)
def _dtw_path_kernel(a: np.ndarray, b: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    n = a.shape[0]
    m = b.shape[0]
    cost = np.full((n + 1, m + 1), np.inf)
    length = np.zeros((n + 1, m + 1), dtype=np.int64)
    moves = np.zeros((n + 1, m + 1), dtype=np.int8)
    cost[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            cost[i, j], length[i, j], moves[i, j] = _dtw_cell(a, b, i, j, cost[i - 1, j - 1], cost[i - 1, j],
                                                              cost[i, j - 1], length[i - 1, j - 1],
                                                              length[i - 1, j], length[i, j - 1])
    path = np.empty((length[n, m], 2), dtype=np.int64)
    i, j = n, m
    for r in range(length[n, m] - 1, -1, -1):
        path[r, 0] = i - 1
        path[r, 1] = j - 1
        move = moves[i, j]
        if move == 0:
            i -= 1
            j -= 1
        elif move == 1:
            i -= 1
        else:
            j -= 1
    return path


def dtw_distance(a: ArrayLike, b: ArrayLike, normalize: bool = False) -> float:
    r"""Dynamic-time-warping distance between two curves (DTWD).

    Unnormalised (default), the sum of distances along the optimal warping path:

    .. math::
        \mathrm{DTWD}(a, b) = \min_{P} \sum_{(i, j) \in P} \|a_i - b_j\|_2

    over monotone warping paths ``P`` from ``(1, 1)`` to ``(n, m)`` with steps
    ``(1, 0)``, ``(0, 1)`` and ``(1, 1)`` (as MATLAB's ``dtw`` with the Euclidean
    metric, which the published LASA figures use). With ``normalize=True``, the mean
    distance per matched pair,

    .. math::
        \overline{\mathrm{DTWD}}(a, b) = \mathrm{DTWD}(a, b) / |P^*|,

    where ``|P*|`` is the number of index pairs on the optimal path
    (``max(n, m) <= |P*| <= n + m - 1``); among equally cheap optimal paths the
    shortest is taken, so the value is well defined.

    Computed by the classic dynamic programme in O(n m d) time and O(m) memory,
    compiled with numba (about 2 ms for two 500-point planar curves).

    Parameters
    ----------
    a : array_like, shape (n, d)
    b : array_like, shape (m, d)
    normalize : bool, default False
        Divide by the optimal path's length.

    Returns
    -------
    float
        In position units (mm for LASA). Symmetric in ``a`` and ``b``; 0 when the
        curves match after warping (e.g. ``a`` equals ``b``).
    """
    a_arr, b_arr = _same_dim(a, b)
    cost, length = _dtw_kernel(a_arr, b_arr)
    return float(cost) / int(length) if normalize else float(cost)


def dtw_path(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """The optimal warping path of :func:`dtw_distance` (same recurrence and tie rule).

    Parameters
    ----------
    a : array_like, shape (n, d)
    b : array_like, shape (m, d)

    Returns
    -------
    (|P*|, 2) int ndarray
        Matched index pairs ``(i, j)`` (0-based), from ``(0, 0)`` to ``(n - 1, m - 1)``,
        non-decreasing in both columns. Memory: ``17 n m`` bytes for the tables.
    """
    a_arr, b_arr = _same_dim(a, b)
    return _dtw_path_kernel(a_arr, b_arr)


def _resample_by_arc_length(x: np.ndarray, n_points: int) -> np.ndarray:
    """``n_points`` points equally spaced in arc length along the polyline ``x``."""
    seg = np.linalg.norm(np.diff(x, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] == 0.0:
        return np.repeat(x[:1], n_points, axis=0)
    grid = np.linspace(0.0, s[-1], n_points)
    idx = np.clip(np.searchsorted(s, grid, side="right") - 1, 0, len(s) - 2)
    frac = (grid - s[idx]) / np.where(seg[idx] > 0, seg[idx], 1.0)
    frac = np.clip(frac, 0.0, 1.0)[:, None]
    return x[idx] * (1.0 - frac) + x[idx + 1] * frac


def _cross2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _triangle_area_nd(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    u, v = q - p, r - p
    uu = np.einsum("ij,ij->i", u, u)
    vv = np.einsum("ij,ij->i", v, v)
    uv = np.einsum("ij,ij->i", u, v)
    return 0.5 * np.sqrt(np.maximum(uu * vv - uv * uv, 0.0))


def _triangle_area_2d(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    return 0.5 * np.abs(_cross2(q - p, r - p))


def _segment_crossing(
    p: np.ndarray, p2: np.ndarray, q: np.ndarray, q2: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Where segments p-p2 and q-q2 cross in their interiors: (mask, point)."""
    r, s = p2 - p, q2 - q
    denom = _cross2(r, s)
    safe = np.where(denom != 0.0, denom, 1.0)
    u = _cross2(q - p, s) / safe
    v = _cross2(q - p, r) / safe
    mask = (denom != 0.0) & (u > 0.0) & (u < 1.0) & (v > 0.0) & (v < 1.0)
    return mask, p + np.where(mask, u, 0.0)[:, None] * r


def _quad_areas_2d(p0: np.ndarray, p1: np.ndarray, p2: np.ndarray, p3: np.ndarray) -> np.ndarray:
    """Areas of the planar quadrilaterals p0-p1-p2-p3, bow-ties split at their crossing."""
    u, v, w = p1 - p0, p2 - p0, p3 - p0
    shoelace = 0.5 * np.abs(_cross2(u, v) + _cross2(v, w))  # about p0: less cancellation
    sides_cross, xs = _segment_crossing(p0, p1, p3, p2)
    rungs_cross, xr = _segment_crossing(p1, p2, p3, p0)
    sides = _triangle_area_2d(p0, xs, p3) + _triangle_area_2d(xs, p1, p2)
    rungs = _triangle_area_2d(p0, p1, xr) + _triangle_area_2d(xr, p2, p3)
    return np.where(sides_cross, sides, np.where(rungs_cross, rungs, shoelace))


def swept_error_area(a: ArrayLike, b: ArrayLike, n_points: int | None = None) -> float:
    r"""Swept error area (SEA) between two curves after arc-length resampling.

    Both curves are resampled to ``n_points`` points equally spaced in arc length
    (linear interpolation, both end points kept), giving ``a'`` and ``b'``. The SEA
    sums the areas of the quadrilaterals between corresponding segments:

    .. math::
        \mathrm{SEA} = \sum_{i=1}^{n-1} \mathcal{A}(a'_i, a'_{i+1}, b'_{i+1}, b'_i)

    In 2-D, :math:`\mathcal{A}` is the exact polygon area (shoelace formula); where the
    two curves (or the two connecting rungs) cross inside a quadrilateral, it is split at
    the crossing into two triangles whose areas are added, so crossing curves do not
    cancel out. For ``d > 2`` the quadrilateral is in general not planar:
    :math:`\mathcal{A}` is the mean of its two triangulations (along either diagonal),
    which equals the area for a planar convex quadrilateral.

    Parameters
    ----------
    a : array_like, shape (n, d)
    b : array_like, shape (m, d)
        Curves with ``d >= 2`` and at least 2 points each.
    n_points : int, optional
        Number of resampled points per curve, ``>= 2``. Default ``max(n, m)``.

    Returns
    -------
    float
        Area in squared position units (mm^2 for LASA). Symmetric in ``a`` and ``b``.
    """
    a_arr, b_arr = _same_dim(a, b, min_rows=2)
    if a_arr.shape[1] < 2:
        raise ParameterError("swept_error_area needs curves of dimension d >= 2")
    if n_points is None:
        n_points = max(a_arr.shape[0], b_arr.shape[0])
    if isinstance(n_points, bool) or not isinstance(n_points, (int, np.integer)) or n_points < 2:
        raise ParameterError(f"n_points must be an int >= 2, got {n_points!r}")
    ra = _resample_by_arc_length(a_arr, int(n_points))
    rb = _resample_by_arc_length(b_arr, int(n_points))
    p0, p1, p2, p3 = ra[:-1], ra[1:], rb[1:], rb[:-1]
    if a_arr.shape[1] == 2:
        areas = _quad_areas_2d(p0, p1, p2, p3)
    else:
        diag02 = _triangle_area_nd(p0, p1, p2) + _triangle_area_nd(p0, p2, p3)
        diag13 = _triangle_area_nd(p0, p1, p3) + _triangle_area_nd(p1, p2, p3)
        areas = 0.5 * (diag02 + diag13)
    return float(np.sum(areas))


def _target(attractor: ArrayLike, dim: int) -> np.ndarray:
    target = np.asarray(attractor, dtype=np.float64)
    if target.shape != (dim,) or not np.all(np.isfinite(target)):
        raise ParameterError(
            f"attractor must be a finite array of shape ({dim},), got {np.asarray(attractor)!r}"
        )
    return target


def final_point_error(x: ArrayLike, attractor: ArrayLike) -> float:
    r"""Distance of a trajectory's last point from the attractor.

    .. math::
        e_T = \| x_T - x^* \|_2

    Parameters
    ----------
    x : array_like, shape (T, d) or (d,)
        A trajectory (its last row is used) or a single final point.
    attractor : array_like, shape (d,)

    Returns
    -------
    float
        In position units.
    """
    arr = np.asarray(x)
    pts = _points(arr[None, :] if arr.ndim == 1 else arr, "x")
    return float(np.linalg.norm(pts[-1] - _target(attractor, pts.shape[1])))


def time_to_converge(t: ArrayLike, x: ArrayLike, attractor: ArrayLike, tol: float) -> float:
    r"""Time after which a trajectory stays within ``tol`` of the attractor.

    .. math::
        t_c = t_k - t_0, \qquad
        k = \min \{ k : \|x_j - x^*\|_2 \le \mathrm{tol} \ \ \forall j \ge k \}

    Parameters
    ----------
    t : array_like, shape (T,)
        Time stamps in seconds, non-decreasing.
    x : array_like, shape (T, d)
        Positions.
    attractor : array_like, shape (d,)
    tol : float
        Radius of the convergence ball, in position units, ``> 0``.

    Returns
    -------
    float
        Seconds from ``t[0]``; ``0.0`` if the trajectory starts (and stays) inside the
        ball, ``math.inf`` if its last sample is outside (it never converged).
    """
    pts = _points(x, "x")
    times = np.asarray(t, dtype=np.float64)
    if times.shape != (pts.shape[0],) or not np.all(np.isfinite(times)):
        raise ParameterError(
            f"t must be a finite array of shape ({pts.shape[0]},) matching x, got {times.shape}"
        )
    if np.any(np.diff(times) < 0):
        raise ParameterError("t must be non-decreasing")
    if not tol > 0:
        raise ParameterError(f"tol must be > 0, got {tol!r}")
    outside = np.linalg.norm(pts - _target(attractor, pts.shape[1]), axis=1) > tol
    if outside[-1]:
        return math.inf
    last_out = np.flatnonzero(outside)
    k = 0 if last_out.size == 0 else int(last_out[-1]) + 1
    return float(times[k] - times[0])


def _timed_path(t: ArrayLike, x: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Checked time stamps (T,) and positions (T, d), ``T >= 4``, ``t`` strictly increasing."""
    pts = _points(x, "x", min_rows=4)
    times = np.asarray(t, dtype=np.float64)
    if times.shape != (pts.shape[0],) or not np.all(np.isfinite(times)):
        raise ParameterError(
            f"t must be a finite array of shape ({pts.shape[0]},) matching x, got {times.shape}"
        )
    if np.any(np.diff(times) <= 0):
        raise ParameterError("t must be strictly increasing")
    return times, pts


def dimensionless_jerk(t: ArrayLike, x: ArrayLike) -> float:
    """Smoothness of a trajectory: the dimensionless squared jerk (lower is smoother).

    ``DJ = (T^5 / L^2) * integral_0^T |d^3 x / dt^3|^2 dt``, with ``T`` the duration
    and ``L`` the path length (Hogan & Sternad 2009, with path length as the
    amplitude). It does not change when time or space are rescaled; a minimum-jerk
    point-to-point motion scores 720 in continuous time. Derivatives are second-order finite
    differences on the samples (``numpy.gradient``, second-order at the ends), the
    integral the trapezoidal rule: a minimum-jerk motion sampled 2,001 times scores
    715 (the ends of the repeated differences cost 0.6 %).

    Parameters
    ----------
    t : array_like, shape (T,)
        Strictly increasing time stamps in seconds (may be non-uniform).
    x : array_like, shape (T, d)
        Positions; the path must have non-zero length.
    """
    times, pts = _timed_path(t, x)
    length = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
    if length == 0.0:
        raise ParameterError("the path has zero length; the dimensionless jerk is undefined")
    jerk = pts
    for _ in range(3):
        jerk = np.gradient(jerk, times, axis=0, edge_order=2)
    duration = float(times[-1] - times[0])
    integral = float(np.trapezoid(np.sum(jerk**2, axis=1), times))
    return duration**5 / length**2 * integral


def acceleration_smoothness(t: ArrayLike, x: ArrayLike) -> float:
    """Smoothness ``1 / (1 + S)`` of the constraint paper's Table III (higher is smoother).

    ``S`` is the time-normalised mean squared acceleration: with time rescaled to
    ``tau = (t - t_0) / T`` in [0, 1], ``S = mean_k |d^2 x / dtau^2 (tau_k)|^2 =
    T^4 mean_k |x''(t_k)|^2`` over the samples (the paper gives no formula beyond
    these words; this is the reading used here). ``x`` in metres, so ``S`` is in m^2
    and depends on the path's size: a minimum-jerk motion over a path of length ``L``
    scores ``S = (120 / 7) L^2`` in continuous time (0.42 for ``L`` = 0.3 m).
    Derivatives are second-order finite differences (``numpy.gradient``).

    Parameters
    ----------
    t : array_like, shape (T,)
        Strictly increasing time stamps (s), ``T >= 4``.
    x : array_like, shape (T, d)
        Positions (m).
    """
    times, pts = _timed_path(t, x)
    tau = (times - times[0]) / (times[-1] - times[0])
    acc = np.gradient(np.gradient(pts, tau, axis=0, edge_order=2), tau, axis=0, edge_order=2)
    return 1.0 / (1.0 + float(np.mean(np.sum(acc**2, axis=1))))


def premature_closure(hand_distance: ArrayLike, finger_error: ArrayLike,
                      reference_distance: ArrayLike, reference_opening: ArrayLike,
                      margin: float, skip: int = 0) -> bool:
    """Whether the fingers closed ahead of the hand (thesis Sec. 2.4.3, Fig. 2.8).

    The opening of the hand is the distance of the fingers to the grasp posture,
    ``||f||``. The closure is premature when, at some sample ``k >= skip`` whose hand
    distance lies within the reference range, the opening is smaller than the
    reference opening at that distance by more than ``margin``: in the thesis' words
    the trajectory converges "from the top of the demonstration envelope", the fingers
    converge faster than the hand and a real grasp closes on air or knocks the object
    away. The reference is typically the smallest opening the demonstrations had at
    each hand distance.

    Parameters
    ----------
    hand_distance : array_like, shape (T,)
        Distance of the hand to its grasp point at each sample (e.g. m).
    finger_error : array_like, shape (T,) or (T, d_f)
        Fingers relative to the grasp posture; rows are reduced to their Euclidean norm.
    reference_distance : array_like, shape (m,)
        Strictly increasing hand distances of the reference, same unit.
    reference_opening : array_like, shape (m,)
        Reference opening at those distances (finger units), linearly interpolated.
    margin : float
        Tolerated shortfall of the opening (finger units), ``>= 0``.
    skip : int
        Samples ignored at the start (a reaction time: a start off the reference cannot
        be corrected instantly).

    Returns
    -------
    bool
    """
    d = np.asarray(hand_distance, dtype=np.float64)
    f = np.asarray(finger_error, dtype=np.float64)
    rd = np.asarray(reference_distance, dtype=np.float64)
    ro = np.asarray(reference_opening, dtype=np.float64)
    if d.ndim != 1 or f.ndim not in (1, 2) or f.shape[0] != d.shape[0] or d.size == 0:
        raise ParameterError(
            f"hand_distance must be (T,) and finger_error (T,) or (T, d_f) with the same T; "
            f"got {d.shape} and {f.shape}"
        )
    if rd.ndim != 1 or rd.shape != ro.shape or rd.size < 2 or np.any(np.diff(rd) <= 0):
        raise ParameterError(
            "reference_distance must be strictly increasing and match reference_opening, "
            f"with at least 2 points; got shapes {rd.shape} and {ro.shape}"
        )
    if not all(np.all(np.isfinite(a)) for a in (d, f, rd, ro)):
        raise ParameterError("premature_closure: every input must be finite")
    if not margin >= 0 or skip < 0:
        raise ParameterError(f"margin must be >= 0 and skip >= 0, got {margin!r}, {skip!r}")
    opening = np.abs(f) if f.ndim == 1 else np.linalg.norm(f, axis=1)
    d, opening = d[skip:], opening[skip:]
    inside = (d >= rd[0]) & (d <= rd[-1])
    shortfall = np.interp(d[inside], rd, ro) - opening[inside]
    return bool(np.any(shortfall > margin))


def _time_series(t: ArrayLike, values: ArrayLike, name: str, ndim: int) -> tuple[np.ndarray,
                                                                              np.ndarray]:
    times = np.asarray(t, dtype=np.float64)
    vals = np.asarray(values, dtype=np.float64)
    if times.ndim != 1 or vals.ndim != ndim or vals.shape[0] != times.shape[0]:
        shape = "(n,)" if ndim == 1 else "(n, d)"
        raise ParameterError(f"t must be (n,) and {name} {shape} with the same n; got "
                             f"{times.shape} and {vals.shape}")
    return times, vals


@dataclass(frozen=True)
class Reopening:
    """The largest reopening of the fingers after a perturbation (:func:`reopening`).

    Attributes
    ----------
    amplitude : float
        Peak-to-trough drop of the curl, curl units (>= 0).
    start, end : int
        Indices into ``t`` of the peak ``t1`` (the first sample at the drop's top level;
        the top may be ``c(T_p)`` itself) and of the trough ``t2``.
    """

    amplitude: float
    start: int
    end: int


def reopening(t: ArrayLike, curl: ArrayLike, t_p: float) -> Reopening:
    r"""How far a (mean) finger curl reopened after ``t_p`` (thesis Figs. 2.11, 2.13(c)).

    .. math::
        A = \max_{T_p \le t_1 \le t_2} c(t_1) - c(t_2)

    peak to trough: the fingers may keep closing for a moment before they reopen.
    ``c(T_p)`` is the sample at ``T_p`` (within :data:`CLOCK_TOL`) or else linearly
    interpolated.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s, increasing.
    curl : array_like, shape (n,)
        The curl ``c`` (larger = more closed), e.g. the mean of the finger joints.
    t_p : float
        Perturbation time ``T_p``, s.

    Returns
    -------
    Reopening

    Raises
    ------
    ParameterError
        Mismatched shapes, or no sample at or after ``t_p``.
    """
    times, c = _time_series(t, curl, "curl", 1)
    after = np.flatnonzero(times >= t_p - CLOCK_TOL)
    if after.size == 0:
        raise ParameterError(f"reopening: no sample at or after t_p={t_p:g} s "
                             f"(last at {times[-1]:g} s)")
    c_after = c[after]
    at_t_p = abs(times[after[0]] - t_p) <= CLOCK_TOL
    start_level = c_after[0] if at_t_p else np.interp(t_p, times, c)
    tops = np.maximum.accumulate(np.maximum(c_after, start_level))
    end = int(np.argmax(tops - c_after))
    start = int(np.argmax(c_after[: end + 1]))
    return Reopening(float(tops[end] - c_after[end]), int(after[start]), int(after[end]))


def _finger_error_after(t: ArrayLike, fingers: ArrayLike, reference: ArrayLike,
                        t_p: float) -> tuple[np.ndarray, np.ndarray]:
    times, f = _time_series(t, fingers, "fingers", 2)
    _, ref = _time_series(t, reference, "reference", 2)
    if ref.shape != f.shape:
        raise ParameterError(f"fingers {f.shape} and reference {ref.shape} must match")
    after = times >= t_p - CLOCK_TOL
    return times[after], np.max(np.abs(f[after] - ref[after]), axis=1)


def finger_rejoin_time(t: ArrayLike, fingers: ArrayLike, reference: ArrayLike, t_p: float,
                       tol: float) -> float:
    r"""``dT_fingers``: time from ``t_p`` until the fingers rejoin ``reference`` for good.

    With ``e(t) = \|\phi(t) - \tilde\phi(t)\|_\infty``, the time from ``t_p`` until
    ``e <= tol`` from then to the last sample (thesis Fig. 2.14: the reference is "the
    position the finger should have been in the unperturbed case").

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s.
    fingers, reference : array_like, shape (n, d_f)
        Finger joints and the posture they should rejoin (curl units).
    t_p : float
        Perturbation time, s.
    tol : float
        Tolerance of ``e``, curl units.

    Returns
    -------
    float
        s; 0 if ``e`` never exceeds ``tol``, nan if it is still above at the end.
    """
    times, err = _finger_error_after(t, fingers, reference, t_p)
    above = np.flatnonzero(err > tol)
    if above.size == 0:
        return 0.0
    if above[-1] == times.size - 1:
        return float("nan")
    return float(times[above[-1] + 1] - t_p)


def reaction_time(t: ArrayLike, fingers: ArrayLike, reference: ArrayLike, t_p: float, *,
                  fraction: float, floor: float, peak_window: float) -> float:
    r"""``dT_react``: the fingers' first reaction to a perturbation at ``t_p``.

    With ``e(t) = \|\phi(t) - \tilde\phi(t)\|_\infty`` peaking at ``e_max`` within
    ``peak_window`` s of ``t_p``, the time from ``t_p`` to the first sample after the peak
    with ``e <= max(fraction e_max, floor)``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s.
    fingers, reference : array_like, shape (n, d_f)
        Finger joints and the posture they should follow (curl units).
    t_p : float
        Perturbation time, s.
    fraction : float
        Share of the peak error the reaction must come down to.
    floor : float
        Error (curl units) below which the fingers count as on the reference.
    peak_window : float
        s after ``t_p`` in which the peak is sought.

    Returns
    -------
    float
        s; 0 if ``e`` never exceeds ``floor``, nan if it never comes back down.
    """
    times, err = _finger_error_after(t, fingers, reference, t_p)
    if times.size == 0:
        return float("nan")
    peak = int(np.argmax(np.where(times <= t_p + peak_window, err, -np.inf)))
    if err[peak] <= floor:
        return 0.0
    below = np.flatnonzero(err[peak:] <= max(fraction * err[peak], floor))
    return float(times[peak + below[0]] - t_p) if below.size else float("nan")


def reach_time(t: ArrayLike, x: ArrayLike, t_p: float, radius: float) -> float:
    """``dT_reach``: time from ``t_p`` until the hand is within ``radius`` of its target.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times, s.
    x : array_like, shape (n, d)
        Hand positions relative to the (current) grasp point, m.
    t_p : float
        Perturbation time, s.
    radius : float
        m.

    Returns
    -------
    float
        s; nan if the hand never gets there after ``t_p``.
    """
    times, pos = _time_series(t, x, "x", 2)
    hit = np.flatnonzero((times >= t_p - CLOCK_TOL) & (np.linalg.norm(pos, axis=1) <= radius))
    return float(times[hit[0]] - t_p) if hit.size else float("nan")


def recovery_time(dt_fingers: float, dt_reach: float) -> float:
    """``dT_adapt``: the time to "completely recover from the perturbation and reach the
    target position" (thesis Sec. 2.5.3, Table 2.1), the later of the finger rejoin time
    (:func:`finger_rejoin_time`) and the reach time (:func:`reach_time`), s; nan if
    either is nan."""
    if np.isfinite(dt_fingers) and np.isfinite(dt_reach):
        return float(max(dt_fingers, dt_reach))
    return float("nan")


def path_length(path: ArrayLike) -> float:
    """Length of a piecewise-linear path (k, d) in state units (0 for k < 2)."""
    p = np.asarray(path, dtype=float)
    if p.ndim != 2:
        raise ParameterError(f"path must have shape (k, d), got {p.shape}")
    return float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))) if len(p) > 1 else 0.0


def path_cost(path: ArrayLike, cost: Callable[[np.ndarray], np.ndarray], resolution: float) -> float:
    """Integral of a cost map along a path, sum over segments of |segment| * mean cost.

    Parameters
    ----------
    path : array_like (k, d)
        Waypoints.
    cost : callable
        Vectorised cost map, (n, d) -> (n,) (e.g. ``DemonstrationCostMap.cost``).
    resolution : float
        Spacing of the cost samples along each segment (state units); each segment is
        split into ceil(|segment| / resolution) pieces evaluated at their midpoints.

    Returns
    -------
    float
        The integral, in cost x state units (the same measure for every planner).
    """
    p = np.asarray(path, dtype=float)
    if p.ndim != 2:
        raise ParameterError(f"path must have shape (k, d), got {p.shape}")
    if not resolution > 0:
        raise ParameterError(f"resolution must be > 0, got {resolution}")
    total = 0.0
    for a, b in zip(p[:-1], p[1:]):
        length = float(np.linalg.norm(b - a))
        if length == 0.0:
            continue
        n = int(np.ceil(length / resolution))
        mids = a + ((np.arange(n) + 0.5) / n)[:, None] * (b - a)
        total += length * float(np.mean(cost(mids)))
    return total
