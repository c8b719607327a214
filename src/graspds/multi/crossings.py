"""Boundary crossings of flows (thesis Fig. 3.2): does a flow leave the region it starts in?

A flow from x0 *crosses* when the active class ``argmax_m h_m`` along its Euler path
ever differs from the one at x0, or when it converges to another class's attractor.
A flow that converges nowhere (a spurious attractor, or too slow for the horizon) is
not a crossing: ``converged`` reports it.

The field is discontinuous at a region boundary (the base DS switches there), so an
Euler step from a start a hair's breadth from the boundary can land across it even
when the continuous flow does not cross. ``refine`` re-integrates the starts that
crossed with a ``refine`` times smaller step (same horizon); a crossing counts only
when it persists (``crossed``), the first pass is kept in ``crossed_coarse``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Crossings:
    """Per start: ``start_region`` (n,), ``crossed`` (n,) bool, ``converged`` (n,) bool
    (reached some attractor within tol), ``end_class`` (n,) nearest attractor at the end."""

    start_region: np.ndarray
    crossed: np.ndarray
    converged: np.ndarray
    end_class: np.ndarray
    crossed_coarse: np.ndarray

    @property
    def rate(self) -> float:
        """Fraction of starts whose flow crossed a region boundary."""
        return float(self.crossed.mean())

    @property
    def rate_coarse(self) -> float:
        """Crossing rate of the first pass (before re-integrating with a finer step)."""
        return float(self.crossed_coarse.mean())


def boundary_crossings(model: Any, X0: np.ndarray, dt: float = 0.01, max_steps: int = 1000,
                       tol: float = 1e-2, chunk: int = 2500, refine: int = 4) -> Crossings:
    """Integrate ``model`` from every row of X0 (n, d) and record region changes.

    ``refine``: step divisor of the second pass over the crossing starts (1: none).
    Memory: ``chunk * (max_steps + 1) * d`` floats per batch of paths.
    """
    X0 = np.asarray(X0, dtype=float)
    first = _integrate(model, X0, dt, max_steps, tol, chunk)
    crossed = first[1].copy()
    if refine > 1 and crossed.any():
        again = _integrate(model, X0[crossed], dt / refine, max_steps * refine, tol, max(1, chunk // refine))
        crossed[crossed] = again[1]
    return Crossings(first[0], crossed, first[2], first[3], first[1])


def _integrate(model: Any, X0: np.ndarray, dt: float, max_steps: int, tol: float, chunk: int) -> tuple:
    parts = []
    for s in range(0, X0.shape[0], chunk):
        r = model.rollout_batch(X0[s:s + chunk], dt=dt, max_steps=max_steps, tol=tol, keep_paths=True)
        T, n, d = r.paths.shape
        lab = np.asarray(model.region(r.paths.reshape(-1, d))).reshape(T, n)
        end = np.argmin(np.linalg.norm(r.x_final[:, None, :] - model.attractors_[None], axis=2), axis=1)
        crossed = (lab != lab[0]).any(axis=0) | (r.converged & (end != lab[0]))
        parts.append((lab[0], crossed, r.converged, end))
    return tuple(np.concatenate(p) for p in zip(*parts))
