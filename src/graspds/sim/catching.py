"""Catching a falling object with a palm-up CDS (thesis Sec. 2.5.3, Fig. 2.15).

As in the thesis (after Kim et al. 2010), the catch point and the time the object takes
to reach it come from a prediction of the fall made at the release (:func:`plan_catch`):
the object falls vertically from rest, ``z(t) = z_0 - g t^2 / 2``; the catch point is the
highest point of its fall line where the CDS, started now, has its fingers at a given
mean curl in time (:func:`time_to_curl`); :func:`fall_time` is the vertical case of
:func:`graspds.sim.flight.predict_flight`, which predicts thrown, spinning objects. The
object frame of the falling target is then placed at that point (:class:`CatchPlanner`), so the CDS brings hand, wrist and
fingers there, and its reaction speed ``alpha`` is raised when the finger reaction
would not fit the time to intercept (:func:`intercept_alpha`).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..coupled.algorithm import update_hand
from ..errors import ParameterError
from .coupled_policy import DEFAULT_MAX_SPEED, HeadingFrame, floor_speed
from .flight import fall_time
from ..geometry import quat_to_matrix


@dataclass(frozen=True)
class CatchRule:
    """How a catch is planned.

    Attributes
    ----------
    gravity : float
        Gravity of the fall, m/s^2.
    heights : sequence of float
        Candidate catch heights (m, of the object's centre) on its fall line, highest
        first.
    curl : float
        Mean finger curl the CDS should have reached when the object arrives.
    dt, horizon : float
        Euler step and horizon (s) of the predicted hand motion (:func:`time_to_curl`).
    min_speed, min_speed_radius, max_speed : float
        The policy's hand speed floor (m/s), the radius (m) inside which it fades out
        and its speed clip (m/s), as in :class:`~graspds.sim.coupled_policy.CoupledPolicy`.
    adapt_share : float
        Share of the time to intercept the finger reaction must fit in
        (:func:`intercept_alpha`).
    max_alpha_factor : float
        Largest factor :func:`intercept_alpha` may raise ``alpha`` by.
    """

    gravity: float
    heights: Sequence[float]
    curl: float
    dt: float
    horizon: float
    min_speed: float
    min_speed_radius: float
    adapt_share: float
    max_alpha_factor: float
    max_speed: float = DEFAULT_MAX_SPEED


def intercept_alpha(alpha: float, dt_react: float, time_to_intercept: float, *,
                    share: float, max_factor: float) -> float:
    """Reaction speed for an interception (thesis Sec. 2.5.3, after Kim et al. 2010).

    The finger reaction time scales as ``1 / alpha``, so the smallest ``alpha' >= alpha``
    whose reaction ``dt_react`` (s, measured at ``alpha``) fits ``share`` of the time to
    intercept is ``alpha max(1, dt_react / (share time_to_intercept))``, capped at
    ``max_factor alpha``; ``alpha`` itself when ``dt_react`` is not finite.
    """
    if not np.isfinite(dt_react):
        return alpha
    factor = max(1.0, dt_react / (share * time_to_intercept))
    return float(alpha * min(factor, max_factor))


def time_to_curl(model, x0: np.ndarray, curl: float, *, dt: float, horizon: float,
                 min_speed: float, min_speed_radius: float,
                 max_speed: float = DEFAULT_MAX_SPEED) -> np.ndarray:
    """Predicted time (s) until the fingers of CDS ``model`` reach mean curl ``curl``,
    from hand positions ``x0`` (k, 3) m in the object frame.

    The hand follows the model's hand DS as the policy runs it (Algorithm 2.1's hand
    update, :func:`graspds.coupled.algorithm.update_hand`, with the speed floor
    ``min_speed`` fading out within ``min_speed_radius`` and the clip ``max_speed``;
    step ``dt``) and the fingers are taken at the inferred posture
    ``grasp_posture_ + E[f | Psi(x)]`` (Eqs. (2.7)-(2.8): with the robot's alpha they
    follow it closely). Returns (k,) times, ``inf`` where ``horizon`` s do not suffice.
    """
    def commanded(v: np.ndarray, x: np.ndarray) -> np.ndarray:
        v = floor_speed(v, np.linalg.norm(x, axis=1), min_speed, min_speed_radius)
        speed = np.linalg.norm(v, axis=1, keepdims=True)
        return v * np.minimum(1.0, max_speed / np.where(speed > 0.0, speed, 1.0))

    x = np.array(x0, float).reshape(-1, 3)
    out = np.full(len(x), np.inf)
    posture = np.asarray(model.grasp_posture_, float)
    for step in range(int(round(horizon / dt)) + 1):
        open_ = np.isinf(out)
        reached = open_ & ((posture + model.inferred_fingers(x)).mean(axis=1) >= curl)
        out[reached] = step * dt
        if not np.any(open_ & ~reached):
            break
        x = update_hand(model, x, dt, commanded)
    return out


def plan_catch(model, hold_point: np.ndarray, ee_position: np.ndarray,
               ball_position: np.ndarray, rule: CatchRule, frame: HeadingFrame,
               name: str = "") -> tuple[np.ndarray, float, bool]:
    """Catch point for an object released at rest at ``ball_position`` (3,) m, with the
    hand's grasp frame at ``ee_position`` (3,) m.

    Of the points of the object's fall line at ``rule.heights`` (m, highest first,
    those below the object only), the catch point is the first where the CDS
    ``model``, started now, has its fingers at ``rule.curl`` (:func:`time_to_curl`) no
    later than the object arrives (:func:`fall_time`): the highest point the hand gets
    to in time (the lowest candidate if none). The grasp point of each candidate ``c``
    is ``c - R_g hold_point``, ``R_g`` the model's grasp orientation in ``frame``'s
    frame of ``name`` centred at ``c``.

    Returns
    -------
    catch_point : ndarray (3,)
        Object centre at the catch, m (world).
    time_to_intercept : float
        Time (s) the object takes to fall there.
    reachable : bool
        Whether the hand gets there in time at some candidate (False: the lowest
        candidate is returned, and the predicted catch comes too late).

    Raises
    ------
    ParameterError
        No candidate height lies below the object.
    """
    p0 = np.asarray(ball_position, float)
    heights = np.asarray(rule.heights, float)
    z = heights[heights < p0[2]]
    if z.size == 0:
        raise ParameterError(f"plan_catch: no catch height below the ball's {p0[2]:.3f} m; "
                             f"heights are {np.min(heights):.3f}-{np.max(heights):.3f} m")
    centres = np.column_stack([np.full(z.size, p0[0]), np.full(z.size, p0[1]), z])
    R_f = frame.rotation(centres[0], name)
    R_g = R_f @ quat_to_matrix(np.asarray(model.grasp_quat_, float))
    grasp_points = centres - (R_g @ np.asarray(hold_point, float))[None, :]
    x0 = (np.asarray(ee_position, float)[None, :] - grasp_points) @ R_f
    ball_time = fall_time(p0[2] - z, rule.gravity)
    reach = time_to_curl(model, x0, rule.curl, dt=rule.dt, horizon=rule.horizon,
                         min_speed=rule.min_speed, min_speed_radius=rule.min_speed_radius,
                         max_speed=rule.max_speed)
    ok = np.flatnonzero(reach <= ball_time)
    k = int(ok[0]) if ok.size else z.size - 1
    return centres[k], float(ball_time[k]), bool(ok.size)


class CatchPlanner:
    """The catch of the falling target ``name``, planned the first time the policy
    meets it as its target (the release: the target switch and the drop coincide).

    Used as the policy's model selection (:meth:`select`, called before the model is
    taken) and as its object frames (``__call__``): at the release it predicts the
    catch point with :func:`plan_catch`, sets ``alpha`` of the target's model from
    the predicted time to intercept (:func:`intercept_alpha`), keeps whether the catch
    is predicted in time (``reachable``) and from then on places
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
    rule : CatchRule
    base : HeadingFrame
        Object frames.
    dt_react : float
        Finger reaction time (s) at the model's alpha (nan: keep alpha).
    """

    def __init__(self, models: dict, name: str, hold_point, rule: CatchRule,
                 base: HeadingFrame, dt_react: float = float("nan")) -> None:
        self.models, self.name = models, name
        self.hold_point = np.asarray(hold_point, float)
        self.rule, self.base, self.dt_react = rule, base, dt_react
        self.catch_point: np.ndarray | None = None
        self.time_to_intercept = float("nan")
        self.reachable: bool | None = None
        self.alpha = float(models[name].alpha)

    def select(self, state) -> str:
        """Model key of ``state``: its target (planning the catch at the release)."""
        if state.target == self.name and self.catch_point is None:
            model = self.models[self.name]
            self.catch_point, self.time_to_intercept, self.reachable = plan_catch(
                model, self.hold_point, state.ee_position, state.objects[self.name].position,
                self.rule, self.base, self.name)
            self.alpha = intercept_alpha(float(model.alpha), self.dt_react,
                                         self.time_to_intercept, share=self.rule.adapt_share,
                                         max_factor=self.rule.max_alpha_factor)
            if self.alpha != model.alpha:
                self.models[self.name] = copy.deepcopy(model).set_params(alpha=self.alpha)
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

