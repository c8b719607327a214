"""What runs on a worker: one cell, timed, with its failure or timeout caught as data.

:func:`execute_cell` never raises for a problem of the cell itself: it returns an
outcome dictionary (status ``ok``, ``failed`` or ``timeout``, metrics, error text,
timings, host, process id, versions) that the coordinating process writes to the store.
"""

from __future__ import annotations

import math
import os
import signal
import socket
import threading
import time
import traceback
from contextlib import contextmanager
from functools import lru_cache
from typing import Any

from .cells import RUNNERS

MAX_ERROR_CHARS = 4000


class CellTimeout(Exception):
    """A cell ran longer than the sweep's ``timeout_s``."""


@lru_cache(maxsize=1)
def worker_versions() -> dict[str, str]:
    """Versions of Python and the numerical libraries in this worker process."""
    from .. import __version__
    from ..bench.report import machine_info

    info = machine_info()
    return {"graspds": __version__, **{k: str(info[k]) for k in ("python", "numpy", "scipy", "scikit_learn", "numba")}}


@lru_cache(maxsize=1)
def _thread_pools():
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


def single_threaded_blas():
    """Context in which BLAS/OpenMP use one thread (cells are the parallelism; it also
    makes results independent of the executor); the previous limits come back on exit."""
    return _thread_pools().limit(limits=1)


def signal_timeouts_available() -> bool:
    """Whether :func:`deadline` can interrupt a cell here (main thread, POSIX)."""
    return hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()


@contextmanager
def deadline(seconds: float | None):
    """Raise :class:`CellTimeout` in the body after ``seconds`` (SIGALRM; main thread only,
    elsewhere a no-op: the coordinator then enforces the limit)."""
    if seconds is None or not signal_timeouts_available():
        yield
        return

    def expire(signum, frame):
        raise CellTimeout(f"cell exceeded its timeout of {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _plain_metric(value: Any) -> Any:
    if hasattr(value, "item"):
        value = value.item()
    if isinstance(value, bool):
        return float(value)
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def execute_cell(kind: str, target: dict[str, Any], params: dict[str, Any], metrics: tuple[str, ...] = (),
                 timeout_s: float | None = None) -> dict[str, Any]:
    """Run one cell and describe what happened.

    Parameters
    ----------
    kind, target : the cell function (:data:`graspds.sweep.cells.RUNNERS`) and its target.
    params : the cell's parameters.
    metrics : names to keep (empty: all); a missing name fails the cell.
    timeout_s : limit in seconds, enforced here when the cell runs on a main thread.

    Returns
    -------
    dict
        ``status`` (``ok``/``failed``/``timeout``), ``metrics`` (dict or None),
        ``error`` (text or None), ``started_at``/``finished_at`` (Unix s), ``wall_s``,
        ``host``, ``pid``, ``versions``.
    """
    started, t0 = time.time(), time.perf_counter()
    status, kept, error = "ok", None, None
    try:
        with single_threaded_blas(), deadline(timeout_s):
            values = RUNNERS[kind](target, params)
        missing = [m for m in metrics if m not in values]
        if missing:
            raise KeyError(f"the cell returned no metric {missing[0]!r} (it has: {', '.join(values)})")
        kept = {k: _plain_metric(values[k]) for k in (metrics or values)}
    except CellTimeout as exc:
        status, error = "timeout", str(exc)
    except Exception as exc:  # noqa: BLE001 - a failing cell is data, the sweep goes on
        status = "failed"
        trace = "".join(traceback.format_exception(exc))
        error = f"{type(exc).__name__}: {exc}\n{trace}"[:MAX_ERROR_CHARS]
    wall = time.perf_counter() - t0
    if status == "ok" and timeout_s is not None and wall > timeout_s:
        status, kept, error = "timeout", None, f"cell exceeded its timeout of {timeout_s:g} s (ran {wall:.3g} s)"
    return {"status": status, "metrics": kept, "error": error, "started_at": started,
            "finished_at": time.time(), "wall_s": wall, "host": socket.gethostname(), "pid": os.getpid(),
            "versions": worker_versions()}
