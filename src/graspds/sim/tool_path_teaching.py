"""Scripted kinesthetic teaching of the tool-held tasks (constraint paper, Sec. III-B, III-C).

The paper's demonstrations were made by guiding the robot by hand: approach the tool,
grasp the handle, carry the tool to the channel and push its fin along the channel with
the tool's heading following the path. Here the demonstrator's hand is a scripted
reference (:class:`~graspds.sim.pose_reference.PoseReference`) that the robot's own
controller (:mod:`graspds.sim.joint_impedance`) tracks, so every recorded motion is real
physics: gravity, joint limits, the gripper's friction grasp and the tool's contacts with
the bolts.

One demonstration:

1. ``approach`` from a varied start pose to 8 cm above a grasp point varied along the
   handle, ``descend``, ``close`` the fingers, ``lift``;
2. after the grasp the demonstrator looks at the tool in the hand (the true
   tool-in-grasp transform) and carries it ``carry`` over the via pose, ``lower`` to
   the via pose and pushes the fin along the channel (``path``) with the heading along
   the path's chord (:meth:`~graspds.sim.tool_path_scene.ToolPathScene.tool_pose_at`).

Fail demonstrations break the constraint near the constraint region (footnote 4 of the
paper): ``"wrong_heading"`` holds the tool 20-30 deg off the path from the via pose on
(it jams on the entry bolts), ``"off_path"`` runs between the two tool poses of the
scene's :meth:`~graspds.sim.tool_path_scene.ToolPathScene.off_path_tool_poses` (the
channel: lifts the fin over the bolts at the entry and cuts straight to above the exit).

The same teacher records the plate rack (:class:`~graspds.sim.plate_rack_scene.
PlateRackConfig`, the second task): there the path is the descent along the leaning
pins, ``"wrong_heading"`` is a plate tilted 20-30 deg off the pins' lean and
``"off_path"`` the right tilt lowered straight down instead of along the pins. A demonstration ends at the monitor's
verdict (:mod:`graspds.sim.tool_path_monitor`) or at the end of the reference; its label
is that verdict (success only if the tip reached the exit without a jam). A fail
demonstration is kept from the via pose on, holding the tool: it shows the failure near
the constraint region, not a second copy of the approach and carry.

Recording as the robot and a vision tracker log it: the grasp-frame pose exactly (the
robot's kinematics), the tool frame with a constant perception bias (a shift and a small
rotation) and Gaussian noise, on the robot's clock.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..data.tool_use_demos import ToolUseDemo, ToolUseDemoSet
from ..data.tool_use_files import save_tool_use_demos
from ..errors import ParameterError
from ..geometry import exp_so3, matrix_to_quat
from .kinematics import Kinematics, solve_ik
from .pose_reference import PoseReference, cruise, line_segment
from .plate_rack_scene import PlateRackConfig
from .tool_path_monitor import JamThresholds, ToolPathMonitor
from .tool_path_scene import Pose, ToolPathConfig, ToolPathScene
from .tool_path_trial import FINGERS_CLOSED, TrialRunner

FAIL_KINDS = ("wrong_heading", "off_path")
APPROACH_HEIGHT = 0.08  # m above the grasp point
CARRY_HEIGHT = 0.08  # m above the via pose while carrying
_SPEED = 0.15  # m/s mean speed of free motions
_PATH_SPEED = 0.04  # m/s mean speed along the channel


@dataclass(frozen=True)
class TrackerModel:
    """Vision-tracker error of the recorded tool pose: a constant ``bias_shift`` (m,
    world) and ``bias_rotation`` (rotation vector, rad) plus Gaussian noise of standard
    deviation ``position_noise`` (m) and ``rotation_noise`` (rad) per sample."""

    bias_shift: tuple[float, float, float] = (0.012, -0.008, 0.004)
    bias_rotation: tuple[float, float, float] = (0.0, 0.0, 0.03)
    position_noise: float = 0.002
    rotation_noise: float = 0.01

    def observe(self, position: np.ndarray, rotation: np.ndarray,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Tracked (n, 3) positions and (n, 3, 3) rotations of true ones."""
        n = len(position)
        p = position + np.asarray(self.bias_shift) + rng.normal(0, self.position_noise, (n, 3))
        noise = exp_so3(rng.normal(0, self.rotation_noise, (n, 3)))
        bias = exp_so3(np.asarray(self.bias_rotation, float))
        return p, np.einsum("nij,jk,nkl->nil", noise, bias, rotation)


