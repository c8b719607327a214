"""The SQLite store: WAL mode, one row per key, ok rows never overwritten, retries counted."""

import sqlite3

import pytest

from graspds.sweep import ResultStore, expand_cells, parse_sweep
from graspds.sweep.worker import execute_cell


@pytest.fixture
def spec():
    return parse_sweep({"sweep": {"name": "s", "cell": "trivial"}, "grid": {"x": [1, 2, 3]}})


def test_store_is_wal_and_keys_are_unique(tmp_path, spec):
    path = tmp_path / "r.sqlite"
    with ResultStore(path) as store:
        store.register(spec)
        cell = expand_cells(spec)[0]
        store.record(spec, cell, execute_cell(spec.cell, spec.target, cell.params), "inline")
    conn = sqlite3.connect(path)
    assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    with pytest.raises(sqlite3.IntegrityError):
        conn.execute("INSERT INTO cells (key, sweep, identity, params, status) VALUES (?, 's', '', '{}', 'ok')",
                     (cell.key,))


def test_ok_rows_are_kept_and_failed_rows_are_retried(tmp_path, spec):
    with ResultStore(tmp_path / "r.sqlite") as store:
        store.register(spec)
        ok_cell, failed_cell = expand_cells(spec)[:2]
        good = execute_cell(spec.cell, spec.target, ok_cell.params)
        bad = execute_cell(spec.cell, spec.target, {**failed_cell.params, "fail": "boom"})
        store.record(spec, ok_cell, good, "inline")
        store.record(spec, failed_cell, bad, "inline")
        store.record(spec, ok_cell, bad, "inline")
        store.record(spec, failed_cell, good, "inline")
        rows = {r["key"]: r for r in store.rows("s")}
        assert rows[ok_cell.key]["status"] == "ok" and rows[ok_cell.key]["attempts"] == 1
        assert rows[failed_cell.key]["status"] == "ok" and rows[failed_cell.key]["attempts"] == 2
        assert store.finished_keys([c.key for c in expand_cells(spec)]) == {ok_cell.key, failed_cell.key}
        assert rows[ok_cell.key]["metrics"] == {"value": 1.0, "residual": 0.0}
        assert rows[ok_cell.key]["versions"]["graspds"]
        assert store.sweeps()["s"]["grid"] == {"x": [1, 2, 3]}
