"""Incremental nearest-neighbour search over a growing tree of states.

A planner inserts one node at a time and queries after every insertion. Rebuilding a
k-d tree per insertion costs O(n log n) each time; here the points live in a k-d tree
that is rebuilt only when a linear buffer of recent points outgrows max(64, sqrt(n))
points: O(sqrt(n)) per query for the buffer plus O(log n) for the tree, and
O(sqrt(n) log n) amortised rebuild cost per insertion.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

MIN_BUFFER = 64
"""Recent points searched linearly before the k-d tree is rebuilt."""


class IncrementalNearest:
    """Nearest neighbours among points added one by one.

    Parameters
    ----------
    dim : int
        Dimension of the points.
    capacity : int, default 1024
        Initial storage (grows by doubling).

    Notes
    -----
    Memory: O(n d) floats for the points plus the k-d tree over the indexed part.
    """

    def __init__(self, dim: int, capacity: int = 1024) -> None:
        self.dim = int(dim)
        self._points = np.empty((max(int(capacity), 1), self.dim))
        self._n = 0
        self._indexed = 0
        self._tree: cKDTree | None = None

    @classmethod
    def from_points(cls, points: np.ndarray) -> IncrementalNearest:
        """An index over ``points`` (n, d) at once (one k-d tree build)."""
        P = np.asarray(points, dtype=float)
        index = cls(P.shape[1], capacity=max(2 * len(P), 1024))
        index._points[: len(P)] = P
        index._n = index._indexed = len(P)
        index._tree = cKDTree(P.copy()) if len(P) else None
        return index

    def __len__(self) -> int:
        return self._n

    @property
    def points(self) -> np.ndarray:
        """The points added so far, shape (n, d) (a view: do not modify)."""
        return self._points[: self._n]

    def add(self, x: np.ndarray) -> int:
        """Add a point (d,); return its index."""
        if self._n == len(self._points):
            grown = np.empty((2 * len(self._points), self.dim))
            grown[: self._n] = self._points[: self._n]
            self._points = grown
        self._points[self._n] = x
        self._n += 1
        if self._n - self._indexed > max(MIN_BUFFER, int(np.sqrt(self._n))):
            self._tree = cKDTree(self._points[: self._n].copy())
            self._indexed = self._n
        return self._n - 1

    def nearest(self, x: np.ndarray) -> tuple[int, float]:
        """Index and distance of the nearest point to ``x`` (d,). Needs one point at least."""
        best_i, best_d = -1, np.inf
        if self._tree is not None:
            best_d, best_i = self._tree.query(x)
        if self._n > self._indexed:
            buf = self._points[self._indexed: self._n]
            d2 = np.einsum("ij,ij->i", buf - x, buf - x)
            j = int(np.argmin(d2))
            dj = float(np.sqrt(d2[j]))
            if dj < best_d:
                best_i, best_d = self._indexed + j, dj
        return int(best_i), float(best_d)

    def k_nearest(self, x: np.ndarray, k: int) -> np.ndarray:
        """Indices of the (up to) k nearest points to ``x``, nearest first."""
        k = min(int(k), self._n)
        idx = np.empty(0, dtype=int)
        dist = np.empty(0)
        if self._tree is not None:
            d, i = self._tree.query(x, k=min(k, self._indexed))
            idx, dist = np.atleast_1d(i), np.atleast_1d(d)
        if self._n > self._indexed:
            buf = self._points[self._indexed: self._n]
            idx = np.concatenate([idx, np.arange(self._indexed, self._n)])
            dist = np.concatenate([dist, np.linalg.norm(buf - x, axis=1)])
        return idx[np.argsort(dist, kind="stable")[:k]]
