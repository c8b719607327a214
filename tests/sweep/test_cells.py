"""Cell functions: a bench suite through its run function, an estimator on a LASA shape."""

import pytest

from graspds.bench.lasa import SUMMARY_KEYS
from graspds.sweep import expand_cells, parse_sweep
from graspds.sweep.cells import flatten_summary
from graspds.sweep.worker import execute_cell


def test_nested_summaries_are_flattened():
    assert flatten_summary({"a": 1, "b": {"c": 2, "d": {"e": 3}}}) == {"a": 1, "b.c": 2, "b.d.e": 3}


@pytest.mark.slow
def test_a_bench_cell_keeps_the_suites_summary_keys():
    spec = parse_sweep({"sweep": {"name": "b", "cell": "bench", "suite": "lasa"},
                        "fixed": {"methods": ["gmr"], "shapes": ["Angle"]}})
    (cell,) = expand_cells(spec)
    out = execute_cell(spec.cell, spec.target, cell.params)
    assert out["status"] == "ok", out["error"]
    assert {f"gmr.{k}_mean" for k in SUMMARY_KEYS} <= set(out["metrics"])
    assert out["metrics"]["gmr.vrmse_test_mean"] > 0 and out["metrics"]["protocol.dt"] == 0.01


def test_only_the_kept_metrics_are_returned_and_a_missing_one_fails_the_cell():
    kept = execute_cell("trivial", {}, {"x": 3.0}, ("value",))
    assert kept["status"] == "ok" and kept["metrics"] == {"value": 9.0}
    missing = execute_cell("trivial", {}, {"x": 3.0}, ("speed",))
    assert missing["status"] == "failed" and "no metric 'speed'" in missing["error"]


def test_an_estimator_cell_scores_like_the_lasa_bench():
    from graspds.bench.lasa import evaluate, split_dsopt
    from graspds.data import load_lasa
    from graspds.ds import GMRDS

    spec = parse_sweep({"sweep": {"name": "e", "cell": "estimator", "estimator": "gmr", "data": "lasa"},
                        "fixed": {"n_components": 3, "shape": "Angle"}, "seeds": {"values": [4]}})
    (cell,) = expand_cells(spec)
    out = execute_cell(spec.cell, spec.target, cell.params)
    assert out["status"] == "ok", out["error"]
    train, test = split_dsopt(load_lasa("Angle"))
    expected, _ = evaluate(GMRDS(n_components=3, random_state=4).fit(train), train, test)
    assert {k: out["metrics"][k] for k in expected} == expected
    assert out["metrics"]["n_components"] == 3 and out["metrics"]["train_s"] > 0
