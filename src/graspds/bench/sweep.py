"""``graspds bench sweep``: what the sweep machinery costs per cell, and how it scales.

Measured with the trivial cell of :mod:`graspds.sweep.cells` (a grid over ``x``, every
cell stored in a fresh SQLite database, one transaction per cell):

- ``inline``: the coordinator calls the cell and writes its row itself (no executor) —
  the floor set by the cell call and the database write;
- ``raw_pool``: the same cells submitted straight to a 2-process
  ``ProcessPoolExecutor`` with no spec, store or progress (the in-run reference of
  ``sweep_local_vs_raw_pool``);
- ``raw_dask``: the same cells sent with one ``Client.map`` to the 2-worker
  LocalCluster and gathered (the reference of ``sweep_dask_vs_raw_dask``);
- ``local``: :func:`graspds.sweep.run_sweep` on 2 local processes;
- ``dask``: the same on a ``distributed.LocalCluster`` of 2 single-threaded worker
  processes;
- scaling: cells that sleep 5 ms on 1 and on 2 workers of each executor (sleeping, not
  spinning, so the figure is the machinery's and not the shared CPUs').

Workers are started and warmed up (one small sweep) before timing; their start-up is
reported separately as ``*_startup_s``. Zero-work timings are medians of ``repeats``
runs. ``ms_per_cell`` is wall time / cells (with zero-work cells, all of it is
overhead); for the sleeping cells ``overhead_ms_per_cell`` is the wall time beyond the
ideal ``cells * 5 ms / workers``, per cell and per worker slot.
"""

from __future__ import annotations

import os
import tempfile
import time
from concurrent import futures as cf
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import MissingExtraError
from ..sweep import DaskExecutor, LocalExecutor, ResultStore, expand_cells, parse_sweep, run_sweep
from ..sweep.cells import run_trivial
from ..sweep.worker import execute_cell
from .report import write_report

SLEEP_S = 0.005
TARGET_LOCAL_OVERHEAD_MS = 5.0


def trivial_spec(cells: int, sleep_s: float = 0.0, name: str = "bench"):
    """A sweep of ``cells`` trivial cells (``x = 0 .. cells-1``), optionally sleeping."""
    data: dict[str, Any] = {"sweep": {"name": name, "cell": "trivial"}, "grid": {"x": list(range(cells))}}
    if sleep_s:
        data["fixed"] = {"sleep_s": sleep_s}
    return parse_sweep(data, source="bench")


def time_sweep(executor, cells: int, sleep_s: float = 0.0) -> float:
    """Wall seconds of one sweep of ``cells`` trivial cells into a fresh database."""
    with tempfile.TemporaryDirectory() as scratch, ResultStore(Path(scratch) / "bench.sqlite") as store:
        run = run_sweep(trivial_spec(cells, sleep_s), store, executor)
        if run.ok != cells:
            raise RuntimeError(f"bench sweep: {run.ok} of {cells} cells ok ({run})")
        return run.wall_s


def time_inline(cells: int) -> float:
    """Wall seconds of calling the cells and storing them from this process alone."""
    spec = trivial_spec(cells)
    with tempfile.TemporaryDirectory() as scratch, ResultStore(Path(scratch) / "bench.sqlite") as store:
        t0 = time.perf_counter()
        store.register(spec)
        for cell in expand_cells(spec):
            store.record(spec, cell, execute_cell(spec.cell, spec.target, cell.params), "inline")
        return time.perf_counter() - t0


def time_raw_pool(pool: cf.ProcessPoolExecutor, cells: int) -> float:
    """Wall seconds of ``cells`` trivial calls submitted straight to ``pool``."""
    t0 = time.perf_counter()
    pending = [pool.submit(run_trivial, {}, {"x": x}) for x in range(cells)]
    for future in cf.as_completed(pending):
        future.result()
    return time.perf_counter() - t0


@contextmanager
def local_executor(workers: int):
    """A started :class:`LocalExecutor`, closed on exit."""
    executor = LocalExecutor(workers)
    try:
        yield executor
    finally:
        executor.close()


@contextmanager
def dask_executor(workers: int):
    """A :class:`DaskExecutor` on a fresh ``LocalCluster`` of single-threaded worker processes."""
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        yield DaskExecutor(client)


def time_raw_dask(client, cells: int) -> float:
    """Wall seconds of ``cells`` trivial calls sent with one ``Client.map`` and gathered."""
    t0 = time.perf_counter()
    client.gather(client.map(run_trivial, [{}] * cells, [{"x": x} for x in range(cells)], pure=False))
    return time.perf_counter() - t0


def _median(fn, repeats: int) -> float:
    return float(np.median([fn() for _ in range(repeats)]))


def _row(config: str, executor: str, workers: int, cells: int, wall: float, sleep_s: float = 0.0) -> dict[str, Any]:
    row = {"config": config, "executor": executor, "workers": workers, "cells": cells, "cell_sleep_s": sleep_s,
           "wall_s": wall, "cells_per_s": cells / wall, "ms_per_cell": wall / cells * 1e3}
    if sleep_s:
        row["overhead_ms_per_cell"] = (wall - cells * sleep_s / workers) / cells * workers * 1e3
    return row


