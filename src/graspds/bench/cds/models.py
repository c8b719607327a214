"""The models of the robot CDS experiments, fitted once per bench run.

Three grasps (:mod:`.demos`): a top power grasp of a ball (experiments 2, 4, 3's
second model and 5's first), a top pinch of a thin upright tool (experiment 3) and a
palm-up power grasp (experiment 5). The power grasp is learned twice from the same
demos, by a :class:`graspds.coupled.CDS` and by the single-GMM baseline
:class:`graspds.coupled.ImplicitCouplingDS`. Fits are cached by ``(quick, seed)``.
"""

from __future__ import annotations

import time
from functools import lru_cache
from dataclasses import dataclass, field

import numpy as np

from ...data.reach_grasp_demos import ReachGraspDemoSet
from ...sim.coupled_policy import sphere_hold_points
from ...sim.grasp_trials import AZIMUTH_RANGE, BallTrial, sample_ball_trials
from ...sim.grasp_trials import RADIUS_RANGE as TRIAL_RADIUS_RANGE
from .demos import (CATCH_READY, CATCH_ZONE_HALF, HAND, PINCH_TOP, POWER_PALM_UP, POWER_TOP,
                    RobotGrasp, catch_ready_pose, grasp_pose, robot_demos)

#: How far (m) the grasp points sit into the ball (sphere_hold_points). 0: the CDS
#: attractor must be reachable (chosen by unperturbed grasp success: with 0.01 the palm
#: stalled 1 cm short of it and the fingers stayed at the posture inferred there).
PRESS = 0.0
#: Ball radii (m) of the CDS trials: the whole range the simulation's grasps support
#: (graspds.sim.grasp_trials.RADIUS_RANGE). With one final posture for every ball the
#: closing fingers touch the upper hemisphere of the larger balls before the palm
#: arrives; each ball's posture comes from its size (ball_posture), and the ablation
#: with one posture shows what that buys.
RADIUS_RANGE = TRIAL_RADIUS_RANGE
#: Squeeze (curl units) of the power grasp's final posture beyond the fingers' first
#: contact with the ball (graspds.sim.grasp_planner.sphere_grasp_posture): 0.55-0.64 for
#: 4.5-3 cm. Chosen on seed 0 by unperturbed reaches to 3, 3.5, 4, 4.25 and 4.5 cm balls
#: (all lifted and enclosed at 0.2 and 0.25, enclosure margin 1 mm at 4.5 cm; 0.3
#: leaves the 4.5 cm ball 2 mm outside the hand; 0.45, the demos' 0.8 at 3.3 cm, leaves
#: the >= 3.8 cm balls lifted but 1 cm outside; >= 0.55 closes the fingers onto the top
#: of the larger balls during the approach and knocks them away), then 16/16 seed-0
#: switches over 3-4.5 cm.
SQUEEZE = 0.25
#: Ball radii (m) the demo targets are drawn from: the grasp-trial workspace's (chosen
#: over RADIUS_RANGE by switch and push success).
DEMO_RADIUS_RANGE = TRIAL_RADIUS_RANGE
#: Thin tool of the pinch grasp: radius and half height (m) of an upright cylinder.
TOOL_RADIUS, TOOL_HALF_HEIGHT = 0.008, 0.06
#: Where thumb and index tips of the Inspire hand meet in the pinch grasp type at
#: 0.8 curl (grasp frame, m; measured from the fingertip geoms), and how far below the
#: tool's top that point pinches it (m).
PINCH_POINT = (0.016, -0.020, -0.002)
PINCH_DEPTH = 0.02
#: Demo targets and demos per target (quick mode: fewer).
TARGETS, PER_TARGET = 6, 2
QUICK_TARGETS, QUICK_PER_TARGET = 4, 2
#: Gaussians of the robot CDS (see make_cds); the hand's K is chosen among candidates
#: by reproduction error (graspds.ds.seds_choose_k).
CDS_COMPONENTS = dict(n_components_hand=(3, 4, 5), n_components_fingers=3,
                      n_components_inference=4, n_components_orientation=2)
#: SEDS options of every sub-model (CDS and baseline): a stability margin of 0.3
#: (normalised units; SEDS default 0.02) removes nearly undamped modes of the finger
#: SEDS and speeds up the last centimetres of the reach (chosen by the finger SEDS'
#: eigenvalues and the hand SEDS' time to 1 cm of the grasp from the demos' starts).
SEDS_OPTIONS = {"stability_margin": 0.3}
#: Gaussians of the single-GMM baseline over the 12-D joint state: candidates, chosen
#: as the CDS hand's.
GMM_COMPONENTS = (3, 4, 5)
#: The one K of the ablation without a choice among candidates (the CDS hand's and the
#: baseline's): the middle candidate, not an outcome.
FIXED_K = 4
#: Reaction speed on the robot. The finger SEDS fitted on these demos answers a finger
#: error slowly (it averages the long still phase of the open hand with the closure),
#: so with alpha = 1 the fingers would lag the inferred posture by seconds; robots may
#: react faster than humans (thesis Sec. 2.5.3, Fig. 2.14), and 10 makes the fingers
#: follow the inferred posture through the reach.
ROBOT_ALPHA = 10.0
#: Side-by-side ball pairs: distance from the base (m) and azimuth separation (rad;
#: 0.35 rad at 0.45 m leaves >= 7 cm between two 4.5 cm balls).
PAIR_DISTANCE = (0.45, 0.6)
PAIR_SEPARATION = (0.35, 0.7)
#: Heights (m) above another ball's grasp of the switch-like demo starts.
LOW_START_HEIGHT = (0.03, 0.12)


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
        Palm-up power grasp (the catch, from the palm-up ready pose).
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


