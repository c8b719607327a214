import numpy as np
import pytest

from graspds.data.synthetic_planning import TARGETS, synthetic_planning_demos
from graspds.energy import DemonstrationCostMap, EnergyMap
from graspds.errors import ParameterError
from graspds.planning import (ERRT, GRRT, HRRT, RRT, TRRT, BoxWorld, EnergyPriorityQueue, PlanningProblem,
                              PointGoal, RegionGoal)

LO, HI = np.zeros(2), np.ones(2)
WALL = BoxWorld(LO, HI, boxes=((np.array([0.45, 0.0]), np.array([0.55, 0.7])),))


@pytest.fixture(scope="module")
def maps():
    ds = synthetic_planning_demos("simple", n_demos=3, n_samples=30, random_state=0)
    energy = EnergyMap(gamma=1 / (2 * 0.07**2), C=10.0, margin=1.0).fit(ds, targets=TARGETS["simple"])
    return ds, energy, DemonstrationCostMap().fit(ds)


def _problem(world=WALL, start=(0.1, 0.3), goal=(0.9, 0.3), time_limit=30.0, **kw):
    return PlanningProblem(np.array(start), PointGoal(np.array(goal), 0.03), LO, HI, world, step=0.03,
                           time_limit=time_limit, **kw)


def _check_path(res, prob):
    assert res.success and res.reason == "goal reached"
    np.testing.assert_array_equal(res.path[0], prob.start)
    assert prob.goal.reached(res.path[-1])
    for a, b in zip(res.path[:-1], res.path[1:]):
        assert np.linalg.norm(b - a) <= prob.step + 1e-12
        assert prob.checker.motion_is_free(a, b)


@pytest.mark.parametrize("name", ["eRRT", "RRT", "hRRT", "T-RRT", "GRRT"])
def test_every_planner_finds_a_free_path_around_a_wall(maps, name):
    _, energy, cost = maps
    planner = {"eRRT": ERRT(energy), "RRT": RRT(), "hRRT": HRRT(cost), "T-RRT": TRRT(cost),
               "GRRT": GRRT(cost, n_fail_max=1)}[name]
    prob = _problem()
    res = planner.plan(prob, random_state=1)
    _check_path(res, prob)
    assert res.n_nodes == len(res.parents)


def test_errt_on_an_open_map_is_mostly_gradient_steps(maps):
    ds, energy, _ = maps
    start = ds.starts()[1] + np.array([0.0, 0.02])
    prob = _problem(world=BoxWorld(LO, HI), start=start, goal=TARGETS["simple"])
    res = ERRT(energy).plan(prob, random_state=0)
    _check_path(res, prob)
    assert res.n_gradient_steps > 0.5 * res.n_nodes


def test_infeasible_queries_return_reasons_not_exceptions(maps):
    _, energy, _ = maps
    res = RRT().plan(_problem(start=(0.5, 0.3)), random_state=0)
    assert not res.success and res.reason == "start in collision" and res.path.shape == (0, 2)
    res = ERRT(energy).plan(_problem(goal=(0.5, 0.5)), random_state=0)
    assert not res.success and res.reason == "goal in collision"
    closed = BoxWorld(LO, HI, boxes=((np.array([0.45, -0.1]), np.array([0.55, 1.1])),))
    res = RRT().plan(_problem(world=closed, time_limit=0.3), random_state=0)
    assert not res.success and res.reason == "time limit" and res.path.shape == (0, 2)
    res = RRT().plan(_problem(world=closed, max_nodes=50), random_state=0)
    assert not res.success and res.reason == "node limit" and res.n_nodes == 50


def test_region_goal():
    goal = RegionGoal(lambda x: x[0] > 0.9, lambda rng: np.array([0.95, rng.uniform()]))
    prob = PlanningProblem(np.array([0.1, 0.5]), goal, LO, HI, WALL, step=0.03, time_limit=30)
    res = RRT().plan(prob, random_state=2)
    assert res.success and res.path[-1][0] > 0.9


