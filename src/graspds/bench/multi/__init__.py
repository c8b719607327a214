"""The multi bench: multi-attractor DS with the Augmented-SVM (thesis Ch. 3).

``graspds bench multi --json PATH [--plots DIR] [--seed N]`` runs :func:`run`:

1. ``4attr``: four closed-form spirals, naive switching vs classifier-only modulation
   vs ASVM (:mod:`.four_attractors`, Figs. 3.2-3.3, 3.6-3.8);
2. ``lasa8``: eight LASA shapes around a circle (:mod:`.lasa_circle`, Fig. 3.1);
3. ``pitcher`` / ``glass``: 3-D grasp points on a pitcher (three) and a champagne-glass
   -like object (two), iso-surfaces, flows and the single-state query cost
   (:mod:`.objects3d`, Figs. 3.9, 3.11);
4. ``catch``: a two-handled object thrown at real gravity and caught by the Panda +
   Inspire hand with the object-frame ASVM beside the naive switching, same throws
   (:mod:`.catching`, Fig. 3.12).

Seeds: the CLI default ``--seed 0`` is the report seed; constants were chosen on
development seeds 100-102 (each constant says so where it is defined). Every
experiment draws from its own child generator of ``seed``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ..report import write_report
from . import catching, four_attractors, lasa_circle, objects3d


def target_checks(s: dict[str, Any]) -> dict[str, Any]:
    """Issue 11's targets as booleans (None where the figure is missing)."""
    return {
        "target_cv_error_met": bool(s["cv_error_pct_4attr_worst_class"] < 1.0),
        "target_sv_fraction_met": bool(s["n_sv_fraction_4attr"] < 0.10),
        "target_train_time_met": bool(s["train_s_4attr"] <= 1.0),
        "target_zero_crossings_met": bool(s["crossing_rate_asvm"] == 0.0),
        "target_query_met": None if s.get("query_us_p50_3d") is None else bool(s["query_us_p50_3d"] <= 20.0),
        "target_catch_met": (None if s.get("catch_success_asvm_reachable") is None
                             else bool(s["catch_success_asvm_reachable"] >= 0.9)),
    }


def run(json_path: str | os.PathLike, plots_dir: str | os.PathLike | None = None, seed: int = 0,
        catch_trials: int = catching.TRIALS) -> dict[str, Any]:
    """Run experiments 1-4 and write the report (JSON, and PNGs when ``plots_dir``);
    ``catch_trials`` throws in experiment 4."""
    plots = Path(plots_dir) if plots_dir is not None else None
    if plots is not None:
        plots.mkdir(parents=True, exist_ok=True)
    r1, r2, r3, r4 = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(4))
    rows: list[dict[str, Any]] = []
    summary: dict[str, Any] = {"seed": seed}
    for module, rng in ((four_attractors, r1), (lasa_circle, r2), (objects3d, r3)):
        more_rows, more = module.run(rng, plots)
        rows += more_rows
        summary.update(more)
    more_rows, more = catching.run(r4, plots, n_trials=catch_trials)
    rows += more_rows
    summary.update(more)
    summary.update(target_checks(summary))
    return write_report("multi", rows, summary, json_path)
