"""Experiment 5 of the CDS bench (thesis Fig. 2.15): a falling-object switch.

The hand reaches palm-down for ball A; ball B, held above the table on the other side,
is released and becomes the target, and the palm-up model must catch it. ``alpha`` of
the palm-up model is set from the time to intercept (:func:`intercept_alpha`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..sim.objects import Sphere
from ..sim.perturbations import DropObject, SwapTarget
from . import cds_sim_plots as plots
from .cds_sim_models import SimModels, side_by_side_pair
from .cds_sim_trials import (SlowFall, ball_object, failure_summary, hold_points,
                             run_coupled, success_rate, with_alpha)

FALL_TRIALS, QUICK_FALL_TRIALS = 6, 1
FALL_SWITCH_TIME = 1.0  # s: B is released and becomes the target
FALL_HEIGHT = (0.40, 0.50)  # m: B's centre when released
FALL_GRAVITY = 0.15  # m/s^2: the slowed free fall (SlowFall fraction 1 - 0.15 / 9.81)
FALL_POLICY_TIME = 6.5  # s
CATCH_Z = 0.25  # m: planned intercept height
ADAPT_SHARE = 0.25  # the finger reaction must fit this share of the time to intercept
MAX_ALPHA_FACTOR = 2.0  # the largest alpha factor of experiment 2 (cds_sim.ALPHA_FACTORS)


def intercept_alpha(alpha: float, dt_react: float, time_to_intercept: float) -> float:
    """Reaction speed for an interception (thesis Sec. 2.5.3, after Kim et al. 2010):
    the finger reaction time scales as ``1 / alpha``, so the smallest ``alpha' >= alpha``
    whose reaction fits ADAPT_SHARE of the time to intercept is
    ``alpha max(1, dt_react / (ADAPT_SHARE time_to_intercept))``, capped at
    ``MAX_ALPHA_FACTOR alpha`` (the largest alpha experiment 2 ran)."""
    if not np.isfinite(dt_react):
        return alpha
    factor = max(1.0, dt_react / (ADAPT_SHARE * time_to_intercept))
    return float(alpha * min(factor, MAX_ALPHA_FACTOR))


def experiment_falling(models: SimModels, n_trials: int, seed: int = 0, *,
                       dt_react: float = float("nan"),
                       plots_dir: Path | None = None) -> tuple[list[dict], dict]:
    """Experiment 5: palm-down reach for ball A; at FALL_SWITCH_TIME ball B, held above
    the table on the other side, is released and becomes the target, and the palm-up
    model must catch it. Real free fall (0.3 m in 0.25 s) is faster than the arm, so
    B falls with FALL_GRAVITY (an upward force, :class:`SlowFall`, removed when the
    policy's time is up, so the lift test lifts its full weight). ``alpha`` of the
    palm-up model comes from the predicted time to fall to CATCH_Z
    (:func:`intercept_alpha`, with the finger reaction time ``dt_react`` measured at
    the robot's alpha in experiment 2)."""
    from ..coupled import CDSSet

    rng = np.random.default_rng([seed, 5])
    fraction = 1.0 - FALL_GRAVITY / 9.81
    runs, alphas, intercepts, labels = [], [], [], []
    for _ in range(n_trials):
        a, b = side_by_side_pair(rng)
        height = float(rng.uniform(*FALL_HEIGHT))
        t_int = float(np.sqrt(2.0 * (height - CATCH_Z) / FALL_GRAVITY))
        alpha = intercept_alpha(float(models.palm_up.alpha), dt_react, t_int)
        palm_up = with_alpha(models.palm_up, alpha) if alpha != models.palm_up.alpha \
            else models.palm_up
        objects = [ball_object("ball", a),
                   Sphere("ball2", position=(b.centre[0], b.centre[1], height), radius=b.radius,
                          hold=True, rgba=(0.2, 0.6, 0.9, 1.0))]
        events = [SlowFall(0.0, "ball2", fraction), SwapTarget(FALL_SWITCH_TIME, "ball2"),
                  DropObject(FALL_SWITCH_TIME, "ball2"),
                  SlowFall(FALL_POLICY_TIME, "ball2", 0.0)]  # full weight for the lift
        run = run_coupled(CDSSet({"ball": models.power, "ball2": palm_up}), objects,
                          hold_points({"ball": a, "ball2": b}), FALL_POLICY_TIME, events,
                          target="ball", select="target")
        runs.append(run)
        alphas.append(alpha)
        intercepts.append(t_int)
        labels.append(f"B r={b.radius * 100:.1f} cm from {height:.2f} m")
    rate = success_rate(runs)
    rows = [{"measure": "cds_success_falling", "value": rate, "unit": "fraction",
             "trials": n_trials, "alpha": float(np.mean(alphas)),
             "time_to_intercept": float(np.mean(intercepts)),
             "what": f"palm-down reach, then a ball falling with {FALL_GRAVITY} m/s^2 from "
                     f"{FALL_HEIGHT} m caught palm-up; failures: {failure_summary(runs, labels)}"}]
    summary = {"falling_success_rate": rate, "falling_trials": n_trials,
               "falling_alpha": float(np.mean(alphas)), "falling_gravity": FALL_GRAVITY,
               "falling_time_to_intercept": float(np.mean(intercepts))}
    if plots_dir is not None:
        plots.plot_falling(plots_dir / "cds_sim_falling.png", runs[0], FALL_SWITCH_TIME)
    return rows, summary
