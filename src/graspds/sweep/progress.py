"""A rich progress bar for a running sweep: cells done, failed, remaining, and an ETA."""

from __future__ import annotations

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn


class SweepProgressBar:
    """Progress of one run of a sweep (use as a context manager around :func:`run_sweep`).

    The line reads ``name  [bar]  12/40  done 10 · failed 2 · remaining 28  0:00:31 < 0:01:10``;
    ``failed`` counts failed and timed-out cells, the ETA is rich's estimate from the
    recent completion rate.
    """

    def __init__(self, name: str, console: Console | None = None, disable: bool = False):
        self.name = name
        self._progress = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("done {task.fields[done]} · failed {task.fields[failed]} · remaining {task.fields[remaining]}"),
            TimeElapsedColumn(), TextColumn("<"), TimeRemainingColumn(),
            console=console, disable=disable)
        self._task = None
        self.done = self.failed = self.total = 0

    def __enter__(self) -> SweepProgressBar:
        self._progress.start()
        return self

    def __exit__(self, *exc) -> None:
        self._progress.stop()

    def start(self, total: int, skipped: int) -> None:
        self.total = total
        label = self.name + (f" ({skipped} already stored)" if skipped else "")
        self._task = self._progress.add_task(label, total=total, done=0, failed=0, remaining=total)

    def advance(self, status: str) -> None:
        if status == "ok":
            self.done += 1
        else:
            self.failed += 1
        self._progress.update(self._task, advance=1, done=self.done, failed=self.failed,
                              remaining=self.total - self.done - self.failed)
