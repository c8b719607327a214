"""Problem 4 of the errt bench: goal regions (thesis Sec. 5.7.3, Figs. 5.13-5.14), in the
plane.

Demonstrations end on two graspable patches of an object (segments above its top face
and below its bottom face, :data:`graspds.data.synthetic_planning.PATCHES`), so the
energy map, learned without point targets, has two connected minima along them. An
obstacle, a cap over one face, makes that face's patch unreachable (its states are in
collision); the planners' goal test is "within ``GOAL_TOL`` of either patch"
(:class:`graspds.planning.SegmentGoal`), so a planner must find the other patch. Both
configurations run (top capped, bottom capped), like the two obstacle placements of
Fig. 5.14.

Setting: the 2-D point state of Sec. 5.7.1 rather than the 7-DoF arm of the thesis,
so that every planner of problem 1 (same validity checker, goal test, step, time
limit and maps) runs ten starts per configuration in seconds; the arm scene exists
(:mod:`graspds.sim.collision`) but one arm query costs minutes at the thesis' limits.
OMPL's planners are not run here: the adapter passes point goals only.

Constants fixed before any run (none chosen from outcomes): the object and patches
(data generator), the caps (:data:`CAPS`, the face's width plus 0.04 each side, 0.12
high), the kernel, margin, step and tolerance of :mod:`.problems`.
"""

from __future__ import annotations

import numpy as np

from ...data.synthetic_planning import PATCH_OBJECT, PATCHES
from ...planning import BoxWorld, PlanningProblem, SegmentGoal
from .planners import make_planner
from .problems import GOAL_TOL, LOWER, START_SD, STEP, UPPER, draw_start, fit_maps
from .runs import run_row

PATCH_PLANNERS = ("eRRT", "eRRT-thesis", "RRT", "hRRT", "T-RRT", "GRRT1", "GRRT30")
PATCH_NAMES = tuple(PATCHES)
CAPS = {"top": ((0.56, 0.62), (0.84, 0.74)), "bottom": ((0.56, 0.26), (0.84, 0.38))}
"""The obstacle over each face (lo, hi); it covers that face's patch."""


def patch_goal() -> SegmentGoal:
    """Reached within GOAL_TOL of either patch (index 0: top, 1: bottom)."""
    return SegmentGoal(np.array([PATCHES[k] for k in PATCH_NAMES]), GOAL_TOL)


def patch_world(capped: str) -> BoxWorld:
    """The unit square with the object and the cap over the ``capped`` face."""
    boxes = tuple((np.array(lo), np.array(hi)) for lo, hi in (PATCH_OBJECT, CAPS[capped]))
    return BoxWorld(LOWER, UPPER, boxes=boxes)


def run_patches(n_seeds: int, time_limit: float, seed: int, rng: np.random.Generator):
    """Rows of every planner of :data:`PATCH_PLANNERS` from ``n_seeds`` starts in each
    capped configuration, the maps, and one example result per (configuration, planner)."""
    maps = fit_maps("two_patches", rng)
    goal = patch_goal()
    rows, examples = [], {}
    for capped in PATCH_NAMES:
        world = patch_world(capped)
        name = f"patches_{capped}_capped"
        examples[capped] = {}
        for k in range(n_seeds):
            while True:
                x0 = draw_start(maps, START_SD, rng)
                if world.is_free(x0):
                    break
            prob = PlanningProblem(x0, goal, LOWER, UPPER, world, step=STEP, time_limit=time_limit, name=name)
            start_side = "top" if x0[1] > 0.5 else "bottom"
            for planner in PATCH_PLANNERS:
                row, res = run_row(maps, planner, make_planner(planner, maps), prob, seed + k,
                                   experiment="goal_regions", capped=capped, start_side=start_side)
                row["problem"] = name
                row["patch"] = PATCH_NAMES[goal.which(res.path[-1])] if res.success else None
                rows.append(row)
                if k == 0:
                    examples[capped][planner] = res
    return rows, maps, examples


def patch_summary(rows: list[dict]) -> dict:
    """Per-configuration statistics of every planner, and the headline keys over both
    configurations: success rate, median time, the share of successes that ended on the
    uncapped patch, eRRT's median-time speed-up over T-RRT and the faster GRRT, and its
    median path cost over hRRT's."""
    from .runs import stats

    out: dict = {}
    for capped in PATCH_NAMES:
        for planner in PATCH_PLANNERS:
            sel = [r for r in rows if r["capped"] == capped and r["planner"] == planner]
            for key, v in stats(sel).items():
                out[f"{key}_patches_{capped}_capped_{planner}"] = v
    both = {p: [r for r in rows if r["planner"] == p] for p in PATCH_PLANNERS}
    for planner, sel in both.items():
        st = stats(sel)
        ok = [r for r in sel if r["success"]]
        out[f"patches_success_{planner}"] = st["success_rate"]
        out[f"patches_median_s_{planner}"] = st["time_s_median"]
        out[f"patches_path_cost_median_{planner}"] = st["path_cost_median"]
        out[f"patches_free_patch_share_{planner}"] = (
            sum(r["patch"] != r["capped"] for r in ok) / len(ok) if ok else None)
    t = {p: out[f"patches_median_s_{p}"] for p in PATCH_PLANNERS}
    out["patches_errt_speedup_vs_trrt"] = t["T-RRT"] / t["eRRT"]
    out["patches_errt_speedup_vs_grrt"] = min(t["GRRT1"], t["GRRT30"]) / t["eRRT"]
    c_e, c_h = out["patches_path_cost_median_eRRT"], out["patches_path_cost_median_hRRT"]
    out["patches_errt_cost_ratio_vs_hrrt"] = None if c_e is None or not c_h else c_e / c_h
    return out
