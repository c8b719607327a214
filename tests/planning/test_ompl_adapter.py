import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.planning import BoxWorld, PlanningProblem, PointGoal, RegionGoal

pytest.importorskip("ompl")
from graspds.planning.ompl_adapter import OMPLPlanner  # noqa: E402

LO, HI = np.zeros(2), np.ones(2)
WALL = BoxWorld(LO, HI, boxes=((np.array([0.45, 0.0]), np.array([0.55, 0.7])),))


@pytest.mark.parametrize("name", ["RRT", "RRTConnect"])
def test_ompl_planner_uses_our_checker_and_goal(name):
    prob = PlanningProblem(np.array([0.1, 0.3]), PointGoal(np.array([0.9, 0.3]), 0.03), LO, HI, WALL,
                           step=0.03, time_limit=10)
    res = OMPLPlanner(name).plan(prob, random_state=0)
    assert res.success and res.n_nodes > 0
    np.testing.assert_allclose(res.path[0], prob.start)
    assert prob.goal.reached(res.path[-1])
    assert all(WALL.motion_is_free(a, b) for a, b in zip(res.path[:-1], res.path[1:]))


def test_ompl_adapter_rejects_region_goals_and_unknown_planners():
    prob = PlanningProblem(np.array([0.1, 0.3]), RegionGoal(lambda x: True, lambda r: np.ones(2)), LO, HI,
                           WALL, step=0.03)
    with pytest.raises(ParameterError):
        OMPLPlanner("RRT").plan(prob)
    with pytest.raises(ParameterError):
        OMPLPlanner("PRM")
    res = OMPLPlanner("RRT").plan(PlanningProblem(np.array([0.5, 0.3]), PointGoal(np.ones(2) * 0.9, 0.03),
                                                  LO, HI, WALL, step=0.03))
    assert not res.success and res.reason == "start in collision"
