"""The sweep file: a TOML description of cells to run, parsed and checked at the boundary.

A sweep file has these tables (only ``[sweep]`` and one of ``[grid]``/``[random]`` or
``[fixed]`` are required)::

    [sweep]
    name = "lasa-seds"          # rows of one sweep share this name in the database
    cell = "estimator"          # estimator | bench | trivial (see graspds.sweep.cells)
    estimator = "seds"          # cell = "estimator": a name of cells.ESTIMATORS
    data = "lasa"               # cell = "estimator": a name of cells.DATASETS
    suite = "gsvm"              # cell = "bench": a name of cells.SUITES
    metrics = ["vrmse_test"]    # metrics to keep (empty or absent: all the cell returns)
    problem = ["shape"]         # parameters that name a problem (best parameters per problem)
    best_by = "vrmse_test"      # metric that ranks parameter choices in the report
    goal = "min"                # min | max
    timeout_s = 600             # per cell (absent: no limit)

    [fixed]                     # parameters every cell gets
    objective = "likelihood"

    [grid]                      # cartesian product of these lists
    n_components = [2, 4, 6]
    shape = ["Angle", "CShape"]

    [random]                    # random search: `samples` draws (crossed with the grid)
    samples = 8
    seed = 0
    [random.params]
    C = {log_uniform = [0.1, 100.0]}
    gamma = {uniform = [0.0, 1.0]}
    n_components = {int = [2, 8]}      # inclusive bounds
    kernel = {choice = ["rbf", "poly"]}

    [seeds]                     # every cell is run once per seed (parameter `seed`)
    values = [0, 1]             # or: count = 3, start = 100

Every problem is reported as a :class:`~graspds.errors.ParameterError` whose message
starts with the file and names the key, e.g. ``sweep.toml: [grid] n_components: expected
a non-empty list``.
"""

from __future__ import annotations

import json
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from .cells import check_cell

CELL_KINDS = ("estimator", "bench", "trivial")
SWEEP_KEYS = {"name", "cell", "estimator", "data", "suite", "metrics", "problem", "best_by", "goal", "timeout_s"}
TABLES = {"sweep", "fixed", "grid", "random", "seeds"}
DISTRIBUTIONS = ("uniform", "log_uniform", "int", "choice")


