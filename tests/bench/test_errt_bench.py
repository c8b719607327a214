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
    assert {r["planner"] for r in report["rows"]} == {"hybrid eRRT", "J+RRT0.4", "J+RRT0.8"}
    assert (tmp_path / "plots" / "errt_corridors.png").stat().st_size > 10_000


def test_stats_skip_rows_without_a_path_cost():
    from graspds.bench.errt.runs import stats

    rows = [{"time_s": t, "success": ok, "nodes": 5, "path_cost": None, "path_length": 1.0}
            for t, ok in ((1.0, True), (2.0, False), (3.0, True))]
    st = stats(rows)
    assert st["success_rate"] == 2 / 3 and st["path_cost_median"] is None and st["path_length_median"] == 1.0
    rows[0]["path_cost"] = 0.5
    assert stats(rows)["path_cost_median"] == 0.5