def run(json_path: str | os.PathLike, plots_dir: str | os.PathLike | None = None, *,
        cells: int = 1000, quick: bool = False) -> dict[str, Any]:
    """Run the sweep bench and write its report (and ``sweep_throughput.png``).

    Raises
    ------
    MissingExtraError
        dask.distributed (the ``dist`` extra) is not installed.
    """
    import multiprocessing

    try:
        import distributed  # noqa: F401
    except ImportError as exc:
        raise MissingExtraError('the sweep bench compares with a Dask LocalCluster: pip install "graspds[dist]"') from exc

    cells = min(cells, 200) if quick else cells
    repeats = 1 if quick else 3
    time_inline(20)
    rows = [_row("inline", "inline", 1, cells, _median(lambda: time_inline(cells), repeats))]
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        time_raw_pool(pool, 20)
        rows.append(_row("raw_pool", "raw_pool", 2, cells, _median(lambda: time_raw_pool(pool, cells), repeats)))
    startup: dict[str, float] = {}
    for workers in (2, 1):
        for name, open_executor in (("local", local_executor), ("dask", dask_executor)):
            t0 = time.perf_counter()
            with open_executor(workers) as executor:
                time_sweep(executor, 4 * workers)
                startup.setdefault(f"{name}_startup_s", time.perf_counter() - t0)
                if workers == 2:
                    rows.append(_row(name, name, 2, cells, _median(lambda: time_sweep(executor, cells), repeats)))
                if workers == 2 and name == "dask":
                    rows.append(_row("raw_dask", "raw_dask", 2, cells,
                                     _median(lambda: time_raw_dask(executor.client, cells), repeats)))
                rows.append(_row(f"{name}_sleep_{workers}w", name, workers, cells,
                                 time_sweep(executor, cells, SLEEP_S), SLEEP_S))
    by = {r["config"]: r for r in rows}
    summary = {
        "cells": cells,
        "repeats": repeats,
        "inline_cells_per_s": by["inline"]["cells_per_s"],
        "raw_pool_cells_per_s": by["raw_pool"]["cells_per_s"],
        "local_cells_per_s": by["local"]["cells_per_s"],
        "dask_cells_per_s": by["dask"]["cells_per_s"],
        "local_ms_per_cell": by["local"]["ms_per_cell"],
        "dask_ms_per_cell": by["dask"]["ms_per_cell"],
        "sweep_local_vs_raw_pool": by["local"]["cells_per_s"] / by["raw_pool"]["cells_per_s"],
        "raw_dask_cells_per_s": by["raw_dask"]["cells_per_s"],
        "sweep_dask_vs_raw_dask": by["dask"]["cells_per_s"] / by["raw_dask"]["cells_per_s"],
        "dask_vs_local": by["dask"]["cells_per_s"] / by["local"]["cells_per_s"],
        "local_sleep_overhead_ms_per_cell": by["local_sleep_2w"]["overhead_ms_per_cell"],
        "dask_sleep_overhead_ms_per_cell": by["dask_sleep_2w"]["overhead_ms_per_cell"],
        "local_2_workers_vs_1": by["local_sleep_2w"]["cells_per_s"] / by["local_sleep_1w"]["cells_per_s"],
        "dask_2_workers_vs_1": by["dask_sleep_2w"]["cells_per_s"] / by["dask_sleep_1w"]["cells_per_s"],
        **startup,
        "target_local_overhead_ms": TARGET_LOCAL_OVERHEAD_MS,
        "local_overhead_target_met": by["local"]["ms_per_cell"] <= TARGET_LOCAL_OVERHEAD_MS,
        "cpu_count": os.cpu_count(),
    }
    if plots_dir is not None:
        plot_throughput(Path(plots_dir) / "sweep_throughput.png", rows)
    return write_report("sweep", rows, summary, json_path)


def plot_throughput(path: Path, rows: list[dict[str, Any]]) -> None:
    """Cells per second of every configuration (zero-work and 5 ms sleeping cells)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2), dpi=100)
    zero = [r for r in rows if not r["cell_sleep_s"]]
    left.bar([r["config"] for r in zero], [r["cells_per_s"] for r in zero], color="tab:blue")
    left.set_yscale("log")
    left.set_ylabel("cells / s")
    left.set_title(f"zero-work cells ({zero[0]['cells']} per sweep)")
    for i, r in enumerate(zero):
        left.text(i, r["cells_per_s"], f"{r['cells_per_s']:.0f}\n{r['ms_per_cell']:.2f} ms", ha="center",
                  va="bottom", fontsize=8)
    sleeping = [r for r in rows if r["cell_sleep_s"]]
    for executor, color in (("local", "tab:green"), ("dask", "tab:orange")):
        mine = sorted((r for r in sleeping if r["executor"] == executor), key=lambda r: r["workers"])
        right.plot([r["workers"] for r in mine], [r["cells_per_s"] for r in mine], "o-", color=color, label=executor)
    ideal = 1.0 / SLEEP_S
    right.plot([1, 2], [ideal, 2 * ideal], "k--", lw=1, label="ideal (no overhead)")
    right.set_xticks([1, 2])
    right.set_xlabel("workers")
    right.set_ylabel("cells / s")
    right.set_title(f"cells sleeping {SLEEP_S * 1e3:.0f} ms: scaling with workers")
    right.legend()
    right.grid(alpha=0.3)
    left.set_ylim(top=max(r["cells_per_s"] for r in zero) * 4)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