@dataclass(frozen=True)
class SweepSpec:
    """A checked sweep file.

    Attributes
    ----------
    name : sweep name (the database groups rows by it).
    cell : cell kind, one of :data:`CELL_KINDS`.
    target : what the cell runs, e.g. ``{"estimator": "seds", "data": "lasa"}``;
        part of every cell's identity.
    fixed : parameters shared by every cell.
    grid : parameter name -> list of values (cartesian product).
    random : parameter name -> ``(distribution, args)``; ``samples`` draws with
        ``random_seed``.
    seeds : seeds every parameter choice is run with (``None``: the cell takes no seed).
    metrics : metric names to keep (empty: everything the cell returns).
    problem : parameter names that identify a problem.
    best_by, goal : the metric ranking parameter choices, ``"min"`` or ``"max"``.
    timeout_s : per-cell limit in seconds (``None``: no limit).
    """

    name: str
    cell: str
    target: dict[str, Any]
    fixed: dict[str, Any] = field(default_factory=dict)
    grid: dict[str, list[Any]] = field(default_factory=dict)
    random: dict[str, tuple[str, list[Any]]] = field(default_factory=dict)
    samples: int = 0
    random_seed: int = 0
    seeds: tuple[int, ...] | None = None
    metrics: tuple[str, ...] = ()
    problem: tuple[str, ...] = ()
    best_by: str | None = None
    goal: str = "min"
    timeout_s: float | None = None

    @property
    def parameter_names(self) -> list[str]:
        """Every parameter a cell receives (``seed`` last when the sweep has seeds)."""
        names = list(dict.fromkeys([*self.fixed, *self.grid, *self.random]))
        return names + (["seed"] if self.seeds is not None else [])

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (stored with the results, read back by the report)."""
        return {"name": self.name, "cell": self.cell, "target": self.target, "fixed": self.fixed,
                "grid": self.grid, "random": {k: [d, a] for k, (d, a) in self.random.items()},
                "samples": self.samples, "random_seed": self.random_seed,
                "seeds": None if self.seeds is None else list(self.seeds), "metrics": list(self.metrics),
                "problem": list(self.problem), "best_by": self.best_by, "goal": self.goal,
                "timeout_s": self.timeout_s}


def load_sweep(path: str | os.PathLike) -> SweepSpec:
    """Read and check a sweep file (see the module docstring for its format).

    Raises
    ------
    ParameterError
        One line naming the file and the offending key.
    FileNotFoundError
        No such file.
    """
    path = Path(path)
    text = path.read_text()
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{path}: not valid TOML: {exc}") from None
    return parse_sweep(data, source=str(path))


def parse_sweep(data: dict[str, Any], source: str = "sweep") -> SweepSpec:
    """Check the tables of a parsed sweep file and build the :class:`SweepSpec`."""
    def fail(key: str, message: str) -> ParameterError:
        return ParameterError(f"{source}: {key}: {message}")

    unknown = sorted(set(data) - TABLES)
    if unknown:
        raise fail(f"[{unknown[0]}]", f"unknown table; a sweep file has {', '.join(sorted(TABLES))}")
    for table in TABLES & set(data):
        if not isinstance(data[table], dict):
            raise fail(table, "expected a table ([" + table + "])")
    head = data.get("sweep")
    if head is None:
        raise fail("[sweep]", "missing table (it names the sweep and its cell)")
    extra = sorted(set(head) - SWEEP_KEYS)
    if extra:
        raise fail(f"[sweep] {extra[0]}", f"unknown key; [sweep] takes {', '.join(sorted(SWEEP_KEYS))}")
    name = _string(head, "name", fail)
    cell = _string(head, "cell", fail)
    if cell not in CELL_KINDS:
        raise fail("[sweep] cell", f"{cell!r} is not a cell kind; use one of {', '.join(CELL_KINDS)}")
    target = {k: _string(head, k, fail) for k in ("estimator", "data", "suite") if k in head}
    metrics = tuple(_string_list(head, "metrics", fail))
    problem = tuple(_string_list(head, "problem", fail))
    best_by = _string(head, "best_by", fail) if "best_by" in head else (metrics[0] if metrics else None)
    goal = _string(head, "goal", fail) if "goal" in head else "min"
    if goal not in ("min", "max"):
        raise fail("[sweep] goal", f"{goal!r}: use 'min' or 'max'")
    if metrics and best_by is not None and best_by not in metrics:
        raise fail("[sweep] best_by", f"{best_by!r} is not among the kept metrics {list(metrics)}")
    timeout_s = head.get("timeout_s")
    if timeout_s is not None and (isinstance(timeout_s, bool) or not isinstance(timeout_s, (int, float))
                                  or timeout_s <= 0):
        raise fail("[sweep] timeout_s", f"{timeout_s!r}: expected a positive number of seconds")

    fixed = dict(data.get("fixed", {}))
    grid = {}
    for key, values in data.get("grid", {}).items():
        if not isinstance(values, list) or not values:
            raise fail(f"[grid] {key}", f"expected a non-empty list of values, got {values!r}")
        if len({_canonical(v) for v in values}) != len(values):
            raise fail(f"[grid] {key}", f"values repeat in {values!r}")
        grid[key] = values
    random, samples, random_seed = _parse_random(data.get("random"), fail)
    seeds = _parse_seeds(data.get("seeds"), fail)
    for key in ("seed", "random_state"):
        if key in {*fixed, *grid, *random}:
            raise fail(f"parameter {key}", "seeds are given in [seeds] (every cell gets `seed`)")
    for table, names in (("fixed", fixed), ("random.params", random)):
        both = sorted(set(names) & set(grid))
        if both:
            raise fail(f"[{table}] {both[0]}", "also in [grid]; give a parameter in one table")
    if set(fixed) & set(random):
        raise fail(f"[random.params] {sorted(set(fixed) & set(random))[0]}", "also in [fixed]")
    if not (grid or random or fixed or seeds):
        raise fail("[grid]", "the sweep has no parameters (give [grid], [random] or [fixed])")
    names = {*fixed, *grid, *random}
    for key in problem:
        if key not in names:
            raise fail("[sweep] problem", f"{key!r} is not a parameter of the sweep ({', '.join(sorted(names))})")
    spec = SweepSpec(name=name, cell=cell, target=target, fixed=fixed, grid=grid, random=random,
                     samples=samples, random_seed=random_seed, seeds=seeds, metrics=metrics,
                     problem=problem, best_by=best_by, goal=goal,
                     timeout_s=None if timeout_s is None else float(timeout_s))
    check_cell(spec, fail)
    return spec


def _string(table: dict[str, Any], key: str, fail) -> str:
    value = table.get(key)
    if not isinstance(value, str) or not value:
        raise fail(f"[sweep] {key}", f"expected a non-empty string, got {value!r}")
    return value


def _string_list(table: dict[str, Any], key: str, fail) -> list[str]:
    value = table.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise fail(f"[sweep] {key}", f"expected a list of strings, got {value!r}")
    return value


def _parse_random(table: dict[str, Any] | None, fail) -> tuple[dict[str, tuple[str, list[Any]]], int, int]:
    if table is None:
        return {}, 0, 0
    extra = sorted(set(table) - {"samples", "seed", "params"})
    if extra:
        raise fail(f"[random] {extra[0]}", "unknown key; [random] takes samples, seed and [random.params]")
    samples, seed = table.get("samples"), table.get("seed", 0)
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise fail("[random] samples", f"expected a positive integer, got {samples!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise fail("[random] seed", f"expected a non-negative integer, got {seed!r}")
    params = table.get("params")
    if not isinstance(params, dict) or not params:
        raise fail("[random.params]", "expected a table of parameter = {distribution = [...]}")
    out = {}
    for key, dist in params.items():
        where = f"[random.params] {key}"
        if not isinstance(dist, dict) or len(dist) != 1 or next(iter(dist)) not in DISTRIBUTIONS:
            raise fail(where, f"expected one of {{{' | '.join(d + ' = [...]' for d in DISTRIBUTIONS)}}}, got {dist!r}")
        kind, args = next(iter(dist.items()))
        if not isinstance(args, list) or not args:
            raise fail(where, f"{kind}: expected a list, got {args!r}")
        if kind != "choice":
            if len(args) != 2 or not all(isinstance(a, (int, float)) and not isinstance(a, bool) for a in args):
                raise fail(where, f"{kind}: expected [low, high] numbers, got {args!r}")
            lo, hi = args
            if kind == "int" and not all(isinstance(a, int) for a in args):
                raise fail(where, f"int: bounds must be integers, got {args!r}")
            if not lo < hi:
                raise fail(where, f"{kind}: need low < high, got {args!r}")
            if kind == "log_uniform" and lo <= 0:
                raise fail(where, f"log_uniform: bounds must be positive, got {args!r}")
        out[key] = (kind, args)
    return out, samples, seed


def _parse_seeds(table: dict[str, Any] | None, fail) -> tuple[int, ...] | None:
    if table is None:
        return None
    extra = sorted(set(table) - {"values", "count", "start"})
    if extra:
        raise fail(f"[seeds] {extra[0]}", "unknown key; [seeds] takes values, or count and start")
    if "values" in table:
        if {"count", "start"} & set(table):
            raise fail("[seeds] values", "give either values or count (+ start), not both")
        values = table["values"]
        if (not isinstance(values, list) or not values
                or not all(isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in values)):
            raise fail("[seeds] values", f"expected a non-empty list of non-negative integers, got {values!r}")
        if len(set(values)) != len(values):
            raise fail("[seeds] values", f"seeds repeat in {values!r}")
        return tuple(values)
    count, start = table.get("count"), table.get("start", 0)
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise fail("[seeds] count", f"expected a positive integer, got {count!r}")
    if isinstance(start, bool) or not isinstance(start, int) or start < 0:
        raise fail("[seeds] start", f"expected a non-negative integer, got {start!r}")
    return tuple(range(start, start + count))


def _canonical(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"))
