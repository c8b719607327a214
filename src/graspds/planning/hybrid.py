"""Hybrid planners: configuration-space trees guided in task space (thesis Sec. 5.6).

* :class:`HybridERRT`, Algorithm 5.3: nodes hold (q, x = f(q)); the best node (lowest
  energy of x) takes an eRRT gradient step in task space, mapped to q by the Jacobian
  pseudo-inverse (q_grad = q_best + J^+ (x_grad - x_best)), kept when the motion in q
  is free and the energy of f(q_grad) is lower (the node stores the true f(q_grad), not
  x_grad); when it fails, the node's priority falls by the N-th-root rule (N = task
  dimension) and one RRT extension in q is made toward the best of n_q uniform
  configurations, ranked by the energy of their nearest node's x.
* :class:`ERRTOA`, "eRRT-OA" (Fig. 5.9): hybrid eRRT whose task-space gradient steps
  go through an obstacle-avoidance controller in joint space (the one TSRRT uses)
  instead of the bare pseudo-inverse.
* :class:`JPlusRRT`, J+RRT (Vahrenkamp et al. 2009): an RRT in q; with probability
  ``p_goal`` the node whose x is nearest the goal takes a Jacobian pseudo-inverse step of
  task length ``task_step`` toward the goal point.
* :class:`TSRRT`, task-space RRT (Shkolnik & Tedrake 2009; Behnisch et al. 2010, as
  thesis Sec. 5.7.2 describes it): the tree grows in task space, each extension a task
  step of length ``task_step`` from the node whose x is nearest a task-space sample (the
  goal with probability ``goal_bias``), mapped to joint space by the obstacle-avoidance
  controller.

All take a :class:`PlanningProblem` in configuration space whose goal is a
:class:`TaskSpaceGoal`.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from .avoidance import NullSpaceAvoidance
from .base import TreePlanner
from .errt import ERRT, Energy
from .nearest import IncrementalNearest
from .problem import PointGoal
from .rrt import GOAL_BIAS
from .task_space import TaskMap, TaskSpaceGoal, pseudo_inverse_step
from .tree import steer


def _task_goal(problem) -> TaskSpaceGoal:
    if not isinstance(problem.goal, TaskSpaceGoal):
        raise ParameterError("hybrid planners need a TaskSpaceGoal (the goal in task space)")
    return problem.goal


class HybridERRT(ERRT):
    """Hybrid Energy-RRT, Algorithm 5.3: eRRT whose nodes are configurations q and whose
    energy, gradient steps and spacing rule live on their task points x = f(q).

    Parameters
    ----------
    energy : Energy
        Energy map over the task space.
    task : TaskMap
        Forward kinematics and Jacobian.
    task_step : float
        Length of a gradient step in task space (task units); ``problem.step`` is the
        configuration-space extension length.
    spacing : float
        Gradient steps landing closer than ``spacing * task_step`` to a node's x fail.
    n_explore : int or None
        Configurations per biased exploration (None: the configuration dimension).
    """

    name = "hybrid eRRT"

    def __init__(self, energy: Energy, task: TaskMap, task_step: float, spacing: float = 0.5,
                 n_explore: int | None = None) -> None:
        super().__init__(energy, spacing=spacing, n_explore=n_explore)
        if not task_step > 0:
            raise ParameterError(f"task_step must be > 0, got {task_step}")
        self.task = task
        self._task_step = task_step

    @property
    def task_step(self) -> float:
        return self._task_step

    def _validate_problem(self) -> None:
        _task_goal(self.problem)

    def _setup(self) -> None:
        self.xs = IncrementalNearest(len(self.task.position(self.problem.start)))
        super()._setup()

    def _prune_task_points(self, kept: np.ndarray) -> None:
        self.xs = IncrementalNearest.from_points(self.xs.points[kept])

    def _task_of(self, state: np.ndarray) -> np.ndarray:
        return self.task.position(state)

    def _on_insert(self, i: int) -> None:
        self.xs.add(self.task.position(self.tree.x(i)))
        super()._on_insert(i)

    def _task_point(self, i: int) -> np.ndarray:
        return self.xs.points[i]

    def _task_clearance(self, x: np.ndarray) -> float:
        return self.xs.nearest(x)[1]

    def _state_for_step(self, best: int, x_grad: np.ndarray) -> np.ndarray | None:
        """q_grad = q_best + J^+ (x_grad - x_best), kept if f(q_grad) still lowers h and
        the joint-space motion is free."""
        q_best = self.tree.x(best)
        q_grad = pseudo_inverse_step(self.task, q_best, x_grad - self.xs.points[best])
        if not float(self.energy.value_and_gradient(self.task.position(q_grad))[0]) < self.h[best]:
            return None
        if not self.problem.checker.motion_is_free(q_best, q_grad):
            return None
        return q_grad


class ERRTOA(HybridERRT):
    """eRRT-OA (thesis Fig. 5.9): hybrid eRRT whose gradient steps are mapped to joint
    space by an obstacle-avoidance controller.

    Parameters
    ----------
    energy, task, task_step, spacing, n_explore
        As :class:`HybridERRT`.
    avoidance : NullSpaceAvoidance
        The controller that turns the task step x_grad - x_best at q_best into a free
        joint step (the same object TSRRT uses).
    """

    name = "eRRT-OA"

    def __init__(self, energy: Energy, task: TaskMap, task_step: float, avoidance: NullSpaceAvoidance,
                 spacing: float = 0.5, n_explore: int | None = None) -> None:
        super().__init__(energy, task, task_step, spacing=spacing, n_explore=n_explore)
        self.avoidance = avoidance

    def _state_for_step(self, best: int, x_grad: np.ndarray) -> np.ndarray | None:
        """The controller's free joint step toward x_grad, kept if f(q) lowers h."""
        q = self.avoidance.step(self.task, self.problem.checker, self.tree.x(best), x_grad - self.xs.points[best])
        if q is None or not float(self.energy.value_and_gradient(self.task.position(q))[0]) < self.h[best]:
            return None
        return q


