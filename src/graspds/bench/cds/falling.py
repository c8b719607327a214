"""Experiment 5 of the CDS bench (thesis Sec. 2.5.3, Fig. 2.15): catching a falling ball
at real gravity.

Physics is real: the ball falls at the simulator's 9.81 m/s^2 (:data:`GRAVITY`), the arm
controller clips joint speeds to the Panda's datasheet limits
(:attr:`graspds.sim.robots.ArmSpec.joint_speed_limit`) and the policy's hand command
to the Franka's Cartesian limits (:data:`MAX_SPEED`, :data:`MAX_ANGULAR_SPEED`).

A real 0.3-1.5 m fall lasts 0.25-0.55 s. The thesis' iCub version (a palm-down reach
for a ball A, then the palm-up model for a falling B) cannot run at that speed: turning
the palm from down to up is a rotation of about pi rad, which at the 2.5 rad/s rotation
limit alone takes 1.3 s, more than any of these falls. So the experiment is the
thesis' KUKA catch (Sec. 3.4, after Kim et al.): the hand waits palm-up at the ready
pose (:func:`graspds.bench.cds.demos.catch_ready_pose`), the ball is released at rest
above the catch zone, and the palm-up CDS (fitted on catch demos from the ready pose,
:data:`graspds.bench.cds.demos.CATCH_DURATION`) catches it at the catch point planned
at the release (:class:`graspds.sim.catching.CatchPlanner` with :data:`CATCH_RULE`:
the free-fall prediction gives the catch point and the time to intercept, which sets
``alpha``).

Throws (:func:`drop_points`): release points uniform in a disc of DROP_RADIUS m about
the catch zone's centre, DROP_HEIGHT m above its height, so that some are reachable and
some are not. A throw is *reachable* when the plan finds a candidate catch height the
hand (the CDS rollout under the policy's clips) gets to in time
(``CatchPlanner.reachable``). Reported: the success over all throws, over the reachable
ones, the reachable fraction, and success against the time the arm had (the flight
time to the catch point).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from ...errors import ParameterError
from ...sim.catching import CatchPlanner, CatchRule
from ...sim.coupled_policy import sphere_hold_points
from ...sim.flight import GRAVITY as FLIGHT_GRAVITY
from ...sim.objects import Sphere
from ...sim.perturbations import DropObject
from ...sim.robots import ARMS
from . import robot_plots as plots
from .demos import CATCH_READY, FRAME, HAND, catch_ready_pose
from .models import PRESS, RADIUS_RANGE, SimModels
from .trials import MIN_SPEED, MIN_SPEED_RADIUS, failure_summary, run_coupled, success_rate

FALL_TRIALS, QUICK_FALL_TRIALS = 40, 4
GRAVITY = float(-FLIGHT_GRAVITY[2])  # m/s^2: the scene's (MuJoCo's default 9.81)
#: The Franka's Cartesian limits (datasheet: 1.7 m/s, 2.5 rad/s) as the policy's clips.
MAX_SPEED, MAX_ANGULAR_SPEED = 1.7, 2.5
JOINT_SPEED_LIMITS = ARMS["panda"].joint_speed_limit  # rad/s
#: Release points: within DROP_RADIUS m (horizontal) of the catch zone's centre, at least
#: MIN_BASE_DISTANCE m from the arm's base axis (nearer, the ball would start in the
#: arm), DROP_HEIGHT m above the zone's height. Set from the task (the issue's 0.3-1.5 m,
#: a disc about twice the catch zone), not from outcomes.
DROP_RADIUS = 0.3
MIN_BASE_DISTANCE = 0.35
DROP_HEIGHT = (0.3, 1.5)
FALL_POLICY_TIME = 1.5  # s before the lift test (the longest fall is 0.55 s)
#: Catch planning (graspds.sim.catching.CatchRule): candidate catch heights (m, the
#: ball centre's) on the fall line, highest first, within the catch demos' heights.
CATCH_HEIGHTS = tuple(float(h) for h in np.round(np.arange(0.40, 0.145, -0.01), 2))
#: Mean finger curl the palm-up CDS should have reached when the ball arrives: closing,
#: but open enough for the ball to land in the palm (chosen by catch success at the
#: former slowed gravity, over timing the catch on the hand's distance; kept as it was).
CATCH_CURL = 0.3
PLAN_DT, PLAN_HORIZON = 0.01, 1.0  # s: Euler step and horizon of the catch rollout
ADAPT_SHARE = 0.25  # the finger reaction must fit this share of the time to intercept
MAX_ALPHA_FACTOR = 2.0  # the largest alpha factor of experiment 2 (experiments.ALPHA_FACTORS)
CATCH_RULE = CatchRule(gravity=GRAVITY, heights=CATCH_HEIGHTS, curl=CATCH_CURL,
                       dt=PLAN_DT, horizon=PLAN_HORIZON, min_speed=MIN_SPEED,
                       min_speed_radius=MIN_SPEED_RADIUS, adapt_share=ADAPT_SHARE,
                       max_alpha_factor=MAX_ALPHA_FACTOR, max_speed=MAX_SPEED)
#: Bin edges (s) of the time the arm had, for the success-versus-time table.
TIME_BINS = (0.0, 0.3, 0.35, 0.4, 0.45, 0.5, 0.6)


def drop_points(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """``n`` release points (n, 3) m (module docstring: uniform in the disc of
    DROP_RADIUS m about the catch zone's centre, redrawn nearer than MIN_BASE_DISTANCE
    to the base axis, DROP_HEIGHT m above the zone) and ball radii (n,) m, uniform in
    :data:`graspds.bench.cds.models.RADIUS_RANGE`."""
    centre = np.asarray(CATCH_READY, float)
    out = np.empty((n, 3))
    for i in range(n):
        while True:
            r, phi = DROP_RADIUS * np.sqrt(rng.random()), rng.uniform(0.0, 2 * np.pi)
            xy = centre[:2] + r * np.array([np.cos(phi), np.sin(phi)])
            if np.hypot(*xy) >= MIN_BASE_DISTANCE:
                break
        out[i] = (xy[0], xy[1], centre[2] + rng.uniform(*DROP_HEIGHT))
    return out, rng.uniform(*RADIUS_RANGE, size=n)


@lru_cache(maxsize=8)
def ready_configuration(radius: float) -> np.ndarray:
    """Arm configuration (7,) rad of the palm-up ready pose for a ball of ``radius`` m
    (IK, :func:`graspds.sim.kinematics.solve_ik`); ParameterError if IK finds none."""
    from ...sim.kinematics import Kinematics, solve_ik
    from ...sim.scene import build_scene

    hold = sphere_hold_points(HAND, {"b": radius}, PRESS)["b"]
    result = solve_ik(Kinematics(build_scene("panda", "inspire")), *catch_ready_pose(hold))
    if not result.success:
        raise ParameterError(f"the palm-up ready pose at CATCH_READY={CATCH_READY} is out of "
                             f"the Panda's reach for a {radius * 100:.1f} cm ball; move it")
    return np.asarray(result.q, float)


def time_table(times: np.ndarray, success: np.ndarray, reachable: np.ndarray) -> list[dict]:
    """Success against the time the arm had: per bin of :data:`TIME_BINS` (s), the
    throws, reachable throws and catches (the last bin takes longer times too)."""
    rows = []
    edges = np.asarray(TIME_BINS, float)
    k = np.clip(np.searchsorted(edges, times, side="right") - 1, 0, len(edges) - 2)
    for b in range(len(edges) - 1):
        sel = k == b
        rows.append({"time_from": float(edges[b]), "time_to": float(edges[b + 1]),
                     "throws": int(sel.sum()), "reachable": int(reachable[sel].sum()),
                     "caught": int(success[sel].sum()),
                     "success_rate": float(success[sel].mean()) if sel.any() else float("nan")})
    return rows


def experiment_falling(models: SimModels, n_trials: int, seed: int = 0, *,
                       dt_react: float = float("nan"),
                       plots_dir: Path | None = None) -> tuple[list[dict], dict]:
    """Experiment 5 (module docstring): ``n_trials`` balls released at rest from
    :func:`drop_points` above the palm-up hand waiting at the ready pose, caught by
    ``models.palm_up`` at the planned catch point, with ``alpha`` from the time to
    intercept and the finger reaction time ``dt_react`` (s) measured at the robot's
    alpha in experiment 2. The plots show the first caught trial (the first if none
    was caught) and success against the time the arm had."""
    rng = np.random.default_rng([seed, 5])
    starts, radii = drop_points(n_trials, rng)
    runs, plans, labels = [], [], []
    for start, radius in zip(starts, radii):
        hold = sphere_hold_points(HAND, {"ball": radius}, PRESS)
        plan = CatchPlanner({"ball": models.palm_up}, "ball", hold["ball"], CATCH_RULE, FRAME,
                            dt_react)
        ball = Sphere("ball", position=tuple(start), radius=float(radius), hold=True,
                      rgba=(0.2, 0.6, 0.9, 1.0))
        runs.append(run_coupled(plan.models, [ball], hold, FALL_POLICY_TIME,
                                [DropObject(0.0, "ball")], target="ball", select=plan.select,
                                frame=plan, q0=ready_configuration(float(radius)),
                                policy_options={"max_speed": MAX_SPEED,
                                                "max_angular_speed": MAX_ANGULAR_SPEED},
                                controller_options={"max_joint_speed": JOINT_SPEED_LIMITS}))
        plans.append(plan)
        labels.append(f"r={radius * 100:.1f} cm from {np.round(start, 2).tolist()}, "
                      f"{'reachable' if plan.reachable else 'unreachable'}, "
                      f"{plan.time_to_intercept:.2f} s to {plan.catch_point[2]:.2f} m")
    success = np.array([r.success for r in runs])
    reachable = np.array([bool(p.reachable) for p in plans])
    times = np.array([p.time_to_intercept for p in plans])
    drop = starts[:, 2] - np.array([p.catch_point[2] for p in plans])
    rate = success_rate(runs)
    rate_reachable = float(success[reachable].mean()) if reachable.any() else float("nan")
    table = time_table(times, success, reachable)
    rows = [{"measure": "cds_success_falling", "value": rate, "unit": "fraction",
             "trials": n_trials, "reachable": int(reachable.sum()),
             "success_reachable": rate_reachable,
             "caught_unreachable": int(success[~reachable].sum()),
             "alpha": float(np.mean([p.alpha for p in plans])),
             "time_to_intercept": float(np.mean(times)),
             "what": f"balls released at rest {DROP_HEIGHT} m above the catch zone within "
                     f"{DROP_RADIUS} m of its centre, real gravity {GRAVITY} m/s^2, caught "
                     f"palm-up from the ready pose at the catch point predicted at the "
                     f"release (highest point of the fall line where the CDS rollout has its "
                     f"fingers at {CATCH_CURL} curl in time; reachable: such a point exists); "
                     f"Panda joint-speed limits, hand clipped to {MAX_SPEED} m/s and "
                     f"{MAX_ANGULAR_SPEED} rad/s; failures: {failure_summary(runs, labels)}"}]
    rows += [{"measure": f"cds_falling_time_{b['time_from']:.2f}_{b['time_to']:.2f}",
              "value": b["success_rate"], "unit": "fraction", **b,
              "what": "catches of the throws whose ball had this flight time (s) to the "
                      "planned catch point"} for b in table]
    summary = {"falling_success_rate": rate, "falling_success_reachable": rate_reachable,
               "falling_reachable_fraction": float(reachable.mean()),
               "falling_trials": n_trials, "falling_gravity": GRAVITY,
               "falling_alpha": float(np.mean([p.alpha for p in plans])),
               "falling_time_to_intercept": float(np.mean(times)),
               "falling_catch_height": float(np.mean([p.catch_point[2] for p in plans])),
               "falling_drop_height": float(np.mean(drop)),
               "falling_success_by_time": {f"{b['time_from']:.2f}-{b['time_to']:.2f}":
                                           b["success_rate"] for b in table}}
    if plots_dir is not None:
        k = next((i for i, r in enumerate(runs) if r.success), 0)
        which = f"trial {k + 1} of {n_trials}, " + (
            "the first caught one" if runs[k].success else "none was caught")
        plots.plot_falling(plots_dir / "cds_sim_falling.png", runs[k], which)
        plots.plot_falling_times(plots_dir / "cds_sim_falling_time.png", times, success,
                                 reachable, table)
    return rows, summary
