"""Boundary crossings of flows (thesis Fig. 3.2): does a flow leave the region it starts in?

A flow from x0 *crosses* when the active class ``argmax_m h_m`` along its Euler path
ever differs from the one at x0, or when it ends at another class's attractor.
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

    @property
    def rate(self) -> float:
        """Fraction of starts whose flow crossed a region boundary."""
        return float(self.crossed.mean())


def boundary_crossings(model: Any, X0: np.ndarray, dt: float = 0.01, max_steps: int = 1000,
                       tol: float = 1e-2, chunk: int = 2500) -> Crossings:
    """Integrate ``model`` from every row of X0 (n, d) and record region changes.

    Memory: ``chunk * (max_steps + 1) * d`` floats per batch of paths.
    """
    X0 = np.asarray(X0, dtype=float)
    parts = []
    for s in range(0, X0.shape[0], chunk):
        r = model.rollout_batch(X0[s:s + chunk], dt=dt, max_steps=max_steps, tol=tol, keep_paths=True)
        T, n, d = r.paths.shape
        lab = np.asarray(model.region(r.paths.reshape(-1, d))).reshape(T, n)
        end = np.argmin(np.linalg.norm(r.x_final[:, None, :] - model.attractors_[None], axis=2), axis=1)
        crossed = (lab != lab[0]).any(axis=0) | (end != lab[0])
        parts.append((lab[0], crossed, r.converged, end))
    return Crossings(*(np.concatenate(p) for p in zip(*parts)))