def test_decrease_priority_reaches_the_start_priority_after_n_failures(maps):
    _, energy, _ = maps
    planner = ERRT(energy)
    prob = _problem(world=BoxWorld(LO, HI), start=(0.2, 0.5))
    planner.plan(prob, random_state=0)  # sets up the tree and queue
    node = int(np.argmin(planner.h))
    p0 = planner.queue.priority[node]
    for _ in range(prob.dim):
        planner._decrease_priority(node)
    assert planner.queue.priority[node] == pytest.approx(-planner.h_start * (p0 / -planner.h[node]))


def test_priority_queue_front_follows_updates():
    q = EnergyPriorityQueue()
    for i, p in enumerate([0.5, 2.0, 1.0]):
        q.push(i, p)
    assert q.front() == 1
    q.push(1, 0.1)
    assert q.front() == 2


def test_bad_parameters():
    with pytest.raises(ParameterError):
        PlanningProblem(np.zeros(2), PointGoal(np.ones(2), 0.1), LO, HI, WALL, step=0.0)
    with pytest.raises(ParameterError):
        PlanningProblem(np.zeros(3), PointGoal(np.ones(2), 0.1), LO, HI, WALL, step=0.1)
    with pytest.raises(ParameterError):
        RRT(goal_bias=1.5)
    with pytest.raises(ParameterError):
        TRRT(cost_map=None, n_fail_max=-1)


def test_hybrid_planners_turn_the_bar_through_a_corridor():
    from graspds.data.synthetic_planning import CORRIDOR_WALLS
    from graspds.planning import HybridERRT, JPlusRRT, PlanarBody, TaskSpaceGoal

    body = PlanarBody(boxes=tuple((np.array(a), np.array(b)) for a, b in CORRIDOR_WALLS))
    ds = synthetic_planning_demos("corridors", n_demos=2, n_samples=40, random_state=0)
    energy = EnergyMap(gamma=1 / (2 * 0.06**2), C=10.0, margin=1.0).fit(ds, targets=TARGETS["corridors"])
    q0 = np.array([0.15, 0.5, np.pi / 2])  # vertical: cannot pass a corridor like this
    goal = TaskSpaceGoal(PointGoal(np.array(TARGETS["corridors"]), 0.03), body)
    prob = PlanningProblem(q0, goal, body.lower, body.upper, body, step=0.03, time_limit=60)
    for planner in (HybridERRT(energy, body, task_step=0.02), JPlusRRT(body, task_step=0.02, p_goal=0.4)):
        res = planner.plan(prob, random_state=0)
        assert res.success, planner.name
        assert goal.reached(res.path[-1])
        assert all(body.motion_is_free(a, b) for a, b in zip(res.path[:-1], res.path[1:]))
        passing = res.path[np.abs(res.path[:, 0] - 0.5) < 0.05]
        assert np.all(np.abs(np.sin(passing[:, 2])) < 0.5)  # near horizontal inside the wall
    with pytest.raises(ParameterError, match="TaskSpaceGoal"):
        JPlusRRT(body, 0.02).plan(_problem())


def test_segment_goal_reaches_either_segment_and_samples_on_them():
    from graspds.planning import SegmentGoal

    goal = SegmentGoal(np.array([[[0.0, 0.0], [1.0, 0.0]], [[0.0, 1.0], [0.0, 2.0]]]), tol=0.1)
    assert goal.which(np.array([0.5, 0.05])) == 0 and goal.which(np.array([0.05, 1.5])) == 1
    assert goal.which(np.array([1.2, 0.0])) == -1  # beyond the end point, outside tol
    np.testing.assert_allclose(goal.distances(np.array([2.0, 0.0])), [1.0, np.sqrt(5.0)])
    rng = np.random.default_rng(0)
    assert all(goal.reached(goal.sample(rng)) for _ in range(20))
    with pytest.raises(ParameterError, match="segments"):
        SegmentGoal(np.zeros((2, 2)), 0.1)
    with pytest.raises(ParameterError, match="tol"):
        SegmentGoal(np.zeros((1, 2, 2)), 0.0)


