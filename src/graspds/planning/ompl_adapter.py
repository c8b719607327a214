"""OMPL's planners on a :class:`PlanningProblem` (the ``planning`` extra, ompl 2.0.1).

The real-library anchor of the planner comparison: OMPL's RRT, RRTConnect, RRT* and
BIT* run on the same bounds, the same validity checker (called per state at the
checker's ``resolution``, as a fraction of the space's extent), the same point goal
and tolerance, the same extension range and time limit.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..errors import ParameterError
from .problem import PlanningProblem, PointGoal
from .result import PlanResult

OMPL_PLANNERS = ("RRT", "RRTConnect", "RRTstar", "BITstar")
_seeded: list[int] = []


def _import_ompl():
    try:
        from ompl import base, geometric, util
    except ImportError as exc:  # pragma: no cover - depends on the extra
        raise ImportError("OMPL planners need the planning extra: pip install 'graspds[planning]'") from exc
    return base, geometric, util


class OMPLPlanner:
    """One of OMPL's geometric planners behind the graspds planner interface.

    Parameters
    ----------
    planner : {"RRT", "RRTConnect", "RRTstar", "BITstar"}

    Notes
    -----
    OMPL's random generator is global to the process and can be seeded only before its
    first use: the first ``plan`` call seeds it from ``random_state``; later calls
    continue its stream, so a single OMPL run is reproducible only in a fresh process.
    """

    def __init__(self, planner: str = "RRTConnect") -> None:
        if planner not in OMPL_PLANNERS:
            raise ParameterError(f"planner must be one of {OMPL_PLANNERS}, got {planner!r}")
        self.planner = planner
        self.name = f"OMPL-{planner}"

    def plan(self, problem: PlanningProblem, random_state: Any = None) -> PlanResult:
        if not isinstance(problem.goal, PointGoal):
            raise ParameterError("the OMPL adapter supports point goals only")
        ob, og, ou = _import_ompl()
        ou.setLogLevel(ou.LogLevel.LOG_WARN)
        if not _seeded:  # OMPL's RNG is process-global and takes a seed only before first use
            _seeded.append(int(np.random.default_rng(random_state).integers(1, 2**31 - 1)))
            ou.RNG.setSeed(_seeded[0])
        d = problem.dim
        empty = np.zeros((0, d))
        t0 = time.perf_counter()
        if not problem.checker.is_free(problem.start):
            return PlanResult(False, "start in collision", empty, empty, np.zeros(0, int), 0.0, 0)
        if not problem.checker.is_free(problem.goal.point):
            return PlanResult(False, "goal in collision", empty, empty, np.zeros(0, int), 0.0, 0)
        space = ob.RealVectorStateSpace(d)
        bounds = ob.RealVectorBounds(d)
        for k in range(d):
            bounds.setLow(k, float(problem.lower[k]))
            bounds.setHigh(k, float(problem.upper[k]))
        space.setBounds(bounds)
        ss = og.SimpleSetup(space)
        checker = problem.checker

        def valid(state) -> bool:
            return bool(checker.is_free(np.array([state[k] for k in range(d)])))

        ss.setStateValidityChecker(valid)
        resolution = getattr(checker, "resolution", problem.step / 4)
        ss.getSpaceInformation().setStateValidityCheckingResolution(
            float(resolution / space.getMaximumExtent()))
        start, goal = space.allocState(), space.allocState()
        for k in range(d):
            start[k] = float(problem.start[k])
            goal[k] = float(problem.goal.point[k])
        ss.setStartAndGoalStates(start, goal, float(problem.goal.tol))
        planner = getattr(og, self.planner)(ss.getSpaceInformation())
        if hasattr(planner, "setRange"):
            planner.setRange(float(problem.step))
        ss.setPlanner(planner)
        status = ss.solve(float(problem.time_limit))
        elapsed = time.perf_counter() - t0
        data = ob.PlannerData(ss.getSpaceInformation())
        ss.getPlannerData(data)
        n = data.numVertices()
        nodes = np.array([[data.getVertex(i).getState()[k] for k in range(d)] for i in range(n)]).reshape(n, d)
        success = bool(status) and ss.haveExactSolutionPath()
        if not success:
            return PlanResult(False, "time limit", empty, nodes, np.full(n, -1), elapsed, 0)
        path = ss.getSolutionPath()
        states = np.array([[path.getState(i)[k] for k in range(d)] for i in range(path.getStateCount())])
        return PlanResult(True, "goal reached", states, nodes, np.full(n, -1), elapsed, 0)
