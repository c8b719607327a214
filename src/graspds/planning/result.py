"""What a planner returns."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

REASONS = ("goal reached", "time limit", "node limit", "start in collision", "goal in collision")


@dataclass(frozen=True)
class PlanResult:
    """Outcome of one planning query.

    Attributes
    ----------
    success : bool
    reason : str
        One of :data:`REASONS`.
    path : ndarray (k, d)
        Start to goal; empty (0, d) when ``success`` is False (no partial paths).
    nodes : ndarray (n, d)
        Every tree node, for plots; ``parents`` (n,) their parent indices (-1: root).
    time_s : float
        Wall time of the query (s).
    n_iter : int
        Planner iterations.
    n_gradient_steps : int
        Nodes added by a gradient step in this query (eRRT, GRRT; 0 for the others).
    n_reused : int
        Nodes kept from the previous query's tree (``replan``; 0 for a fresh plan).
    """

    success: bool
    reason: str
    path: np.ndarray
    nodes: np.ndarray
    parents: np.ndarray
    time_s: float
    n_iter: int
    n_gradient_steps: int = 0
    n_reused: int = 0

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)
