"""Plain RRT (Kuffner & LaValle 2000) with goal-biased sampling: the cost-agnostic
baseline of thesis Sec. 5.7.1."""

from __future__ import annotations

from ..errors import ParameterError
from .base import TreePlanner

GOAL_BIAS = 0.05
"""Probability of sampling the goal, for every baseline that samples (RRT, T-RRT, GRRT)."""


class RRT(TreePlanner):
    """RRT: extend the nearest node toward a uniform (or, with ``goal_bias``, goal) sample."""

    name = "RRT"

    def __init__(self, goal_bias: float = GOAL_BIAS) -> None:
        if not 0 <= goal_bias < 1:
            raise ParameterError(f"goal_bias must be in [0, 1), got {goal_bias}")
        self.goal_bias = goal_bias

    def _iterate(self) -> int | None:
        x_rand = self._sample(self.goal_bias)
        i_near, _ = self.tree.nearest(x_rand)
        x_new = self._extend_from(i_near, x_rand)
        return None if x_new is None else self._insert(x_new, i_near)
