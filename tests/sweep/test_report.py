"""The report: best parameters per problem, Markdown tables, metric-vs-parameter and heat-map PNGs."""

import numpy as np
import pytest

from graspds.sweep import ResultStore, expand_cells, parse_sweep, sweep_report, write_report_plots
from graspds.sweep.report import summarize_sweep
from graspds.sweep.worker import execute_cell

SPEC = {"sweep": {"name": "toy", "cell": "trivial", "metrics": ["value", "residual"], "problem": ["n"],
                  "best_by": "value"},
        "grid": {"x": [-1.0, 0.5, 2.0], "busy_ms": [0, 0.01], "n": [5, 9]}, "seeds": {"values": [0, 1, 2]}}


@pytest.fixture
def store(tmp_path):
    spec = parse_sweep(SPEC)
    with ResultStore(tmp_path / "r.sqlite") as store:
        store.register(spec)
        for cell in expand_cells(spec):
            params = dict(cell.params)
            if params["x"] == 2.0 and params["seed"] == 2:
                params["fail"] = "diverged"
            store.record(spec, cell, execute_cell(spec.cell, spec.target, params), "inline")
        yield store


def test_best_parameters_per_problem_average_over_seeds(store):
    summary = summarize_sweep(store, "toy")
    assert summary.swept == ["x", "busy_ms"]
    assert summary.counts == {"ok": 32, "failed": 4}
    assert sorted(c.problem["n"] for c in summary.best) == [5, 9]
    for best in summary.best:
        assert best.params["x"] == 0.5
        assert best.n == 3
        assert best.mean["value"] == pytest.approx(0.25 + 1.0)
        assert best.std["value"] == pytest.approx(np.std([0, 1, 2]))
    failed = [c for c in summary.choices if c.params["x"] == 2.0]
    assert all(c.n == 2 for c in failed)


def test_markdown_has_the_best_table_every_choice_and_the_failures(store):
    text = sweep_report(store)
    assert "### Best parameters per problem" in text
    assert "| 5 | 0.5 | 0 | 1.25 ± 0.82 | 3 |" in text
    assert text.count("| 9 | ") == 1 + 6
    assert "RuntimeError: diverged" in text


def test_plots_are_written_for_each_metric_and_parameter(store, tmp_path):
    written = write_report_plots(store, tmp_path / "plots")
    names = sorted(p.name for p in written)
    assert names == sorted(f"toy_{m}_{kind}.png" for m in ("value", "residual")
                           for kind in ("vs_x", "vs_busy_ms", "heatmap"))
    assert all(p.stat().st_size > 10_000 for p in written)