def _duration(a: np.ndarray, b: np.ndarray, speed: float, minimum: float = 0.6) -> float:
    return max(minimum, float(np.linalg.norm(b - a)) / speed)


def grasp_reference(tps: ToolPathScene, start: Pose, grasp: Pose) -> PoseReference:
    """approach -> descend -> close (hold still) -> lift, from ``start`` to ``grasp``."""
    p_g, R_g = grasp
    above = (p_g + np.array([0.0, 0.0, APPROACH_HEIGHT]), R_g)
    return PoseReference([
        (line_segment(start, above), _duration(start[0], above[0], _SPEED, 1.5), "approach"),
        (line_segment(above, grasp), 1.0, "descend"),
        (line_segment(grasp, grasp), 0.8, "close"),
        (line_segment(grasp, above), 1.0, "lift"),
    ])


def path_reference(tps: ToolPathScene, start: Pose, transform: Pose, *,
                   kind: str = "correct", error: float = 0.0,
                   path_speed: float = _PATH_SPEED, carry: bool = True,
                   carry_shift: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> PoseReference:
    """Carry from ``start`` to the via pose and push the fin along the channel.

    Parameters
    ----------
    tps : ToolPathScene
    start : Pose
        Grasp-frame pose at the start of the reference.
    transform : Pose
        Tool frame in the grasp frame (as held).
    kind : {"correct", "wrong_heading", "off_path"}
    error : float
        Heading error (rad) of ``"wrong_heading"``, held from the via pose on (the carry
        turns the tool into it).
    path_speed : float
        Mean tip speed along the channel (m/s).
    carry : bool
        Pass ``CARRY_HEIGHT`` above the via pose first (a start far from the channel).
    carry_shift : (float, float, float)
        Shift (m, world) of that carry waypoint: a demonstrator's free motion that
        differs from one demonstration to the next.
    """
    if kind not in ("correct",) + FAIL_KINDS:
        raise ParameterError(f"kind={kind!r} is unknown; choose 'correct' or one of {FAIL_KINDS}")
    back = tps.config.via_back
    heading = error if kind == "wrong_heading" else 0.0

    def ee_at(s: float, heading: float = 0.0) -> Pose:
        return tps.ee_from_tool(*tps.tool_pose_at(s, heading), transform)

    via = ee_at(-back, heading)
    length = tps.path.length
    if kind == "off_path":  # the scene's way of leaving the constraint
        off_start, off_end = (tps.ee_from_tool(p, R, transform) for p, R in tps.off_path_tool_poses())
        via = off_start
    segments = []
    if carry:
        high = (via[0] + np.array([0.0, 0.0, CARRY_HEIGHT]) + np.asarray(carry_shift, float), via[1])
        segments += [(line_segment(start, high), _duration(start[0], high[0], _SPEED, 1.5),
                      "carry"), (line_segment(high, via), 1.2, "lower")]
    elif np.linalg.norm(start[0] - via[0]) > 0.005:
        segments.append((line_segment(start, via), _duration(start[0], via[0], _SPEED, 1.0),
                         "to_via"))
    if kind == "off_path":
        segments.append((line_segment(via, off_end),
                         _duration(via[0], off_end[0], path_speed), "cut", cruise(0.15)))
        return PoseReference(segments)

    def along(s0: float, s1: float, h0: float, h1: float):
        return lambda u: ee_at(s0 + u * (s1 - s0), h0 + u * (h1 - h0))

    segments.append((along(-back, length, heading, heading),
                     (length + back) / path_speed, "path", cruise(0.15)))
    return PoseReference(segments)


class ScriptedToolPathPolicy:
    """The demonstrator's motion as a :class:`~graspds.sim.tool_path_trial.ToolPathPolicy`:
    a scripted reference, not a learned model (the reference executions of tests and
    benches: what a correct or a deliberately wrong execution does).

    At ``t == 0`` (each hand-over) it looks at the tool in the hand (its true pose, as
    the demonstrator sees it) and builds :func:`path_reference` from the current grasp
    pose, passing over the via pose first when the hand is more than 5 cm from it.

    Parameters
    ----------
    tps : ToolPathScene
    kind : {"correct", "wrong_heading", "off_path"}
    error : float
        Heading error (rad) of ``"wrong_heading"``.
    grasp_along : float
        Grasp point along the handle (m) of :meth:`grasp_pose`.
    path_speed : float
        Mean tip speed along the channel (m/s).
    """

    def __init__(self, tps: ToolPathScene, kind: str = "correct", error: float = 0.0,
                 grasp_along: float = 0.0, path_speed: float = _PATH_SPEED) -> None:
        self.tps, self.kind, self.error = tps, kind, error
        self.grasp_along, self.path_speed = grasp_along, path_speed
        self.reference: PoseReference | None = None

    def grasp_pose(self) -> Pose:
        """Grasp-frame pose (world) of the top grasp of the resting tool."""
        return self.tps.grasp_pose(self.grasp_along)

    def desired_twist(self, r: np.ndarray, R: np.ndarray,
                      t: float) -> tuple[np.ndarray, np.ndarray]:
        """Tracking twist of the reference (world frame, m/s and rad/s)."""
        if t == 0.0 or self.reference is None:
            p_t, R_t = self.tps.tool_pose()
            transform = (R.T @ (p_t - r), R.T @ R_t)
            far = np.linalg.norm(r - self.tps.via_pose()[0]) > 0.05
            self.reference = path_reference(self.tps, (r, R), transform, kind=self.kind,
                                            error=self.error, path_speed=self.path_speed,
                                            carry=far)
        return self.reference.desired_twist(r, R, t)


def _start_pose(tps: ToolPathScene, rng: np.random.Generator) -> Pose:
    p_g, R_g = tps.grasp_pose()
    p = p_g + np.array([rng.uniform(-0.2, -0.05), rng.uniform(-0.05, 0.2),
                        rng.uniform(0.15, 0.3)])
    return p, exp_so3(rng.normal(0, 0.15, 3)) @ R_g


def record_demonstration(tps: ToolPathScene, rng: np.random.Generator, *, kind: str = "correct",
                         tracker: TrackerModel = TrackerModel(), name: str = "demo",
                         thresholds: JamThresholds = JamThresholds(),
                         record_rate: float = 100.0, carry_spread: float = 0.0
                         ) -> tuple[ToolUseDemo, str]:
    """Record one demonstration (module docstring); returns it and the monitor's
    verdict (``"success"``, a jam reason, or ``"incomplete"``). ``carry_spread`` (m):
    the carry waypoint moves by a uniform draw within +-``carry_spread`` in x and y and
    [-carry_spread / 2, carry_spread] in z (0: the same carry in every demonstration)."""
    s = tps.scene
    kin = Kinematics(s)
    start = _start_pose(tps, rng)
    ik = solve_ik(kin, start[0], matrix_to_quat(start[1]), random_state=rng)
    s.reset(ik.q)
    runner = TrialRunner(tps, record_rate=record_rate)
    runner.ctrl.reset()
    runner.set_fingers(0.0)
    along = rng.uniform(-0.012, 0.012)
    ref = grasp_reference(tps, tps.ee_pose(), tps.grasp_pose(along))
    dt = runner.period
    t = 0.0
    closed = False
    while t < ref.duration:
        if not closed and ref.label_at(t) == "close":
            runner.set_fingers(FINGERS_CLOSED)
            closed = True
        runner.step(ref.desired_twist, t, False)
        t += dt
    p_ee, R_ee = tps.ee_pose()
    p_t, R_t = tps.tool_pose()
    transform = (R_ee.T @ (p_t - p_ee), R_ee.T @ R_t)
    error = 0.0
    if kind == "wrong_heading":
        error = rng.choice([-1.0, 1.0]) * np.deg2rad(rng.uniform(20.0, 30.0))
    shift = (0.0, 0.0, 0.0)
    if carry_spread > 0:
        shift = rng.uniform([-carry_spread, -carry_spread, -carry_spread / 2],
                            [carry_spread, carry_spread, carry_spread])
    ref2 = path_reference(tps, (p_ee, R_ee), transform, kind=kind, error=error, carry_shift=shift)
    monitor = ToolPathMonitor(tps, thresholds)
    verdict, t = "incomplete", 0.0
    while t < ref2.duration + 1.0:
        runner.step(ref2.desired_twist, t, True)
        t += dt
        found = monitor.update(t)
        if found is not None:
            verdict = found
            break
    rows = runner.recorder.arrays()
    if kind != "correct":
        rows = _near_the_region(rows, ref2)
    tool_p, tool_R = tracker.observe(rows["tool_position"], rows["tool_rotation"], rng)
    demo = ToolUseDemo(rows["time"], rows["ee_position"], _orthonormal(rows["ee_rotation"]),
                       tool_p, _orthonormal(tool_R), success=verdict == "success", name=name)
    return demo, verdict


def _near_the_region(rows: dict[str, np.ndarray], ref: PoseReference) -> dict[str, np.ndarray]:
    """The rows of a fail demonstration from the via pose on: the demonstrator shows the
    failure near the constraint region (footnote 4 of the paper), holding the tool; the
    approach, grasp and carry, the same as a success's, are not part of it (they would
    make Eq. (3)'s closest approach of fail to success demonstrations that of two
    copies of one carry)."""
    free = sum(d for d, label in zip(ref.durations, ref.labels) if label in ("carry", "lower", "to_via"))
    active = np.flatnonzero(rows["policy_active"])
    t0 = rows["time"][active[0]] + free
    keep = rows["time"] >= t0 - 1e-9
    return {k: v[keep] for k, v in rows.items()}


def _orthonormal(R: np.ndarray) -> np.ndarray:
    u, _, vt = np.linalg.svd(R)
    out = u @ vt
    return out


def record_tool_path_demos(seed: int, n_success: int = 6, n_fail: int = 3,
                           path: str | Path | None = None,
                           config: ToolPathConfig | PlateRackConfig = ToolPathConfig(),
                           tracker: TrackerModel = TrackerModel(),
                           carry_spread: float = 0.0) -> ToolUseDemoSet:
    """Record ``n_success`` correct and ``n_fail`` fail demonstrations (module docstring).

    Fail kinds alternate ``wrong_heading``, ``wrong_heading``, ``off_path``, ... . Each
    demonstration's label is its monitored outcome; a correct demonstration that does
    not succeed is recorded again with new variations (at most ``2 n_success`` tries,
    else :class:`ParameterError`), so the set holds exactly ``n_success`` successes.

    Parameters
    ----------
    seed : int
        Seeds the numpy Generator of all variations and the tracker noise.
    n_success, n_fail : int
    path : str or Path, optional
        Where to save the set (:func:`graspds.data.save_tool_use_demos`).
    config : ToolPathConfig or PlateRackConfig
        The task (the bolt channel or the plate rack).
    tracker : TrackerModel
    carry_spread : float
        Spread (m) of the carry from the grasp to above the via pose
        (:func:`record_demonstration`). With 0 every demonstration carries the same way;
        for a task whose tool turns only about the grasped handle (the plate rack) the
        carries then coincide in the relative state and Eq. (4) marks the whole carry
        critical, putting the via point at the grasp.

    Returns
    -------
    ToolUseDemoSet
    """
    if n_success < 0 or n_fail < 0 or n_success + n_fail == 0:
        raise ParameterError("n_success and n_fail must be >= 0 and not both 0")
    rng = np.random.default_rng(seed)
    tps = config.make_scene()
    demos: list[ToolUseDemo] = []
    tries = 0
    while sum(d.success for d in demos) < n_success:
        tries += 1
        if tries > 2 * n_success:
            raise ParameterError(f"only {sum(d.success for d in demos)} of {tries - 1} correct "
                                 "demonstrations succeeded; check the scene configuration")
        demo, _ = record_demonstration(tps, rng, tracker=tracker, carry_spread=carry_spread,
                                       name=f"success_{sum(d.success for d in demos)}")
        if demo.success:
            demos.append(demo)
    kinds = [FAIL_KINDS[0], FAIL_KINDS[0], FAIL_KINDS[1]]
    for k in range(n_fail):
        demo, verdict = record_demonstration(tps, rng, kind=kinds[k % 3], tracker=tracker,
                                             carry_spread=carry_spread,
                                             name=f"fail_{k}_{kinds[k % 3]}")
        demos.append(demo)
    out = ToolUseDemoSet(demos, name=f"{config.name}_seed{seed}")
    if path is not None:
        save_tool_use_demos(out, path)
    return out


__all__ = ["FAIL_KINDS", "ScriptedToolPathPolicy", "TrackerModel", "grasp_reference", "path_reference",
           "record_demonstration", "record_tool_path_demos"]
