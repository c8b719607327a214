"""Cell expansion: grid (cartesian product) and random search, crossed with the seeds.

A cell is one call of the sweep's cell function with one set of parameters. Its key is
the SHA-256 of the canonical JSON of ``(sweep name, cell kind, target, parameters)``, so
a cell of a sweep has the same key in every run, and two sweeps never share a row.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from .spec import SweepSpec


@dataclass(frozen=True)
class Cell:
    """One cell: the parameters it is called with and its identity.

    Attributes
    ----------
    key : hex SHA-256 of the sweep name and :func:`cell_identity` (the database's
        uniqueness key).
    params : parameter name -> value (JSON-compatible), ``seed`` included.
    """

    key: str
    params: dict[str, Any]


def canonical_json(value: Any) -> str:
    """JSON with sorted keys and no spaces: equal values give equal text."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def cell_identity(spec: SweepSpec, params: dict[str, Any]) -> str:
    """Canonical JSON naming what a cell computes: its kind, target and parameters."""
    return canonical_json({"cell": spec.cell, "target": spec.target, "params": params})


def random_draws(spec: SweepSpec) -> list[dict[str, Any]]:
    """The ``spec.samples`` random-search draws (reproducible from ``spec.random_seed``).

    ``uniform`` and ``log_uniform`` draw floats in ``[low, high)`` (log-uniform: uniform
    in ``log``), ``int`` draws integers in ``[low, high]``, ``choice`` one listed value.
    """
    if not spec.random:
        return [{}]
    rng = np.random.default_rng(spec.random_seed)
    draws = []
    for _ in range(spec.samples):
        draw = {}
        for name, (kind, args) in spec.random.items():
            if kind == "uniform":
                draw[name] = float(rng.uniform(args[0], args[1]))
            elif kind == "log_uniform":
                draw[name] = float(np.exp(rng.uniform(np.log(args[0]), np.log(args[1]))))
            elif kind == "int":
                draw[name] = int(rng.integers(args[0], args[1], endpoint=True))
            else:
                draw[name] = args[int(rng.integers(len(args)))]
        draws.append(draw)
    return draws


def expand_cells(spec: SweepSpec) -> list[Cell]:
    """Every cell of the sweep: fixed x grid product x random draws x seeds.

    Cells whose parameters coincide (e.g. two identical ``int`` draws) appear once.
    """
    names = list(spec.grid)
    grid_points = [dict(zip(names, values)) for values in itertools.product(*spec.grid.values())]
    seeds: list[int | None] = list(spec.seeds) if spec.seeds is not None else [None]
    cells: dict[str, Cell] = {}
    for point in grid_points:
        for draw in random_draws(spec):
            for seed in seeds:
                params = {**spec.fixed, **point, **draw}
                if seed is not None:
                    params["seed"] = seed
                key = hashlib.sha256(canonical_json([spec.name, cell_identity(spec, params)]).encode()).hexdigest()
                cells.setdefault(key, Cell(key, params))
    return list(cells.values())
