"""Sampling-based planners on energy and cost maps (thesis Ch. 5).

Public API::

    from graspds.planning import (PlanningProblem, PointGoal, RegionGoal, SegmentGoal, BoxWorld,
                                  ERRT, RRT, HRRT, TRRT, GRRT, PlanResult,
                                  HybridERRT, ERRTOA, TSRRT, JPlusRRT, NullSpaceAvoidance,
                                  TaskSpaceGoal, PlanarBody)

    problem = PlanningProblem(start, PointGoal(x_star, tol=0.03), lower, upper,
                              BoxWorld(lower, upper), step=0.02, time_limit=10.0)
    planner = ERRT(energy_map)
    result = planner.plan(problem, random_state=0)
    result.success, result.reason, result.path, result.n_nodes, result.time_s
    again = planner.replan(moved_problem)   # ERRT family: reuse the still-valid tree

Every planner shares the validity checker, the goal test (on every new node) and the
time and node limits of the problem; an infeasible query returns ``success=False`` with
its reason. Planners take the robot/validity protocol objects of DESIGN.md and never
import :mod:`graspds.sim`.
"""

from .avoidance import NullSpaceAvoidance
from .base import TreePlanner
from .cost_planners import GRRT, HRRT, TRRT
from .errt import ERRT, EnergyPriorityQueue
from .hybrid import ERRTOA, TSRRT, HybridERRT, JPlusRRT
from .nearest import IncrementalNearest
from .planar_body import PlanarBody
from .problem import BoxWorld, PlanningProblem, PointGoal, RegionGoal, SegmentGoal, ValidityChecker
from .result import PlanResult
from .rrt import RRT
from .task_space import TaskMap, TaskSpaceGoal, pseudo_inverse_step
from .tree import Tree, steer

__all__ = [
    "BoxWorld", "ERRT", "ERRTOA", "EnergyPriorityQueue", "GRRT", "HRRT", "HybridERRT", "IncrementalNearest",
    "JPlusRRT", "NullSpaceAvoidance", "PlanResult", "PlanarBody", "PlanningProblem", "PointGoal", "RRT",
    "RegionGoal", "SegmentGoal", "TRRT", "TSRRT",
    "TaskMap", "TaskSpaceGoal", "Tree", "TreePlanner", "ValidityChecker", "pseudo_inverse_step", "steer",
]
