"""Running sweeps: failures and timeouts recorded per cell, resume, Dask = local processes."""

import pytest

from graspds.sweep import LocalExecutor, ResultStore, parse_sweep, run_sweep

OUTCOMES = {"sweep": {"name": "outcomes", "cell": "trivial", "timeout_s": 1.0},
            "grid": {"fail": ["", "boom"], "sleep_s": [0.0, 5.0]}, "fixed": {"n": 6}}
NUMBERS = {"sweep": {"name": "numbers", "cell": "trivial", "metrics": ["value", "residual"]},
           "grid": {"x": [0.5, 1.5, 2.5], "n": [5, 8]}, "seeds": {"values": [0, 1]}}


@pytest.fixture(scope="module")
def local():
    executor = LocalExecutor(2)
    yield executor
    executor.close()


def by_params(store, name):
    return {tuple(sorted(r["params"].items())): r for r in store.rows(name)}


def check_outcomes(store):
    rows = {(r["params"]["fail"], r["params"]["sleep_s"]): r for r in store.rows("outcomes")}
    assert rows[("", 0.0)]["status"] == "ok" and rows[("", 0.0)]["error"] is None
    assert rows[("boom", 0.0)]["status"] == "failed"
    assert rows[("boom", 0.0)]["error"].startswith("RuntimeError: boom")
    assert rows[("boom", 0.0)]["metrics"] is None
    for fail in ("", "boom"):
        assert rows[(fail, 5.0)]["status"] == "timeout"
        assert "timeout of 1 s" in rows[(fail, 5.0)]["error"]


def test_a_raising_and_a_timing_out_cell_are_recorded_and_the_sweep_goes_on(tmp_path, local):
    spec = parse_sweep(OUTCOMES)
    with ResultStore(tmp_path / "r.sqlite") as store:
        run = run_sweep(spec, store, local)
        assert (run.cells, run.ok, run.failed, run.timeout) == (4, 1, 1, 2)
        check_outcomes(store)
        again = run_sweep(spec, store, local)
        assert (again.skipped, again.ran) == (4, 0)
        retried = run_sweep(spec, store, local, retry_failed=True)
        assert (retried.skipped, retried.ran) == (1, 3)
        assert len(store.rows("outcomes")) == 4
        assert {r["attempts"] for r in store.rows("outcomes") if r["status"] != "ok"} == {2}


def test_a_dask_cluster_gives_the_metrics_of_local_processes(tmp_path, local):
    distributed = pytest.importorskip("distributed")
    from graspds.sweep import DaskExecutor

    spec = parse_sweep(NUMBERS)
    with ResultStore(tmp_path / "local.sqlite") as store:
        assert run_sweep(spec, store, local).ok == 12
        on_local = by_params(store, "numbers")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client, \
            ResultStore(tmp_path / "dask.sqlite") as store:
        executor = DaskExecutor(client)
        assert run_sweep(spec, store, executor).ok == 12
        on_dask = by_params(store, "numbers")
        outcomes = parse_sweep({**OUTCOMES, "grid": {"fail": ["", "boom"], "sleep_s": [0.0, 2.5]}})
        run_sweep(outcomes, store, executor)
        statuses = sorted(r["status"] for r in store.rows("outcomes"))
    assert on_dask.keys() == on_local.keys()
    for params, row in on_local.items():
        assert on_dask[params]["metrics"] == row["metrics"]
        assert on_dask[params]["key"] == row["key"]
        assert (row["executor"], on_dask[params]["executor"]) == ("local", "dask")
    assert any(r["metrics"]["residual"] > 0 for r in on_local.values())
    assert statuses == ["failed", "ok", "timeout", "timeout"]
