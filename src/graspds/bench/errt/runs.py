"""One planner run as a bench row, and per-planner statistics over runs."""

from __future__ import annotations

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
