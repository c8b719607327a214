"""Parameter sweeps: a TOML sweep file expanded into cells, run on local processes or a
Dask cluster, each finished cell stored in SQLite (resumable, crash-safe), and reported
as Markdown tables and PNG plots.

Typical use::

    spec = load_sweep("examples/sweeps/lasa_seds.toml")
    with ResultStore("results.sqlite") as store:
        executor = LocalExecutor(workers=2)
        try:
            run = run_sweep(spec, store, executor)
        finally:
            executor.close()
        print(sweep_report(store))
"""

from .executors import DaskExecutor, LocalExecutor
from .report import sweep_report, write_report_plots
from .runner import SweepRun, run_sweep
from .search import Cell, expand_cells
from .spec import SweepSpec, load_sweep, parse_sweep
from .store import ResultStore

__all__ = ["Cell", "DaskExecutor", "LocalExecutor", "ResultStore", "SweepRun", "SweepSpec", "expand_cells",
           "load_sweep", "parse_sweep", "run_sweep", "sweep_report", "write_report_plots"]
