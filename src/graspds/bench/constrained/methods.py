"""The methods of Table III, fitted on one recorded demonstration set and wrapped as the
policies :func:`graspds.sim.run_tool_path_trial` drives.

* ``proposed``: :class:`graspds.constraints.ConstraintAwareDS` on the full success and
  fail demonstrations (grasp included), with ``d_thrd`` and ``c_act`` chosen by its own
  leave-one-success-out cross-validation (:data:`PROPOSED`);
* ``proposed`` runs in the target's frame (:class:`graspds.constraints.TargetFrameDS`:
  the route turns with a turned target); ``proposed-world-frame`` is the same model with
  Eq. (2)'s relative positions in {s} as the paper has them (the ablation);
* ``proposed-obstacles``: ``proposed`` with its critical-region capsules as obstacles of
  the via-point branch (``avoid_regions=True``), the paper's best variant;
* ``seds`` (relative ``[r, xi]``), ``lpvds-2d`` (relative ``[r_x, r_y]``, as the paper
  ran it), ``lpvds-3d`` (relative ``r``) and ``mt`` (relative ``[r, xi]``), each driven
  through :class:`graspds.ds.RelativePoseField`.

The paper trimmed the baselines' demonstrations by hand to resemble the proposed
method's critical routes. Here the same is done by rule, with the proposed method's own
estimate: every success demo from its sample nearest to the estimated via point (in the
relative ``[r, xi]`` state) to its end. All baselines get the same six demos and the
same selection effort: their number of components (or MT's gain) chosen by
leave-one-demo-out on those demos (:class:`graspds.ds.demo_cross_validation.LeaveOneDemoOutSearch`),
as in ``graspds bench lasa``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...constraints import ConstraintAwareDS, TargetFrameDS
from ...data import ToolUseDemoSet, subsample
from ...data.tool_use_demos import relative_demo_set
from ...ds import LPVDS, SEDS, MeanTrajectoryDS, RelativePoseField
from ...ds.demo_cross_validation import LeaveOneDemoOutSearch

PROPOSED: dict[str, Any] = {"orientation_input_weight": 0.0, "length_scale": 0.3,
                             "d_thrd_fractions": (0.05, 0.1, 0.25)}
"""Hyper-parameters of ``proposed`` beyond the library defaults, chosen on development
seed 0 (kinematic rollouts from the via point and 5 simulated trials each):

* ``orientation_input_weight = 0``: with Eq. (6)'s inputs as written the tool turned
  towards the target orientation along the straight entry (15 deg off the demonstrations
  in a kinematic rollout, every trial jammed; :func:`graspds.constraints.motion_gp.gp_inputs`);
* ``length_scale = 0.3``: with the paper's 1.0 the rollout from the via point did not
  converge to the target (0/5 trials), with 0.3 it did (3/5);
* ``d_thrd_fractions = (0.05, 0.1, 0.25)`` of ``d_bound``: the default candidates
  (0.25 .. 1) all put the route start in the carry and the rollout stalled.

