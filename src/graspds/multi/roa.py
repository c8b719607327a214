"""Region-of-attraction size r_ROA by meshing iso-surfaces of h_m (thesis Sec. 3.5.3).

For class m the iso-surfaces ``h_m(x) = c`` for c from ``h_m(x*)`` down to 0 are
meshed on a grid (marching squares in 2-D, marching cubes in 3-D, scikit-image), and
the multi-attractor DS is integrated from the mesh points. ``h_ROA`` is the lowest
level down to which every tested surface drains to ``x*_m``, and
``r_ROA = (h_m(x*) - h_ROA) / h_m(x*)`` (0: only x* itself, 1: the whole
``h_m >= 0`` set). Only mesh points inside class m's region (``argmax_k h_k = m``)
are tested: where an iso-surface of h_m passes into another class's region, that part
belongs to the other attractor by the partition. All levels are integrated in one
batch. A mesh point that ends elsewhere is a *spurious* end when it is
near no attractor, or a *crossing* when it ends at another class's attractor.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError


def _measure():
    try:
        from skimage import measure
    except ModuleNotFoundError as exc:
        raise ModuleNotFoundError(
            "graspds.multi.region_of_attraction meshes iso-surfaces with scikit-image; "
            "install it with `pip install scikit-image`") from exc
    return measure


def iso_points(values: np.ndarray, level: float, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Vertices (k, d) of the iso-contour/-surface ``values == level`` of a grid
    ``values`` (r,)*d sampled evenly on the box [lo, hi] (first axis = first coordinate)."""
    measure = _measure()
    d = values.ndim
    step = (hi - lo) / (np.array(values.shape) - 1)
    if not (values.min() < level < values.max()):
        return np.zeros((0, d))
    if d == 2:
        parts = measure.find_contours(values, level)
        idx = np.concatenate(parts) if parts else np.zeros((0, 2))
    elif d == 3:
        idx = measure.marching_cubes(values, level)[0]
    else:
        raise ParameterError(f"region_of_attraction meshes 2-D or 3-D states, got dimension {d}")
    return lo + idx * step


def grid_values(model: Any, m: int, lo: np.ndarray, hi: np.ndarray, resolution: int) -> tuple:
    """(axes, h_m on the grid (resolution,)*d) over the box [lo, hi]."""
    axes = [np.linspace(a, b, resolution) for a, b in zip(lo, hi)]
    mesh = np.meshgrid(*axes, indexing="ij")
    X = np.stack([g.ravel() for g in mesh], axis=1)
    return axes, model.decision_values(X)[:, m].reshape(mesh[0].shape)


@dataclass(frozen=True)
class RegionOfAttraction:
    """r_ROA of one class and what was tested.

    Attributes
    ----------
    r_roa : float
    h_star, h_roa : float
        h_m at the attractor and the lowest level that passed.
    levels : (L,) ndarray
        Tested levels, from high to low.
    n_points : (L,) int ndarray
        Mesh points integrated per level (those in class m's region, see below).
    failing_ends : (k, d) ndarray
        End points of the first failing level's rollouts that missed x*_m.
    n_spurious, n_crossing : int
        Of those, ends near no attractor and ends at another class's attractor.
    """

    r_roa: float
    h_star: float
    h_roa: float
    levels: np.ndarray
    n_points: np.ndarray
    failing_ends: np.ndarray
    n_spurious: int
    n_crossing: int


def region_of_attraction(model: Any, m: int, lo: Any, hi: Any, n_levels: int = 10, resolution: int = 60,
                         max_points: int = 48, dt: float = 0.01, max_steps: int = 3000,
                         tol: float = 1e-2) -> RegionOfAttraction:
    """r_ROA of class m of a fitted multi-attractor DS (thesis Sec. 3.5.3, Fig. 3.8).

    Parameters
    ----------
    model : MultiAttractorDS (or an alternative with the same queries)
    m : int
        Class index.
    lo, hi : (d,) array_like
        Box meshed for the iso-surfaces (state units); a surface leaving the box is
        cut at its border.
    n_levels : int
        Levels ``h* (1 - k / n_levels)``, k = 1 .. n_levels (the last is 0).
    resolution : int
        Grid points per axis (memory ``resolution^d`` floats).
    max_points : int
        Mesh points integrated per level (evenly subsampled).
    dt, max_steps, tol : rollout step (s), step limit and convergence radius; a
        rollout that has not reached x*_m within ``tol`` by then fails the level.
    """
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    if lo.shape != (model.dim,) or hi.shape != (model.dim,) or not np.all(hi > lo):
        raise ParameterError(f"region_of_attraction: lo and hi must be ({model.dim},) with hi > lo")
    if not 0 <= m < model.n_classes_:
        raise ParameterError(f"region_of_attraction: class {m} out of range 0..{model.n_classes_ - 1}")
    x_star = model.attractors_[m]
    h_star = float(model.decision_values(x_star)[m])
    levels = h_star * (1.0 - np.arange(1, n_levels + 1) / n_levels)
    _, values = grid_values(model, m, lo, hi, resolution)
    chunks = []
    for level in levels:
        pts = iso_points(values, level, lo, hi)
        pts = pts[np.asarray(model.region(pts)) == m] if pts.shape[0] else pts
        if pts.shape[0] > max_points:
            pts = pts[np.linspace(0, pts.shape[0] - 1, max_points).round().astype(int)]
        chunks.append(pts)
    n_points = np.array([c.shape[0] for c in chunks], dtype=np.int64)
    owner = np.repeat(np.arange(n_levels), n_points)
    pts = np.concatenate(chunks)
    miss = np.zeros(0, dtype=bool)
    end = pts
    if pts.shape[0]:
        end = model.rollout_batch(pts, dt=dt, max_steps=max_steps, tol=tol).x_final
        miss = np.linalg.norm(end - x_star, axis=1) > tol
    failed = np.zeros(n_levels, dtype=bool)
    np.logical_or.at(failed, owner, miss)
    first = int(np.argmax(failed)) if failed.any() else n_levels
    h_roa = h_star if first == 0 else float(levels[first - 1])
    ends = end[miss & (owner == first)] if first < n_levels else np.zeros((0, model.dim))
    near = np.linalg.norm(ends[:, None, :] - model.attractors_[None], axis=2).min(axis=1) <= tol
    r = (h_star - h_roa) / h_star if h_star > 0 else 0.0
    return RegionOfAttraction(float(r), h_star, h_roa, levels, n_points, ends, int((~near).sum()), int(near.sum()))
