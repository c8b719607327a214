"""Where cells run: local worker processes, or a Dask cluster (the ``dist`` extra).

Both wrap an existing pool — :class:`concurrent.futures.ProcessPoolExecutor` or a
:class:`distributed.Client` — behind the few calls the coordinator needs: ``submit`` a batch,
``wait`` for the first finished futures, ``outcomes`` of finished futures, ``cancel``.
Neither schedules nor transports anything itself.
"""

from __future__ import annotations

import multiprocessing
import os
import socket
import threading
import time
from collections.abc import Callable, Iterable
from concurrent import futures as cf
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from ..errors import MissingExtraError, ParameterError

IN_FLIGHT_PER_DASK_THREAD = 8
MIN_IN_FLIGHT_DASK = 32
DASK_POLL_S = 0.002


def failure_outcome(error: str, status: str = "failed") -> dict[str, Any]:
    """An outcome for a cell that never reported back (its worker died, it was cancelled)."""
    now = time.time()
    return {"status": status, "metrics": None, "error": error, "started_at": None, "finished_at": now,
            "wall_s": None, "host": socket.gethostname(), "pid": None, "versions": {}}


def exit_with_parent(parent_pid: int, poll_s: float = 0.5) -> None:
    """Worker initializer: end this process once ``parent_pid`` is gone (a killed
    coordinator would otherwise leave its idle workers running: each holds both ends of
    the pool's call queue, so it never reads an end-of-file)."""

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(poll_s)
        os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


class LocalExecutor:
    """Cells in ``workers`` local processes (spawned, so no thread state is forked).

    Timeouts are enforced inside the workers (each cell runs on a worker's main thread,
    see :func:`graspds.sweep.worker.deadline`). A worker that dies (a crash in native
    code, ``os._exit``) breaks the pool: the cells in flight are recorded as failed and a
    fresh pool is started. Workers end themselves when the coordinating process is gone
    (:func:`exit_with_parent`).

    Parameters
    ----------
    workers : number of processes (default: the CPU count).
    """

    name = "local"
    enforces_timeouts = True

    def __init__(self, workers: int | None = None):
        if workers is None:
            workers = os.cpu_count() or 1
        if workers < 1:
            raise ParameterError(f"workers must be >= 1, got {workers}")
        self.workers = workers
        self.capacity = 2 * workers
        self._pool = self._new_pool()
        self._broken = False

    def _new_pool(self) -> cf.ProcessPoolExecutor:
        return cf.ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"),
                                      initializer=exit_with_parent, initargs=(os.getpid(),))

    def submit(self, fn: Callable[..., Any], calls: list[tuple[Any, ...]]) -> list[cf.Future]:
        """Futures of ``fn(*args)`` for every ``args`` in ``calls``."""
        if self._broken:
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool, self._broken = self._new_pool(), False
        return [self._pool.submit(fn, *args) for args in calls]

    def wait(self, pending: Iterable[cf.Future], timeout: float) -> list[cf.Future]:
        done, _ = cf.wait(list(pending), timeout=timeout, return_when=cf.FIRST_COMPLETED)
        return list(done)

    def outcomes(self, done: list[cf.Future]) -> list[dict[str, Any]]:
        """The outcome dictionaries of finished futures (failures of the pool as data)."""
        return [self._outcome(f) for f in done]

    def _outcome(self, future: cf.Future) -> dict[str, Any]:
        try:
            return future.result()
        except BrokenProcessPool as exc:
            self._broken = True
            return failure_outcome(f"BrokenProcessPool: a worker process died while this cell was in flight ({exc})")
        except Exception as exc:  # noqa: BLE001 - e.g. a result that cannot be pickled
            return failure_outcome(f"{type(exc).__name__}: {exc}")

    def cancel(self, future: cf.Future) -> None:
        future.cancel()

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """Cells on a Dask cluster through a :class:`distributed.Client`.

    Every round trip to the scheduler costs milliseconds, so without a timeout many
    cells are kept in flight (:data:`IN_FLIGHT_PER_DASK_THREAD` per worker thread, at
    least :data:`MIN_IN_FLIGHT_DASK`), submitted in batches with ``Client.map``, and
    results are fetched as they finish by ``distributed.as_completed``.
    Dask runs tasks on worker threads, where a cell cannot be interrupted: with a
    timeout the coordinator keeps one cell per worker thread in flight (so a cell starts
    when it is submitted), enforces ``timeout_s`` from submission, cancels the future
    and records the cell as timed out. The thread itself runs on until the cell returns.

    The cells run on the workers, which must import the same graspds (its version is
    stored with every row).

    Parameters
    ----------
    scheduler : a ``tcp://HOST:PORT`` address, or a connected ``distributed.Client``.
    """

    name = "dask"
    enforces_timeouts = False

    def __init__(self, scheduler: Any):
        try:
            import distributed
        except ImportError:
            raise MissingExtraError('a Dask cluster needs dask.distributed, which is not installed: '
                                    'pip install "graspds[dist]"') from None
        self._distributed = distributed
        if isinstance(scheduler, distributed.Client):
            self.client, self._owned = scheduler, False
        else:
            try:
                self.client, self._owned = distributed.Client(scheduler, timeout="20s"), True
            except (OSError, TimeoutError, ValueError) as exc:
                raise ParameterError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
        self.workers = max(1, sum(self.client.nthreads().values()))
        self.capacity = max(IN_FLIGHT_PER_DASK_THREAD * self.workers, MIN_IN_FLIGHT_DASK)
        self._completed = distributed.as_completed(with_results=True, raise_errors=False)
        self._results: dict[Any, Any] = {}

    def with_timeouts(self) -> None:
        """One cell per worker thread in flight (timeouts count from submission)."""
        self.capacity = self.workers

    def submit(self, fn: Callable[..., Any], calls: list[tuple[Any, ...]]) -> list[Any]:
        """Futures of ``fn(*args)`` for every ``args`` in ``calls`` (one ``Client.map``)."""
        if not calls:
            return []
        futures = self.client.map(fn, *zip(*calls), pure=False)
        self._completed.update(futures)
        return futures

    def wait(self, pending: Iterable[Any], timeout: float) -> list[Any]:
        """Futures finished since the last call (their results already fetched by Dask's
        ``as_completed``), waiting up to ``timeout`` seconds for the first."""
        end = time.monotonic() + timeout
        while True:
            batch = self._completed.next_batch(block=False)
            if batch:
                for future, result in batch:
                    self._results[future] = result
                return [future for future, _ in batch]
            if time.monotonic() >= end:
                return []
            time.sleep(DASK_POLL_S)

    def outcomes(self, done: list[Any]) -> list[dict[str, Any]]:
        """The outcome dictionaries of finished futures (an error of Dask itself, e.g. a
        worker that died too often, as a failed outcome)."""
        out = []
        for future in done:
            result = self._results.pop(future)
            out.append(result if isinstance(result, dict)
                       else failure_outcome(f"{type(result).__name__}: {result}"))
        return out

    def cancel(self, future: Any) -> None:
        future.cancel()

    def close(self) -> None:
        if self._owned:
            self.client.close()
