"""``graspds bench lasa``: learned DS on the LASA Handwriting benchmark.

Protocol ``dsopt`` (the published one): the 26 single-pattern shapes; demos 1-4
sub-sampled x2 for training, demos 5-7 for testing; rollouts from each test demo's
20th sample with ``dt = 0.01`` s, at most 3000 Euler steps, stop tolerance 0.1 mm,
compared by DTW with the test demo sub-sampled x2. Velocity RMSE and e-dot are
taken at every sample of the test demos (positions in mm, velocities in mm/s).

How each method's settings were chosen (training demos only, never demos 5-7):

- ``seds``: the library defaults; ``max_iter`` and ``stability_margin`` are the
  candidates of lowest leave-one-demo-out score on the training demos of all 26 shapes
  (``graspds bench lasa-select``, :mod:`graspds.bench.lasa_selection`); ``K`` by BIC.
- ``seds-lodo``: the same, with ``K`` chosen per shape among :data:`SEDS_K_GRID` by
  leave-one-demo-out on the shape's training demos at fit time
  (:class:`graspds.ds.demo_cross_validation.LeaveOneDemoOutSearch`).
- ``seds-select``: ``seds-lodo``'s search and score over :data:`SEDS_SELECT_K_GRID`
  instead (see there for the training-demo outcome that chose the grid; ``seds-lodo``
  is the run without it).
- ``lpvds-<clustering>-<lyapunov>``: :class:`graspds.ds.LPVDS` defaults, ``K`` by BIC
  of the clustering's mixture (the published recipe); ``lpvds-directional-pqlf-lodo``
  chooses ``K`` among :data:`LPVDS_K_GRID` by leave-one-demo-out instead.
- ``mt``: :class:`graspds.ds.MeanTrajectoryDS` with its gain chosen per shape among
  :data:`MT_GAIN_GRID` by leave-one-demo-out.

The defaults of LPVDS and MeanTrajectoryDS (margin, direction weight, speed floor,
phase count) were set before any LASA run and not tuned on outcomes. ``train_s`` of the
``-lodo`` and ``mt`` methods includes their selection (every fold's fit).

Query timings come with in-run references (DESIGN.md): the model's own NumPy reference
path on one state and scikit-learn's ``GaussianMixture.predict_proba`` on one state (the
per-step cost of the public Python LPV-DS/SEDS ports), as ``query_vs_numpy`` and
``query_vs_sklearn_predict_proba`` ratios.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from pathlib import Path
from typing import Any

import numpy as np
from rich.progress import Progress

from .. import metrics
from ..data import LASA_SINGLE_SHAPES, DemoSet, load_lasa, subsample
from ..ds import GMRDS, LPVDS, SEDS, DynamicalSystem, MeanTrajectoryDS
from ..ds.demo_cross_validation import LeaveOneDemoOutSearch
from .plots import draw_streamlines, padded_box, plot_field
from .report import write_report
from .timing import per_call_us

SEDS_K_GRID = (3, 5, 7, 10)
SEDS_SELECT_K_GRID = (7, 10, 13, 16)
"""``K`` candidates of ``seds-select``, chosen on the training demos 1-4 of the 26 shapes
only, from the held-out scores of every leave-one-demo-out fold at K = 3, 5, 7, 10, 13, 16
(``SEDS(K, random_state=0)``). The mean held-out vRMSE over shapes is lowest at K = 10
(7.52, 6.62, 6.64, 6.06, 6.40, 7.10 mm/s for K = 3 ... 16), so :data:`SEDS_K_GRID` has its
best candidate at its edge and a noisy choice can only err towards worse, smaller K. With
the K chosen on three folds and scored on the fourth (no selection optimism), the
leave-one-demo-out choice is +0.61 mm/s (bootstrap over shapes 95 % [-0.26, +2.07]) worse
than a fixed K = 10 over :data:`SEDS_K_GRID`, and -0.23 [-0.48, -0.01] better over this
grid, which brackets the optimum. Scoring the folds by the velocity term alone was
no better (+0.48 and -0.12 mm/s), nor was a one-standard-error rule towards smaller K
(+0.75 and -0.28 mm/s, with more DTW error)."""
LPVDS_K_GRID = (4, 6, 8, 10)
MT_GAIN_GRID = (1.0, 3.0, 10.0)

METHODS: dict[str, Callable[[int], DynamicalSystem]] = {
    "gmr": lambda seed: GMRDS(random_state=seed),
    "seds": lambda seed: SEDS(random_state=seed),
    "seds-mse": lambda seed: SEDS(objective="mse", random_state=seed),
    "seds-likelihood": lambda seed: SEDS(objective="likelihood", random_state=seed),
    "seds-lodo": lambda seed: LeaveOneDemoOutSearch(SEDS(random_state=seed), {"n_components": list(SEDS_K_GRID)}),
    "seds-select": lambda seed: LeaveOneDemoOutSearch(SEDS(random_state=seed),
                                                      {"n_components": list(SEDS_SELECT_K_GRID)}),
    **{f"lpvds-{c}-{v}": (lambda seed, c=c, v=v: LPVDS(clustering=c, lyapunov=v, random_state=seed))
       for c in ("gmm", "directional") for v in ("qlf", "pqlf")},
    "lpvds-directional-pqlf-lodo": lambda seed: LeaveOneDemoOutSearch(
        LPVDS(clustering="directional", lyapunov="pqlf", random_state=seed), {"n_components": list(LPVDS_K_GRID)}),
    "mt": lambda seed: LeaveOneDemoOutSearch(MeanTrajectoryDS(), {"gain": list(MT_GAIN_GRID)}),
}
"""Method name -> factory taking a random seed (see the module docstring)."""

METHOD_GROUPS = {"lpvds": [m for m in METHODS if m.startswith("lpvds-")]}
"""Names that expand to several methods on the command line."""

PUBLISHED = {
    "SEDS (published)": {"vrmse_test_mean": 6.34, "edot_test_mean": 0.099, "dtwd_test_mean": 3954.0},
    "LPV-DS PC-GMM + P-QLF (published)": {"vrmse_test_mean": 5.19, "edot_test_mean": 0.062,
                                          "dtwd_test_mean": 1749.0},
}
"""Figures to beat (Figueroa & Billard 2018, ds-opt protocol, 26 shapes, means; lower is better)."""

QUICK_SHAPES = ("Angle", "CShape", "Sshape", "WShape")
DT, MAX_STEPS, TOL, START_INDEX, SUBSAMPLE = 0.01, 3000, 0.1, 19, 2
SUMMARY_KEYS = ("vrmse_train", "vrmse_test", "edot_test", "dtwd_test", "dtwd_point_test",
                "sea_test", "final_error_test", "converged_test")


def split_dsopt(demos: DemoSet) -> tuple[DemoSet, DemoSet]:
    """Training set (demos 1-4 sub-sampled x2) and test set (demos 5-7) of one shape."""
    return subsample(demos[0:4], SUBSAMPLE), demos[4:7]


def batch_states_per_s(model: DynamicalSystem, lo: np.ndarray, hi: np.ndarray,
                       n: int = 50_000, repeats: int = 3) -> float:
    """States per second of ``model.velocity`` on ``n`` random states (median of repeats)."""
    X = np.random.default_rng(0).uniform(lo, hi, size=(n, model.dim))
    model.velocity(X[:1000])
    best = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        model.velocity(X)
        best.append(time.perf_counter() - t0)
    return n / float(np.median(best))


def query_timings(model: DynamicalSystem, x: np.ndarray, train: DemoSet, n_components: int) -> dict[str, float]:
    """Per-state query cost (us) of ``model.step`` with its in-run references (module docstring)."""
    from sklearn.mixture import GaussianMixture as SklearnGaussianMixture

    reference = SklearnGaussianMixture(n_components, random_state=0).fit(train.positions())
    x_row = x[None, :]
    query = per_call_us(lambda: model.step(x, DT))
    numpy_us = per_call_us(lambda: model._velocity_batch(x_row), calls=500)
    sklearn_us = per_call_us(lambda: reference.predict_proba(x_row), calls=200)
    return {"query_us": query, "query_numpy_us": numpy_us, "query_vs_numpy": query / numpy_us,
            "sklearn_predict_proba_us": sklearn_us, "query_vs_sklearn_predict_proba": query / sklearn_us}


def evaluate(model: DynamicalSystem, train: DemoSet, test: DemoSet) -> tuple[dict[str, float], list[np.ndarray]]:
    """Accuracy metrics of a fitted model on one shape and its test rollouts ``(T, 2)``."""
    row = {
        "vrmse_train": metrics.velocity_rmse(train.velocities(), model.velocity(train.positions())),
        "vrmse_test": metrics.velocity_rmse(test.velocities(), model.velocity(test.positions())),
        "edot_test": metrics.cosine_error(test.velocities(), model.velocity(test.positions())),
    }
    dtw, dtw_point, sea, final, conv, paths = [], [], [], [], [], []
    for full, reference in zip(test, subsample(test, SUBSAMPLE)):
        tr = model.rollout(full.x[START_INDEX], dt=DT, max_steps=MAX_STEPS, tol=TOL)
        dtw.append(metrics.dtw_distance(tr.x, reference.x))
        dtw_point.append(metrics.dtw_distance(tr.x, reference.x, normalize=True))
        sea.append(metrics.swept_error_area(tr.x, reference.x))
        final.append(metrics.final_point_error(tr.x, model.attractor))
        conv.append(float(tr.converged))
        paths.append(tr.x)
    row.update(dtwd_test=np.mean(dtw), dtwd_point_test=np.mean(dtw_point), sea_test=np.mean(sea),
               final_error_test=np.mean(final), converged_test=np.mean(conv))
    return {k: float(v) for k, v in row.items()}, paths


def run_shape(name: str, method: str, repeats: int, plots_dir: Path | None) -> dict[str, Any]:
    """Fit ``method`` on shape ``name`` ``repeats`` times (seeds 0..repeats-1) and evaluate.

    Accuracy metrics are means over the repeats; ``train_s`` is the median fit time.
    """
    train, test = split_dsopt(load_lasa(name))
    fits, scores, paths, model = [], [], [], None
    for seed in range(repeats):
        model = METHODS[method](seed)
        t0 = time.perf_counter()
        model.fit(train)
        fits.append(time.perf_counter() - t0)
        score, seed_paths = evaluate(model, train, test)
        scores.append(score)
        paths = paths or seed_paths
    row: dict[str, Any] = {"shape": name, "method": method}
    row.update({k: float(np.mean([s[k] for s in scores])) for k in SUMMARY_KEYS})
    row["train_s"] = float(np.median(fits))
    row["n_components"] = int(getattr(model, "n_components_", None) or 0)
    row["selected"] = ", ".join(f"{k}={v}" for k, v in getattr(model, "best_params_", {}).items())
    lo, hi = padded_box(np.vstack([train.positions(), test.positions()]), pad=0.5)
    x = np.ascontiguousarray(test[0].x[START_INDEX])
    row.update(query_timings(model, x, train, row["n_components"] or 8))
    row["batch_states_per_s"] = batch_states_per_s(model, lo, hi)
    if plots_dir is not None:
        settings = ", ".join(filter(None, [f"K={row['n_components']}" if row["n_components"] else "",
                                           row["selected"] if "n_components" not in row["selected"] else ""]))
        plot_field(plots_dir / f"{name}_{method}.png", model,
                   title=f"{name} — {method} ({settings}, test vRMSE {row['vrmse_test']:.1f} mm/s)",
                   train=[d.x for d in train], test=[d.x for d in test], rollouts=paths)
    row["_model"] = model
    row["_paths"] = paths
    return row


def summarize(rows: Sequence[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Per-method summary: means of the accuracy metrics, medians of the timings."""
    summary: dict[str, dict[str, float]] = {}
    for method in dict.fromkeys(r["method"] for r in rows):
        mine = [r for r in rows if r["method"] == method]
        s = {f"{k}_mean": float(np.mean([r[k] for r in mine])) for k in SUMMARY_KEYS}
        s["n_shapes"] = len(mine)
        s["train_s_median"] = float(np.median([r["train_s"] for r in mine]))
        s["train_s_max"] = float(np.max([r["train_s"] for r in mine]))
        s["query_us_p50"] = float(np.median([r["query_us"] for r in mine]))
        for key in ("query_numpy_us", "query_vs_numpy", "sklearn_predict_proba_us", "query_vs_sklearn_predict_proba"):
            s[f"{key}_p50"] = float(np.median([r[key] for r in mine]))
        ks = [r["n_components"] for r in mine if r["n_components"]]
        if ks:
            s["n_components_counts"] = {str(k): ks.count(k) for k in sorted(set(ks))}
        s["batch_states_per_s"] = float(np.median([r["batch_states_per_s"] for r in mine]))
        summary[method] = s
    return summary


