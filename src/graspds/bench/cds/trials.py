"""One closed-loop CDS trial on the robot and what is measured on it.

:func:`run_coupled` builds the scene (Panda + Inspire hand, the table and the trial's
objects), runs a :class:`graspds.sim.coupled_policy.CoupledPolicy` under the scheduled
perturbations and judges the grasp of the final target with the lift test of
:mod:`graspds.sim.lift`. The measures (thesis Sec. 2.5.3), computed by
:mod:`graspds.metrics` with the constants below (:func:`adaptation_measures`):

reopening amplitude
    the largest peak-to-trough drop of the mean finger curl ``fbar = mean_j phi_j``
    after the perturbation (curl units, :func:`graspds.metrics.reopening`): how far the
    fingers reopen (Fig. 2.13(c)); before the peak aperture of the reach this includes
    the opening the reach would have made anyway;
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

from ...geometry import quat_to_matrix
from ...metrics import (finger_rejoin_time, reach_time, reaction_time, recovery_time,
                        reopening)
from ...sim.coupled_policy import CoupledPolicy, CoupledTrace, sphere_hold_points
from ...sim.episode import Episode, run_episode
from ...sim.grasp import GraspOutcome
from ...sim.objects import SceneObject, Sphere
from ...sim.perturbations import Perturbation
from ...sim.scene import Scene, build_scene
from .demos import FRAME, HAND
from .models import PRESS, ball_posture

RATE_HZ = 100.0
SUBSTEPS = 4  # finger-reference Euler steps per 10 ms control period (CoupledPolicy)
#: Hand speed floor of the policy (m/s) and the radius (m) inside which it fades out
#: (CoupledPolicy.min_speed), for both the CDS and the single-GMM baseline: the hand
#: SEDS fitted on minimum-jerk demos is nearly still where the demos never went (where
#: a push leaves the hand); chosen by the push experiment's success of both methods.
#: The ablation ``no_speed_floor`` (:mod:`.ablations`) runs both without it.
MIN_SPEED, MIN_SPEED_RADIUS = 0.08, 0.05
ADAPT_TOL = 0.05  # curl units (inf-norm): the demos' finger tolerance at the grasp
REACT_FRACTION = 0.1  # dT_react: error down to 10 % of its peak ...
ADAPT_FLOOR = 0.01  # ... or to this many curl units (inf-norm), whichever is larger
PEAK_WINDOW = 0.5  # s after the perturbation in which the error peaks
REACH_RADIUS = 0.02  # m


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
                grasp_postures: Mapping[str, np.ndarray] | None = None,
                min_speed: float = MIN_SPEED, frame=FRAME, q0: np.ndarray | None = None,
                policy_options: Mapping | None = None,
                controller_options: Mapping | None = None) -> CoupledRun:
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
    grasp_postures : mapping of str to (6,), optional
        Final finger postures by object name (CoupledPolicy; :func:`ball_postures`);
        default the model's posture for every object.
    min_speed : float
        Hand speed floor, m/s (default :data:`MIN_SPEED`; 0 is the ablation without it).
    frame : callable
        Object frames.
    q0 : ndarray (7,), optional
        Start configuration of the arm (default home).
    policy_options, controller_options : mapping, optional
        Further keyword arguments of the policy (e.g. its speed clips) and of
        :class:`~graspds.sim.control.ArmController` (e.g. ``max_joint_speed``).
    """
    scene: Scene = build_scene("panda", "inspire", objects=objects, grasp_type=grasp_type,
                               target=target)
    policy = CoupledPolicy(model, hold_points, frame, select=select, grasp_types=grasp_types,
                           grasp_postures=grasp_postures, substeps=SUBSTEPS, min_speed=min_speed,
                           min_speed_radius=MIN_SPEED_RADIUS, record=True,
                           **(policy_options or {}))
    episode = run_episode(policy, scene, rate_hz=RATE_HZ, duration=duration,
                          perturbations=perturbations, lift_test=True, q0=q0,
                          controller_options=dict(controller_options or {}))
    return CoupledRun(episode, policy.trace(), episode.grasp)