``proposed-paper`` runs the library defaults (the paper's settings) beside it."""

SEDS_K_GRID = (2, 3, 4, 5)
LPVDS_K_GRID = (2, 3, 4, 5)
MT_GAIN_GRID = (1.0, 3.0, 10.0)
METHODS = ("proposed", "proposed-world-frame", "proposed-obstacles", "proposed-paper", "seds", "lpvds-2d", "lpvds-3d", "mt")
BASELINE_SUBSAMPLE = 5
"""Baselines learn from every 5th sample (20 Hz) of the trimmed demonstrations."""


class ProposedPolicy:
    """The constraint-aware DS (or its :class:`TargetFrameDS`) towards a fixed target
    (``reverse``: the reversed task of Eq. (7))."""

    def __init__(self, model: ConstraintAwareDS | TargetFrameDS, target: tuple[np.ndarray, np.ndarray],
                 reverse: bool = False) -> None:
        self.model, self.reverse = model, reverse
        self.r_tar, self.R_tar = (np.ascontiguousarray(a, dtype=np.float64) for a in target)

    def desired_twist(self, r: np.ndarray, R: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        v, w, _ = self.model.step_pose(r, R, self.r_tar, self.R_tar, self.reverse)
        return v, w


class RetracePolicy:
    """The reversed task along the route (:meth:`ConstraintAwareDS.retrace_step_pose`),
    leaving the forward target towards the via point."""

    def __init__(self, model: ConstraintAwareDS | TargetFrameDS, target: tuple[np.ndarray, np.ndarray]) -> None:
        self.model = model
        self.r_tar, self.R_tar = (np.ascontiguousarray(a, dtype=np.float64) for a in target)

    def desired_twist(self, r: np.ndarray, R: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        return self.model.retrace_step_pose(r, R, self.r_tar, self.R_tar)


class FieldPolicy:
    """A baseline DS on the relative state towards a fixed target."""

    def __init__(self, field: RelativePoseField, target: tuple[np.ndarray, np.ndarray]) -> None:
        self.field = field
        self.r_tar, self.R_tar = (np.asarray(a, dtype=np.float64) for a in target)

    def desired_twist(self, r: np.ndarray, R: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        return self.field.twist(r, R, self.r_tar, self.R_tar)


@dataclass
class FittedMethod:
    """One fitted method: ``policy(target)`` builds its policy for a target pose."""

    name: str
    policy: Callable[[tuple[np.ndarray, np.ndarray]], Any]
    fit_s: float
    model: Any
    info: dict[str, Any]


def baseline_masks(model: ConstraintAwareDS, demos: ToolUseDemoSet) -> list[np.ndarray]:
    """Per success demo, the samples from the one nearest to the estimated via point on
    (module docstring)."""
    masks = []
    for demo in demos.successes:
        p = demo.relative_states()
        start = int(np.argmin(np.linalg.norm(p - model.via_rel_, axis=1)))
        keep = np.zeros(demo.n_samples, bool)
        keep[start:] = True
        masks.append(keep)
    return masks


def _timed(fit: Callable[[], Any]) -> tuple[Any, float]:
    t0 = time.perf_counter()
    out = fit()
    return out, time.perf_counter() - t0


def fit_methods(demos: ToolUseDemoSet, seed: int, methods: tuple[str, ...] = METHODS
                ) -> dict[str, FittedMethod]:
    """Fit every method of ``methods`` on ``demos`` (module docstring)."""
    out: dict[str, FittedMethod] = {}
    proposed, fit_s = _timed(lambda: ConstraintAwareDS(**PROPOSED, random_state=seed).fit(demos))
    info = {"d_thrd": proposed.d_thrd_, "c_act": proposed.c_act_, "d_bound": proposed.d_bound_}
    turning = TargetFrameDS(proposed)
    if "proposed" in methods:
        out["proposed"] = FittedMethod("proposed", lambda tar: ProposedPolicy(turning, tar), fit_s, turning, info)
    if "proposed-world-frame" in methods:
        out["proposed-world-frame"] = FittedMethod("proposed-world-frame", lambda tar: ProposedPolicy(proposed, tar),
                                                   fit_s, proposed, info)
    if "proposed-obstacles" in methods:
        avoiding, s = _timed(lambda: ConstraintAwareDS(**{**PROPOSED, "avoid_regions": True},
                                                       random_state=seed).fit(demos))
        avoiding_turning = TargetFrameDS(avoiding)
        out["proposed-obstacles"] = FittedMethod(
            "proposed-obstacles", lambda tar: ProposedPolicy(avoiding_turning, tar), s, avoiding_turning,
            {**info, "n_capsules": int(len(avoiding.capsules_))})
    if "proposed-paper" in methods:
        paper, s = _timed(lambda: ConstraintAwareDS(random_state=seed).fit(demos))
        out["proposed-paper"] = FittedMethod("proposed-paper", lambda tar: ProposedPolicy(paper, tar), s, paper,
                                             {"d_thrd": paper.d_thrd_, "c_act": paper.c_act_})
    masks = baseline_masks(proposed, demos)
    successes = demos.successes
    searches = {
        "seds": ("pose", lambda: LeaveOneDemoOutSearch(SEDS(random_state=seed), {"n_components": list(SEDS_K_GRID)})),
        "lpvds-2d": ("planar", lambda: LeaveOneDemoOutSearch(
            LPVDS(random_state=seed), {"n_components": list(LPVDS_K_GRID)})),
        "lpvds-3d": ("position", lambda: LeaveOneDemoOutSearch(
            LPVDS(random_state=seed), {"n_components": list(LPVDS_K_GRID)})),
        "mt": ("pose", lambda: LeaveOneDemoOutSearch(MeanTrajectoryDS(), {"gain": list(MT_GAIN_GRID)})),
    }
    for name, (layout, make) in searches.items():
        if name not in methods:
            continue
        data = subsample(relative_demo_set(successes, layout, masks, name=name), BASELINE_SUBSAMPLE)
        search, s = _timed(lambda: make().fit(data))
        field = RelativePoseField(search, layout)
        out[name] = FittedMethod(name, lambda tar, field=field: FieldPolicy(field, tar), s, search,
                                 {"selected": {k: (v if isinstance(v, (int, float)) else str(v))
                                               for k, v in search.best_params_.items()}})
    return out


__all__ = ["BASELINE_SUBSAMPLE", "FieldPolicy", "RetracePolicy", "FittedMethod", "METHODS", "PROPOSED", "ProposedPolicy", "baseline_masks",
           "fit_methods"]
