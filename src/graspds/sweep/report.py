"""Reading a results store: best parameters per problem, Markdown tables, PNG plots.

Cells are grouped by problem (the sweep's ``problem`` parameters) and parameter choice
(the other parameters that vary, seeds excluded); a choice's score is the mean of the
``best_by`` metric over its seeds that finished ``ok``.
"""

from __future__ import annotations

import os
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .search import canonical_json
from .store import ResultStore


@dataclass
class Choice:
    """One parameter choice on one problem, over its seeds.

    Attributes
    ----------
    problem, params : the problem's and the choice's parameter values.
    n : seeds that finished ``ok``.
    mean, std : metric name -> mean / standard deviation over those seeds (numbers only).
    """

    problem: dict[str, Any]
    params: dict[str, Any]
    n: int
    mean: dict[str, float]
    std: dict[str, float]


@dataclass
class SweepSummary:
    """What the report says about one sweep."""

    name: str
    spec: dict[str, Any]
    counts: Counter
    swept: list[str]
    choices: list[Choice]
    best: list[Choice]
    failures: list[dict[str, Any]]
    levels: dict[str, list[Any]]

    def problems(self) -> list[dict[str, Any]]:
        """The distinct problems, in the order of their parameters' levels."""
        unique = {canonical_json(c.problem): c.problem for c in self.choices}.values()
        return sorted(unique, key=lambda p: [self.rank(k, v) for k, v in p.items()])

    def rank(self, name: str, value: Any) -> int:
        """Position of ``value`` among the levels of parameter ``name``."""
        return [canonical_json(v) for v in self.levels[name]].index(canonical_json(value))

    @property
    def metrics(self) -> list[str]:
        seen = dict.fromkeys(k for c in self.choices for k in c.mean)
        return [m for m in self.spec["metrics"] if m in seen] or list(seen)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def ordered_values(values: list[Any], listed: list[Any] | None = None) -> list[Any]:
    """Distinct values, sorted when they are all numbers, else in the order of ``listed``
    (a grid's list) and then of appearance."""
    unique = list({canonical_json(v): v for v in values}.values())
    if all(_is_number(v) for v in unique):
        return sorted(unique)
    rank = {canonical_json(v): i for i, v in enumerate(listed or [])}
    return sorted(unique, key=lambda v: rank.get(canonical_json(v), len(rank)))


def summarize_sweep(store: ResultStore, name: str) -> SweepSummary:
    """Group one sweep's stored cells into parameter choices and pick the best per problem."""
    spec = store.sweeps()[name]
    rows = store.rows(name)
    counts = Counter(r["status"] for r in rows)
    ok = [r for r in rows if r["status"] == "ok"]
    problem_keys = list(spec["problem"])
    names = [*spec["fixed"], *spec["grid"], *spec["random"]]
    swept = [k for k in names if k not in problem_keys
             and len({canonical_json(r["params"].get(k)) for r in ok}) > 1]
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in ok:
        groups.setdefault(canonical_json([[r["params"].get(k) for k in problem_keys],
                                          [r["params"].get(k) for k in swept]]), []).append(r)
    choices = []
    for members in groups.values():
        first = members[0]["params"]
        numbers: dict[str, list[float]] = {}
        for r in members:
            for k, v in r["metrics"].items():
                if _is_number(v):
                    numbers.setdefault(k, []).append(float(v))
        choices.append(Choice(problem={k: first.get(k) for k in problem_keys}, params={k: first.get(k) for k in swept},
                              n=len(members), mean={k: float(np.mean(v)) for k, v in numbers.items()},
                              std={k: float(np.std(v)) for k, v in numbers.items()}))
    best_by, sign = spec["best_by"], (1.0 if spec["goal"] == "min" else -1.0)
    best: dict[str, Choice] = {}
    for c in choices:
        if best_by not in c.mean:
            continue
        key = canonical_json(c.problem)
        if key not in best or sign * c.mean[best_by] < sign * best[key].mean[best_by]:
            best[key] = c
    failures = [r for r in rows if r["status"] != "ok"]
    levels = {k: ordered_values([r["params"].get(k) for r in ok], spec["grid"].get(k)) for k in names}
    return SweepSummary(name, spec, counts, swept, choices, list(best.values()), failures, levels)


