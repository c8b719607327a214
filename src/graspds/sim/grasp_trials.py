"""Randomized reach-to-grasp trials: balls on the table at random reachable places,
grasped by a policy from the home pose and judged by the lift test.

Balls are drawn uniformly in radius, in distance from the arm's base and in azimuth
(the defaults are the workspace measured reachable with a top grasp, see
:mod:`graspds.sim.grasp_pose`), resting on the table (centre height = radius). Trial
kinds (:data:`TRIAL_KINDS`) add the perturbations of the thesis' experiments:

``"plain"``  one ball;
``"push"``   one ball, the hand pushed mid-reach (impulse 2-6 N s in a random
             direction over 50 ms, at 0.3-1.5 s);
``"swap"``   two balls at least ``HAND_GAP`` apart, the target switched from the first
             to the second at 0.5-1.5 s;
``"drop"``   one ball held 15-30 cm above its place and released at 0.3-1.0 s, so the
             hand has to follow a falling, bouncing ball.

``RADIUS_RANGE`` stops at 4.5 cm because of the hand, not the policy: the Inspire hand
(palm 8 cm wide, fingers 9.5 cm long) wraps a ball from above only down to about its
equator, so the ball's centre moves to the boundary of the hand's hull as the radius
grows (chosen by the enclosure margin at the end of the lift test, a few mm at 4.5 cm
and negative at 5 cm, where the ball is still lifted without slipping).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .episode import Episode, Recording, run_episode
from .grasp import GraspOutcome
from .objects import Sphere
from .perturbations import DropObject, Perturbation, PushEndEffector, SwapTarget
from .scripted_grasp import ReachGraspPolicy
from .scene import Scene, build_scene

RADIUS_RANGE = (0.03, 0.045)  # m
DISTANCE_RANGE = (0.4, 0.65)  # m from the base, horizontal
AZIMUTH_RANGE = (-0.6, 0.6)  # rad about the base's z axis
#: Policy time (s) before the lift test, by kind: a switched target is reached later.
TRIAL_DURATIONS = {"plain": 5.0, "push": 5.0, "swap": 6.5, "drop": 5.0}
HAND_GAP = 0.12  # m between two balls' surfaces: room for the hand
TRIAL_KINDS = ("plain", "push", "swap", "drop")


@dataclass(frozen=True)
class BallTrial:
    """One ball: centre (3,) m (world), radius m, and whether it starts held in place
    (floating, until a :class:`~graspds.sim.perturbations.DropObject`)."""

    centre: tuple[float, float, float]
    radius: float
    held: bool = False


@dataclass(frozen=True)
class TrialSetup:
    """A trial: its balls (the first is the initial target, named ``"ball"``; see
    :func:`ball_names`), the scheduled perturbations, the trial kind and the policy
    time (s) before the lift test."""

    balls: tuple[BallTrial, ...]
    perturbations: tuple[Perturbation, ...] = ()
    kind: str = "plain"
    duration: float = TRIAL_DURATIONS["plain"]


@dataclass(frozen=True)
class TrialResult:
    """A trial, the grasp outcome of the final target and the policy's final phase."""

    setup: TrialSetup
    outcome: GraspOutcome
    final_phase: str

    @property
    def success(self) -> bool:
        return self.outcome.success


def _check_range(name: str, value: tuple[float, float]) -> None:
    lo, hi = value
    if not lo <= hi:
        raise ParameterError(f"{name}={value} must be (low, high) with low <= high")


def sample_ball_trials(n: int, random_state: int | np.random.Generator | None = 0, *,
                       radius_range: tuple[float, float] = RADIUS_RANGE,
                       distance_range: tuple[float, float] = DISTANCE_RANGE,
                       azimuth_range: tuple[float, float] = AZIMUTH_RANGE,
                       base_position=(0.0, 0.0, 0.0)) -> list[BallTrial]:
    """``n`` balls resting on the table (top at z = 0), uniform in radius (m), distance
    from the base (m) and azimuth (rad)."""
    if n < 1:
        raise ParameterError(f"n={n} must be >= 1")
    for name, value in (("radius_range", radius_range), ("distance_range", distance_range),
                        ("azimuth_range", azimuth_range)):
        _check_range(name, value)
    rng = np.random.default_rng(random_state)
    bx, by, _ = (float(v) for v in base_position)
    out = []
    for _ in range(n):
        r = float(rng.uniform(*radius_range))
        rho, phi = float(rng.uniform(*distance_range)), float(rng.uniform(*azimuth_range))
        out.append(BallTrial((bx + rho * float(np.cos(phi)), by + rho * float(np.sin(phi)), r),
                             r))
    return out


