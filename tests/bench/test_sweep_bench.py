"""``graspds bench sweep``: its measuring pieces (the full bench starts clusters; run it from the CLI)."""

import pytest

from graspds.bench.sweep import _row, plot_throughput, time_inline, trivial_spec
from graspds.sweep import expand_cells


def test_trivial_sweeps_have_the_asked_cells_and_sleep():
    spec = trivial_spec(50, sleep_s=0.005)
    cells = expand_cells(spec)
    assert len(cells) == 50 and {c.params["sleep_s"] for c in cells} == {0.005}


def test_rows_derive_rates_and_overheads_and_plot(tmp_path):
    wall = time_inline(30)
    rows = [_row("inline", "inline", 1, 30, wall)]
    assert rows[0]["cells_per_s"] == 30 / wall and rows[0]["ms_per_cell"] == wall / 30 * 1e3
    for executor in ("local", "dask"):
        for workers in (1, 2):
            rows.append(_row(f"{executor}_sleep_{workers}w", executor, workers, 100, 0.5 / workers + 0.1, 0.005))
    assert rows[-1]["overhead_ms_per_cell"] == pytest.approx((0.35 - 100 * 0.005 / 2) / 100 * 2 * 1e3)
    plot_throughput(tmp_path / "sweep_throughput.png", rows)
    assert (tmp_path / "sweep_throughput.png").stat().st_size > 10_000
