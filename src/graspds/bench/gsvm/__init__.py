"""The gsvm bench: the gradient-constrained SVM's applications of thesis Sec. 4.4, plus scaling.

``graspds bench gsvm --json PATH [--plots DIR] [--seed N]`` runs :func:`run`:

1. ``sine``: 10 sin(x) with and without gradient constraints, Table 4.1a under both
   readings of the thesis' kernel width, 30 random draws per cell, and the nu sweep
   of Table 4.1b (:mod:`.sine`);
2. ``surface``: implicit surface of a synthetic cup from 300 points and normals, with a
   marching-cubes render (:mod:`.surface`);
3. ``energy``: a two-basin energy function / classifier from two sets of trajectories
   (:mod:`.energy`, Fig. 4.5);
4. ``scaling``: training time against the number of constraints for SMO, Clarabel,
   OSQP and libsvm at matched tolerances, and the single-point query cost
   (:mod:`.scaling`).

Seeds: every random draw comes from one ``numpy.random.Generator`` seeded with ``seed``,
and each application gets its own child generator so their results do not depend on
which others ran. :data:`REPORT_SEED` (the CLI default) was never run while constants
were chosen; the constants below were chosen on :data:`DEVELOPMENT_SEEDS`.

Timings: each one comes with an in-run reference, so that it reads as a ratio on any
machine (``<name>_vs_<reference>`` keys): scaling fits against libsvm's value-only fit
of the same size, queries against the NumPy reference expansion and libsvm's
one-point predict, and the per-application wall times against
``reference_libsvm_2000_s``, libsvm's fit of one fixed 2,000-point value-only
two-basin problem (position noise 1.0, ``tol = 1e-3``, median of 5) measured at the
start of the run.

Constants chosen from bench outcomes (on the development seeds), with the outcome that
chose each and where the run without it is reported:

* sine, the ``scaled`` reading of sigma = 0.3 (a width on inputs scaled to [0, 1]):
  read as a Gaussian width on the raw domain, the few-data fits collapsed to the
  bias between points (value RMSE ~4 with or without gradients). Reported beside the
  ``rbf_d`` reading (App. A.3's ``exp(-d |x - z|^2)``, d = 0.3), which needs no choice;
  the raw-width reading is the first point of the width sweep (``sine_sigma`` rows).
* sine, stratified placement of the 5 few-data points: i.i.d. draws often left half
  the period empty and both fits failed in the gap. The headline cells now use random
  draws as the thesis did; stratified is the ablation column (``t41_*_stratified_*``).
* scaling, SMO ``tol = 1e-6``: at 1e-3 the SMO objective stayed up to ~1e-2 relative
  above the optimum. Both tolerances are now run and reported with their objective
  and KKT gaps (``*_tol1e-3_*``, ``*_tol1e-6_*``).
* scaling, ``FEASIBLE_RESIDUAL = 1e-6`` (which runs may define the best objective of a
  size): first 1e-9, which on the report seed (17) left the noisy family without a
  reference objective, because SMO's exact polish and the QP solvers meet the bias
  equality only to ~1e-8..1e-5. A measurement fix chosen from a report-seed outcome.
* scaling, position noise 0.15 of the ``clean`` family (problems that are not
  trivially separable) and 1.0 of the ``noisy`` stress family (the regime where SMO
  is slow): both families are reported, the noisy one with ``_noisy`` keys.
* surface, fixed bias ``b = 2``: with a learned bias the values-only fit is the
  constant ``h = 1``, with ``b <= 1`` the level set grows an outer shell. No run
  without it is reported.
* surface, gradient tube 0.1: makes the gradient multipliers sparse (cf. the thesis'
  374 of 900). No run without it is reported.
* energy, the nu form (nu = 0.2) of the plotted gradient set: the plain form's optimum
  is nearly flat; the plain variant is reported beside it.
* The SMO solver's own heuristics (subspace Newton steps, exact polish; library
  constants of :mod:`graspds.svm.smo`) were tuned on scaling problems of the
  development seed; the Clarabel and OSQP runs on the same data show what they buy.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..report import write_report

REPORT_SEED = 17
"""The CLI's default seed: never run while the constants above were chosen."""
DEVELOPMENT_SEEDS = (0,)
"""Seeds the constants were chosen on (the bench's default before report seeds existed)."""


