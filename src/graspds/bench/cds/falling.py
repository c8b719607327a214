"""Experiment 5 of the CDS bench (thesis Fig. 2.15): a falling-object switch.

The hand reaches palm-down for ball A; ball B, held above the table to the left of A, is
released and becomes the target, and the palm-up model must catch it at the catch point
predicted at the release (:class:`graspds.sim.catching.CatchPlanner` with
:data:`CATCH_RULE`, which also sets ``alpha`` from the time to intercept).

Slowed gravity: a real 0.3 m fall lasts 0.25 s, far less than the arm needs to turn the
palm up, so B falls with FALL_GRAVITY (an upward force,
:class:`graspds.sim.perturbations.SlowFall`). That force stands for slow motion of the
flight only, so it goes when B first touches the hand (``SlowFall(until_touch=True)``;
chosen by catch success: a ball left at about 1 % of its weight is pushed out of the
palm by the closing fingers); the ball's own physics (mass, friction, contact) is
unchanged.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...sim.catching import CatchPlanner, CatchRule
from ...sim.objects import Sphere
from ...sim.perturbations import DropObject, SlowFall, SwapTarget
from . import robot_plots as plots
from .demos import FRAME
from .models import SimModels, side_by_side_pair
from .trials import (MIN_SPEED, MIN_SPEED_RADIUS, ball_object, failure_summary, hold_points,
                     run_coupled, success_rate)

FALL_TRIALS, QUICK_FALL_TRIALS = 6, 1
FALL_SWITCH_TIME = 1.0  # s: B is released and becomes the target
FALL_HEIGHT = (0.40, 0.50)  # m: B's centre when released
#: Slowed gravity of the fall (m/s^2, about 1 % of g: slow motion by ~10x); chosen by
#: catch success (a faster fall leaves the slower palm-up fit no catch point in time).
FALL_GRAVITY = 0.10
FALL_POLICY_TIME = 6.5  # s
B_MIN_AZIMUTH = 0.4  # rad: B at least this far left of the base's x axis (falling_pair)
#: Catch planning (graspds.sim.catching.CatchRule): candidate catch heights (m, the
#: ball centre's) on B's fall line, highest first.
CATCH_HEIGHTS = tuple(float(h) for h in np.round(np.arange(0.50, 0.115, -0.01), 2))
#: Mean finger curl the palm-up CDS should have reached when the ball arrives: closing,
#: but open enough for the ball to land in the palm (chosen over timing the catch on the
#: hand's distance, which met the ball at a finger curl that differed between fits).
CATCH_CURL = 0.3
PLAN_DT, PLAN_HORIZON = 0.02, 6.0  # s: Euler step and horizon of the catch rollout
ADAPT_SHARE = 0.25  # the finger reaction must fit this share of the time to intercept
MAX_ALPHA_FACTOR = 2.0  # the largest alpha factor of experiment 2 (experiments.ALPHA_FACTORS)
CATCH_RULE = CatchRule(gravity=FALL_GRAVITY, heights=CATCH_HEIGHTS, curl=CATCH_CURL,
                       dt=PLAN_DT, horizon=PLAN_HORIZON, min_speed=MIN_SPEED,
                       min_speed_radius=MIN_SPEED_RADIUS, adapt_share=ADAPT_SHARE,
                       max_alpha_factor=MAX_ALPHA_FACTOR)


def azimuth(ball) -> float:
    """Azimuth (rad) of a drawn ball's centre about the base's z axis."""
    return float(np.arctan2(ball.centre[1], ball.centre[0]))


def falling_pair(rng: np.random.Generator):
    """Balls A (reached palm-down) and B (held, then falling): a side-by-side pair
    (:func:`~graspds.bench.cds.models.side_by_side_pair`) with B on the left (the
    larger azimuth) and at least B_MIN_AZIMUTH rad left of the base's x axis, redrawn
    until it is. B on the left because the palm-up hand's forearm trails to its right:
    coming from a ball on B's left, it swings the wrist across B's fall line. Away from
    the x axis because there the hand at home or on its palm-down way out touches the
    held B before its release (B_MIN_AZIMUTH chosen by catch success)."""
    while True:
        a, b = side_by_side_pair(rng)
        if azimuth(b) < azimuth(a):
            a, b = b, a
        if azimuth(b) >= B_MIN_AZIMUTH:
            return a, b


def experiment_falling(models: SimModels, n_trials: int, seed: int = 0, *,
                       dt_react: float = float("nan"),
                       plots_dir: Path | None = None) -> tuple[list[dict], dict]:
    """Experiment 5: palm-down reach for ball A; at FALL_SWITCH_TIME ball B, held above
    the table to its left (:func:`falling_pair`), is released and becomes the target, and
    the palm-up model must catch it at the catch point planned at the release
    (:class:`~graspds.sim.catching.CatchPlanner`, which also sets its ``alpha`` from the
    predicted time to intercept and the finger reaction time ``dt_react`` measured at
    the robot's alpha in experiment 2). B falls with FALL_GRAVITY until it first touches the hand
    (module docstring; the upward force is also gone for the lift test). The plot
    shows the first successful trial (the first trial if none succeeded)."""
    rng = np.random.default_rng([seed, 5])
    fraction = 1.0 - FALL_GRAVITY / 9.81
    runs, alphas, intercepts, catch_z, labels = [], [], [], [], []
    for _ in range(n_trials):
        a, b = falling_pair(rng)
        height = float(rng.uniform(*FALL_HEIGHT))
        holds = hold_points({"ball": a, "ball2": b})
        plan = CatchPlanner({"ball": models.power, "ball2": models.palm_up}, "ball2",
                            holds["ball2"], CATCH_RULE, FRAME, dt_react)
        objects = [ball_object("ball", a),
                   Sphere("ball2", position=(b.centre[0], b.centre[1], height), radius=b.radius,
                          hold=True, rgba=(0.2, 0.6, 0.9, 1.0))]
        events = [SlowFall(0.0, "ball2", fraction), SwapTarget(FALL_SWITCH_TIME, "ball2"),
                  DropObject(FALL_SWITCH_TIME, "ball2"),
                  SlowFall(FALL_SWITCH_TIME, "ball2", fraction, until_touch=True),
                  SlowFall(FALL_POLICY_TIME, "ball2", 0.0)]  # full weight for the lift
        run = run_coupled(plan.models, objects, holds, FALL_POLICY_TIME, events, target="ball",
                          select=plan.select, frame=plan)
        runs.append(run)
        alphas.append(plan.alpha)
        intercepts.append(plan.time_to_intercept)
        catch_z.append(float(plan.catch_point[2]) if plan.catch_point is not None else np.nan)
        labels.append(f"B r={b.radius * 100:.1f} cm from {height:.2f} m, caught at "
                      f"{catch_z[-1]:.2f} m")
    rate = success_rate(runs)
    rows = [{"measure": "cds_success_falling", "value": rate, "unit": "fraction",
             "trials": n_trials, "alpha": float(np.mean(alphas)),
             "time_to_intercept": float(np.nanmean(intercepts)),
             "catch_height": float(np.nanmean(catch_z)),
             "what": f"palm-down reach, then a ball released left of it from {FALL_HEIGHT} m "
                     f"falls with slowed gravity {FALL_GRAVITY} m/s^2 (real weight from its "
                     f"first touch of the hand) and is caught palm-up at the catch point "
                     f"predicted at the release (highest point of its fall line where the "
                     f"palm-up CDS rollout has its fingers at {CATCH_CURL} curl in time); "
                     f"failures: {failure_summary(runs, labels)}"}]
    summary = {"falling_success_rate": rate, "falling_trials": n_trials,
               "falling_alpha": float(np.mean(alphas)), "falling_gravity": FALL_GRAVITY,
               "falling_time_to_intercept": float(np.nanmean(intercepts)),
               "falling_catch_height": float(np.nanmean(catch_z))}
    if plots_dir is not None:
        k = next((i for i, r in enumerate(runs) if r.success), 0)
        which = f"trial {k + 1} of {n_trials}, " + (
            "the first successful one" if runs[k].success else "none succeeded")
        plots.plot_falling(plots_dir / "cds_sim_falling.png", runs[k], FALL_SWITCH_TIME, which)
    return rows, summary
