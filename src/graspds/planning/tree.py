"""The search tree every planner grows, and the shared RRT extension step."""

from __future__ import annotations

import numpy as np

from .nearest import IncrementalNearest


def steer(x_from: np.ndarray, x_to: np.ndarray, step: float) -> np.ndarray:
    """The state ``step`` from ``x_from`` toward ``x_to`` (``x_to`` itself when closer)."""
    delta = x_to - x_from
    dist = float(np.linalg.norm(delta))
    if dist <= step:
        return np.array(x_to, dtype=float)
    return x_from + delta * (step / dist)


class Tree:
    """Nodes (states), their parents, and a nearest-neighbour index.

    Parameters
    ----------
    dim : int
        State dimension.
    """

    def __init__(self, dim: int) -> None:
        self.index = IncrementalNearest(dim)
        self.parents: list[int] = []

    @classmethod
    def from_nodes(cls, points: np.ndarray, parents: list[int]) -> Tree:
        """A tree over ``points`` (n, d) with ``parents`` (n,) (each before its children)."""
        tree = cls(np.asarray(points).shape[1])
        tree.index = IncrementalNearest.from_points(points)
        tree.parents = [int(p) for p in parents]
        return tree

    def __len__(self) -> int:
        return len(self.parents)

    def add(self, x: np.ndarray, parent: int) -> int:
        """Insert ``x`` (d,) as a child of node ``parent`` (-1 for the root); its index."""
        self.parents.append(int(parent))
        return self.index.add(x)

    def x(self, i: int) -> np.ndarray:
        """State of node ``i`` (d,) (a view)."""
        return self.index.points[i]

    def nearest(self, x: np.ndarray) -> tuple[int, float]:
        return self.index.nearest(x)

    def path_to(self, i: int) -> np.ndarray:
        """States from the root to node ``i``, shape (k, d)."""
        chain = []
        while i >= 0:
            chain.append(i)
            i = self.parents[i]
        return self.index.points[chain[::-1]].copy()
