"""The coordinator: expand a sweep, skip what the store has, run the rest, store each result.

Only this process writes to the store, one transaction per finished cell, in the order
cells finish. Killing it loses at most the cells in flight; running the same sweep again
runs exactly the cells without a row.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass
from typing import Any, Protocol

from .executors import failure_outcome
from .search import expand_cells
from .spec import SweepSpec
from .store import ResultStore
from .worker import execute_cell

TIMEOUT_GRACE_S = 1.0
"""Added to ``timeout_s`` before the coordinator gives up on a cell it cannot interrupt
(submission and result transfer are part of the measured time)."""
POLL_S = 0.5


class Progress(Protocol):
    """What the coordinator reports while it runs (e.g. :class:`graspds.sweep.progress.SweepProgressBar`)."""

    def start(self, total: int, skipped: int) -> None: ...

    def advance(self, status: str) -> None: ...


@dataclass
class SweepRun:
    """Counts of one run of a sweep.

    Attributes
    ----------
    cells : cells in the sweep.
    skipped : cells the store already had (not run again).
    ok, failed, timeout : outcomes of the cells run now.
    wall_s : wall time of the run, seconds.
    """

    cells: int
    skipped: int
    ok: int = 0
    failed: int = 0
    timeout: int = 0
    wall_s: float = 0.0

    @property
    def ran(self) -> int:
        return self.ok + self.failed + self.timeout


def run_sweep(spec: SweepSpec, store: ResultStore, executor: Any, *, retry_failed: bool = False,
              progress: Progress | None = None) -> SweepRun:
    """Run every cell of ``spec`` that ``store`` has no row for.

    Parameters
    ----------
    spec : the checked sweep.
    store : where results go (only this function writes to it).
    executor : a :class:`~graspds.sweep.executors.LocalExecutor` or
        :class:`~graspds.sweep.executors.DaskExecutor`.
    retry_failed : also run again the cells stored as failed or timed out.
    progress : told the totals and every finished cell.
    """
    t0 = time.perf_counter()
    cells = expand_cells(spec)
    store.register(spec)
    statuses = ("ok",) if retry_failed else ("ok", "failed", "timeout")
    finished = store.finished_keys((c.key for c in cells), statuses=statuses)
    todo = deque(c for c in cells if c.key not in finished)
    run = SweepRun(cells=len(cells), skipped=len(cells) - len(todo))
    if progress is not None:
        progress.start(len(todo), run.skipped)
    coordinator_deadlines = spec.timeout_s is not None and not executor.enforces_timeouts
    if coordinator_deadlines:
        executor.with_timeouts()
    in_flight: dict[Any, tuple[Any, float]] = {}

    def finish(cell, outcome: dict[str, Any]) -> None:
        store.record(spec, cell, outcome, executor.name)
        setattr(run, outcome["status"], getattr(run, outcome["status"]) + 1)
        if progress is not None:
            progress.advance(outcome["status"])

    while todo or in_flight:
        batch = [todo.popleft() for _ in range(min(len(todo), executor.capacity - len(in_flight)))]
        calls = [(spec.cell, spec.target, cell.params, spec.metrics, spec.timeout_s) for cell in batch]
        submitted = time.monotonic()
        for cell, future in zip(batch, executor.submit(execute_cell, calls)):
            in_flight[future] = (cell, submitted)
        done = executor.wait(in_flight, timeout=POLL_S)
        for future, outcome in zip(done, executor.outcomes(done)):
            if future in in_flight:  # else: already recorded as timed out
                finish(in_flight.pop(future)[0], outcome)
        if coordinator_deadlines:
            now = time.monotonic()
            late = [f for f, (_, submitted) in in_flight.items() if now - submitted > spec.timeout_s + TIMEOUT_GRACE_S]
            for future in late:
                cell, submitted = in_flight.pop(future)
                executor.cancel(future)
                finish(cell, failure_outcome(f"cell exceeded its timeout of {spec.timeout_s:g} s "
                                             f"(no result {now - submitted:.3g} s after submission; cancelled)",
                                             status="timeout"))
    run.wall_s = time.perf_counter() - t0
    return run
