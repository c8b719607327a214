"""Energy-RRT, thesis Algorithms 5.1 and 5.2.

The tree keeps a priority queue of its nodes keyed by alpha_i = -h(x_i) (h: the energy
map). Each iteration takes the best node and tries one step of length ``step`` down the
energy gradient (ERRTGRADSTEP); the step is taken when it lowers the energy (a step that
raises it marks a local minimum), the motion is free, and it lands at least
``spacing * step`` from every node (line 28: gradient steps do not re-explore; the
garbled inequality of the text version is read as the sentence around it says). When
the step fails, the node's priority is lowered by the N-th-root rule
alpha <- alpha (h(x_start) / h(x_fail))^(1/N), N the state dimension (DECREASEPRIORITY:
after N failures a node ranks like the start), and one RRT extension is made toward the
best of N uniform samples, ranked by the energy of their nearest tree node
(BIASEDEXPLORE). Energies are used as h <= -1e-12 in the root rule (h may touch 0 far
from the demonstrations).

Incremental replanning (thesis Sec. 6.2.3, future work there): :meth:`ERRT.replan`
takes a changed problem (an obstacle or the goal moved, same start) and keeps the part
of the last tree that is still valid: every edge is re-checked in the new world, a
node stays when its edge from its parent is free and its parent stays (the component
of the root), and the kept nodes keep their energies and gradients (the energy map is
not re-evaluated) and their priorities, except the nodes that lost a child, whose
priority returns to -h so the search resumes at the cut. A kept node in the new goal
ends the query at once; otherwise the search continues from the kept tree.
"""

from __future__ import annotations

import dataclasses
import heapq
import time
from typing import Any, Protocol

import numpy as np

from ..errors import ParameterError
from .base import TreePlanner
from .problem import PlanningProblem, PointGoal
from .result import PlanResult
from .tree import Tree

ENERGY_CEILING = -1e-12
"""Energies above this are treated as this value in the N-th-root rule (h must be < 0)."""


class Energy(Protocol):
    """An energy map: one state in, (h, grad h) out."""

    def value_and_gradient(self, x: np.ndarray) -> tuple[float, np.ndarray]: ...


class EnergyPriorityQueue:
    """Max-priority queue of node indices with priority updates (lazy deletion)."""

    def __init__(self) -> None:
        self._heap: list[tuple[float, int, int]] = []
        self._version: list[int] = []
        self.priority: list[float] = []

    def push(self, i: int, priority: float) -> None:
        if i == len(self.priority):
            self.priority.append(priority)
            self._version.append(0)
        else:
            self.priority[i] = priority
            self._version[i] += 1
        heapq.heappush(self._heap, (-priority, i, self._version[i]))

    def front(self) -> int:
        """The node with the highest current priority."""
        while True:
            neg, i, version = self._heap[0]
            if version == self._version[i]:
                return i
            heapq.heappop(self._heap)