def sample_ball_pair(rng: np.random.Generator, min_gap: float = HAND_GAP,
                     **kwargs) -> tuple[BallTrial, BallTrial]:
    """Two balls (:func:`sample_ball_trials`, same ``kwargs``) whose surfaces are at
    least ``min_gap`` m apart; the second is redrawn until it is."""
    first = sample_ball_trials(1, rng, **kwargs)[0]
    for _ in range(1000):
        second = sample_ball_trials(1, rng, **kwargs)[0]
        distance = float(np.linalg.norm(np.subtract(first.centre, second.centre)))
        if distance - first.radius - second.radius >= min_gap:
            return first, second
    raise ParameterError(f"min_gap={min_gap} m: no second ball fits in the workspace")


def sample_trials(n: int, kind: str = "plain",
                  random_state: int | np.random.Generator | None = 0,
                  **kwargs) -> list[TrialSetup]:
    """``n`` trials of ``kind`` (one of :data:`TRIAL_KINDS`, see the module docstring);
    ``kwargs`` (ranges) go to :func:`sample_ball_trials`."""
    if kind not in TRIAL_KINDS:
        raise ParameterError(f"kind={kind!r} is unknown; choose one of {TRIAL_KINDS}")
    if n < 1:
        raise ParameterError(f"n={n} must be >= 1")
    rng = np.random.default_rng(random_state)
    setups = []
    for _ in range(n):
        if kind == "swap":
            pair = sample_ball_pair(rng, **kwargs)
            events = (SwapTarget(float(rng.uniform(0.5, 1.5)), "ball2"),)
            setups.append(TrialSetup(pair, events, kind, TRIAL_DURATIONS[kind]))
            continue
        ball = sample_ball_trials(1, rng, **kwargs)[0]
        events: tuple[Perturbation, ...] = ()
        if kind == "push":
            direction = rng.normal(size=3)
            direction /= np.linalg.norm(direction)
            impulse = direction * float(rng.uniform(2.0, 6.0))
            events = (PushEndEffector(float(rng.uniform(0.3, 1.5)),
                                      impulse=tuple(float(v) for v in impulse), duration=0.05),)
        elif kind == "drop":
            x, y, _ = ball.centre
            ball = BallTrial((x, y, float(rng.uniform(0.15, 0.3))), ball.radius, held=True)
            events = (DropObject(float(rng.uniform(0.3, 1.0)), "ball"),)
        setups.append(TrialSetup((ball,), events, kind, TRIAL_DURATIONS[kind]))
    return setups


def ball_names(count: int) -> list[str]:
    """Object names of the balls of a trial scene: ``"ball"``, ``"ball2"``, ..."""
    return ["ball"] + [f"ball{k}" for k in range(2, count + 1)]


def ball_scene(balls: Sequence[BallTrial], arm: str = "panda", hand: str = "inspire",
               **kwargs) -> Scene:
    """The trial scene: ``arm`` + ``hand``, the table and the balls (named by
    :func:`ball_names`; the first is the target); ``kwargs`` go to :func:`build_scene`."""
    objects = [Sphere(name, position=b.centre, radius=b.radius, hold=b.held)
               for name, b in zip(ball_names(len(balls)), balls)]
    return build_scene(arm, hand, objects=objects, **kwargs)


def run_trial(setup: TrialSetup | BallTrial,
              policy_factory: Callable[[Scene], object] | None = None, *,
              arm: str = "panda", hand: str = "inspire", rate_hz: float = 100.0,
              record: Recording | None = None) -> tuple[TrialResult, Episode, Scene]:
    """Run one trial from the home pose, then the lift test.

    ``policy_factory(scene)`` makes the policy (default
    :meth:`ReachGraspPolicy.for_scene`). Returns the result, the episode and the scene
    (in its final state, e.g. for a snapshot).
    """
    if isinstance(setup, BallTrial):
        setup = TrialSetup((setup,))
    scene = ball_scene(setup.balls, arm, hand)
    policy = (ReachGraspPolicy.for_scene(scene) if policy_factory is None
              else policy_factory(scene))
    episode = run_episode(policy, scene, rate_hz=rate_hz, duration=setup.duration,
                          perturbations=setup.perturbations, record=record, lift_test=True)
    return TrialResult(setup, episode.grasp, str(getattr(policy, "phase", ""))), episode, scene


def grasp_success_rate(n: int, kind: str = "plain",
                       random_state: int | np.random.Generator | None = 0,
                       **kwargs) -> tuple[float, list[TrialResult]]:
    """Success rate over ``n`` random trials of ``kind`` (:func:`sample_trials`);
    ``kwargs`` go to :func:`run_trial`."""
    results = [run_trial(setup, **kwargs)[0] for setup in sample_trials(n, kind, random_state)]
    return sum(r.success for r in results) / n, results