def side_by_side_pair(rng: np.random.Generator, radius_range: tuple[float, float] = RADIUS_RANGE
                      ) -> tuple[BallTrial, BallTrial]:
    """Two balls on the table side by side, as in the thesis' two-ball switch: about
    the same distance from the base (PAIR_DISTANCE, each +- 2 cm), azimuths
    PAIR_SEPARATION rad apart within the grasp-trial workspace, radii uniform in
    ``radius_range`` (m)."""
    rho = rng.uniform(*PAIR_DISTANCE)
    lo, hi = AZIMUTH_RANGE
    sep = rng.uniform(*PAIR_SEPARATION)
    first = rng.uniform(lo, hi - sep)
    azimuths = (first, first + sep) if rng.random() < 0.5 else (first + sep, first)
    balls = []
    for phi in azimuths:
        r = float(rng.uniform(*radius_range))
        d = rho + rng.uniform(-0.02, 0.02)
        balls.append(BallTrial((d * float(np.cos(phi)), d * float(np.sin(phi)), r), r))
    return balls[0], balls[1]


def ball_targets(n: int, rng: np.random.Generator) -> list[tuple]:
    """Random balls of the grasp-trial workspace as (centre, hold point) pairs, and as
    many (centre, hold point, start) triples whose hand starts above another ball:
    LOW_START_HEIGHT m above its top grasp, in that grasp's orientation, where a
    target switch catches the hand (without these the hand DS, never shown such a
    start, sweeps low across the table into the new ball)."""
    out = []
    for b, a in (side_by_side_pair(rng, DEMO_RADIUS_RANGE) for _ in range(n)):
        hold = sphere_hold_points(HAND, {"b": b.radius}, PRESS)["b"]
        out.append((np.array(b.centre), hold))
        p, quat = grasp_pose(POWER_TOP, a.centre,
                             sphere_hold_points(HAND, {"a": a.radius}, PRESS)["a"])
        lift = np.array([0.0, 0.0, rng.uniform(*LOW_START_HEIGHT)])
        out.append((np.array(b.centre), hold, (p + lift, quat)))
    return out


@lru_cache(maxsize=256)
def _posture(radius: float) -> tuple[float, ...]:
    from ...sim.grasp_planner import sphere_grasp_posture

    return tuple(sphere_grasp_posture(HAND, radius, SQUEEZE, "power").tolist())


def ball_posture(radius: float) -> np.ndarray:
    """Final finger posture (6,) of the power grasp of a ball of ``radius`` m: first
    contact of the closing fingers plus :data:`SQUEEZE`
    (:func:`graspds.sim.grasp_planner.sphere_grasp_posture`; cached by radius)."""
    return np.array(_posture(float(radius)))


def tool_offset() -> np.ndarray:
    """Offset (3,) m from the tool's body origin (its centre) to the pinched point."""
    return np.array([0.0, 0.0, TOOL_HALF_HEIGHT - PINCH_DEPTH])


def tool_targets(n: int, rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray]]:
    """Thin tools standing at random places: pinched points and the pinch hold point."""
    return [(np.array([b.centre[0], b.centre[1], TOOL_HALF_HEIGHT]) + tool_offset(),
             np.array(PINCH_POINT))
            for b in sample_ball_trials(n, rng, radius_range=DEMO_RADIUS_RANGE)]


def catch_targets(n: int, rng: np.random.Generator) -> list[tuple]:
    """Palm-up catch points in the catch zone (uniform within CATCH_ZONE_HALF of
    CATCH_READY), for balls of the workspace' radii, each reached from the palm-up ready
    pose (:func:`~graspds.bench.cds.demos.catch_ready_pose`): (centre, hold point,
    start) triples."""
    out = []
    for _ in range(n):
        r = float(rng.uniform(*DEMO_RADIUS_RANGE))
        hold = sphere_hold_points(HAND, {"b": r}, PRESS)["b"]
        centre = np.asarray(CATCH_READY) + rng.uniform(-1.0, 1.0, 3) * np.asarray(CATCH_ZONE_HALF)
        out.append((centre, hold, catch_ready_pose(hold)))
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
    from ...coupled import CDS

    options = {**CDS_COMPONENTS, "alpha": ROBOT_ALPHA, "seds_options": dict(SEDS_OPTIONS),
               **params}
    return CDS(orientation=True, random_state=seed, **options)


def make_gmm(seed: int, n_components=GMM_COMPONENTS):
    """The single-GMM baseline for the robot experiments: one SEDS over the joint state
    with ``n_components`` Gaussians (default the candidates :data:`GMM_COMPONENTS`,
    not BIC for the reason given in make_cds)."""
    from ...coupled import ImplicitCouplingDS

    return ImplicitCouplingDS(n_components, orientation=True, seds_options=dict(SEDS_OPTIONS),
                              random_state=seed)


_FIXED_K_CACHE: dict[tuple[bool, int], tuple] = {}


def fit_fixed_k_models(quick: bool = False, seed: int = 0) -> tuple:
    """The power-grasp CDS and baseline refitted on the same demos with :data:`FIXED_K`
    Gaussians (hand SEDS and joint SEDS; no choice among candidates), for the
    ablation; cached by ``(quick, seed)``. Returns ``(cds, gmm)``."""
    key = (bool(quick), int(seed))
    if key not in _FIXED_K_CACHE:
        demos = fit_sim_models(quick, seed).demos["power_top"]
        _FIXED_K_CACHE[key] = (make_cds(seed, n_components_hand=FIXED_K).fit(demos),
                               make_gmm(seed, FIXED_K).fit(demos))
    return _FIXED_K_CACHE[key]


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