class ERRT(TreePlanner):
    """Energy-RRT (Algorithms 5.1-5.2) on an energy map.

    Parameters
    ----------
    energy : Energy
        E.g. a fitted :class:`graspds.energy.EnergyMap`.
    spacing : float, default 0.5
        A gradient step is refused when it lands closer than ``spacing * step`` to a node.
    n_explore : int or None
        Samples per BIASEDEXPLORE; None: the state dimension (the thesis' rule).
    """

    name = "eRRT"

    def __init__(self, energy: Energy, spacing: float = 0.5, n_explore: int | None = None) -> None:
        if not 0 <= spacing < 1:
            raise ParameterError(f"spacing must be in [0, 1), got {spacing}")
        if n_explore is not None and n_explore < 1:
            raise ParameterError(f"n_explore must be >= 1 or None, got {n_explore}")
        self.energy = energy
        self.spacing = spacing
        self.n_explore = n_explore

    def replan(self, problem: PlanningProblem, random_state: Any = None) -> PlanResult:
        """Plan again in a changed world or toward a changed goal, reusing the last tree.

        Parameters
        ----------
        problem : PlanningProblem
            The new query: same start (and state space) as the last :meth:`plan` or
            ``replan`` of this planner; checker, goal and limits may differ.
        random_state : None, int or numpy.random.Generator

        Returns
        -------
        PlanResult
            ``n_reused`` counts the nodes kept; ``time_s`` includes re-checking the
            old tree's edges.

        Raises
        ------
        ParameterError
            No previous query on this planner, or a different start.
        """
        t0 = time.perf_counter()
        if not hasattr(self, "queue"):
            raise ParameterError(f"{self.name}.replan needs a previous query: call plan(problem) first")
        if problem.dim != self.problem.dim or not np.array_equal(problem.start, self.problem.start):
            raise ParameterError(f"{self.name}.replan keeps the tree rooted at the old start: the new problem's "
                                 "start must equal it (plan afresh for a new start)")
        self.rng = np.random.default_rng(random_state)
        self.problem = problem
        self.n_gradient_steps = 0
        self._validate_problem()
        if not problem.checker.is_free(problem.start):
            return self._result(False, "start in collision", -1, t0, 0)
        if isinstance(problem.goal, PointGoal) and not problem.checker.is_free(problem.goal.point):
            return self._result(False, "goal in collision", -1, t0, 0)
        kept = self._prune()
        n_reused = len(kept)
        in_goal = [i for i in range(n_reused) if problem.goal.reached(self.tree.x(i))]
        if in_goal:
            best = min(in_goal, key=lambda i: self.h[i])
            return self._result(True, "goal reached", best, t0, 0, n_reused)
        return dataclasses.replace(self._search(t0), n_reused=n_reused)

    def _validate_problem(self) -> None:
        """Check the problem fits this planner (called by plan's setup and by replan)."""

    def _prune(self) -> np.ndarray:
        """Keep the root's component of still-free edges; rebuild tree, energies, queue.

        Returns the old indices of the kept nodes (new index = position in it).
        """
        check = self.problem.checker.motion_is_free
        parents = self.tree.parents
        n = len(parents)
        keep = np.zeros(n, dtype=bool)
        keep[0] = True
        lost_child = np.zeros(n, dtype=bool)
        for i in range(1, n):
            p = parents[i]
            if keep[p]:
                keep[i] = check(self.tree.x(p), self.tree.x(i))
                lost_child[p] |= not keep[i]
        kept = np.flatnonzero(keep)
        new_index = np.full(n, -1)
        new_index[kept] = np.arange(len(kept))
        old_priority = self.queue.priority
        self.tree = Tree.from_nodes(self.tree.index.points[kept],
                                    [-1 if parents[i] < 0 else int(new_index[parents[i]]) for i in kept])
        self.h = [self.h[i] for i in kept]
        self.grad = [self.grad[i] for i in kept]
        self.queue = EnergyPriorityQueue()
        for j, i in enumerate(kept):
            self.queue.push(j, -self.h[j] if lost_child[i] else old_priority[i])
        self._prune_task_points(kept)
        return kept

    def _prune_task_points(self, kept: np.ndarray) -> None:
        """Keep the task points of the kept nodes (eRRT: they are the states)."""

    def _setup(self) -> None:
        self._validate_problem()
        self.queue = EnergyPriorityQueue()
        self.h: list[float] = []
        self.grad: list[np.ndarray] = []
        x0 = self._task_of(self.problem.start)
        self.N = len(x0)
        self.h_start = min(float(self.energy.value_and_gradient(x0)[0]), ENERGY_CEILING)

    # The energy lives on task points; for eRRT a node's task point is its state.
    def _task_of(self, state: np.ndarray) -> np.ndarray:
        return state

    def _task_point(self, i: int) -> np.ndarray:
        return self.tree.x(i)

    def _task_clearance(self, x: np.ndarray) -> float:
        """Distance from task point ``x`` to the nearest node's task point."""
        return self.tree.nearest(x)[1]

    def _state_for_step(self, best: int, x_grad: np.ndarray) -> np.ndarray | None:
        """The new node's state for a gradient step to task point ``x_grad``."""
        x_best = self.tree.x(best)
        return x_grad if self.problem.checker.motion_is_free(x_best, x_grad) else None

    def _on_insert(self, i: int) -> None:
        h, g = self.energy.value_and_gradient(self._task_point(i))
        self.h.append(float(h))
        self.grad.append(np.array(g, dtype=float))
        self.queue.push(i, -float(h))

    def _gradient_step(self, best: int) -> np.ndarray | None:
        """ERRTGRADSTEP: the new state one task step down the gradient, or None."""
        g = self.grad[best]
        norm = float(np.linalg.norm(g))
        if norm == 0.0:
            return None
        x_grad = self._task_point(best) - g * (self.task_step / norm)
        h_grad = float(self.energy.value_and_gradient(x_grad)[0])
        if not h_grad < self.h[best]:
            return None  # a local minimum along the gradient
        if self._task_clearance(x_grad) < self.spacing * self.task_step:
            return None
        return self._state_for_step(best, x_grad)

    def _decrease_priority(self, i: int) -> None:
        ratio = self.h_start / min(self.h[i], ENERGY_CEILING)
        self.queue.push(i, self.queue.priority[i] * ratio ** (1.0 / self.N))

    def _biased_explore(self) -> tuple[np.ndarray, int]:
        """BIASEDEXPLORE: the best of n uniform samples by the energy of their nearest node."""
        best_x, best_near, best_h = None, -1, np.inf
        for _ in range(self.n_explore or self.problem.dim):
            x = self.problem.random_state(self.rng)
            i_near, _ = self.tree.nearest(x)
            if self.h[i_near] < best_h:
                best_x, best_near, best_h = x, i_near, self.h[i_near]
        return best_x, best_near

    @property
    def task_step(self) -> float:
        return self.problem.step

    def _iterate(self) -> int | None:
        best = self.queue.front()
        state = self._gradient_step(best)
        if state is not None:
            self.n_gradient_steps += 1
            return self._insert(state, best)
        self._decrease_priority(best)
        x_rand, i_near = self._biased_explore()
        x_new = self._extend_from(i_near, x_rand)
        return None if x_new is None else self._insert(x_new, i_near)