def ball_object(name: str, ball) -> Sphere:
    """The scene sphere ``name`` of a drawn ball (``BallTrial``: centre, radius)."""
    return Sphere(name, position=ball.centre, radius=ball.radius)


def hold_points(balls: dict) -> dict:
    """Hold points (3,) m, grasp frame, of drawn balls by name (grasp points PRESS m into
    each ball)."""
    return sphere_hold_points(HAND, {n: b.radius for n, b in balls.items()}, PRESS)


def ball_postures(balls: dict) -> dict:
    """Final finger postures (6,) of drawn balls by name, from each ball's size
    (:func:`.models.ball_posture`)."""
    return {n: ball_posture(b.radius) for n, b in balls.items()}


def success_rate(runs: list[CoupledRun]) -> float:
    """Fraction of successful trials (nan for none)."""
    return float(np.mean([r.success for r in runs])) if runs else float("nan")


#: Radius buckets (m) of the success-by-size figures (the grasp trials' 3-4.5 cm in thirds).
RADIUS_BUCKETS = ((0.03, 0.035), (0.035, 0.04), (0.04, 0.045))


def success_by_radius(runs: list[CoupledRun], radii: Sequence[float]) -> dict[str, dict]:
    """Success rate and trial count by :data:`RADIUS_BUCKETS` of the final target's
    radius ``radii`` (m, one per run); keys ``"3.0-3.5"`` (cm), rates nan for an empty
    bucket. Lower edges are inside a bucket, upper edges only the last's."""
    r = np.asarray(radii, float)
    ok = np.array([run.success for run in runs], bool)
    out = {}
    for k, (lo, hi) in enumerate(RADIUS_BUCKETS):
        sel = (r >= lo) & ((r < hi) | ((k == len(RADIUS_BUCKETS) - 1) & (r <= hi)))
        out[f"{100 * lo:.1f}-{100 * hi:.1f}"] = {
            "success_rate": float(np.mean(ok[sel])) if sel.any() else float("nan"),
            "trials": int(sel.sum())}
    return out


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


def adaptation_measures(run: CoupledRun, reference: np.ndarray, t_p: float) -> dict:
    """The measures of a trial perturbed at ``t_p`` (s; module docstring), computed by
    :mod:`graspds.metrics` with this bench's constants: ``reopening`` (of the mean
    finger curl), ``dT_fingers``, ``dT_reach``, ``dT_adapt`` and ``dT_react``;
    ``reference`` (n, 6) is the finger posture to rejoin (:func:`inferred_reference`)."""
    tr = run.trace
    fingers = finger_rejoin_time(tr.time, tr.fingers, reference, t_p, ADAPT_TOL)
    reach = reach_time(tr.time, tr.x, t_p, REACH_RADIUS)
    return {"reopening": mean_curl_reopening(run, t_p), "dT_fingers": fingers,
            "dT_reach": reach, "dT_adapt": recovery_time(fingers, reach),
            "dT_react": reaction_time(tr.time, tr.fingers, reference, t_p,
                                      fraction=REACT_FRACTION, floor=ADAPT_FLOOR,
                                      peak_window=PEAK_WINDOW)}


def mean_curl_reopening(run: CoupledRun, t_p: float) -> float:
    """Reopening (curl units) of the mean finger curl after ``t_p`` (s)."""
    return reopening(run.trace.time, run.trace.fingers.mean(axis=1), t_p).amplitude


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
    each traced hand position: ``posture + inferred_fingers(x)``, with the final posture
    the policy used at each step (``trace.posture``), clipped to the hand's range [0, 1]
    as the policy clips its finger reference (a ball's posture below the demos' puts
    the far part of the inferred closure below 0: the fingers wait fully open)."""
    out = np.empty_like(trace.fingers)
    keys = trace.key
    for key in dict.fromkeys(keys.tolist()):
        rows = np.flatnonzero(keys == key) if key is not None else np.arange(len(keys))
        cds = cds_of_key(key)
        out[rows] = trace.posture[rows] + cds.inferred_fingers(trace.x[rows])
    return np.clip(out, 0.0, 1.0)
