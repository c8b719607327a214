"""The results store: one SQLite database, one row per finished cell.

Only the coordinating process writes, one transaction per finished cell. The database
runs in WAL mode with ``synchronous = NORMAL``: a committed transaction survives the
writing process being killed at any moment (SIGKILL included; only a power loss can
roll back the last commits), and readers never see a half-written row. The cell key
(:class:`graspds.sweep.search.Cell`) is the primary key, so no cell is stored twice.

Tables
------
``sweeps``: ``name`` (primary key), ``spec`` (JSON of
:meth:`graspds.sweep.spec.SweepSpec.to_dict`), ``created_at``, ``updated_at``.
``cells``: ``key`` (primary key), ``sweep``, ``identity`` (canonical JSON of what the
cell computes), ``params`` (JSON), ``status`` (``ok``/``failed``/``timeout``),
``metrics`` (JSON), ``error``, ``started_at``, ``finished_at``, ``wall_s``, ``host``,
``pid``, ``versions`` (JSON), ``executor``, ``attempts``.
"""

from __future__ import annotations

import json
import os
import sqlite3
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from .search import Cell, canonical_json, cell_identity
from .spec import SweepSpec

SCHEMA = """
CREATE TABLE IF NOT EXISTS sweeps (
    name TEXT PRIMARY KEY,
    spec TEXT NOT NULL,
    created_at REAL NOT NULL,
    updated_at REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS cells (
    key TEXT PRIMARY KEY,
    sweep TEXT NOT NULL,
    identity TEXT NOT NULL,
    params TEXT NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('ok', 'failed', 'timeout')),
    metrics TEXT,
    error TEXT,
    started_at REAL,
    finished_at REAL,
    wall_s REAL,
    host TEXT,
    pid INTEGER,
    versions TEXT,
    executor TEXT,
    attempts INTEGER NOT NULL DEFAULT 1
);
CREATE INDEX IF NOT EXISTS cells_by_sweep ON cells (sweep, status);
"""


class ResultStore:
    """A SQLite results database (created on first use).

    Parameters
    ----------
    path : database file; parents are created.
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._conn = sqlite3.connect(self.path, isolation_level=None, timeout=30.0)
        self._conn.execute("PRAGMA journal_mode = WAL")
        self._conn.execute("PRAGMA synchronous = NORMAL")
        self._conn.executescript(SCHEMA)

    def close(self) -> None:
        self._conn.close()

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def register(self, spec: SweepSpec) -> None:
        """Record the sweep's specification (replaced when the file changed)."""
        now = time.time()
        with self._transaction():
            self._conn.execute(
                "INSERT INTO sweeps (name, spec, created_at, updated_at) VALUES (?, ?, ?, ?) "
                "ON CONFLICT(name) DO UPDATE SET spec = excluded.spec, updated_at = excluded.updated_at",
                (spec.name, json.dumps(spec.to_dict()), now, now))

    def finished_keys(self, keys: Iterable[str], *, statuses: tuple[str, ...] = ("ok", "failed", "timeout")) -> set[str]:
        """Those of ``keys`` whose row has one of ``statuses``."""
        wanted, found = list(keys), set()
        marks = ",".join("?" * len(statuses))
        for i in range(0, len(wanted), 500):
            chunk = wanted[i:i + 500]
            rows = self._conn.execute(
                f"SELECT key FROM cells WHERE status IN ({marks}) AND key IN ({','.join('?' * len(chunk))})",
                (*statuses, *chunk))
            found.update(r[0] for r in rows)
        return found

    def record(self, spec: SweepSpec, cell: Cell, outcome: dict[str, Any], executor: str) -> None:
        """Write one finished cell in its own transaction.

        A new key inserts a row; a key stored as failed or timed out is replaced (a
        retry, ``attempts`` counts up); a key stored as ``ok`` is never overwritten.
        """
        metrics = None if outcome["metrics"] is None else canonical_json(outcome["metrics"])
        row = (cell.key, spec.name, cell_identity(spec, cell.params), canonical_json(cell.params),
               outcome["status"], metrics, outcome["error"], outcome["started_at"], outcome["finished_at"],
               outcome["wall_s"], outcome["host"], outcome["pid"], canonical_json(outcome["versions"]), executor)
        with self._transaction():
            self._conn.execute(
                "INSERT INTO cells (key, sweep, identity, params, status, metrics, error, started_at, "
                "finished_at, wall_s, host, pid, versions, executor) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?) "
                "ON CONFLICT(key) DO UPDATE SET status = excluded.status, metrics = excluded.metrics, "
                "error = excluded.error, started_at = excluded.started_at, finished_at = excluded.finished_at, "
                "wall_s = excluded.wall_s, host = excluded.host, pid = excluded.pid, versions = excluded.versions, "
                "executor = excluded.executor, attempts = cells.attempts + 1 WHERE cells.status != 'ok'",
                row)

    def sweeps(self) -> dict[str, dict[str, Any]]:
        """Sweep name -> its specification (as :meth:`SweepSpec.to_dict` gave it)."""
        return {name: json.loads(spec) for name, spec in self._conn.execute("SELECT name, spec FROM sweeps")}

    def rows(self, sweep: str | None = None) -> list[dict[str, Any]]:
        """Every stored cell (of one sweep), JSON columns decoded."""
        query = "SELECT * FROM cells" + (" WHERE sweep = ?" if sweep is not None else "") + " ORDER BY finished_at"
        cursor = self._conn.execute(query, () if sweep is None else (sweep,))
        names = [d[0] for d in cursor.description]
        out = []
        for values in cursor:
            row = dict(zip(names, values))
            for key in ("params", "metrics", "versions"):
                row[key] = None if row[key] is None else json.loads(row[key])
            out.append(row)
        return out

    def _transaction(self):
        return _Transaction(self._conn)


class _Transaction:
    """``BEGIN IMMEDIATE`` ... ``COMMIT`` (``ROLLBACK`` on an exception)."""

    def __init__(self, conn: sqlite3.Connection):
        self.conn = conn

    def __enter__(self):
        self.conn.execute("BEGIN IMMEDIATE")

    def __exit__(self, exc_type, exc, tb):
        self.conn.execute("ROLLBACK" if exc_type else "COMMIT")
