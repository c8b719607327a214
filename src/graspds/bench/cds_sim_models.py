"""The models of the robot CDS experiments, fitted once per bench run.

Three grasps (:mod:`.cds_sim_demos`): a top power grasp of a ball (experiments 2, 4, 3's
second model and 5's first), a top pinch of a thin upright tool (experiment 3) and a
palm-up power grasp (experiment 5). The power grasp is learned twice from the same
demos, by a :class:`graspds.coupled.CDS` and by the single-GMM baseline
:class:`graspds.coupled.ImplicitCouplingDS`. Fits are cached by ``(quick, seed)``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..data.reach_grasp import ReachGraspDemoSet
from ..sim.coupled_policy import sphere_hold_points
from ..sim.grasp_trials import sample_ball_trials
from .cds_sim_demos import HAND, PINCH_TOP, POWER_PALM_UP, POWER_TOP, RobotGrasp, robot_demos

PRESS = 0.01  # m: grasp points this far into the object (sphere_hold_points)
#: Thin tool of the pinch grasp: radius and half height (m) of an upright cylinder.
TOOL_RADIUS, TOOL_HALF_HEIGHT = 0.012, 0.06
#: Demo targets and demos per target (quick mode: fewer).
TARGETS, PER_TARGET = 6, 2
QUICK_TARGETS, QUICK_PER_TARGET = 4, 2
#: Gaussians of the robot CDS (see make_cds).
CDS_COMPONENTS = dict(n_components_hand=3, n_components_fingers=3, n_components_inference=4,
                      n_components_orientation=2)
#: Reaction speed on the robot. The finger SEDS fitted on these demos answers a finger
#: error e with about 0.2 e /s (it averages the long still phase of the open hand with
#: the closure), so with alpha = 1 the fingers would lag the inferred posture by
#: seconds; robots may react faster than humans (thesis Sec. 2.5.3, Fig. 2.14), and 10
#: makes the fingers follow the inferred posture through the reach.
ROBOT_ALPHA = 10.0
#: Catch points of the palm-up grasp: height (m) above the table and their region.
CATCH_HEIGHT = 0.25


@dataclass
class SimModels:
    """Fitted models and their demos.

    Attributes
    ----------
    power, power_gmm : CDS, ImplicitCouplingDS
        Top power grasp of a ball, CDS and single-GMM baseline (same demos).
    pinch : CDS
        Top pinch grasp of the thin tool.
    palm_up : CDS
        Palm-up power grasp.
    demos : dict of str to ReachGraspDemoSet
    fit_seconds : dict of str to float
    """

    power: object
    power_gmm: object
    pinch: object
    palm_up: object
    demos: dict[str, ReachGraspDemoSet] = field(default_factory=dict)
    fit_seconds: dict[str, float] = field(default_factory=dict)


_CACHE: dict[tuple[bool, int], SimModels] = {}


def ball_targets(n: int, rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray]]:
    """Random balls of the grasp-trial workspace as (centre, hold point) pairs."""
    return [(np.array(b.centre), sphere_hold_points(HAND, {"b": b.radius}, PRESS)["b"])
            for b in sample_ball_trials(n, rng)]


def tool_hold_point() -> np.ndarray:
    """Hold point (3,) m of the thin tool's top, treated as a sphere of its radius."""
    return sphere_hold_points(HAND, {"t": TOOL_RADIUS}, PRESS)["t"]


def tool_targets(n: int, rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray]]:
    """Thin tools at random places; centres at their top minus the radius."""
    top = 2 * TOOL_HALF_HEIGHT - TOOL_RADIUS
    return [(np.array([b.centre[0], b.centre[1], top]), tool_hold_point())
            for b in sample_ball_trials(n, rng)]


def catch_targets(n: int, rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray]]:
    """Palm-up catch points above the table, for balls of the workspace' radii."""
    out = []
    for b in sample_ball_trials(n, rng):
        hold = sphere_hold_points(HAND, {"b": b.radius}, PRESS)["b"]
        out.append((np.array([b.centre[0], b.centre[1], CATCH_HEIGHT]), hold))
    return out


def grasp_demos(grasp: RobotGrasp, quick: bool, seed: int) -> ReachGraspDemoSet:
    """The demos of ``grasp`` (targets drawn from ``seed``)."""
    names = ("power_top", "pinch_top", "power_palm_up")
    rng = np.random.default_rng([seed, names.index(grasp.name)])
    n, per = (QUICK_TARGETS, QUICK_PER_TARGET) if quick else (TARGETS, PER_TARGET)
    targets = (ball_targets, tool_targets, catch_targets)[names.index(grasp.name)](n, rng)
    return robot_demos(grasp, targets, per, rng)


def make_cds(seed: int, **params):
    """A CDS for the robot experiments (hyper-parameters of this bench).

    Components are fixed (:data:`CDS_COMPONENTS`) rather than chosen by BIC: on these
    demos BIC takes 6 hand Gaussians, and the ones at the demos' starts, where the
    minimum-jerk hand is still at rest, learn a near-zero velocity, so the arm
    creeps away from home for seconds. ``alpha`` is :data:`ROBOT_ALPHA`.
    """
    from ..coupled import CDS

    options = {**CDS_COMPONENTS, "alpha": ROBOT_ALPHA, **params}
    return CDS(orientation=True, random_state=seed, **options)


def make_gmm(seed: int):
    """The single-GMM baseline for the robot experiments."""
    from ..coupled import ImplicitCouplingDS

    return ImplicitCouplingDS(random_state=seed)


def fit_sim_models(quick: bool = False, seed: int = 0) -> SimModels:
    """Fit (or return the cached) models of the robot experiments."""
    key = (bool(quick), int(seed))
    if key in _CACHE:
        return _CACHE[key]
    demos = {g.name: grasp_demos(g, quick, seed) for g in (POWER_TOP, PINCH_TOP, POWER_PALM_UP)}
    fitted, seconds = {}, {}
    for name, factory, grasp in (("power", make_cds, "power_top"),
                                 ("power_gmm", make_gmm, "power_top"),
                                 ("pinch", make_cds, "pinch_top"),
                                 ("palm_up", make_cds, "power_palm_up")):
        t0 = time.perf_counter()
        fitted[name] = factory(seed).fit(demos[grasp])
        seconds[name] = time.perf_counter() - t0
    models = SimModels(demos=demos, fit_seconds=seconds, **fitted)
    _CACHE[key] = models
    return models
