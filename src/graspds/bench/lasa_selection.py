"""``graspds bench lasa-select``: SEDS's constants chosen on LASA training demos only.

SEDS's iteration budget ``max_iter`` and stability margin were first chosen on test
accuracy (issue 13); this run re-chooses them as DESIGN.md's "Honest benchmarks" asks:
for every candidate, the leave-one-demo-out score
(:func:`graspds.ds.demo_cross_validation.leave_one_demo_out_score`) on the dsopt
training demos (1-4, sub-sampled x2) of each shape, never demos 5-7; the candidate of
lowest mean score over the shapes wins and becomes the :class:`graspds.ds.SEDS` default
(run on :data:`SELECTION_SHAPES`).
To keep the run affordable (four fits per candidate and shape), ``K`` is held at
:data:`SELECTION_K` and each fit has one restart; the per-shape ``K`` is chosen
separately, at fit time, by the ``seds-lodo`` method of :mod:`graspds.bench.lasa`.
"""

from __future__ import annotations

import os
import time
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from ..data import LASA_SINGLE_SHAPES, load_lasa
from ..ds import SEDS
from ..ds.demo_cross_validation import leave_one_demo_out_score
from ..errors import ConvergenceWarning
from .lasa import split_dsopt
from .report import write_report

SEDS_CANDIDATES = (
    {"max_iter": 200, "stability_margin": 0.02},
    {"max_iter": 100, "stability_margin": 0.02},
    {"max_iter": 400, "stability_margin": 0.02},
    {"max_iter": 200, "stability_margin": 0.005},
    {"max_iter": 200, "stability_margin": 0.05},
)
"""The previous defaults (first) and a factor 2-4 either side, one constant at a time."""
SELECTION_K = 5
SELECTION_SHAPES = tuple(LASA_SINGLE_SHAPES[::3])
"""Every third shape: the CLI default, affordable on a loaded 2-core machine (4 fits per
candidate and shape); ``--shapes all`` scores all 26."""


def _score(name: str, candidate: dict[str, Any], seed: int) -> dict[str, Any]:
    train, _ = split_dsopt(load_lasa(name))
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        score = leave_one_demo_out_score(SEDS(SELECTION_K, n_init=1, random_state=seed, **candidate), train)
    return {"shape": name, **candidate, "lodo_score": score, "seconds": time.perf_counter() - t0}


def run(json_path: str | os.PathLike, shapes: Sequence[str] | None = None, seed: int = 0, jobs: int = 1,
        progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Score every :data:`SEDS_CANDIDATES` entry on every shape's training demos; write JSON.

    ``jobs`` worker processes share the (shape, candidate) pairs; ``progress(text)`` is
    called as each pair is done.
    """
    shapes = list(SELECTION_SHAPES) if shapes is None else list(shapes)
    candidates = [dict(c) for c in SEDS_CANDIDATES]
    pairs = [(name, c) for name in shapes for c in candidates]
    with ProcessPoolExecutor(max(1, int(jobs))) as pool:
        futures = [pool.submit(_score, name, c, seed) for name, c in pairs]
        rows = []
        for (name, c), future in zip(pairs, futures):
            rows.append(future.result())
            if progress is not None:
                progress(f"{name} {c}: {rows[-1]['lodo_score']:.4f}")
    means = [float(np.mean([r["lodo_score"] for r in rows if all(r[k] == v for k, v in c.items())]))
             for c in candidates]
    best = candidates[int(np.argmin(means))]
    summary = {"candidates": [{**c, "lodo_score_mean": m} for c, m in zip(candidates, means)],
               "best": best, "shapes": shapes, "selection_k": SELECTION_K}
    return write_report("lasa-select", rows, summary, json_path)
