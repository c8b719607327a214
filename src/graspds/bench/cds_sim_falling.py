"""Experiment 5 of the CDS bench (thesis Fig. 2.15): a falling-object switch.

The hand reaches palm-down for ball A; ball B, held above the table to the left of A, is
released and becomes the target, and the palm-up model must catch it. As in the thesis
(after Kim et al. 2010), the catch point and the time the ball takes to reach it come
from a prediction of the fall made at the release (:func:`plan_catch`); the target's
object frame sits at that catch point, so the palm-up CDS brings hand, wrist and fingers
there, and ``alpha`` is set from the time to intercept (:func:`intercept_alpha`).

Slowed gravity: a real 0.3 m fall lasts 0.25 s, far less than the arm needs to turn the
palm up, so B falls with FALL_GRAVITY (an upward force, :class:`SlowFall`). That force
stands for slow motion of the flight only. Left on, it leaves a ball of 1-1.5 % of its
weight in the hand, which the closing fingers push out across the palm: 2 of 12
catches held with the force on against 11 of 12 with the ball at its real weight from
its first touch of the hand on (the same trials, 0.15 m/s^2, seed-0 models with hand
K = 4; 0 vs 10 of 12 for seed 1). So the force goes when B first touches the hand
(``SlowFall(until_touch=True)``); the ball's own physics (mass, friction, contact) is
unchanged.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..geometry import quat_to_matrix
from ..sim.coupled_policy import DEFAULT_MAX_SPEED, floor_speed
from ..sim.objects import Sphere
from ..sim.perturbations import DropObject, SwapTarget
from . import cds_sim_plots as plots
from .cds_sim_demos import FRAME
from .cds_sim_models import SimModels, side_by_side_pair
from .cds_sim_trials import (MIN_SPEED, MIN_SPEED_RADIUS, SlowFall, ball_object,
                             failure_summary, hold_points, run_coupled, success_rate,
                             with_alpha)

FALL_TRIALS, QUICK_FALL_TRIALS = 6, 1
FALL_SWITCH_TIME = 1.0  # s: B is released and becomes the target
FALL_HEIGHT = (0.40, 0.50)  # m: B's centre when released
#: Slowed gravity of the fall (m/s^2, about 1 % of g: slow motion by ~10x). With the
#: palm-up CDS of hand K chosen by reproduction error, 0.15 m/s^2 left the slower fit
#: no catch point it reaches in time (the lowest, 0.12 m, in 10 of 12 trials): 3 and
#: 10 of 12 catches (seed-0 and seed-1 models) against 7 and 12 of 12 with 0.10.
FALL_GRAVITY = 0.10
FALL_POLICY_TIME = 6.5  # s
B_MIN_AZIMUTH = 0.4  # rad: B at least this far left of the base's x axis (falling_pair)
#: Candidate catch heights (m, the ball centre's) on B's fall line, highest first.
CATCH_HEIGHTS = tuple(float(h) for h in np.round(np.arange(0.50, 0.115, -0.01), 2))
#: Mean finger curl the palm-up CDS should have reached when the ball arrives: closing,
#: but open enough for the ball to land in the palm. (Catches timed on the hand's
#: distance instead, 2 cm, met the ball with the fingers at 0.23-0.31 curl for the
#: seed-0 model and at 0.41-0.51 for seed 1's, B from 0.6-0.7 m: the posture at a given
#: distance differs between fits.)
CATCH_CURL = 0.3
PLAN_DT, PLAN_HORIZON = 0.02, 6.0  # s: Euler step and horizon of the catch rollout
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


def fall_time(drop: np.ndarray | float, gravity: float = FALL_GRAVITY) -> np.ndarray | float:
    """Time (s) a ball released at rest takes to fall ``drop`` m: ``sqrt(2 drop / g)``."""
    return np.sqrt(2.0 * np.maximum(drop, 0.0) / gravity)


def time_to_curl(model, x0: np.ndarray, curl: float = CATCH_CURL, *, dt: float = PLAN_DT,
                 horizon: float = PLAN_HORIZON, min_speed: float = MIN_SPEED,
                 min_speed_radius: float = MIN_SPEED_RADIUS,
                 max_speed: float = DEFAULT_MAX_SPEED) -> np.ndarray:
    """Predicted time (s) until the fingers of CDS ``model`` reach mean curl ``curl``,
    from hand positions ``x0`` (k, 3) m in the object frame.

    The hand follows the model's hand DS as the policy runs it (speed floor
    ``min_speed`` fading out within ``min_speed_radius``, clip ``max_speed``; explicit
    Euler, step ``dt``) and the fingers are taken at the inferred posture
    ``grasp_posture_ + E[f | x]`` (thesis Eq. 2.7: with the robot's alpha they follow it
    closely). Returns (k,) times, ``inf`` where ``horizon`` s do not suffice.
    """
    x = np.array(x0, float).reshape(-1, 3)
    out = np.full(len(x), np.inf)
    posture = np.asarray(model.grasp_posture_, float)
    for step in range(int(round(horizon / dt)) + 1):
        open_ = np.isinf(out)
        reached = open_ & ((posture + model.inferred_fingers(x)).mean(axis=1) >= curl)
        out[reached] = step * dt
        if not np.any(open_ & ~reached):
            break
        v = floor_speed(np.asarray(model.hand_ds_.velocity(x), float).reshape(-1, 3),
                        np.linalg.norm(x, axis=1), min_speed, min_speed_radius)
        speed = np.linalg.norm(v, axis=1, keepdims=True)
        x = x + dt * v * np.minimum(1.0, max_speed / np.where(speed > 0.0, speed, 1.0))
    return out


def plan_catch(model, hold_point: np.ndarray, ee_position: np.ndarray,
               ball_position: np.ndarray, *, gravity: float = FALL_GRAVITY,
               heights=CATCH_HEIGHTS, curl: float = CATCH_CURL, frame=FRAME,
               name: str = "") -> tuple[np.ndarray, float]:
    """Catch point for a ball released at rest at ``ball_position`` (3,) m, with the hand's
    grasp frame at ``ee_position`` (3,) m.

    The ball falls vertically (``z(t) = z_0 - g t^2 / 2``); of the points of its fall line
    at ``heights`` (m, highest first), the catch point is the first where the palm-up
    CDS ``model``, started now, has its fingers at ``curl`` (:func:`time_to_curl`) no
    later than the ball arrives: the highest point the hand gets to in time (the lowest
    candidate if none). The grasp point of each candidate is ``c - R_g hold_point`` in
    ``frame``.

    Returns
    -------
    catch_point : ndarray (3,)
        Ball centre at the catch, m (world).
    time_to_intercept : float
        Time (s) the ball takes to fall there.
    """
    p0 = np.asarray(ball_position, float)
    z = np.asarray(heights, float)
    z = z[z < p0[2]]
    if z.size == 0:
        raise ParameterError(f"plan_catch: no catch height below the ball's {p0[2]:.3f} m; "
                             f"heights are {np.min(heights):.3f}-{np.max(heights):.3f} m")
    centres = np.column_stack([np.full(z.size, p0[0]), np.full(z.size, p0[1]), z])
    R_f = frame.rotation(centres[0], name)
    R_g = R_f @ quat_to_matrix(np.asarray(model.grasp_quat_, float))
    grasp_points = centres - (R_g @ np.asarray(hold_point, float))[None, :]
    x0 = (np.asarray(ee_position, float)[None, :] - grasp_points) @ R_f
    ball_time = fall_time(p0[2] - z, gravity)
    ok = np.flatnonzero(time_to_curl(model, x0, curl) <= ball_time)
    k = int(ok[0]) if ok.size else z.size - 1
    return centres[k], float(ball_time[k])


class CatchPlanner:
    """The catch of the falling target ``name``, planned the first time the policy
    meets it as its target (the release: the target switch and the drop coincide).

    Used as the policy's model selection (:meth:`select`, called before the model is
    taken) and as its object frames (``__call__``): at the release it predicts the
    catch point with :func:`plan_catch`, sets ``alpha`` of the target's model from
    the predicted time to intercept (:func:`intercept_alpha`) and from then on places
    the target's frame at the catch point, turned by that point's heading; the other
    objects keep their frames in ``base``.

    Parameters
    ----------
    models : dict of str to CDS
        Models by target name; the falling target's entry is replaced by a copy with
        the intercept ``alpha`` (if it differs).
    name : str
        The falling target.
    hold_point : array-like (3,)
        Its hold point (grasp frame, m).
    dt_react : float
        Finger reaction time (s) at the model's alpha (nan: keep alpha).
    gravity : float
        Its (slowed) gravity, m/s^2.
    base : HeadingFrame
    """

    def __init__(self, models: dict, name: str, hold_point, dt_react: float = float("nan"),
                 gravity: float = FALL_GRAVITY, base=FRAME) -> None:
        self.models, self.name = models, name
        self.hold_point = np.asarray(hold_point, float)
        self.dt_react, self.gravity, self.base = dt_react, gravity, base
        self.catch_point: np.ndarray | None = None
        self.time_to_intercept = float("nan")
        self.alpha = float(models[name].alpha)

    def select(self, state) -> str:
        """Model key of ``state``: its target (planning the catch at the release)."""
        if state.target == self.name and self.catch_point is None:
            model = self.models[self.name]
            self.catch_point, self.time_to_intercept = plan_catch(
                model, self.hold_point, state.ee_position, state.objects[self.name].position,
                gravity=self.gravity, frame=self.base, name=self.name)
            self.alpha = intercept_alpha(float(model.alpha), self.dt_react,
                                         self.time_to_intercept)
            if self.alpha != model.alpha:
                self.models[self.name] = with_alpha(model, self.alpha)
        return state.target

    def centre(self, position: np.ndarray, target: str) -> np.ndarray:
        """Frame centre (3,) m of ``target`` at ``position``: the catch point once planned."""
        if target == self.name and self.catch_point is not None:
            return self.catch_point
        return self.base.centre(position, target)

    def rotation(self, centre: np.ndarray, target: str) -> np.ndarray:
        """Frame rotation (3, 3) of ``target`` centred at ``centre``."""
        return self.base.rotation(centre, target)

    def __call__(self, state, target: str) -> tuple[np.ndarray, np.ndarray]:
        """Centre (3,) m and rotation (3, 3) of the frame of ``target`` in ``state``."""
        c = self.centre(np.asarray(state.objects[target].position, float), target)
        return c, self.rotation(c, target)


def azimuth(ball) -> float:
    """Azimuth (rad) of a drawn ball's centre about the base's z axis."""
    return float(np.arctan2(ball.centre[1], ball.centre[0]))


def falling_pair(rng: np.random.Generator):
    """Balls A (reached palm-down) and B (held, then falling): a side-by-side pair
    (:func:`~graspds.bench.cds_sim_models.side_by_side_pair`) with B on the left (the
    larger azimuth) and at least B_MIN_AZIMUTH rad left of the base's x axis, redrawn
    until it is. B on the left because the palm-up hand's forearm trails to its right:
    coming from a ball on B's left, it swings the wrist across B's fall line (ray casts
    along the fall line 1 s after the release met the Panda's links 5-7 at 0.45-0.55 m
    in 4 of 5 such trials, seed-1 models, B from 0.6-0.7 m). Away from the x axis
    because there the hand at home or on its palm-down way out touched the held B
    before its release and the slowed ball drifted off (5 of 12 trials with B anywhere
    left of A, seed-0 models; seeds 0-2 together, 29 of 36 catches with and without
    the bound)."""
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
    (:class:`CatchPlanner`, which also sets its ``alpha`` from the predicted time to
    intercept and the finger reaction time ``dt_react`` measured at the robot's alpha
    in experiment 2). B falls with FALL_GRAVITY until it first touches the hand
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
                            holds["ball2"], dt_react)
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
