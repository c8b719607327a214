"""Problem 2 of the errt bench: the planar bar robot through two corridors (thesis
Fig. 5.8-5.9), hybrid eRRT against eRRT-OA, TSRRT and J+RRT with pGoal 0.4 and 0.8.

The energy map lives on the bar's centre (task space), learned from demonstrations
through the corridors; the planners search (x, y, theta) and must turn the bar near
horizontal to pass. Kernel width, margin and steps are those of :mod:`.problems`.
eRRT-OA and TSRRT share one obstacle-avoidance controller,
:class:`graspds.planning.NullSpaceAvoidance` with :data:`NULL_STEP` and
:data:`N_NULL_STEPS` (fixed before any run: a quarter turn either side, so any heading
can reach horizontal; not tuned) and :data:`LOOKAHEAD`; rows count its null-space
candidates (``oa_checks``), the cost the thesis attributes to explicit obstacle
avoidance.

Constant chosen from outcomes (development runs, DESIGN.md "Honest benchmarks"):
``LOOKAHEAD = 0.12`` (one bar length, scored by the body's signed clearance). Without
look-ahead TSRRT failed 4 of 4 development runs from a vertical start within 60 s
(the bar parks against the wall, where it cannot turn); with a binary (is_free) probe
also 4 of 4; with the clearance probe 2 of 4. The bench also runs TSRRT without it
(``TSRRT-contact``).

Replanning (thesis Sec. 6.2.3, :func:`run_replanning`): hybrid eRRT's ``replan`` after
the wall moves 5 cm or the goal moves 5 cm, against a fresh plan, on this planar
problem (not yet on the 7-DoF window of :mod:`.window`).
"""

from __future__ import annotations

import numpy as np

from ...data.synthetic_planning import CORRIDOR_WALLS, TARGETS, synthetic_planning_demos
from ...energy import EnergyMap
from ...planning import (ERRTOA, TSRRT, HybridERRT, JPlusRRT, NullSpaceAvoidance, PlanarBody, PlanningProblem,
                         PointGoal, TaskSpaceGoal)
from ...metrics import path_length
from .problems import ENERGY_C, ENERGY_MARGIN, GOAL_TOL, KERNEL_SIGMA, STEP

HYBRID_PLANNERS = ("hybrid eRRT", "eRRT-OA", "TSRRT", "TSRRT-contact", "J+RRT0.4", "J+RRT0.8")
NULL_STEP = 0.1
"""Heading increment of the obstacle-avoidance line search (rad)."""
N_NULL_STEPS = 16
"""Increments per sign: up to 1.6 rad either side."""
LOOKAHEAD = 0.12
"""Task distance of the controller's probe (one bar length)."""
JOINT_STEP = 0.03
"""Configuration-space extension length ((x, y) units; theta in rad)."""
START_SD = (0.03, 0.05)
"""Spread of the start centre around (0.1, 0.5); the heading is uniform in [-pi, pi]."""


def corridor_world(rng: np.random.Generator):
    """The bar robot, its energy map and demonstrations."""
    demos = synthetic_planning_demos("corridors", n_demos=4, random_state=rng)
    body = PlanarBody(boxes=tuple((np.array(lo), np.array(hi)) for lo, hi in CORRIDOR_WALLS))
    energy = EnergyMap(gamma=1.0 / (2.0 * KERNEL_SIGMA**2), C=ENERGY_C, margin=ENERGY_MARGIN).fit(
        demos, targets=TARGETS["corridors"])
    return body, energy, demos


def draw_configuration(body: PlanarBody, rng: np.random.Generator) -> np.ndarray:
    """A free start configuration left of the wall."""
    while True:
        q = np.array([0.1 + rng.normal(0.0, START_SD[0]), 0.5 + rng.normal(0.0, START_SD[1]),
                      rng.uniform(-np.pi, np.pi)])
        if body.is_free(q):
            return q


def make_hybrid_planner(name: str, body: PlanarBody, energy: EnergyMap):
    if name == "hybrid eRRT":
        return HybridERRT(energy, body, task_step=STEP)
    if name == "eRRT-OA":
        return ERRTOA(energy, body, STEP, NullSpaceAvoidance(NULL_STEP, N_NULL_STEPS, lookahead=LOOKAHEAD))
    if name.startswith("TSRRT"):
        lookahead = 0.0 if name == "TSRRT-contact" else LOOKAHEAD
        return TSRRT(body, STEP, NullSpaceAvoidance(NULL_STEP, N_NULL_STEPS, lookahead=lookahead),
                     body.lower_xy, body.upper_xy)
    return JPlusRRT(body, task_step=STEP, p_goal=float(name[5:]))


