"""One trial of the bolt-channel task run the way the paper's robot ran it (seed 001,
Sec. III): a policy's task twist -> Jacobian inverse -> integrated joint targets ->
variable-impedance joint PD (:mod:`graspds.sim.joint_impedance`), with the jam/success
monitor of :mod:`graspds.sim.tool_path_monitor`.

The policy interface (:class:`ToolPathPolicy`) is ``desired_twist(r, R, t) -> (v,
omega)``: the grasp frame's position ``r`` (3,) m and rotation ``R`` (3, 3) in the
world frame and the time ``t`` (s) since the hand-over to the policy in, the desired
linear (m/s) and angular (rad/s) velocity of the grasp frame in the world frame out. A
policy that starts from the grasp also answers ``grasp_pose() -> (r, R)``, the grasp-frame
pose (world) at which to take the tool.

Two starts:

``"holding"``
    the arm is put at ``initial_q`` (or the IK solution of ``initial_pose``) with the
    tool between the open fingers at the nominal grasp (``grasp_along`` m along the
    handle); the fingers close on the handle and the arm holds still for
    ``settle_time`` s (real contact and friction hold the tool), then the policy runs.
``"grasp"``
    the arm starts at ``initial_q`` (default the home pose) with open fingers, the tool
    on its board; the executor moves (minimum-jerk reference, :mod:`graspds.sim.
    pose_reference`) to ``approach_height`` above ``policy.grasp_pose()``, descends,
    closes the fingers, lifts by ``approach_height`` and hands over to the policy.

A scripted push (:class:`graspds.sim.perturbations.PushEndEffector` with an ``impulse``;
its time counts from the hand-over) is a constant force on the grasp frame's origin for
its duration; its generalised force enters the controller's external-torque estimate.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from typing import Protocol

import mujoco
import numpy as np

from ..errors import ParameterError
from ..geometry import matrix_to_quat
from .kinematics import Kinematics, solve_ik
from .grasp import fingers_touching
from .joint_impedance import VariableImpedanceController
from .perturbations import PushEndEffector
from .pose_reference import PoseReference, line_segment
from .plate_rack_scene import PlateRackConfig
from .tool_path_monitor import JamThresholds, ToolPathMonitor
from .tool_path_scene import Pose, ToolPathConfig, ToolPathScene

STARTS = ("holding", "grasp")
FINGERS_CLOSED = 1.0  # finger-state curl commanded to close (the handle stops the fingers)


class ToolPathPolicy(Protocol):
    """What :func:`run_tool_path_trial` drives (see the module docstring)."""

    def desired_twist(self, r: np.ndarray, R: np.ndarray,
                      t: float) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
        ...


@dataclass
class ToolPathResult:
    """Outcome and recording of one trial (n samples at the record rate).

    Attributes
    ----------
    success : bool
    reason : str
        ``"success"``, a jam reason of :data:`graspds.sim.tool_path_monitor.REASONS`,
        ``"timeout"``, ``"grasp_failed"`` (the tool was not in the hand at the
        hand-over) or ``"ik_failed"`` (no configuration for ``initial_pose``).
    end_time, handover_time : float
        Simulated time (s) of the end and of the hand-over to the policy.
    time : ndarray (n,)
    ee_position, tool_position, tip_position : ndarray (n, 3)
        Grasp frame, tool frame (handle centre) and fin tip (m, world).
    ee_rotation, tool_rotation : ndarray (n, 3, 3)
    q, qdot, qacc, tau : ndarray (n, 7)
        Joint positions, velocities, accelerations (rad/s^2) and commanded torques (N m)
        (Table III's smoothness of the grasp-frame path is
        :func:`graspds.metrics.acceleration_smoothness` of ``time``, ``ee_position``).
    gamma : ndarray (n,)
        Compliance gamma_h of Eq. (15b).
    policy_active : ndarray of bool (n,)
    max_contact_force, max_penetration : float
        Largest tool-environment contact force (N) and penetration (m) under the policy.
    wall_time : float
        Wall-clock seconds of the simulation loop.
    events : list of str
        Scheduled perturbations with their simulated times.
    """

    success: bool
    reason: str
    end_time: float
    handover_time: float
    time: np.ndarray
    ee_position: np.ndarray
    ee_rotation: np.ndarray
    tool_position: np.ndarray
    tool_rotation: np.ndarray
    tip_position: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    qacc: np.ndarray
    tau: np.ndarray
    gamma: np.ndarray
    policy_active: np.ndarray
    max_contact_force: float
    max_penetration: float
    wall_time: float
    events: list[str] = field(default_factory=list)

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return self.end_time / self.wall_time if self.wall_time > 0 else float("inf")

class _Recorder:
    def __init__(self) -> None:
        self.rows: dict[str, list] = {k: [] for k in (
            "time", "ee_position", "ee_rotation", "tool_position", "tool_rotation",
            "tip_position", "q", "qdot", "qacc", "tau", "gamma", "policy_active")}

    def add(self, tps: ToolPathScene, ctrl: VariableImpedanceController, t: float,
            active: bool) -> None:
        s, d = tps.scene, tps.scene.data
        p, R = tps.ee_pose()
        pt, Rt = tps.tool_pose()
        for key, value in (("time", t), ("ee_position", p), ("ee_rotation", R),
                           ("tool_position", pt), ("tool_rotation", Rt),
                           ("tip_position", tps.tip_position()),
                           ("q", d.qpos[s.arm_qpos].copy()), ("qdot", d.qvel[s.arm_dof].copy()),
                           ("qacc", d.qacc[s.arm_dof].copy()), ("tau", ctrl.tau.copy()),
                           ("gamma", ctrl.gamma), ("policy_active", active)):
            self.rows[key].append(value)

    def arrays(self) -> dict[str, np.ndarray]:
        return {k: np.asarray(v) for k, v in self.rows.items()}


class TrialRunner:
    """The physics loop shared by trials and scripted demonstrations.

    Parameters
    ----------
    tps : ToolPathScene
    control_rate : float
        Rate (Hz) at which the twist source is queried; the torque law runs every
        physics step.
    record_rate : float
        Rate (Hz) of the recording.
    controller : VariableImpedanceController, optional
        Default: the paper's gains.
    goal : {"exit", "entry"}
        Where the tip must get: the channel's exit, or back out through its entry (the
        reversed task; :class:`~graspds.sim.tool_path_monitor.ToolPathMonitor`).
    """

    def __init__(self, tps: ToolPathScene, *, control_rate: float = 500.0,
                 record_rate: float = 100.0,
                 controller: VariableImpedanceController | None = None) -> None:
        if control_rate <= 0 or record_rate <= 0:
            raise ParameterError("control_rate and record_rate must be > 0 Hz")
        self.tps = tps
        s = tps.scene
        h = s.model.opt.timestep
        self.substeps = max(1, int(round(1.0 / (control_rate * h))))
        self.record_every = max(1, int(round(1.0 / (record_rate * h * self.substeps))))
        self.ctrl = controller or VariableImpedanceController(s)
        self.recorder = _Recorder()
        self.fingers = 0.0
        self._site_point = np.zeros(3)
        self._qfrc = np.zeros(s.model.nv)
        self.events: list[str] = []
        self._steps = 0
        mujoco.mj_forward(s.model, s.data)

    def set_fingers(self, curl: float) -> None:
        """Command both gripper fingers to curl ``curl`` (0 open, 1 closed)."""
        s = self.tps.scene
        self.fingers = float(np.clip(curl, 0.0, 1.0))
        target = np.full(6, self.fingers)
        s.virtual_fingers[:] = target
        s.data.ctrl[s.fingers.actuators] = s.fingers.joint_targets(target, s.grasp_type)

    def step(self, twist_source, t_policy: float, active: bool,
             push_force: np.ndarray | None = None) -> None:
        """One control period: query ``twist_source(r, R, t_policy)`` and integrate."""
        s, d, m = self.tps.scene, self.tps.scene.data, self.tps.scene.model
        r, R = self.tps.ee_pose()
        v, w = twist_source(r, R, t_policy)
        self.ctrl.set_twist(np.asarray(v, float), np.asarray(w, float))
        h = m.opt.timestep
        for _ in range(self.substeps):
            tau_push = None
            self._qfrc[:] = 0.0
            d.qfrc_applied[:] = 0.0
            if push_force is not None:
                mujoco.mj_applyFT(m, d, push_force, np.zeros(3), d.site_xpos[s.ee_site],
                                  int(m.site_bodyid[s.ee_site]), self._qfrc)
                d.qfrc_applied[:] = self._qfrc
                tau_push = self._qfrc[s.arm_dof]
            self.ctrl.apply(h, tau_push)
            mujoco.mj_step(m, d)
        if self._steps % self.record_every == 0:
            self.recorder.add(self.tps, self.ctrl, d.time, active)
        self._steps += 1

    @property
    def period(self) -> float:
        """Control period (s)."""
        return self.substeps * self.tps.scene.model.opt.timestep


def place_holding(tps: ToolPathScene, q: np.ndarray, grasp_along: float = 0.0) -> None:
    """Reset ``tps`` with the arm at ``q`` (7,), the fingers closed onto the handle and
    the tool at the nominal grasp ``grasp_along`` m along the handle, all at rest."""
    s = tps.scene
    handle = tps.tool.handle_radius
    s.reset(q)
    p_ee, R_ee = tps.ee_pose()
    p_rel, R_rel = tps.grasp_transform(grasp_along)
    s.set_object_pose(tps.tool.name, p_ee + R_ee @ p_rel, matrix_to_quat(R_ee @ R_rel))
    targets = s.fingers.joint_targets(np.ones(6), s.grasp_type)
    open_ = s.fingers.joint_targets(np.zeros(6), s.grasp_type)
    # each finger joint stops where its pad meets the handle: |travel| = radius
    s.data.qpos[s.fingers.qpos_adr] = np.where(open_ > targets, 1, -1) * handle
    s.data.ctrl[s.fingers.actuators] = targets
    mujoco.mj_forward(s.model, s.data)


def _zero_twist(r, R, t):
    return np.zeros(3), np.zeros(3)


def _resolve_q(tps: ToolPathScene, initial_q, initial_pose) -> np.ndarray | None:
    if initial_q is not None and initial_pose is not None:
        raise ParameterError("give initial_q or initial_pose, not both")
    if initial_pose is None:
        return tps.scene.home.copy() if initial_q is None else np.asarray(initial_q, float)
    p, R = initial_pose
    kin = Kinematics(tps.scene)
    res = solve_ik(kin, np.asarray(p, float), matrix_to_quat(np.asarray(R, float)),
                   random_state=0)
    return res.q if res.success else None


def run_tool_path_trial(
    scene: ToolPathScene | ToolPathConfig | PlateRackConfig,
    policy: ToolPathPolicy,
    *,
    start: str = "holding",
    initial_q: np.ndarray | None = None,
    initial_pose: Pose | None = None,
    grasp_along: float = 0.0,
    push: PushEndEffector | None = None,
    max_time: float = 30.0,
    thresholds: JamThresholds = JamThresholds(),
    control_rate: float = 500.0,
    record_rate: float = 100.0,
    settle_time: float = 0.3,
    approach_height: float = 0.08,
    controller: VariableImpedanceController | None = None,
    goal: str = "exit",
) -> ToolPathResult:
    """Run one trial (module docstring) until success, a jam or ``max_time`` s of policy
    time.

    Parameters
    ----------
    scene : ToolPathScene (or a subclass) or ToolPathConfig or PlateRackConfig
        A built scene (reset here) or the configuration to build one.
    policy : ToolPathPolicy
    start : {"holding", "grasp"}
    initial_q : ndarray (7,), optional
    initial_pose : (ndarray (3,), ndarray (3, 3)), optional
        Grasp-frame start pose (world); solved by IK.
    grasp_along : float
        Grasp point along the handle (m) of a ``"holding"`` start.
    push : PushEndEffector, optional
        An ``impulse`` push, ``push.time`` s after the hand-over.
    max_time : float
        Policy time budget (s).
    thresholds : JamThresholds
    control_rate, record_rate : float
        Hz.
    settle_time, approach_height : float
        s and m (see the module docstring).
    controller : VariableImpedanceController, optional
        Default: the paper's gains.
    goal : {"exit", "entry"}
        Where the tip must get: the channel's exit, or back out through its entry (the
        reversed task; :class:`~graspds.sim.tool_path_monitor.ToolPathMonitor`).

    Returns
    -------
    ToolPathResult
    """
    if start not in STARTS:
        raise ParameterError(f"start={start!r} is unknown; choose one of {STARTS}")
    if push is not None and push.impulse is None:
        raise ParameterError("run_tool_path_trial: push must be an impulse push "
                             "(PushEndEffector(time, impulse=..., duration=...))")
    if start == "grasp" and not hasattr(policy, "grasp_pose"):
        raise ParameterError("start='grasp' needs a policy with grasp_pose() -> (r, R)")
    tps = scene if isinstance(scene, ToolPathScene) else scene.make_scene()
    wall0 = _time.perf_counter()
    q0 = _resolve_q(tps, initial_q, initial_pose)
    if q0 is None:
        return _empty_result(tps, "ik_failed", wall0)
    if start == "holding":
        place_holding(tps, q0, grasp_along)
    else:
        tps.scene.reset(q0)
    runner = TrialRunner(tps, control_rate=control_rate, record_rate=record_rate,
                         controller=controller)
    runner.ctrl.reset()
    dt = runner.period
    if start == "holding":
        runner.set_fingers(FINGERS_CLOSED)
        for _ in range(int(round(settle_time / dt))):
            runner.step(_zero_twist, 0.0, False)
    else:
        _scripted_grasp(runner, policy.grasp_pose(), approach_height, settle_time)
    handover = float(tps.scene.data.time)
    monitor = ToolPathMonitor(tps, thresholds, goal)
    if not _tool_in_hand(tps):
        return _result(runner, monitor, "grasp_failed", handover, wall0)
    runner.ctrl.reset(posture=runner.ctrl.posture)
    reason, t = "timeout", 0.0
    force = None if push is None else np.asarray(push.impulse, float) / push.duration
    if push is not None:
        runner.events.append(f"{handover + push.time:.3f} s: push {list(push.impulse)} N s "
                             f"over {push.duration} s")
    while t < max_time:
        pushing = push is not None and push.time <= t < push.time + push.duration
        runner.step(policy.desired_twist, t, True, force if pushing else None)
        t += dt
        found = monitor.update(t)
        if found is not None:
            reason = found
            break
    return _result(runner, monitor, reason, handover, wall0)


def _tool_in_hand(tps: ToolPathScene) -> bool:
    """Both fingers touch the tool and the tool is more than 1 cm from its rest."""
    touching = fingers_touching(tps.scene, tps.tool.name)
    moved = np.linalg.norm(tps.tool_pose()[0] - tps.rest_tool_pose()[0])
    return len(touching) >= 2 and moved > 0.01


def _scripted_grasp(runner: TrialRunner, grasp: Pose, height: float, settle: float) -> None:
    tps = runner.tps
    p_g, R_g = np.asarray(grasp[0], float), np.asarray(grasp[1], float)
    above = (p_g + np.array([0.0, 0.0, height]), R_g)
    start = tps.ee_pose()
    dist = np.linalg.norm(above[0] - start[0])
    ref = PoseReference([(line_segment(start, above), max(1.0, dist / 0.15), "approach"),
                         (line_segment(above, (p_g, R_g)), 1.0, "descend")])
    _follow(runner, ref, 0.0)
    runner.set_fingers(FINGERS_CLOSED)
    hold = PoseReference([(line_segment((p_g, R_g), (p_g, R_g)), 0.6 + settle, "close"),
                          (line_segment((p_g, R_g), above), 1.0, "lift")])
    _follow(runner, hold, 0.0)


def _follow(runner: TrialRunner, ref: PoseReference, extra: float) -> None:
    dt = runner.period
    for k in range(int(np.ceil((ref.duration + extra) / dt))):
        runner.step(ref.desired_twist, k * dt, False)


def _result(runner: TrialRunner, monitor: ToolPathMonitor, reason: str, handover: float,
            wall0: float) -> ToolPathResult:
    arrays = runner.recorder.arrays()
    arrays["policy_active"] = arrays["policy_active"].astype(bool)
    return ToolPathResult(success=reason == "success", reason=reason,
                          end_time=float(runner.tps.scene.data.time), handover_time=handover,
                          max_contact_force=monitor.max_force,
                          max_penetration=monitor.max_penetration,
                          wall_time=_time.perf_counter() - wall0, events=runner.events,
                          **arrays)


def _empty_result(tps: ToolPathScene, reason: str, wall0: float) -> ToolPathResult:
    z3, z33, z7 = np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros((0, 7))
    return ToolPathResult(False, reason, 0.0, 0.0, np.zeros(0), z3, z33, z3, z33, z3, z7, z7,
                          z7, z7, np.zeros(0), np.zeros(0, bool), 0.0, 0.0,
                          _time.perf_counter() - wall0)


__all__ = ["STARTS", "ToolPathPolicy", "ToolPathResult", "TrialRunner", "place_holding",
           "run_tool_path_trial"]
