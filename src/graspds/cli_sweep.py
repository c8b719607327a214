"""The sweep commands of the command line: ``graspds sweep``, ``graspds report`` and
``graspds bench sweep`` (registered on the app by :func:`add_sweep_commands`)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from .errors import ParameterError


def sweep(
    file: Annotated[Path, typer.Argument(metavar="FILE", help="Sweep file (TOML, see graspds.sweep.spec).")],
    db: Annotated[Path, typer.Option(help="Results database (SQLite; created, or resumed when it exists).")],
    scheduler: Annotated[str | None, typer.Option(help="Run on this Dask scheduler (tcp://HOST:PORT) "
                                                       "instead of local processes.")] = None,
    workers: Annotated[int | None, typer.Option(help="Local processes (default: the CPU count).")] = None,
    retry_failed: Annotated[bool, typer.Option(help="Run failed and timed-out cells again.")] = False,
    progress: Annotated[bool, typer.Option(help="Show the progress bar.")] = True,
) -> None:
    """Run a parameter sweep; every finished cell is stored at once, re-running resumes."""
    from .sweep import DaskExecutor, LocalExecutor, ResultStore, load_sweep, run_sweep
    from .sweep.progress import SweepProgressBar

    console = Console()
    spec = load_sweep(file)
    if scheduler is not None and workers is not None:
        raise ParameterError("--workers sets local processes; with --scheduler the cluster decides")
    executor = DaskExecutor(scheduler) if scheduler is not None else LocalExecutor(workers)
    try:
        with ResultStore(db) as store, SweepProgressBar(spec.name, console, disable=not progress) as bar:
            run = run_sweep(spec, store, executor, retry_failed=retry_failed, progress=bar)
    finally:
        executor.close()
    console.print(f"sweep {spec.name}: {run.cells} cells, {run.skipped} already stored; ran {run.ran} "
                  f"on {executor.name} ({executor.workers} workers) in {run.wall_s:.1f} s: "
                  f"{run.ok} ok, {run.failed} failed, {run.timeout} timed out -> {db}", highlight=False)


def report(
    db: Annotated[Path, typer.Option(help="Results database written by graspds sweep.")],
    plots: Annotated[Path | None, typer.Option(help="Folder for PNG plots.")] = None,
    out: Annotated[Path | None, typer.Option("-o", "--out", help="Also write the Markdown here.")] = None,
    sweep_name: Annotated[list[str] | None, typer.Option("--sweep", help="Only this sweep (repeatable).")] = None,
) -> None:
    """Best parameters per problem and tables (Markdown), plots of metric vs parameter (PNG)."""
    from .sweep import ResultStore, sweep_report, write_report_plots

    if not db.is_file():
        raise ParameterError(f"--db {db}: no such database (run graspds sweep FILE --db {db} first)")
    with ResultStore(db) as store:
        known = store.sweeps()
        for name in sweep_name or []:
            if name not in known:
                raise ParameterError(f"--sweep {name}: not in {db} (it holds {', '.join(sorted(known)) or 'no sweep'})")
        text = sweep_report(store, sweep_name)
        written = write_report_plots(store, plots, sweep_name) if plots is not None else []
    typer.echo(text)
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text + "\n")
        typer.echo(f"wrote {out}")
    if written:
        typer.echo(f"wrote {len(written)} plots to {plots}")


def bench_sweep(
    json_path: Annotated[Path, typer.Option("--json", help="Report to write.")],
    plots: Annotated[Path | None, typer.Option(help="Folder for PNGs.")] = None,
    cells: Annotated[int, typer.Option(help="Cells per measured sweep.")] = 1000,
    quick: Annotated[bool, typer.Option(help="Fewer cells (200) and one repeat.")] = False,
) -> None:
    """Sweep machinery: trivial-cell throughput and per-cell overhead, local processes vs LocalCluster."""
    from .bench import sweep as sweep_bench
    from .cli import _print_summary, console

    if cells < 10:
        raise ParameterError(f"--cells {cells}: give at least 10")
    with console.status("sweep bench: trivial cells on local processes and a 2-worker LocalCluster..."):
        result = sweep_bench.run(json_path, plots, cells=cells, quick=quick)
    _print_summary(result, json_path)


def add_sweep_commands(app: typer.Typer, bench_app: typer.Typer) -> None:
    """Register ``sweep`` and ``report`` on ``app`` and ``sweep`` on ``bench_app``."""
    app.command("sweep")(sweep)
    app.command("report")(report)
    bench_app.command("sweep")(bench_sweep)