def choice_order(summary: SweepSummary, choice: Choice) -> list[int]:
    """Sort key of a choice: the rank of each of its values, problem first."""
    return [summary.rank(k, v) for part in (choice.problem, choice.params) for k, v in part.items()]


def format_value(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return "" if value is None else str(value)


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    return lines + ["| " + " | ".join(r) + " |" for r in rows]


def sweep_markdown(summary: SweepSummary) -> str:
    """The Markdown section of one sweep: counts, best per problem, every choice, failures."""
    spec, counts = summary.spec, summary.counts
    metrics, best_by = summary.metrics, spec["best_by"]
    problem_keys = list(spec["problem"])
    lines = [f"## Sweep `{summary.name}`", "",
             f"{sum(counts.values())} cells stored: {counts['ok']} ok, {counts['failed']} failed, "
             f"{counts['timeout']} timed out. Cell: {spec['cell']} {canonical_json(spec['target'])}; "
             f"swept: {', '.join(summary.swept) or 'nothing'}; seeds: {spec['seeds']}. "
             f"Best = {spec['goal']} of the mean `{best_by}` over seeds.", ""]
    order = sorted(summary.choices, key=lambda c: choice_order(summary, c))
    if summary.best:
        lines += ["### Best parameters per problem", ""]
        header = [*(problem_keys or ["problem"]), *summary.swept, f"{best_by} (mean ± std)", "seeds",
                  *[m for m in metrics if m != best_by]]
        rows = []
        for c in sorted(summary.best, key=lambda c: choice_order(summary, c)):
            rows.append([*([format_value(c.problem[k]) for k in problem_keys] or ["all"]),
                         *[format_value(c.params[k]) for k in summary.swept],
                         f"{c.mean[best_by]:.4g} ± {c.std[best_by]:.2g}", str(c.n),
                         *[format_value(c.mean.get(m)) for m in metrics if m != best_by]])
        lines += _table(header, rows) + [""]
    lines += ["### Every parameter choice (means over seeds)", ""]
    header = [*problem_keys, *summary.swept, "seeds", *metrics]
    rows = [[*[format_value(c.problem[k]) for k in problem_keys], *[format_value(c.params[k]) for k in summary.swept], str(c.n),
             *[format_value(c.mean.get(m)) for m in metrics]] for c in order]
    lines += _table(header, rows) + [""]
    if summary.failures:
        lines += ["### Failed and timed-out cells", ""]
        rows = [[f"`{canonical_json(r['params'])}`", r["status"], (r["error"] or "").splitlines()[0].replace("|", "/")]
                for r in summary.failures]
        lines += _table(["parameters", "status", "error"], rows) + [""]
    return "\n".join(lines)


def sweep_report(store: ResultStore, sweeps: list[str] | None = None) -> str:
    """Markdown report of the sweeps in ``store`` (all, or those named)."""
    names = sweeps or sorted(store.sweeps())
    parts = ["# Sweep report", ""]
    for name in names:
        parts.append(sweep_markdown(summarize_sweep(store, name)))
    return "\n".join(parts)


def write_report_plots(store: ResultStore, plots_dir: str | os.PathLike, sweeps: list[str] | None = None) -> list[Path]:
    """PNG plots of every sweep: each kept metric against each swept parameter (one line
    per problem, mean ± std over seeds, averaged over the other swept parameters), and
    heat maps (one panel per problem) when exactly two parameters are swept."""
    from .plots import plot_heatmaps, plot_metric_vs_parameter

    out_dir = Path(plots_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name in sweeps or sorted(store.sweeps()):
        summary = summarize_sweep(store, name)
        for metric in summary.metrics:
            for param in summary.swept:
                path = out_dir / f"{name}_{metric}_vs_{param}.png"
                plot_metric_vs_parameter(path, summary, metric, param)
                written.append(path)
            if len(summary.swept) == 2:
                path = out_dir / f"{name}_{metric}_heatmap.png"
                plot_heatmaps(path, summary, metric)
                written.append(path)
    return written
