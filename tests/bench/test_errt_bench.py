import json

import pytest

from graspds.bench import errt


@pytest.mark.slow
def test_quick_errt_bench_writes_rows_summary_and_plots(tmp_path):
    report = errt.run(tmp_path / "errt.json", tmp_path / "plots", quick=True, seed=7, kinds=("simple",))
    on_disk = json.loads((tmp_path / "errt.json").read_text())
    assert on_disk["suite"] == "errt" and on_disk["summary"] == report["summary"]
    names = errt.available(errt.PLANNERS)
    assert {r["planner"] for r in report["rows"]} == set(names)
    assert len(report["rows"]) == 2 * len(names)
    s = report["summary"]
    assert s["success_rate_simple_eRRT"] == 1.0
    assert s["energy_query_vs_numpy"] == pytest.approx(s["energy_query_us_p50"] / s["energy_query_numpy_us_p50"])
    assert (tmp_path / "plots" / "errt_trees_simple.png").stat().st_size > 10_000
    assert (tmp_path / "plots" / "errt_time_cost.png").stat().st_size > 10_000


@pytest.mark.slow
def test_quick_errt_bench_runs_the_bar_robot_alone(tmp_path):
    report = errt.run(tmp_path / "errt.json", tmp_path / "plots", quick=True, seed=7, kinds=("corridors",))
    from graspds.bench.errt.hybrid_toy import HYBRID_PLANNERS

    assert {r["planner"] for r in report["rows"]} == set(HYBRID_PLANNERS)
    assert (tmp_path / "plots" / "errt_corridors.png").stat().st_size > 10_000


@pytest.mark.slow
def test_quick_errt_bench_runs_the_goal_regions_alone(tmp_path):
    from graspds.bench.errt.goal_regions import PATCH_PLANNERS

    report = errt.run(tmp_path / "errt.json", tmp_path / "plots", quick=True, seed=7, kinds=("patches",))
    assert {r["planner"] for r in report["rows"]} == set(PATCH_PLANNERS)
    assert len(report["rows"]) == 2 * 2 * len(PATCH_PLANNERS)  # two starts, two cap placements
    s = report["summary"]
    assert s["patches_free_patch_share_eRRT"] == 1.0
    assert s["patches_errt_speedup_vs_trrt"] == pytest.approx(s["patches_median_s_T-RRT"] / s["patches_median_s_eRRT"])
    assert (tmp_path / "plots" / "errt_goal_regions.png").stat().st_size > 10_000


def test_stats_skip_rows_without_a_path_cost():
    from graspds.bench.errt.runs import stats

    rows = [{"time_s": t, "success": ok, "nodes": 5, "path_cost": None, "path_length": 1.0}
            for t, ok in ((1.0, True), (2.0, False), (3.0, True))]
    st = stats(rows)
    assert st["success_rate"] == 2 / 3 and st["path_cost_median"] is None and st["path_length_median"] == 1.0
    rows[0]["path_cost"] = 0.5
    assert stats(rows)["path_cost_median"] == 0.5


@pytest.mark.parametrize("capped", ["top", "bottom"])
def test_planners_reach_the_patch_the_cap_leaves_free(capped):
    import numpy as np

    from graspds.bench.errt.goal_regions import PATCH_NAMES, patch_goal, patch_world
    from graspds.bench.errt.problems import LOWER, STEP, UPPER, fit_maps
    from graspds.planning import ERRT, RRT, PlanningProblem

    maps = fit_maps("two_patches", np.random.default_rng(0))
    goal, world = patch_goal(), patch_world(capped)
    assert not any(world.is_free(goal.segments[PATCH_NAMES.index(capped)][j]) for j in (0, 1))
    start = np.array([0.1, 0.62 if capped == "top" else 0.38])  # on the capped patch's side
    prob = PlanningProblem(start, goal, LOWER, UPPER, world, step=STEP, time_limit=30.0)
    for planner in (ERRT(maps.energy), RRT()):
        res = planner.plan(prob, random_state=1)
        assert res.success, planner.name
        assert PATCH_NAMES[goal.which(res.path[-1])] != capped
        assert all(world.motion_is_free(a, b) for a, b in zip(res.path[:-1], res.path[1:]))


@pytest.mark.slow
def test_quick_errt_bench_runs_the_replanning_alone(tmp_path):
    report = errt.run(tmp_path / "errt.json", None, quick=True, seed=7, kinds=("replan",))
    rows = report["rows"]
    assert {r["mode"] for r in rows} == {"replan", "fresh"}
    assert all(r["path_valid"] for r in rows if r["success"])
    s = report["summary"]
    ratio = s["fresh_median_s_wall_moved"] / s["replan_median_s_wall_moved"]
    assert s["replan_speedup_wall_moved"] == pytest.approx(ratio)
    assert 0 < s["replan_reused_share_median_wall_moved"] < 1 and s["replan_reused_share_median_goal_moved"] == 1.0
