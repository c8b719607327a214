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
