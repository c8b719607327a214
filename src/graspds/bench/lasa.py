"""``graspds bench lasa``: learned DS on the LASA Handwriting benchmark.

Protocol ``dsopt`` (the published one): the 26 single-pattern shapes; demos 1-4
sub-sampled x2 for training, demos 5-7 for testing; rollouts from each test demo's
20th sample with ``dt = 0.01`` s, at most 3000 Euler steps, stop tolerance 0.1 mm,
compared by DTW with the test demo sub-sampled x2. Velocity RMSE and e-dot are
taken at every sample of the test demos (positions in mm, velocities in mm/s).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from rich.progress import Progress

from .. import metrics
from ..data import LASA_SINGLE_SHAPES, DemoSet, load_lasa, subsample
from ..ds import GMRDS, SEDS, DynamicalSystem
from .plots import draw_streamlines, padded_box, plot_field
from .report import write_report
from .timing import per_call_us

METHODS: dict[str, Callable[[int], DynamicalSystem]] = {
    "gmr": lambda seed: GMRDS(random_state=seed),
    "seds": lambda seed: SEDS(random_state=seed),
    "seds-mse": lambda seed: SEDS(objective="mse", random_state=seed),
    "seds-likelihood": lambda seed: SEDS(objective="likelihood", random_state=seed),
}
"""Method name -> factory taking a random seed (defaults of each model)."""

QUICK_SHAPES = ("Angle", "CShape", "Sshape", "WShape")
DT, MAX_STEPS, TOL, START_INDEX, SUBSAMPLE = 0.01, 3000, 0.1, 19, 2
SUMMARY_KEYS = ("vrmse_train", "vrmse_test", "edot_test", "dtwd_test", "dtwd_point_test",
                "sea_test", "final_error_test", "converged_test")


def split_dsopt(demos: DemoSet) -> tuple[DemoSet, DemoSet]:
    """Training set (demos 1-4 sub-sampled x2) and test set (demos 5-7) of one shape."""
    return subsample(demos[0:4], SUBSAMPLE), demos[4:7]


def batch_states_per_s(model: DynamicalSystem, lo: np.ndarray, hi: np.ndarray,
                       n: int = 200_000, repeats: int = 5) -> float:
    """States per second of ``model.velocity`` on ``n`` random states (median of repeats)."""
    X = np.random.default_rng(0).uniform(lo, hi, size=(n, model.dim))
    model.velocity(X[:1000])
    best = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        model.velocity(X)
        best.append(time.perf_counter() - t0)
    return n / float(np.median(best))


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
    row["n_components"] = int(getattr(model, "n_components_", 0))
    lo, hi = padded_box(np.vstack([train.positions(), test.positions()]), pad=0.5)
    x = np.ascontiguousarray(test[0].x[START_INDEX])
    row["query_us"] = per_call_us(lambda: model.step(x, DT))
    row["batch_states_per_s"] = batch_states_per_s(model, lo, hi)
    if plots_dir is not None:
        plot_field(plots_dir / f"{name}_{method}.png", model,
                   title=f"{name} — {method} (K={row['n_components']}, "
                         f"test vRMSE {row['vrmse_test']:.1f} mm/s)",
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


def run(json_path: str | os.PathLike, plots_dir: str | os.PathLike | None = None, *,
        methods: Sequence[str] = ("gmr", "seds"), shapes: Sequence[str] | None = None,
        protocol: str = "dsopt", repeats: int = 1, quick: bool = False,
        show_progress: bool = True) -> dict[str, Any]:
    """Run the LASA benchmark and write its JSON report (and PNGs into ``plots_dir``).

    Parameters
    ----------
    methods : names in :data:`METHODS`.
    shapes : LASA shape names; ``None`` = all 26 single-pattern shapes
        (:data:`QUICK_SHAPES` with ``quick=True``).
    protocol : only ``"dsopt"`` (see the module docstring).
    repeats : fits per shape and method (seeds 0..repeats-1).
    """
    from ..errors import ParameterError

    if protocol != "dsopt":
        raise ParameterError(f"unknown protocol {protocol!r}; available: dsopt")
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ParameterError(f"unknown methods {unknown}; available: {', '.join(METHODS)}")
    if repeats < 1:
        raise ParameterError(f"repeats must be >= 1, got {repeats}")
    valid = list(LASA_SINGLE_SHAPES)
    if shapes is None:
        shapes = QUICK_SHAPES if quick else valid
    bad = [s for s in shapes if s not in valid]
    if bad:
        raise ParameterError(f"unknown or multi-pattern LASA shapes {bad}; the dsopt protocol uses: {', '.join(valid)}")
    plots = Path(plots_dir) if plots_dir is not None else None
    rows = []
    with Progress(disable=not show_progress, transient=True) as progress:
        task = progress.add_task("LASA bench", total=len(shapes) * len(methods))
        for name in shapes:
            for method in methods:
                progress.update(task, description=f"{method} on {name}")
                rows.append(run_shape(name, method, repeats, plots))
                progress.advance(task)
    if plots is not None:
        for method in methods:
            plot_overview(plots / f"overview_{method}.png", rows, method)
    summary = summarize(rows)
    summary["protocol"] = {"name": protocol, "dt": DT, "max_steps": MAX_STEPS, "tol": TOL,
                           "start_index": START_INDEX + 1, "subsample": SUBSAMPLE, "repeats": repeats}
    clean = [{k: v for k, v in r.items() if not k.startswith("_")} for r in rows]
    return write_report("lasa", clean, summary, json_path)
