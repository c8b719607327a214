"""The gsvm bench: the gradient-constrained SVM's applications of thesis Sec. 4.4, plus scaling.

``graspds bench gsvm --json PATH [--plots DIR]`` runs :func:`run`:

1. ``sine``: 10 sin(x) with and without gradient constraints, few-data and large-noise
   cases, and the nu sweep of Table 4.1b (:mod:`.sine`);
2. ``surface``: implicit surface of a synthetic cup from 300 points and normals, with a
   marching-cubes render (:mod:`.surface`);
3. ``energy``: a two-basin energy function / classifier from two sets of trajectories
   (:mod:`.energy`, Fig. 4.5);
4. ``scaling``: training time against the number of constraints for SMO, the QP
   backend and libsvm, and the single-point query cost (:mod:`.scaling`).

Every random draw comes from one ``numpy.random.Generator`` seeded with ``seed``, and
each application gets its own child generator so their results do not depend on
which others ran.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..report import write_report


def target_checks(summary: dict[str, Any]) -> dict[str, Any]:
    """The issue's targets as booleans (None where the figure is missing).

    * sine few-data: with-gradient errors no worse than Table 4.1a (0.72, 0.73) and at
      least 4x lower than without, for value and gradient;
    * SMO at least 10x faster than the QP backend at 4,000 constraints, with the same
      dual objective (largest relative difference over the sizes both solved <= 1e-6);
    * value-only SMO within 3x of libsvm;
    * single-point ``decision_function`` + ``gradient`` <= 10 us with 20 SVs in 3-D.
    """
    def ok(value, test):
        return None if value is None else bool(test(value))

    s = summary
    return {
        "target_sine_few_met": bool(
            s["sine_few_value_rmse_grad"] <= 0.72 and s["sine_few_grad_rmse_grad"] <= 0.73
            and s["sine_few_value_rmse_nograd"] >= 4 * s["sine_few_value_rmse_grad"]
            and s["sine_few_grad_rmse_nograd"] >= 4 * s["sine_few_grad_rmse_grad"]),
        "target_smo_vs_qp_met": ok(s.get("smo_vs_qp_speedup_at_4000"), lambda v: v >= 10
                                   and (s.get("smo_qp_objective_rel_diff_max") or 0.0) <= 1e-6),
        "target_smo_vs_libsvm_met": ok(s.get("smo_vs_libsvm_slowdown_value_only"),
                                       lambda v: v <= 3),
        "target_query_met": ok(s.get("query_us_p50_20sv"), lambda v: v <= 10),
    }


def run(json_path: str | os.PathLike, plots_dir: str | os.PathLike | None = None,
        quick: bool = False, seed: int = 0) -> dict[str, Any]:
    """Run the four gsvm applications and write the report.

    Parameters
    ----------
    json_path : path
        Where the JSON report goes (parents created).
    plots_dir : path, optional
        Directory for ``gsvm_sine.png``, ``gsvm_cup.png``, ``gsvm_two_basin.png`` and
        ``gsvm_scaling.png``; no plots when omitted.
    quick : bool
        Smaller problems and fewer draws (a smoke run of well under a minute).
    seed : int
        Seed of the generator all problems are drawn from.

    Returns
    -------
    dict
        The report (``suite``, ``version``, ``machine``, ``rows``, ``summary``).
    """
    from .energy import run_energy
    from .scaling import BUDGET_S, run_query_timing, run_scaling
    from .sine import run_sine, test_grid
    from .surface import run_surface

    rng_sine, rng_surface, rng_energy, rng_scaling = (
        np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(4))
    rows: list[dict[str, Any]] = []
    summary: dict[str, Any] = {"quick": quick, "seed": seed}

    stamps = [time.perf_counter()]
    sine_rows, sine_summary, sine_examples = run_sine(quick, rng_sine)
    stamps.append(time.perf_counter())
    surface_rows, surface_summary, surface_plot = run_surface(quick, rng_surface)
    stamps.append(time.perf_counter())
    energy_rows, energy_summary, energy_plot = run_energy(quick, rng_energy)
    stamps.append(time.perf_counter())
    scaling_rows, scaling_summary = run_scaling(quick, rng_scaling)
    stamps.append(time.perf_counter())
    query_summary = run_query_timing()
    stamps.append(time.perf_counter())
    for name, a, b in zip(("sine", "surface", "energy", "scaling", "query"), stamps, stamps[1:]):
        summary[f"{name}_wall_s"] = b - a
    for part_rows, part_summary in ((sine_rows, sine_summary), (surface_rows, surface_summary),
                                    (energy_rows, energy_summary),
                                    (scaling_rows, scaling_summary), ([], query_summary)):
        rows.extend(part_rows)
        summary.update(part_summary)
    summary.update(target_checks(summary))
    summary["wall_s"] = time.perf_counter() - stamps[0]

    if plots_dir is not None:
        from .plots import plot_scaling, plot_sine, plot_surface, plot_two_basin

        out = Path(plots_dir)
        out.mkdir(parents=True, exist_ok=True)
        plot_sine(sine_examples, test_grid(), out / "gsvm_sine.png")
        plot_surface(*surface_plot, out / "gsvm_cup.png")
        plot_two_basin(*energy_plot, out / "gsvm_two_basin.png")
        plot_scaling(scaling_rows, BUDGET_S, out / "gsvm_scaling.png")
    return write_report("gsvm", rows, summary, json_path)