def _corridor_body():
    from graspds.data.synthetic_planning import CORRIDOR_WALLS
    from graspds.planning import PlanarBody

    return PlanarBody(boxes=tuple((np.array(a), np.array(b)) for a, b in CORRIDOR_WALLS))


def test_planar_body_clearance_is_signed_distance_to_the_inflated_boxes():
    body = _corridor_body()  # wall x in [0.45, 0.55], inflated by width / 2 = 0.01
    assert body.clearance(np.array([0.2, 0.5, np.pi / 2])) == pytest.approx(0.45 - 0.01 - 0.2)
    assert body.clearance(np.array([0.2, 0.5, 0.0])) == pytest.approx(0.45 - 0.01 - 0.26)  # tip 0.06 closer
    assert body.clearance(np.array([0.47, 0.5, np.pi / 2])) == pytest.approx(-0.03)


def test_null_space_avoidance_turns_the_bar_before_the_corridor_and_refuses_a_wall():
    from graspds.planning import NullSpaceAvoidance

    body = _corridor_body()
    q = np.array([0.36, 1.0 / 3.0, np.pi / 2])  # vertical, in front of the lower corridor
    dx = np.array([0.02, 0.0])
    plain = NullSpaceAvoidance(0.1, 16).step(body, body, q, dx)
    np.testing.assert_allclose(plain, q + [0.02, 0.0, 0.0])  # free: the pseudo-inverse step, no turn
    oa = NullSpaceAvoidance(0.1, 16, lookahead=0.12)
    turned = oa.step(body, body, q, dx)
    np.testing.assert_allclose(turned[:2], q[:2] + dx)  # the task step is kept exactly
    assert abs(np.sin(turned[2])) < 0.2 and body.motion_is_free(q, turned) and oa.n_null_tries > 0
    assert oa.step(body, body, np.array([0.43, 0.5, np.pi / 2]), dx) is None  # into the wall: nothing free
    with pytest.raises(ParameterError, match="lookahead"):
        NullSpaceAvoidance(0.1, 4, lookahead=-1.0)
    with pytest.raises(ParameterError, match="n_null_steps"):
        NullSpaceAvoidance(0.1, 0)


def test_tsrrt_and_errt_oa_turn_the_bar_through_a_corridor():
    from graspds.planning import ERRTOA, TSRRT, NullSpaceAvoidance, TaskSpaceGoal

    body = _corridor_body()
    ds = synthetic_planning_demos("corridors", n_demos=2, n_samples=40, random_state=0)
    energy = EnergyMap(gamma=1 / (2 * 0.06**2), C=10.0, margin=1.0).fit(ds, targets=TARGETS["corridors"])
    goal = TaskSpaceGoal(PointGoal(np.array(TARGETS["corridors"]), 0.03), body)
    prob = PlanningProblem(np.array([0.15, 0.5, np.pi / 2]), goal, body.lower, body.upper, body, step=0.03,
                           time_limit=60)
    for planner in (ERRTOA(energy, body, 0.02, NullSpaceAvoidance(0.1, 16, lookahead=0.12)),
                    TSRRT(body, 0.02, NullSpaceAvoidance(0.1, 16, lookahead=0.12), (0.0, 0.0), (1.0, 1.0))):
        res = planner.plan(prob, random_state=0)
        assert res.success, planner.name
        assert goal.reached(res.path[-1]) and planner.avoidance.n_null_tries > 0
        assert all(body.motion_is_free(a, b) for a, b in zip(res.path[:-1], res.path[1:]))
        passing = res.path[np.abs(res.path[:, 0] - 0.5) < 0.05]
        assert len(passing) and np.all(np.abs(np.sin(passing[:, 2])) < 0.5)
    assert res.n_gradient_steps == 0  # TSRRT takes no energy steps
    with pytest.raises(ParameterError, match="TaskSpaceGoal"):
        TSRRT(body, 0.02, NullSpaceAvoidance(0.1, 4), (0.0, 0.0), (1.0, 1.0)).plan(_problem())
    with pytest.raises(ParameterError, match="task_lower"):
        TSRRT(body, 0.02, NullSpaceAvoidance(0.1, 4), (0.0, 0.0), (1.0,))


