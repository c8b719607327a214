"""PNG plots of a sweep summary: metric against parameter, and 2-parameter heat maps."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .report import SweepSummary, format_value
from .search import canonical_json


def _problem_label(problem: dict[str, Any]) -> str:
    return ", ".join(f"{v}" for v in problem.values()) or "all"


def _axis(ax, values: list[Any], which: str) -> list[float]:
    """Positions of ``values`` on an axis: the numbers themselves (log scale when they
    span >= 50x, else a tick at each of up to 12 values), else 0, 1, 2, ... with the
    values as tick labels."""
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        if min(values) > 0 and max(values) / min(values) >= 50:
            (ax.set_xscale if which == "x" else ax.set_yscale)("log")
        elif len(values) <= 12:
            (ax.set_xticks if which == "x" else ax.set_yticks)(values, [format_value(v) for v in values])
        return [float(v) for v in values]
    (ax.set_xticks if which == "x" else ax.set_yticks)(range(len(values)), [str(v) for v in values])
    return list(range(len(values)))


def plot_metric_vs_parameter(path: Path, summary: SweepSummary, metric: str, param: str) -> None:
    """``metric`` against ``param``, one line per problem.

    With one swept parameter the error bars are the standard deviation over seeds; with
    more, each point averages the choices of the other parameters and the bars are the
    standard deviation over those choices.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    values = summary.levels[param]
    problems = summary.problems()
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=100)
    xs = _axis(ax, values, "x")
    alone = len(summary.swept) == 1
    for problem in problems:
        mine = [c for c in summary.choices if c.problem == problem and metric in c.mean]
        ys, errs, at = [], [], []
        for x, v in zip(xs, values):
            here = [c for c in mine if canonical_json(c.params[param]) == canonical_json(v)]
            if not here:
                continue
            means = [c.mean[metric] for c in here]
            at.append(x)
            ys.append(float(np.mean(means)))
            errs.append(here[0].std[metric] if alone else float(np.std(means)))
        if at:
            ax.errorbar(at, ys, yerr=errs, marker="o", capsize=3, label=_problem_label(problem))
    ax.margins(x=0.08)
    ax.set_xlabel(param)
    ax.set_ylabel(metric)
    spread = "std over seeds" if alone else f"mean and std over {', '.join(p for p in summary.swept if p != param)}"
    ax.set_title(f"{summary.name}: {metric} vs {param} ({spread})", fontsize=10)
    ax.grid(alpha=0.3)
    if len(problems) > 1 or problems[0]:
        ax.legend(fontsize=8, title=", ".join(summary.spec["problem"]) or None)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_heatmaps(path: Path, summary: SweepSummary, metric: str) -> None:
    """Heat map of ``metric`` (mean over seeds) over the two swept parameters, one panel
    per problem; each cell is annotated and the problem's best choice is outlined."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    px, py = summary.swept
    xv, yv = summary.levels[px], summary.levels[py]
    problems = summary.problems()
    cols = min(3, len(problems))
    rows = int(np.ceil(len(problems) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.9 * rows), dpi=100, squeeze=False)
    for ax in axes.ravel()[len(problems):]:
        ax.axis("off")
    best_by = summary.spec["best_by"]
    for ax, problem in zip(axes.ravel(), problems):
        grid = np.full((len(yv), len(xv)), np.nan)
        for c in summary.choices:
            if c.problem == problem and metric in c.mean:
                i = [canonical_json(v) for v in yv].index(canonical_json(c.params[py]))
                j = [canonical_json(v) for v in xv].index(canonical_json(c.params[px]))
                grid[i, j] = c.mean[metric]
        image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
        fig.colorbar(image, ax=ax, shrink=0.85)
        for i in range(len(yv)):
            for j in range(len(xv)):
                if np.isfinite(grid[i, j]):
                    bright = image.norm(grid[i, j]) > 0.6
                    ax.text(j, i, format_value(float(grid[i, j])), ha="center", va="center", fontsize=7,
                            color="black" if bright else "white")
        best = next((c for c in summary.best if c.problem == problem), None)
        if best is not None and metric == best_by:
            j = [canonical_json(v) for v in xv].index(canonical_json(best.params[px]))
            i = [canonical_json(v) for v in yv].index(canonical_json(best.params[py]))
            ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="red", lw=2))
        ax.set_xticks(range(len(xv)), [format_value(v) for v in xv])
        ax.set_yticks(range(len(yv)), [format_value(v) for v in yv])
        ax.set_xlabel(px)
        ax.set_ylabel(py)
        ax.set_title(_problem_label(problem), fontsize=10)
    fig.suptitle(f"{summary.name}: {metric}, mean over seeds\n(red box: best by {best_by}, {summary.spec['goal']})", fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
