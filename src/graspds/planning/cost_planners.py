"""Cost-map planners of thesis Sec. 5.3: hRRT, T-RRT and GRRT.

* hRRT (Urmson & Simmons 2003), as the thesis describes it: for each uniform sample, of
  its k nearest nodes the one of lowest cost is extended toward it.
* T-RRT (Jaillet et al. 2010): an RRT extension x_near -> x_new passes the transition
  test when the cost falls, or else with probability exp(-(dc / d) / (K T)) (dc the
  cost rise, d the step length, K the mean of the start and goal costs); an accepted
  climb cools the search (T /= 2^(dc / (0.1 c_range)), c_range at least K while the
  tree spans a narrower range), and after ``n_fail_max``
  consecutive refusals it heats up (T *= 2).
* GRRT (Berenson et al. 2011): T-RRT, and when an extension fails the transition
  test, one step from x_near down the cost gradient is tried instead (kept when it
  lowers the cost and the motion is free). ``n_fail_max`` is its temperature parameter
  (GRRT1, GRRT30 in Fig. 5.5).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from ..errors import ParameterError
from .base import TreePlanner
from .rrt import GOAL_BIAS

INITIAL_TEMPERATURE = 1e-6
"""T-RRT's starting temperature (Jaillet et al. 2010 start near zero: downhill only)."""


class CostMap(Protocol):
    def cost(self, x: np.ndarray) -> float: ...

    def gradient(self, x: np.ndarray) -> np.ndarray: ...


class HRRT(TreePlanner):
    """hRRT: extend the lowest-cost of the k nearest nodes of each sample."""

    name = "hRRT"

    def __init__(self, cost_map: CostMap, k: int = 10) -> None:
        if k < 1:
            raise ParameterError(f"k must be >= 1, got {k}")
        self.cost_map = cost_map
        self.k = k

    def _setup(self) -> None:
        self.c: list[float] = []

    def _on_insert(self, i: int) -> None:
        self.c.append(float(self.cost_map.cost(self.tree.x(i))))

    def _iterate(self) -> int | None:
        x_rand = self.problem.random_state(self.rng)
        near = self.tree.index.k_nearest(x_rand, self.k)
        i_best = int(near[np.argmin([self.c[j] for j in near])])
        x_new = self._extend_from(i_best, x_rand)
        return None if x_new is None else self._insert(x_new, i_best)


class TRRT(TreePlanner):
    """Transition-based RRT (Jaillet et al. 2010) on a cost map."""

    name = "T-RRT"

    def __init__(self, cost_map: CostMap, n_fail_max: int = 10, goal_bias: float = GOAL_BIAS,
                 temperature_rate: float = 2.0) -> None:
        if n_fail_max < 0:
            raise ParameterError(f"n_fail_max must be >= 0, got {n_fail_max}")
        if temperature_rate <= 1:
            raise ParameterError(f"temperature_rate must be > 1, got {temperature_rate}")
        self.cost_map = cost_map
        self.n_fail_max = n_fail_max
        self.goal_bias = goal_bias
        self.temperature_rate = temperature_rate

    def _setup(self) -> None:
        self.c: list[float] = []
        self.T = INITIAL_TEMPERATURE
        self.n_fail = 0
        c_start = float(self.cost_map.cost(self.problem.start))
        c_goal = float(self.cost_map.cost(self.problem.goal.sample(self.rng)))
        self.K = max(0.5 * (c_start + c_goal), 1e-9)
        self.c_min = self.c_max = c_start

    def _on_insert(self, i: int) -> None:
        c = float(self.cost_map.cost(self.tree.x(i)))
        self.c.append(c)
        self.c_min, self.c_max = min(self.c_min, c), max(self.c_max, c)

    def _transition_test(self, c_near: float, c_new: float, dist: float) -> bool:
        if c_new <= c_near:
            return True
        rise = c_new - c_near
        if self.rng.random() < np.exp(-(rise / dist) / (self.K * self.T)):
            self.T /= 2.0 ** min(rise / (0.1 * max(self.c_max - self.c_min, self.K)), 60.0)
            self.n_fail = 0
            return True
        if self.n_fail > self.n_fail_max:
            self.T *= self.temperature_rate
            self.n_fail = 0
        else:
            self.n_fail += 1
        return False

    def _refused(self, i_near: int) -> int | None:
        """What to do when the transition test refuses an extension from ``i_near``."""
        return None

    def _iterate(self) -> int | None:
        x_rand = self._sample(self.goal_bias)
        i_near, _ = self.tree.nearest(x_rand)
        x_new = self._extend_from(i_near, x_rand)
        if x_new is None:
            return None
        c_new = float(self.cost_map.cost(x_new))
        dist = float(np.linalg.norm(x_new - self.tree.x(i_near)))
        if self._transition_test(self.c[i_near], c_new, dist):
            return self._insert(x_new, i_near)
        return self._refused(i_near)


class GRRT(TRRT):
    """Gradient-RRT (Berenson et al. 2011): T-RRT plus a cost-gradient step on refusal."""

    name = "GRRT"

    def _refused(self, i_near: int) -> int | None:
        x_near = self.tree.x(i_near)
        g = np.asarray(self.cost_map.gradient(x_near), dtype=float)
        norm = float(np.linalg.norm(g))
        if norm == 0.0:
            return None
        x_grad = x_near - g * (self.problem.step / norm)
        if not float(self.cost_map.cost(x_grad)) < self.c[i_near]:
            return None
        if not self.problem.checker.motion_is_free(x_near, x_grad):
            return None
        self.n_gradient_steps += 1
        return self._insert(x_grad, i_near)
