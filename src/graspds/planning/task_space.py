"""Task-space maps for hybrid planning: forward kinematics and its Jacobian.

Hybrid planners (thesis Sec. 5.6) search the configuration space q while the energy map
and the goal live in a task space x = f(q) (e.g. the hand position). They take any object
with ``position(q) -> (m,)`` and ``position_jacobian(q) -> (m, n)``; for a simulated arm
the bench wraps :class:`graspds.sim.collision.PlannerRobot` (rows 0-2 of its Jacobian).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .problem import PointGoal, RegionGoal, SegmentGoal


class TaskMap(Protocol):
    def position(self, q: np.ndarray) -> np.ndarray: ...

    def position_jacobian(self, q: np.ndarray) -> np.ndarray: ...


@dataclass(frozen=True)
class TaskSpaceGoal:
    """A goal given in task space, tested on f(q) of configuration-space nodes."""

    goal: PointGoal | RegionGoal | SegmentGoal
    task: TaskMap

    def reached(self, q: np.ndarray) -> bool:
        return self.goal.reached(self.task.position(q))

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        raise TypeError("a task-space goal has no configuration to sample; "
                        "hybrid planners step toward it through the Jacobian")


def pseudo_inverse_step(task: TaskMap, q: np.ndarray, dx: np.ndarray, damping: float = 1e-6) -> np.ndarray:
    """The configuration q + J^+ dx (damped least squares, J = df/dq at q)."""
    J = task.position_jacobian(q)
    return q + J.T @ np.linalg.solve(J @ J.T + damping * np.eye(J.shape[0]), dx)
