"""One closed-loop CDS trial on the robot and what is measured on it.

:func:`run_coupled` builds the scene (Panda + Inspire hand, the table and the trial's
objects), runs a :class:`graspds.sim.coupled_policy.CoupledPolicy` under the scheduled
perturbations and judges the grasp of the final target with the lift test of
:mod:`graspds.sim.lift`. The measures (thesis Sec. 2.5.3):

reopening amplitude
    the largest drop of the mean finger curl ``fbar = mean_j phi_j`` after the
    perturbation below its running maximum since the perturbation (curl units): how
    far the fingers reopen (Fig. 2.13(c)); before the peak aperture of the reach this
    includes the opening the reach would have made anyway;
finger rejoin time ``dT_fingers``
    the time from the perturbation until the finger reference rejoins the posture the
    inference model assigns to the current hand position,
    ``phi~ = grasp_posture + E[f | Psi(x)]`` (Fig. 2.14: "the position the finger
    should have been in the unperturbed case"), and stays with it:
    ``e(t) = |phi(t) - phi~(t)|_inf <= ADAPT_TOL`` from then to the end of the policy's
    time (nan if never). A finger reference that lags the closing posture by more
    than the tolerance has not rejoined, so with a slow ``alpha`` this runs to the
    end of the grasp;
recovery time ``dT_adapt``
    the thesis' "time it takes for the robot to completely recover from the
    perturbation and reach the target position" (Sec. 2.5.3, Table 2.1, Fig. 2.14):
    the later of ``dT_fingers`` and ``dT_reach`` (nan if either is). With a fast
    ``alpha`` the fingers rejoin within tens of ms and the reach sets it; with a
    slow one the fingers do;
reaction time ``dT_react``
    the first reaction only: with ``e`` peaking at ``e_max`` within ``PEAK_WINDOW`` s
    of the perturbation, the first time after the peak with
    ``e <= max(REACT_FRACTION e_max, ADAPT_FLOOR)`` (90 % of the jump undone; 0 if
    ``e`` never exceeds the floor);
reach time ``dT_reach``
    the time from the perturbation until the hand is within ``REACH_RADIUS`` of the
    new grasp point (the thesis' "completely recover ... and reach the target");
distance to target
    ``|x|``, the hand's distance to the grasp point of the current target.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..geometry import quat_to_matrix
from ..sim.coupled_policy import CoupledPolicy, CoupledTrace, sphere_hold_points
from ..sim.episode import Episode, run_episode
from ..sim.grasp import GraspOutcome, fingers_touching
from ..sim.objects import SceneObject, Sphere
from ..sim.perturbations import Perturbation
from ..sim.scene import Scene, build_scene
from .cds_sim_demos import FRAME, HAND
from .cds_sim_models import PRESS

RATE_HZ = 100.0
SUBSTEPS = 4  # finger-reference Euler steps per 10 ms control period (CoupledPolicy)
#: Hand speed floor of the policy (m/s) and the radius (m) inside which it fades out
#: (CoupledPolicy.min_speed), for both the CDS and the single-GMM baseline: the hand
#: SEDS fitted on minimum-jerk demos is nearly still where the demos never went (where
#: a push leaves the hand). Push experiment, seed 0, 50 trials, CDS vs baseline: no
#: floor 52 % vs 0 %; 0.08 m/s within 5 cm 100 % vs 76 %; 0.12 m/s within 15 cm 94 % vs
#: 8 %. (With the grasp points 1 cm inside the ball, before PRESS = 0, floors had
#: helped only the baseline.)
MIN_SPEED, MIN_SPEED_RADIUS = 0.08, 0.05
ADAPT_TOL = 0.05  # curl units (inf-norm): the demos' finger tolerance at the grasp
REACT_FRACTION = 0.1  # dT_react: error down to 10 % of its peak ...
ADAPT_FLOOR = 0.01  # ... or to this many curl units (inf-norm), whichever is larger
PEAK_WINDOW = 0.5  # s after the perturbation in which the error peaks
REACH_RADIUS = 0.02  # m


@dataclass(frozen=True)
class SlowFall(Perturbation):
    """From ``time`` on, an upward force ``fraction m g`` on free object ``name``: it
    falls (and weighs, in the hand) with ``(1 - fraction) g``.

    The force is written to the object's row of ``xfrc_applied``, which the episode loop
    leaves alone (it only writes the palm's), so it stays until the next reset, or, with
    ``until_touch``, until the object first touches the hand (palm or a finger; checked
    every control step, :meth:`graspds.sim.episode.EpisodeContext.watch`), from when on
    it has its real weight.
    """

    name: str = ""
    fraction: float = 0.0
    until_touch: bool = False

    def apply(self, ctx) -> str:
        scene = ctx.scene
        body = scene.handles[self.name].body
        weight = float(scene.model.body_subtreemass[body]) * 9.81
        scene.data.xfrc_applied[body, 2] = self.fraction * weight
        if self.until_touch:
            ctx.watch(self._full_weight_on_touch)
        return f"{self.name!r} falls with {1 - self.fraction:.2f} g" + (
            " until it touches the hand" if self.until_touch else "")

    def _full_weight_on_touch(self, ctx) -> str | None:
        if not fingers_touching(ctx.scene, self.name):
            return None
        ctx.scene.data.xfrc_applied[ctx.scene.handles[self.name].body, 2] = 0.0
        return f"{self.name!r} touches the hand: full weight"


@dataclass
class CoupledRun:
    """A finished trial.

    Attributes
    ----------
    episode : Episode
    trace : CoupledTrace
        What the policy saw and commanded (object-frame hand, finger reference).
    outcome : GraspOutcome
        The lift test of the final target.
    """

    episode: Episode
    trace: CoupledTrace
    outcome: GraspOutcome

    @property
    def success(self) -> bool:
        return bool(self.outcome.success)


def run_coupled(model, objects: Sequence[SceneObject], hold_points: Mapping[str, np.ndarray],
                duration: float, perturbations: Sequence[Perturbation] = (), *,
                target: str | None = None, grasp_type: str = "power",
                select: str | Callable | None = None,
                grasp_types: Mapping[object, str] | None = None,
                frame=FRAME) -> CoupledRun:
    """Run ``model`` (CDS-like or keyed models) for ``duration`` s, then the lift test.

    Parameters
    ----------
    model : CDS-like or mapping
        See :class:`~graspds.sim.coupled_policy.CoupledPolicy`.
    objects : sequence of SceneObject
        The trial's objects (the table is added).
    hold_points : mapping of str to (3,)
        Hold points by object name.
    duration : float
        Policy time, s.
    perturbations : sequence of Perturbation
    target : str, optional
        Initial target (default the first free object).
    grasp_type : str
        Initial grasp type of the hand.
    select, grasp_types :
        Model selection, see CoupledPolicy.
    frame : callable
        Object frames.
    """
    scene: Scene = build_scene("panda", "inspire", objects=objects, grasp_type=grasp_type,
                               target=target)
    policy = CoupledPolicy(model, hold_points, frame, select=select, grasp_types=grasp_types,
                           substeps=SUBSTEPS, min_speed=MIN_SPEED,
                           min_speed_radius=MIN_SPEED_RADIUS, record=True)
    episode = run_episode(policy, scene, rate_hz=RATE_HZ, duration=duration,
                          perturbations=perturbations, lift_test=True)
    return CoupledRun(episode, policy.trace(), episode.grasp)


def ball_object(name: str, ball) -> Sphere:
    """The scene sphere ``name`` of a drawn ball (``BallTrial``: centre, radius)."""
    return Sphere(name, position=ball.centre, radius=ball.radius)


def hold_points(balls: dict) -> dict:
    """Hold points (3,) m, grasp frame, of drawn balls by name (grasp points PRESS m into
    each ball)."""
    return sphere_hold_points(HAND, {n: b.radius for n, b in balls.items()}, PRESS)


def success_rate(runs: list[CoupledRun]) -> float:
    """Fraction of successful trials (nan for none)."""
    return float(np.mean([r.success for r in runs])) if runs else float("nan")


def failure_summary(runs: list[CoupledRun], labels: list[str]) -> str:
    """The failed trials, by label, with what the lift test found."""
    bad = [f"{label}: enclosed={r.outcome.enclosed} (margin "
           f"{1000 * r.outcome.enclosure_margin:.0f} mm), fingers={len(r.outcome.fingers)}, "
           f"rise {100 * r.outcome.object_rise:.1f} cm"
           for r, label in zip(runs, labels) if not r.success]
    return "; ".join(bad) or "none"


def with_alpha(cds, alpha: float):
    """A copy of a fitted CDS with reaction speed ``alpha``."""
    out = copy.deepcopy(cds)
    out.set_params(alpha=alpha)
    return out


def reopening_amplitude(time: np.ndarray, fingers: np.ndarray, t_p: float) -> float:
    """Largest drop (curl) of the mean finger curl after ``t_p`` below its running
    maximum since ``t_p``; ``fingers`` (n, 6) at ``time`` (n,)."""
    fbar = fingers[time >= t_p - 1e-9].mean(axis=1)
    if fbar.size == 0:
        return float("nan")
    return float(np.max(np.maximum.accumulate(fbar) - fbar))


def finger_rejoin_time(time: np.ndarray, fingers: np.ndarray, reference: np.ndarray,
                    t_p: float) -> float:
    """``dT_fingers`` (s, module docstring): from ``t_p`` until the inf-norm error stays
    within ADAPT_TOL (0 if it never leaves, nan if it is still out at the end).

    ``fingers`` and ``reference`` are (n, 6) at ``time`` (n,).
    """
    after = time >= t_p - 1e-9
    t = time[after]
    err = np.max(np.abs(fingers[after] - reference[after]), axis=1)
    above = np.flatnonzero(err > ADAPT_TOL)
    if above.size == 0:
        return 0.0
    if above[-1] == t.size - 1:
        return float("nan")
    return float(t[above[-1] + 1] - t_p)


def reaction_time(time: np.ndarray, fingers: np.ndarray, reference: np.ndarray,
                  t_p: float) -> float:
    """``dT_react`` (s, module docstring; nan if the error never falls back)."""
    after = time >= t_p - 1e-9
    t = time[after]
    err = np.max(np.abs(fingers[after] - reference[after]), axis=1)
    if t.size == 0:
        return float("nan")
    peak = int(np.argmax(np.where(t <= t_p + PEAK_WINDOW, err, -np.inf)))
    if err[peak] <= ADAPT_FLOOR:
        return 0.0
    below = np.flatnonzero(err[peak:] <= max(REACT_FRACTION * err[peak], ADAPT_FLOOR))
    return float(t[peak + below[0]] - t_p) if below.size else float("nan")


def recovery_time(dt_fingers: float, dt_reach: float) -> float:
    """``dT_adapt`` (s, module docstring): the later of the finger rejoin time and the
    hand's reach time (nan if either is nan)."""
    return float(max(dt_fingers, dt_reach)) if np.isfinite(dt_fingers) and np.isfinite(dt_reach) \
        else float("nan")


def reach_time(time: np.ndarray, x: np.ndarray, t_p: float) -> float:
    """``dT_reach`` (s): from ``t_p`` until ``|x| <= REACH_RADIUS`` (nan if never);
    ``x`` (n, 3) hand positions relative to the current grasp point."""
    hit = np.flatnonzero((time >= t_p - 1e-9) & (np.linalg.norm(x, axis=1) <= REACH_RADIUS))
    return float(time[hit[0]] - t_p) if hit.size else float("nan")


def object_frame_positions(run: CoupledRun, name: str, grasp_quat: np.ndarray,
                           hold_point: np.ndarray, frame=FRAME) -> np.ndarray:
    """Hand positions (n, 3) m in the object frame of ``name`` (grasp point at 0) over
    the policy's n steps, whatever the target was: what a model of that object would
    have seen."""
    n = len(run.trace.time)
    pose = run.episode.objects[name][:n, :3]
    ee = run.episode.ee_position[:n]
    R_grasp = quat_to_matrix(np.asarray(grasp_quat, float))
    out = np.empty((n, 3))
    for k in range(n):
        c = frame.centre(pose[k], name)
        R_f = frame.rotation(c, name)
        out[k] = R_f.T @ (ee[k] - (c - R_f @ R_grasp @ hold_point))
    return out


def inferred_reference(trace: CoupledTrace, cds_of_key: Callable[[object], object]) -> np.ndarray:
    """Absolute finger posture (n, 6) the inference model of the model in use assigns to
    each traced hand position: ``grasp_posture_ + inferred_fingers(x)``."""
    out = np.empty_like(trace.fingers)
    keys = trace.key
    for key in dict.fromkeys(keys.tolist()):
        rows = np.flatnonzero(keys == key) if key is not None else np.arange(len(keys))
        cds = cds_of_key(key)
        out[rows] = np.asarray(cds.grasp_posture_) + cds.inferred_fingers(trace.x[rows])
    return out