class TSRRT(TreePlanner):
    """Task-space RRT with an obstacle-avoidance controller in joint space.

    Parameters
    ----------
    task : TaskMap
    task_step : float
        Task-space extension length (task units).
    avoidance : NullSpaceAvoidance
        Maps each task step to a free joint step (or refuses it).
    task_lower, task_upper : array_like (m,)
        Bounds of the task-space samples.
    goal_bias : float
        Probability of sampling the goal (a point of the task-space goal).
    """

    name = "TSRRT"

    def __init__(self, task: TaskMap, task_step: float, avoidance: NullSpaceAvoidance, task_lower, task_upper,
                 goal_bias: float = GOAL_BIAS) -> None:
        if not task_step > 0:
            raise ParameterError(f"task_step must be > 0, got {task_step}")
        if not 0 <= goal_bias < 1:
            raise ParameterError(f"goal_bias must be in [0, 1), got {goal_bias}")
        lo, hi = np.asarray(task_lower, dtype=float), np.asarray(task_upper, dtype=float)
        if lo.ndim != 1 or lo.shape != hi.shape or not np.all(hi > lo):
            raise ParameterError("task_lower and task_upper must be vectors of one length with upper > lower")
        self.task = task
        self.task_step = task_step
        self.avoidance = avoidance
        self.task_lower, self.task_upper = lo, hi
        self.goal_bias = goal_bias

    def _setup(self) -> None:
        self.goal = _task_goal(self.problem).goal
        self.xs = IncrementalNearest(len(self.task_lower))

    def _on_insert(self, i: int) -> None:
        self.xs.add(self.task.position(self.tree.x(i)))

    def _iterate(self) -> int | None:
        if self.goal_bias > 0 and self.rng.random() < self.goal_bias:
            x_rand = self.goal.sample(self.rng)
        else:
            x_rand = self.rng.uniform(self.task_lower, self.task_upper)
        i_near, dist = self.xs.nearest(x_rand)
        if dist == 0.0:
            return None
        x_near = self.xs.points[i_near]
        q = self.avoidance.step(self.task, self.problem.checker, self.tree.x(i_near),
                                steer(x_near, x_rand, self.task_step) - x_near)
        return None if q is None else self._insert(q, i_near)


class JPlusRRT(TreePlanner):
    """J+RRT (Vahrenkamp et al. 2009): configuration-space RRT with Jacobian goal steps.

    Parameters
    ----------
    task : TaskMap
    task_step : float
        Task-space length of a goal step.
    p_goal : float
        Probability of a goal step per iteration (the thesis runs 0.4 and 0.8).
    """

    name = "J+RRT"

    def __init__(self, task: TaskMap, task_step: float, p_goal: float = 0.4) -> None:
        if not 0 < p_goal < 1:
            raise ParameterError(f"p_goal must be in (0, 1), got {p_goal}")
        if not task_step > 0:
            raise ParameterError(f"task_step must be > 0, got {task_step}")
        self.task = task
        self.task_step = task_step
        self.p_goal = p_goal

    def _setup(self) -> None:
        goal = _task_goal(self.problem).goal
        if not isinstance(goal, PointGoal):
            raise ParameterError("J+RRT steps toward a goal point: give a PointGoal in task space")
        self.goal_point = np.asarray(goal.point, dtype=float)
        self.xs = IncrementalNearest(len(self.goal_point))

    def _on_insert(self, i: int) -> None:
        self.xs.add(self.task.position(self.tree.x(i)))

    def _iterate(self) -> int | None:
        if self.rng.random() < self.p_goal:
            i, dist = self.xs.nearest(self.goal_point)
            if dist == 0.0:
                return None
            x = self.xs.points[i]
            dx = (self.goal_point - x) * min(1.0, self.task_step / dist)
            q = self.tree.x(i)
            q_new = pseudo_inverse_step(self.task, q, dx)
            if self.problem.checker.motion_is_free(q, q_new):
                return self._insert(q_new, i)
            return None
        q_rand = self.problem.random_state(self.rng)
        i_near, _ = self.tree.nearest(q_rand)
        q_new = self._extend_from(i_near, q_rand)
        return None if q_new is None else self._insert(q_new, i_near)