def run_corridors(n_seeds: int, time_limit: float, seed: int, rng: np.random.Generator):
    """Rows of every hybrid planner from ``n_seeds`` start configurations, and one example."""
    body, energy, demos = corridor_world(rng)
    goal = TaskSpaceGoal(PointGoal(np.asarray(TARGETS["corridors"], dtype=float), GOAL_TOL), body)
    rows, examples = [], {}
    for k in range(n_seeds):
        q0 = draw_configuration(body, rng)
        prob = PlanningProblem(q0, goal, body.lower, body.upper, body, step=JOINT_STEP, time_limit=time_limit,
                               name="corridors")
        for name in HYBRID_PLANNERS:
            planner = make_hybrid_planner(name, body, energy)
            res = planner.plan(prob, random_state=seed + k)
            avoidance = getattr(planner, "avoidance", None)
            rows.append({"experiment": "corridors", "problem": "corridors", "planner": name, "seed": seed + k,
                         "success": res.success, "reason": res.reason, "time_s": res.time_s,
                         "nodes": res.n_nodes, "gradient_steps": res.n_gradient_steps,
                         "oa_checks": None if avoidance is None else avoidance.n_null_tries,
                         "path_cost": None,
                         "path_length": path_length(res.path[:, :2]) if res.success else None})
            if k == 0:
                examples[name] = res
    return rows, (body, demos, examples)


WALL_SHIFT = 0.05
"""How far the replanning experiment moves the wall (+x, space units; the issue's 5 cm)."""
GOAL_SHIFT = (0.0, 0.05)
"""How far it moves the goal point (space units)."""


def shifted_body(shift: float) -> PlanarBody:
    """The corridor world with the wall moved by ``shift`` along x."""
    dx = np.array([shift, 0.0])
    return PlanarBody(boxes=tuple((np.array(lo) + dx, np.array(hi) + dx) for lo, hi in CORRIDOR_WALLS))


def run_replanning(n_seeds: int, time_limit: float, seed: int, rng: np.random.Generator) -> list[dict]:
    """Hybrid eRRT's ``replan`` against a fresh plan after the wall or the goal moves.

    Per start: plan in the original world, then (a) the wall moved by :data:`WALL_SHIFT`,
    (b) the goal moved by :data:`GOAL_SHIFT`: ``replan`` on the first query's planner
    against a new planner's ``plan`` with the same seed. The energy map is the original
    one in both (the demonstrations did not change). Timed: the second query only
    (replan includes re-checking the old tree's edges).
    """
    body, energy, _ = corridor_world(rng)
    moved = shifted_body(WALL_SHIFT)
    target = np.asarray(TARGETS["corridors"], dtype=float)
    goal = TaskSpaceGoal(PointGoal(target, GOAL_TOL), body)
    changes = {"wall_moved": (moved, goal),
               "goal_moved": (body, TaskSpaceGoal(PointGoal(target + np.asarray(GOAL_SHIFT), GOAL_TOL), body))}
    rows = []
    for k in range(n_seeds):
        while True:
            q0 = draw_configuration(body, rng)
            if moved.is_free(q0):
                break
        first = PlanningProblem(q0, goal, body.lower, body.upper, body, step=JOINT_STEP, time_limit=time_limit)
        for change, (world, new_goal) in changes.items():
            new = PlanningProblem(q0, new_goal, body.lower, body.upper, world, step=JOINT_STEP,
                                  time_limit=time_limit, name=f"corridors_{change}")
            planner = HybridERRT(energy, body, task_step=STEP)
            initial = planner.plan(first, random_state=seed + k)
            results = {"replan": planner.replan(new, random_state=seed + k) if initial.success else None,
                       "fresh": HybridERRT(energy, body, task_step=STEP).plan(new, random_state=seed + k)}
            for mode, res in results.items():
                if res is None:
                    continue
                valid = res.success and all(world.motion_is_free(a, b) for a, b in zip(res.path[:-1], res.path[1:]))
                rows.append({"experiment": "replan", "problem": f"corridors_{change}", "planner": "hybrid eRRT",
                             "mode": mode, "seed": seed + k, "success": res.success, "reason": res.reason,
                             "path_valid": valid, "time_s": res.time_s, "nodes": res.n_nodes,
                             "reused": res.n_reused, "initial_nodes": initial.n_nodes,
                             "gradient_steps": res.n_gradient_steps, "path_cost": None,
                             "path_length": path_length(res.path[:, :2]) if res.success else None})
    return rows


def replan_summary(rows: list[dict]) -> dict:
    """Per change: success, median time of replan and fresh, the ratio of the medians and
    the median of the per-start ratios, and the median share of the old tree reused."""
    out = {}
    for change in ("wall_moved", "goal_moved"):
        sel = {m: [r for r in rows if r["problem"] == f"corridors_{change}" and r["mode"] == m]
               for m in ("replan", "fresh")}
        for mode, rs in sel.items():
            out[f"{mode}_success_{change}"] = float(np.mean([r["success"] and r["path_valid"] for r in rs])) \
                if rs else None
            out[f"{mode}_median_s_{change}"] = float(np.median([r["time_s"] for r in rs])) if rs else None
        fresh = {r["seed"]: r["time_s"] for r in sel["fresh"]}
        pairs = [fresh[r["seed"]] / r["time_s"] for r in sel["replan"] if r["seed"] in fresh and r["time_s"] > 0]
        out[f"replan_speedup_{change}"] = (out[f"fresh_median_s_{change}"] / out[f"replan_median_s_{change}"]
                                           if sel["replan"] and sel["fresh"] else None)
        out[f"replan_speedup_paired_median_{change}"] = float(np.median(pairs)) if pairs else None
        out[f"replan_reused_share_median_{change}"] = (
            float(np.median([r["reused"] / r["initial_nodes"] for r in sel["replan"]])) if sel["replan"] else None)
    return out