def target_checks(summary: dict[str, Any]) -> dict[str, Any]:
    """The issue's targets as booleans (None where the figure is missing).

    * sine few-data, random placement, per reading: with-gradient mean errors no worse
      than Table 4.1a (0.72, 0.73) and at least 4x lower than without (value and slope);
    * SMO at least 10x faster than Clarabel at the reference size at matched accuracy
      (both objectives within ``scaling_matched_gap`` of the best one), with the same
      dual objective at tol 1e-6 (largest relative difference over the sizes <= 1e-6);
    * value-only SMO within 3x of libsvm at matched accuracy;
    * single-point ``decision_function`` + ``gradient`` <= 10 us with 20 SVs in 3-D.
    """
    def ok(value, test):
        return None if value is None else bool(test(value))

    s = summary
    out: dict[str, Any] = {}
    for reading in ("rbf_d", "scaled"):
        k = f"t41_{reading}_few_random"
        out[f"target_sine_few_met_{reading}"] = bool(
            s[f"{k}_with_value_rmse_mean"] <= 0.72 and s[f"{k}_with_slope_rmse_mean"] <= 0.73
            and s[f"{k}_value_ratio_without_over_with"] >= 4
            and s[f"{k}_slope_ratio_without_over_with"] >= 4)
    out["target_smo_vs_qp_met"] = ok(
        s.get("smo_vs_clarabel_speedup_at_ref_matched"),
        lambda v: v >= 10 and (s.get("smo_clarabel_objective_rel_diff_max_tol1e-6") or 0.0) <= 1e-6)
    out["target_smo_vs_libsvm_met"] = ok(s.get("smo_value_only_vs_libsvm_slowdown_at_ref_matched"),
                                         lambda v: v <= 3)
    out["target_query_met"] = ok(s.get("query_us_p50_20sv"), lambda v: v <= 10)
    return out


def reference_libsvm_seconds(repeats: int = 5) -> float:
    """libsvm's fit of one fixed value-only two-basin problem (2,000 points, noise 1.0, tol 1e-3), median."""
    from .scaling import _fit_libsvm, scaling_points

    X, _, y = scaling_points(2000, 1.0, np.random.default_rng(12345))
    _fit_libsvm(1e-3, X, y)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        _fit_libsvm(1e-3, X, y)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def run(json_path: str | os.PathLike, plots_dir: str | os.PathLike | None = None,
        quick: bool = False, seed: int = REPORT_SEED) -> dict[str, Any]:
    """Run the four gsvm applications and write the report.

    Parameters
    ----------
    json_path : path
        Where the JSON report goes (parents created).
    plots_dir : path, optional
        Directory for ``gsvm_sine.png``, ``gsvm_table41.png``, ``gsvm_cup.png``,
        ``gsvm_two_basin.png`` and ``gsvm_scaling.png``; no plots when omitted.
    quick : bool
        Smaller problems and fewer draws (a smoke run of well under a minute).
    seed : int
        Seed of the generator all problems are drawn from (default :data:`REPORT_SEED`;
        :data:`DEVELOPMENT_SEEDS` are the ones the constants were chosen on).

    Returns
    -------
    dict
        The report (``suite``, ``version``, ``machine``, ``rows``, ``summary``).
    """
    from .energy import run_energy
    from .scaling import BUDGET_S, run_query_timing, run_scaling
    from .sine import READINGS, THESIS_TABLE_41A, run_sine, test_grid
    from .surface import run_surface

    rng_sine, rng_surface, rng_energy, rng_scaling = (
        np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(4))
    rows: list[dict[str, Any]] = []
    summary: dict[str, Any] = {"quick": quick, "seed": seed,
                               "seed_is_report_seed": seed not in DEVELOPMENT_SEEDS,
                               "development_seeds": ",".join(map(str, DEVELOPMENT_SEEDS))}

    reference_s = reference_libsvm_seconds()
    summary["reference_libsvm_2000_s"] = reference_s
    stamps = [time.perf_counter()]
    sine_rows, sine_summary, sine_plot = run_sine(quick, rng_sine)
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
        summary[f"{name}_wall_s_vs_libsvm_2000"] = (b - a) / reference_s
    for part_rows, part_summary in ((sine_rows, sine_summary), (surface_rows, surface_summary),
                                    (energy_rows, energy_summary),
                                    (scaling_rows, scaling_summary), ([], query_summary)):
        rows.extend(part_rows)
        summary.update(part_summary)
    summary.update(target_checks(summary))
    summary["wall_s"] = time.perf_counter() - stamps[0]
    summary["wall_s_vs_libsvm_2000"] = summary["wall_s"] / reference_s

    if plots_dir is not None:
        from .plots import plot_scaling, plot_sine, plot_surface, plot_table41, plot_two_basin

        out = Path(plots_dir)
        out.mkdir(parents=True, exist_ok=True)
        plot_sine(sine_plot["examples"], READINGS, test_grid(), out / "gsvm_sine.png")
        plot_table41(sine_plot["errors"], THESIS_TABLE_41A, out / "gsvm_table41.png")
        plot_surface(*surface_plot, out / "gsvm_cup.png")
        plot_two_basin(*energy_plot, out / "gsvm_two_basin.png")
        plot_scaling(scaling_rows, BUDGET_S, out / "gsvm_scaling.png")
    return write_report("gsvm", rows, summary, json_path)
