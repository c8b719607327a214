"""A sweep killed with SIGKILL mid-run and resumed stores every cell exactly once (Linux: /proc)."""

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from graspds.sweep import expand_cells, load_sweep

SRC = Path(__file__).resolve().parents[2] / "src"
CELLS = 24
SWEEP = f"""
[sweep]
name = "killed"
cell = "trivial"
metrics = ["value"]

[fixed]
sleep_s = 0.25

[grid]
x = {list(range(CELLS))}
"""


def start(sweep_file, db):
    env = {**os.environ, "PYTHONPATH": str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.Popen([sys.executable, "-m", "graspds", "sweep", str(sweep_file), "--db", str(db),
                             "--workers", "2", "--no-progress"], env=env, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def stored(db) -> int:
    if not db.exists():
        return 0
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as conn:
            return conn.execute("SELECT COUNT(*) FROM cells").fetchone()[0]
    except sqlite3.OperationalError:  # tables not created yet
        return 0


def children(pid: int) -> list[int]:
    out = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie waiting for its reaper counts as gone)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (FileNotFoundError, ProcessLookupError):
        return False


@pytest.mark.slow
def test_sigkill_mid_run_then_resume_stores_every_cell_exactly_once(tmp_path):
    sweep_file, db = tmp_path / "killed.toml", tmp_path / "killed.sqlite"
    sweep_file.write_text(SWEEP)
    proc = start(sweep_file, db)
    deadline = time.monotonic() + 180
    while stored(db) < 4:
        assert proc.poll() is None, proc.stdout.read()
        assert time.monotonic() < deadline, "the sweep stored no cells in 180 s"
        time.sleep(0.05)
    workers = children(proc.pid)
    assert len(workers) >= 2  # the pool's processes (and its resource tracker)
    proc.kill()  # SIGKILL to the coordinator alone
    proc.wait()
    proc.stdout.close()
    try:
        deadline = time.monotonic() + 30
        while any(alive(pid) for pid in workers):
            assert time.monotonic() < deadline, "worker processes outlived their coordinator by 30 s"
            time.sleep(0.1)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
    with sqlite3.connect(db) as conn:
        assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        before = conn.execute("SELECT COUNT(*) FROM cells").fetchone()[0]
    assert 4 <= before < CELLS

    resumed = start(sweep_file, db)
    out, _ = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, out
    assert f"{before} already stored" in out and f"ran {CELLS - before}" in out

    expected = {c.key: c.params for c in expand_cells(load_sweep(sweep_file))}
    with sqlite3.connect(db) as conn:
        count, distinct = conn.execute("SELECT COUNT(*), COUNT(DISTINCT key) FROM cells").fetchone()
        rows = conn.execute("SELECT key, status, attempts, metrics FROM cells").fetchall()
    assert count == distinct == CELLS
    assert {key for key, *_ in rows} == set(expected)
    assert all(status == "ok" and attempts == 1 for _, status, attempts, _ in rows)
    assert all(metrics == f'{{"value":{float(expected[key]["x"]) ** 2}}}' for key, _, _, metrics in rows)
