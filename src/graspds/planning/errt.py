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
"""

from __future__ import annotations

import heapq
from typing import Protocol

import numpy as np

from ..errors import ParameterError
from .base import TreePlanner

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

    def _setup(self) -> None:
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
