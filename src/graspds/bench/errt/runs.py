"""One planner run as a bench row, per-planner statistics over runs, and the in-run timing
references the planning and fitting times are divided by (issue 17)."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ...metrics import path_cost, path_length
from .problems import STEP, Maps


def run_row(maps: Maps, planner_name: str, planner, prob, seed: int, **extra: Any) -> tuple[dict, Any]:
    """Plan once; the row (plain numbers) and the result (for plots)."""
    res = planner.plan(prob, random_state=seed)
    row = {"problem": maps.kind, "planner": planner_name, "seed": seed, "success": res.success,
           "reason": res.reason, "time_s": res.time_s, "nodes": res.n_nodes,
           "gradient_steps": res.n_gradient_steps,
           "path_cost": path_cost(res.path, maps.cost.cost, STEP / 4) if res.success else None,
           "path_length": path_length(res.path) if res.success else None, **extra}
    return row, res


def stats(rows: list[dict]) -> dict[str, Any]:
    """Success rate, median and IQR of the time, median nodes and path cost of ``rows``
    (path cost over the successful rows that have one: the bar robot's have none)."""
    t = np.array([r["time_s"] for r in rows])
    ok = [r for r in rows if r["success"]]
    costs = [r["path_cost"] for r in ok if r["path_cost"] is not None]
    q25, q50, q75 = np.percentile(t, [25, 50, 75])
    return {
        "runs": len(rows),
        "success_rate": len(ok) / len(rows),
        "time_s_median": float(q50),
        "time_s_iqr": float(q75 - q25),
        "nodes_median": float(np.median([r["nodes"] for r in rows])),
        "path_cost_median": float(np.median(costs)) if costs else None,
        "path_length_median": float(np.median([r["path_length"] for r in ok])) if ok else None,
    }


def check_time_s(checker, state: np.ndarray, n: int = 2000) -> float:
    """Median time of one ``checker.is_free(state)`` (s; 5 rounds of ``n`` calls, warm)."""
    checker.is_free(state)
    t = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(n):
            checker.is_free(state)
        t.append((time.perf_counter() - t0) / n)
    return float(np.median(t))


def oneclass_fit_s(demos, gamma: float, repeats: int = 3) -> float:
    """Median fit time (s) of scikit-learn's ``OneClassSVM`` (libsvm) on the same samples
    with the same RBF kernel: the value-only one-class problem, the reference for an
    energy map's fit (which adds the gradient constraints of Eq. 5.1)."""
    from sklearn.svm import OneClassSVM

    from ...energy import demonstration_arrays

    X, _ = demonstration_arrays(demos)
    t = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        OneClassSVM(kernel="rbf", gamma=gamma).fit(X)
        t.append(time.perf_counter() - t0)
    return float(np.median(t))
