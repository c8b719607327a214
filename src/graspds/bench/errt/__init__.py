"""The errt bench: energy maps and Energy-RRT against cost-map planners (thesis Ch. 5).

``graspds bench errt --json PATH [--plots DIR] [--seeds N] [--seed S]`` runs :func:`run`:

1. the 2-D ``simple``, ``wavy`` and ``localmin`` problems (Figs. 5.1, 5.5, 5.6): energy
   and cost maps from the same demonstrations, N start states around the
   demonstrations, every planner of :data:`.planners.PLANNERS` from each (same
   validity checker, goal test, step and time limit);
2. the start-variance sweep on ``localmin`` (Fig. 5.7): start spread up to 50 % of the
   space;
3. the planar bar robot through two corridors (Figs. 5.8-5.9, :mod:`.hybrid_toy`):
   hybrid eRRT against eRRT-OA, TSRRT and J+RRT (pGoal 0.4, 0.8) in (x, y, theta);
4. goal regions (Figs. 5.13-5.14, :mod:`.goal_regions`): demonstrations ending on two
   patches of an object, a cap making one patch unreachable, every 2-D planner with
   the same two-patch goal test, both cap placements;
5. incremental replanning on the bar robot (:func:`.hybrid_toy.run_replanning`):
   hybrid eRRT's ``replan`` after the wall or the goal moves 5 cm, against a fresh plan;
6. the simulated 7-DoF arm through a window of side 0.6-0.25 m (Figs. 5.10-5.12,
   :mod:`.window`): hybrid eRRT against J+RRT (pGoal 0.4, 0.8) and OMPL's RRTConnect and
   RRT, 180 s per run (``window_time_limit``).

``kinds`` names the parts to run: the 2-D kinds, ``"corridors"``, ``"replan"``,
``"patches"`` and ``"window"`` (default: all of them in a full run, the 2-D kinds in a
quick one).

Seeds: ``--seed`` (default :data:`REPORT_SEED`) seeds the demonstration draws, the
starts and the planners; the constants of :mod:`.problems` were chosen on seeds 0-20,
never on the report seed; those of :mod:`.window` on its development seeds.

Timing references (``<name>_vs_<reference>``, measured in the same run): energy queries
against the NumPy expansion; energy-map fits against scikit-learn's ``OneClassSVM``
(libsvm) on the same samples and kernel (``fit_s_<kind>_vs_libsvm_oneclass``,
``window_fit_s_vs_libsvm_oneclass``); eRRT's median planning time on each 2-D kind
against OMPL RRTConnect's on the same problem (``errt_median_s_<kind>_vs_ompl_rrtconnect``);
the bar robot's planning times in units of one collision check
(``time_s_median_corridors_<p>_vs_collision_check``); the window problem's against hybrid
eRRT's and one collision check (:func:`.window.window_summary`,
:func:`.window.add_check_references`).
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import ParameterError
from ..report import write_report
from .planners import PLANNERS, available, make_planner  # noqa: F401 (re-exported)
from .problems import KERNEL_SIGMA, KINDS, START_SD, draw_start, fit_maps, problem
from .runs import check_time_s, oneclass_fit_s, run_row, stats

PARTS = KINDS + ("corridors", "replan", "patches", "window")
"""Every part of the bench (the default ``kinds`` of a full run)."""
REPORT_SEED = 2026
"""Default seed of the report runs (never used while choosing constants)."""
VARIANCE_FRACTIONS = (0.05, 0.1, 0.2, 0.35, 0.5)
"""Start spreads of the Fig. 5.7 sweep, as standard deviation / side of the space."""
SWEEP_PLANNERS = ("eRRT", "RRT", "hRRT", "GRRT1")


def _query_timing(maps) -> dict[str, float]:
    """Median single-state energy query (compiled) against the NumPy reference expansion."""
    from ...svm import expansion, make_kernel

    svm = maps.energy.svm_
    kern = make_kernel(svm.kernel, svm.gamma, svm.degree, svm.coef0)
    args = (svm.sv_points_, svm.sv_directions_, svm.sv_is_value_, svm.sv_coef_)
    x = np.array([0.5, 0.5])
    X = x[None, :]

    def numpy_value_and_gradient():
        return expansion.value(kern, X, *args, svm.bias_), expansion.gradient(kern, X, *args)


    def median_us(f, n=2000):
        f()
        t = []
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(n):
                f()
            t.append((time.perf_counter() - t0) / n * 1e6)
        return float(np.median(t))
    fast = median_us(lambda: maps.energy.value_and_gradient(x))
    ref = median_us(numpy_value_and_gradient, n=200)
    return {"energy_query_us_p50": fast, "energy_query_numpy_us_p50": ref,
            "energy_query_vs_numpy": fast / ref}


def run(json_path: str | os.PathLike, plots_dir: str | os.PathLike | None = None,
        quick: bool = False, n_seeds: int = 10, seed: int = REPORT_SEED,
        kinds: tuple[str, ...] | None = None, window_time_limit: float | None = None) -> dict[str, Any]:
    """Run the errt bench and write the report (see the module docstring).

    Parameters
    ----------
    n_seeds : int
        Start states (and planner seeds) per problem.
    quick : bool
        Two starts, 2 s limit, no sweep (a smoke run).
    kinds : tuple of str, optional
        Parts of :data:`PARTS` to run (the sweep needs ``"localmin"``); default: all in a
        full run, the 2-D kinds in a quick one.
    window_time_limit : float, optional
        Limit per window run (s; default 180, in a quick run 5).
    """
    if kinds is None:
        kinds = KINDS if quick else PARTS
    unknown = [k for k in kinds if k not in PARTS]
    if unknown or not kinds:
        raise ParameterError(f"kinds: unknown or no parts {unknown}; choose from {', '.join(PARTS)}")
    if window_time_limit is not None and not window_time_limit > 0:
        raise ParameterError(f"window_time_limit={window_time_limit}: give a positive number of seconds")
    time_limit = 2.0 if quick else 10.0
    n_seeds = 2 if quick else n_seeds
    names = available(PLANNERS)
    rng_maps, rng_starts, rng_sweep, rng_hybrid, rng_patches, rng_replan, rng_window = (
        np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(7))
    rows: list[dict] = []
    summary: dict[str, Any] = {"quick": quick, "seed": seed, "n_seeds": n_seeds, "time_limit_s": time_limit}
    examples: dict[str, dict] = {}
    maps_by_kind = {}
    t_start = time.perf_counter()
    for kind in (k for k in kinds if k in KINDS):
        maps = fit_maps(kind, rng_maps)
        maps_by_kind[kind] = maps
        summary[f"fit_s_{kind}"] = maps.fit_s
        summary[f"fit_s_{kind}_vs_libsvm_oneclass"] = maps.fit_s / oneclass_fit_s(
            maps.demos, 1.0 / (2.0 * KERNEL_SIGMA**2))
        starts = [draw_start(maps, START_SD, rng_starts) for _ in range(n_seeds)]
        examples[kind] = {}
        for k, x0 in enumerate(starts):
            prob = problem(maps, x0, time_limit)
            for name in names:
                row, res = run_row(maps, name, make_planner(name, maps), prob, seed + k, experiment="problems")
                rows.append(row)
                if k == 0:
                    examples[kind][name] = res
        for name in names:
            st = stats([r for r in rows if r["problem"] == kind and r["planner"] == name
                        and r["experiment"] == "problems"])
            for key, v in st.items():
                summary[f"{key}_{kind}_{name}"] = v
    if not quick and "localmin" in kinds:
        maps = maps_by_kind["localmin"]
        for frac in VARIANCE_FRACTIONS:
            for k in range(n_seeds):
                x0 = draw_start(maps, frac, rng_sweep)
                prob = problem(maps, x0, time_limit)
                for name in SWEEP_PLANNERS:
                    row, _ = run_row(maps, name, make_planner(name, maps), prob, seed + k,
                                     experiment="variance", start_sd_fraction=frac)
                    rows.append(row)
    hybrid_example = None
    if "corridors" in kinds:
        from .hybrid_toy import HYBRID_PLANNERS, run_corridors

        hybrid_rows, hybrid_example = run_corridors(n_seeds, 2 * time_limit, seed, rng_hybrid)
        rows.extend(hybrid_rows)
        body = hybrid_example[0]
        check_s = check_time_s(body, np.array([0.1, 0.5, 0.0]))
        summary["collision_check_us_corridors"] = check_s * 1e6
        for name in HYBRID_PLANNERS:
            for key, v in stats([r for r in hybrid_rows if r["planner"] == name]).items():
                summary[f"{key}_corridors_{name}"] = v
            summary[f"time_s_median_corridors_{name}_vs_collision_check"] = (
                summary[f"time_s_median_corridors_{name}"] / check_s)
    if "replan" in kinds:
        from .hybrid_toy import replan_summary, run_replanning

        replan_rows = run_replanning(n_seeds, 2 * time_limit, seed, rng_replan)
        rows.extend(replan_rows)
        summary.update(replan_summary(replan_rows))
    patches = None
    if "patches" in kinds:
        from .goal_regions import patch_summary, run_patches

        patch_rows, patch_maps, patch_examples = run_patches(n_seeds, time_limit, seed, rng_patches)
        rows.extend(patch_rows)
        summary.update(patch_summary(patch_rows))
        summary["fit_s_two_patches"] = patch_maps.fit_s
        patches = (patch_maps, patch_examples)
    window = None
    if "window" in kinds:
        from .window import QUICK_SIDES, QUICK_WINDOW_PLANNERS, TIME_LIMIT, WINDOW_PLANNERS, WINDOW_SIDES, run_window

        limit = window_time_limit if window_time_limit is not None else (5.0 if quick else TIME_LIMIT)
        window_rows, window_summary, window = run_window(
            n_seeds, limit, seed, rng_window, sides=QUICK_SIDES if quick else WINDOW_SIDES,
            planners=available(QUICK_WINDOW_PLANNERS if quick else WINDOW_PLANNERS))
        rows.extend(window_rows)
        summary.update(window_summary)
    summary.update(_headline(summary, names))
    if maps_by_kind:
        summary.update(_query_timing(next(iter(maps_by_kind.values()))))
    summary["wall_s"] = time.perf_counter() - t_start
    if plots_dir is not None:
        from .plots import plot_trees, plot_summary, plot_variance

        out = Path(plots_dir)
        out.mkdir(parents=True, exist_ok=True)
        for kind in maps_by_kind:
            plot_trees(maps_by_kind[kind], examples[kind], out / f"errt_trees_{kind}.png")
        if maps_by_kind:
            plot_summary(rows, names, tuple(maps_by_kind), out / "errt_time_cost.png")
        if not quick and "localmin" in kinds:
            plot_variance(rows, out / "errt_variance.png")
        if hybrid_example is not None:
            from .plots import plot_corridors

            plot_corridors(*hybrid_example, out / "errt_corridors.png")
        if patches is not None:
            from .plots import plot_patches

            plot_patches(*patches, out / "errt_goal_regions.png")
        if window is not None:
            from .plots import plot_window_paths, plot_window_summary

            plot_window_paths(*window, out / "errt_window_paths.png")
            plot_window_summary([r for r in rows if r.get("experiment") == "window"], summary["window_time_limit_s"],
                                out / "errt_window.png")
    return write_report("errt", rows, summary, json_path)


def _headline(summary: dict[str, Any], names: tuple[str, ...]) -> dict[str, Any]:
    """The issue's summary keys: median-time speed-ups and the cost ratio to hRRT."""
    def t(kind, name):
        return summary.get(f"time_s_median_{kind}_{name}")

    def ratio(a, b):
        return None if a is None or b is None or b == 0 else a / b

    def fastest(kind, *planners):
        times = [t(kind, p) for p in planners if t(kind, p) is not None]
        return min(times) if times else None

    out = {
        "errt_speedup_vs_trrt_wavy": ratio(t("wavy", "T-RRT"), t("wavy", "eRRT")),
        "errt_speedup_vs_trrt_localmin": ratio(t("localmin", "T-RRT"), t("localmin", "eRRT")),
        "errt_speedup_vs_grrt_wavy": ratio(fastest("wavy", "GRRT1", "GRRT30"), t("wavy", "eRRT")),
        "errt_speedup_vs_grrt_localmin": ratio(fastest("localmin", "GRRT1", "GRRT30"),
                                               t("localmin", "eRRT")),
        "errt_thesis_speedup_vs_trrt_wavy": ratio(t("wavy", "T-RRT"), t("wavy", "eRRT-thesis")),
        "hybrid_errt_speedup_vs_jrrt04_corridors": ratio(t("corridors", "J+RRT0.4"), t("corridors", "hybrid eRRT")),
        "hybrid_errt_speedup_vs_jrrt08_corridors": ratio(t("corridors", "J+RRT0.8"), t("corridors", "hybrid eRRT")),
        "hybrid_errt_speedup_vs_tsrrt_corridors": ratio(t("corridors", "TSRRT"), t("corridors", "hybrid eRRT")),
        "errt_oa_speedup_vs_hybrid_errt_corridors": ratio(t("corridors", "hybrid eRRT"), t("corridors", "eRRT-OA")),
    }
    costs = [ratio(summary.get(f"path_cost_median_{k}_eRRT"), summary.get(f"path_cost_median_{k}_hRRT"))
             for k in KINDS if f"path_cost_median_{k}_eRRT" in summary]
    costs = [c for c in costs if c is not None]
    out["errt_cost_ratio_vs_hrrt"] = float(np.median(costs)) if costs else None
    for kind in KINDS:
        key = f"errt_median_s_{kind}_vs_ompl_rrtconnect"
        if t(kind, "OMPL-RRTConnect") is not None and t(kind, "eRRT") is not None:
            out[key] = ratio(t(kind, "eRRT"), t(kind, "OMPL-RRTConnect"))
    if "OMPL-RRT" in names:
        out["errt_vs_ompl_rrt_time_wavy"] = ratio(t("wavy", "eRRT"), t("wavy", "OMPL-RRT"))
        out["rrt_vs_ompl_rrt_time_wavy"] = ratio(t("wavy", "RRT"), t("wavy", "OMPL-RRT"))
    return out