def plot_overview(path: Path, rows: Sequence[dict[str, Any]], method: str) -> None:
    """One small streamline panel per shape for ``method``, with its reproductions."""
    import matplotlib.pyplot as plt

    mine = [r for r in rows if r["method"] == method]
    cols = 6
    nrows = int(np.ceil(len(mine) / cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(2.6 * cols, 2.6 * nrows), dpi=90, squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, r in zip(axes.ravel(), mine):
        demos = load_lasa(r["shape"])
        lo, hi = padded_box(demos.positions())
        draw_streamlines(ax, r["_model"], lo, hi, resolution=50)
        for d in demos:
            ax.plot(d.x[:, 0], d.x[:, 1], color="0.4", lw=1.0)
        for p in r["_paths"]:
            ax.plot(p[:, 0], p[:, 1], color="tab:red", lw=1.0)
        ax.set_title(f"{r['shape']} ({r['vrmse_test']:.1f})", fontsize=9)
    fig.suptitle(f"LASA dsopt — {method}: demos (grey), reproductions (red), test vRMSE [mm/s]")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def leaderboard_markdown(summary: dict[str, Any], command: str) -> str:
    """The leaderboard as a Markdown table: our methods (sorted by test vRMSE) and the
    published figures beside them."""
    ours = sorted((m for m in summary if m in METHODS), key=lambda m: summary[m]["vrmse_test_mean"])
    lines = ["# LASA leaderboard (dsopt protocol)", "", f"`{command}`", "",
             "Means over shapes of the test demos 5-7 (lower is better); train and query times are medians.", "",
             "| method | vRMSE [mm/s] | e-dot | DTWD [mm] | converged | train s | query us | query / sklearn "
             "predict_proba | K |",
             "|---|---|---|---|---|---|---|---|---|"]
    for m in ours:
        s = summary[m]
        ks = s.get("n_components_counts", {})
        k_text = " ".join(f"{k}:{n}" for k, n in ks.items()) if ks else "-"
        lines.append(f"| {m} | {s['vrmse_test_mean']:.2f} | {s['edot_test_mean']:.3f} | {s['dtwd_test_mean']:.0f} | "
                     f"{s['converged_test_mean']:.2f} | {s['train_s_median']:.2f} | {s['query_us_p50']:.2f} | "
                     f"{s['query_vs_sklearn_predict_proba_p50']:.3f} | {k_text} |")
    for name, p in PUBLISHED.items():
        lines.append(f"| {name} | {p['vrmse_test_mean']:.2f} | {p['edot_test_mean']:.3f} | {p['dtwd_test_mean']:.0f} "
                     "| - | - | - | - | - |")
    return "\n".join(lines) + "\n"


def expand_methods(methods: Sequence[str]) -> list[str]:
    """Method names with :data:`METHOD_GROUPS` expanded (order kept, duplicates dropped)."""
    out: list[str] = []
    for m in methods:
        for name in METHOD_GROUPS.get(m, [m]):
            if name not in out:
                out.append(name)
    return out


def run(json_path: str | os.PathLike, plots_dir: str | os.PathLike | None = None, *,
        methods: Sequence[str] = ("gmr", "seds"), shapes: Sequence[str] | None = None,
        protocol: str = "dsopt", repeats: int = 1, quick: bool = False, jobs: int = 1,
        show_progress: bool = True) -> dict[str, Any]:
    """Run the LASA benchmark and write its JSON report, the Markdown leaderboard beside it
    (same name, ``.md``) and PNGs into ``plots_dir``.

    Parameters
    ----------
    methods : names in :data:`METHODS` or :data:`METHOD_GROUPS`.
    shapes : LASA shape names; ``None`` = all 26 single-pattern shapes
        (:data:`QUICK_SHAPES` with ``quick=True``).
    protocol : only ``"dsopt"`` (see the module docstring).
    repeats : fits per shape and method (seeds 0..repeats-1).
    jobs : worker processes sharing the (shape, method) pairs (timings then compete for
        the cores; the in-run reference ratios are measured under the same load).
    """
    from ..errors import ParameterError

    methods = expand_methods(methods)
    if protocol != "dsopt":
        raise ParameterError(f"unknown protocol {protocol!r}; available: dsopt")
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ParameterError(f"unknown methods {unknown}; available: {', '.join([*METHODS, *METHOD_GROUPS])}")
    if repeats < 1:
        raise ParameterError(f"repeats must be >= 1, got {repeats}")
    valid = list(LASA_SINGLE_SHAPES)
    if shapes is None:
        shapes = QUICK_SHAPES if quick else valid
    bad = [s for s in shapes if s not in valid]
    if bad:
        raise ParameterError(f"unknown or multi-pattern LASA shapes {bad}; the dsopt protocol uses: {', '.join(valid)}")
    plots = Path(plots_dir) if plots_dir is not None else None
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ParameterError(f"jobs must be a positive integer, got {jobs!r}")
    pairs = [(name, method) for name in shapes for method in methods]
    rows = []
    with Progress(disable=not show_progress, transient=True) as progress, \
            ProcessPoolExecutor(jobs) if jobs > 1 else nullcontext() as pool:
        task = progress.add_task("LASA bench", total=len(pairs))
        futures = [pool.submit(run_shape, name, method, repeats, plots) for name, method in pairs] if pool else None
        command = (f"graspds bench lasa --protocol {protocol} --methods {','.join(methods)} --shapes "
                   f"{'all' if list(shapes) == valid else ','.join(shapes)} --repeats {repeats} --jobs {jobs}")
        for i, (name, method) in enumerate(pairs):
            progress.update(task, description=f"{method} on {name}")
            rows.append(futures[i].result() if futures else run_shape(name, method, repeats, plots))
            progress.advance(task)
            report = _write(rows, protocol, repeats, command, json_path, done=i + 1 == len(pairs))
    if plots is not None:
        for method in methods:
            plot_overview(plots / f"overview_{method}.png", rows, method)
    return report


def _write(rows: Sequence[dict[str, Any]], protocol: str, repeats: int, command: str,
           json_path: str | os.PathLike, done: bool) -> dict[str, Any]:
    """Write the JSON report and the Markdown leaderboard of the rows so far (after every
    (shape, method) pair, so an interrupted run leaves its finished shapes; ``summary.complete``
    says whether every pair is in)."""
    summary: dict[str, Any] = summarize(rows)
    summary["protocol"] = {"name": protocol, "dt": DT, "max_steps": MAX_STEPS, "tol": TOL,
                           "start_index": START_INDEX + 1, "subsample": SUBSAMPLE, "repeats": repeats}
    summary["complete"] = done
    clean = [{k: v for k, v in r.items() if not k.startswith("_")} for r in rows]
    report = write_report("lasa", clean, summary, json_path)
    Path(json_path).with_suffix(".md").write_text(leaderboard_markdown(summary, command))
    return report
