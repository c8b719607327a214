"""The loop every tree planner shares: input checks, termination rule, result."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from .problem import PlanningProblem, PointGoal
from .result import PlanResult
from .tree import Tree, steer


class TreePlanner:
    """Base of the tree planners.

    A subclass implements :meth:`_iterate` (one planner iteration, returning the index
    of the node it added or None) and may override :meth:`_setup` and
    :meth:`_on_insert`. The base checks the start and a point goal for collisions,
    runs iterations until a new node reaches the goal, the time limit or the node
    limit, and returns a :class:`PlanResult` (never raises for an infeasible query).
    """

    name = "tree planner"

    def plan(self, problem: PlanningProblem, random_state: Any = None) -> PlanResult:
        """Plan from ``problem.start`` to ``problem.goal``."""
        rng = np.random.default_rng(random_state)
        t0 = time.perf_counter()
        self.problem = problem
        self.rng = rng
        self.tree = Tree(problem.dim)
        self.n_gradient_steps = 0
        if not problem.checker.is_free(problem.start):
            return self._result(False, "start in collision", -1, t0, 0)
        if isinstance(problem.goal, PointGoal) and not problem.checker.is_free(problem.goal.point):
            return self._result(False, "goal in collision", -1, t0, 0)
        self._setup()
        root = self._insert(problem.start, -1)
        if problem.goal.reached(problem.start):
            return self._result(True, "goal reached", root, t0, 0)
        return self._search(t0)

    def _search(self, t0: float) -> PlanResult:
        """Iterate until a new node reaches the goal or a limit is hit (time from ``t0``)."""
        problem = self.problem
        n_iter = 0
        while True:
            if time.perf_counter() - t0 > problem.time_limit:
                return self._result(False, "time limit", -1, t0, n_iter)
            if len(self.tree) >= problem.max_nodes:
                return self._result(False, "node limit", -1, t0, n_iter)
            new = self._iterate()
            n_iter += 1
            if new is not None and problem.goal.reached(self.tree.x(new)):
                return self._result(True, "goal reached", new, t0, n_iter)

    # ------------------------------------------------------------- hooks
    def _setup(self) -> None:
        """Prepare per-query state (called before the root is inserted)."""

    def _on_insert(self, i: int) -> None:
        """Called after node ``i`` was added."""

    def _iterate(self) -> int | None:
        raise NotImplementedError

    # ----------------------------------------------------------- helpers
    def _insert(self, x: np.ndarray, parent: int) -> int:
        i = self.tree.add(x, parent)
        self._on_insert(i)
        return i

    def _sample(self, goal_bias: float) -> np.ndarray:
        """A uniform state, or with probability ``goal_bias`` a goal state."""
        if goal_bias > 0 and self.rng.random() < goal_bias:
            return self.problem.goal.sample(self.rng)
        return self.problem.random_state(self.rng)

    def _extend_from(self, i_near: int, x_rand: np.ndarray) -> np.ndarray | None:
        """The RRT extension of node ``i_near`` toward ``x_rand`` if the motion is free."""
        x_near = self.tree.x(i_near)
        x_new = steer(x_near, x_rand, self.problem.step)
        if np.array_equal(x_new, x_near) or not self.problem.checker.motion_is_free(x_near, x_new):
            return None
        return x_new

    def _result(self, success: bool, reason: str, last: int, t0: float, n_iter: int, n_reused: int = 0) -> PlanResult:
        dim = self.problem.dim
        path = self.tree.path_to(last) if success else np.zeros((0, dim))
        nodes = self.tree.index.points.copy() if len(self.tree) else np.zeros((0, dim))
        return PlanResult(success=success, reason=reason, path=path, nodes=nodes,
                          parents=np.asarray(self.tree.parents, dtype=int),
                          time_s=time.perf_counter() - t0, n_iter=n_iter,
                          n_gradient_steps=self.n_gradient_steps, n_reused=n_reused)