def _valid(path, checker):
    return all(checker.motion_is_free(a, b) for a, b in zip(path[:-1], path[1:]))


def test_errt_replan_keeps_the_valid_part_of_the_tree_after_a_wall_moves(maps):
    _, energy, _ = maps
    planner = ERRT(energy)
    prob = _problem()
    first = planner.plan(prob, random_state=3)
    assert first.success
    moved = BoxWorld(LO, HI, boxes=((np.array([0.35, 0.0]), np.array([0.45, 0.75])),))
    assert not _valid(first.path, moved)  # the old path runs through the moved wall
    new = _problem(world=moved)
    res = planner.replan(new, random_state=3)
    _check_path(res, new)
    assert 0 < res.n_reused < first.n_nodes
    kept = res.nodes[: res.n_reused]
    assert all(any(np.array_equal(x, y) for y in first.nodes) for x in kept[:: max(1, len(kept) // 20)])
    assert all(moved.motion_is_free(res.nodes[p], res.nodes[i]) for i, p in enumerate(res.parents) if p >= 0)
    assert len(planner.h) == res.n_nodes  # the carried-over energies belong to the kept nodes
    np.testing.assert_allclose(planner.h[: res.n_reused], energy.energy(kept), atol=1e-12)
    with pytest.raises(ParameterError, match="start"):
        planner.replan(_problem(world=moved, start=(0.1, 0.4)))
    with pytest.raises(ParameterError, match="plan"):
        ERRT(energy).replan(new)


def test_errt_replan_toward_a_moved_goal_reuses_the_whole_tree(maps):
    _, energy, _ = maps
    planner = ERRT(energy)
    first = planner.plan(_problem(), random_state=0)
    res = planner.replan(_problem(goal=(0.9, 0.36)), random_state=0)
    assert first.success and res.success and res.n_reused == first.n_nodes
    assert np.linalg.norm(res.path[-1] - [0.9, 0.36]) <= 0.03 and _valid(res.path, WALL)


def test_hybrid_errt_replan_after_the_corridor_wall_moves():
    from graspds.data.synthetic_planning import CORRIDOR_WALLS
    from graspds.planning import HybridERRT, PlanarBody, TaskSpaceGoal

    body = _corridor_body()
    moved = PlanarBody(boxes=tuple((np.array(a) + [0.05, 0.0], np.array(b) + [0.05, 0.0]) for a, b in CORRIDOR_WALLS))
    ds = synthetic_planning_demos("corridors", n_demos=2, n_samples=40, random_state=0)
    energy = EnergyMap(gamma=1 / (2 * 0.06**2), C=10.0, margin=1.0).fit(ds, targets=TARGETS["corridors"])
    goal = TaskSpaceGoal(PointGoal(np.array(TARGETS["corridors"]), 0.03), body)
    q0 = np.array([0.15, 0.5, 0.3])
    planner = HybridERRT(energy, body, task_step=0.02)
    first = planner.plan(PlanningProblem(q0, goal, body.lower, body.upper, body, step=0.03, time_limit=60),
                         random_state=0)
    assert first.success and not _valid(first.path, moved)
    new = PlanningProblem(q0, goal, body.lower, body.upper, moved, step=0.03, time_limit=60)
    res = planner.replan(new, random_state=0)
    assert res.success and goal.reached(res.path[-1]) and _valid(res.path, moved)
    assert 0 < res.n_reused < first.n_nodes
    assert len(planner.xs) == res.n_nodes  # task points rebuilt with the tree
