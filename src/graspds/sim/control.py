"""Task-space control of the arm (torque motors) and position control of the fingers.

The arm's actuators are torque motors, so every mode adds the bias forces (gravity and
Coriolis, ``qfrc_bias``) computed by MuJoCo for the current state.

``mode="ik"`` (stiff, default): the commanded twist ``v*`` of the grasp frame is resolved
into joint velocities by damped least squares with a nullspace posture term,
``qdot* = J^+ v* + (I - J^+ J) k_post (q_home - q)``; a joint reference ``q*`` integrates
``qdot*`` (clipped to the joint limits minus a margin, and kept within ``max_lag`` of the
measured ``q`` so a pushed arm is not dragged back to where it was) and a computed-torque
law tracks it::

    tau = M_arm (k_p (q* - q) + k_d (qdot* - qdot)) + bias.

``mode="impedance"`` (compliant): a task-space damping (+ optional stiffness about a
reference integrated from the command) turns the velocity error into a wrench, in the
manner of passive-DS control (Kronander & Billard)::

    F = D (v* - v) + K (x* - x),   tau = J^T F + (I - J^T J^{+T}) tau_posture + bias.

Both clip torques to the motors' limits. Fingers: position actuators track the joint
targets of the 6-D finger target (:class:`graspds.sim.fingers.FingerMap`).
"""

from __future__ import annotations

import mujoco
import numpy as np

from ..errors import ParameterError
from ..geometry import matrix_to_quat, rotate_quat_world, world_rotation_error
from .kinematics import dls_pinv
from .scene import Scene
from .state import Command

MODES = ("ik", "impedance")


def clip_norm(v: np.ndarray, limit: float) -> np.ndarray:
    """``v`` scaled down to Euclidean norm ``limit`` if it is longer (the speed clip
    policies apply to their commands)."""
    n = float(np.linalg.norm(v))
    return v * (limit / n) if n > limit else v


class ArmController:
    """Turns grasp-frame twists into arm torques (see the module docstring).

    Parameters
    ----------
    scene : Scene
    mode : {"ik", "impedance"}
    stiffness : float
        Joint-space k_p of the ik mode (1/s^2); k_d = 2 sqrt(k_p) (critical damping).
    dls_damping : float
        Damping of the pseudo-inverse (m).
    posture_gain : float
        Nullspace pull towards the home pose (1/s).
    max_lag : float
        Largest |q* - q| per joint (rad) in the ik mode.
    limit_margin : float
        Distance (rad) kept from the joint limits by the reference.
    max_joint_speed : float or ndarray (7,)
        Clip of |qdot*| (rad/s), one for all joints or per joint (e.g. the arm's
        datasheet limits, ``scene.joint_speed_limit``).
    task_damping : (float, float)
        Linear (N s/m) and angular (N m s/rad) damping of the impedance mode.
    task_stiffness : (float, float)
        Linear (N/m) and angular (N m/rad) stiffness of the impedance mode.
    """

    def __init__(self, scene: Scene, mode: str = "ik", *, stiffness: float = 900.0,
                 dls_damping: float = 0.03, posture_gain: float = 1.0, max_lag: float = 0.05,
                 limit_margin: float = 0.03, max_joint_speed: float | np.ndarray = 2.0,
                 task_damping: tuple[float, float] = (60.0, 3.0),
                 task_stiffness: tuple[float, float] = (300.0, 10.0)) -> None:
        if mode not in MODES:
            raise ParameterError(f"mode={mode!r} is unknown; choose one of {MODES}")
        if stiffness <= 0 or dls_damping <= 0 or max_lag <= 0:
            raise ParameterError("stiffness, dls_damping and max_lag must be > 0")
        self.scene, self.mode = scene, mode
        self.kp, self.kd = stiffness, 2.0 * np.sqrt(stiffness)
        self.dls_damping, self.posture_gain = dls_damping, posture_gain
        self.max_lag, self.max_joint_speed = max_lag, np.asarray(max_joint_speed, float)
        self.task_damping = np.repeat(np.asarray(task_damping, float), 3)
        self.task_stiffness = np.repeat(np.asarray(task_stiffness, float), 3)
        self.lo = scene.lower + limit_margin
        self.hi = scene.upper - limit_margin
        m = scene.model
        self._jacp = np.zeros((3, m.nv))
        self._jacr = np.zeros((3, m.nv))
        self._full = np.zeros(m.nv)
        self._out = np.zeros(m.nv)
        self._eye = np.eye(len(scene.arm_dof))
        self.reset()

    def reset(self) -> None:
        """Hold the current configuration and pose (zero commanded twist)."""
        d, s = self.scene.data, self.scene
        self.q_ref = np.clip(d.qpos[s.arm_qpos], self.lo, self.hi)
        self.qdot_ref = np.zeros(len(s.arm_dof))
        self.twist = np.zeros(6)
        self.x_ref = d.site_xpos[s.ee_site].copy()
        self.quat_ref = matrix_to_quat(d.site_xmat[s.ee_site].reshape(3, 3))

    def _jacobian(self) -> np.ndarray:
        s = self.scene
        mujoco.mj_jacSite(s.model, s.data, self._jacp, self._jacr, s.ee_site)
        return np.vstack([self._jacp[:, s.arm_dof], self._jacr[:, s.arm_dof]])

    def set_command(self, command: Command) -> None:
        """Take a new twist; call with data whose kinematics are current (after
        ``mj_step1`` or ``mj_forward``)."""
        self.twist[:3] = command.linear_velocity
        self.twist[3:] = command.angular_velocity
        if self.mode == "ik":
            s = self.scene
            J = self._jacobian()
            Jp = dls_pinv(J, self.dls_damping)
            q = s.data.qpos[s.arm_qpos]
            posture = self.posture_gain * (s.home - q)
            qdot = Jp @ self.twist + (self._eye - Jp @ J) @ posture
            self.qdot_ref = np.clip(qdot, -self.max_joint_speed, self.max_joint_speed)

    def apply(self, h: float) -> None:
        """Write arm torques for the next physics step of length ``h`` (s)."""
        s, d = self.scene, self.scene.data
        q, qdot = d.qpos[s.arm_qpos], d.qvel[s.arm_dof]
        if self.mode == "ik":
            ref = self.q_ref + self.qdot_ref * h
            ref = np.clip(ref, q - self.max_lag, q + self.max_lag)
            ref = np.clip(ref, self.lo, self.hi)
            self.q_ref = ref
            qdot_ref = np.where((ref <= self.lo) | (ref >= self.hi), 0.0, self.qdot_ref)
            acc = self.kp * (ref - q) + self.kd * (qdot_ref - qdot)
            self._full[s.arm_dof] = acc
            mujoco.mj_mulM(s.model, d, self._out, self._full)
            tau = self._out[s.arm_dof] + d.qfrc_bias[s.arm_dof]
        else:
            J = self._jacobian()
            self.x_ref += self.twist[:3] * h
            self.quat_ref = rotate_quat_world(self.quat_ref, self.twist[3:] * h)
            cur = matrix_to_quat(d.site_xmat[s.ee_site].reshape(3, 3))
            err = np.concatenate([self.x_ref - d.site_xpos[s.ee_site],
                                  world_rotation_error(self.quat_ref, cur)])
            wrench = self.task_damping * (self.twist - J @ qdot) + self.task_stiffness * err
            Jp = dls_pinv(J, self.dls_damping)
            posture = self.kp * 0.05 * (s.home - q) - 2.0 * np.sqrt(self.kp * 0.05) * qdot
            tau = J.T @ wrench + (self._eye - J.T @ Jp.T) @ posture + d.qfrc_bias[s.arm_dof]
        d.ctrl[s.arm_act] = np.clip(tau, -s.torque_limit, s.torque_limit)


class FingerController:
    """Integrates finger commands into a 6-D finger target and drives the hand's position
    actuators to the matching joint targets. Targets are clipped to [0, 1] (the joint
    ranges): that is the hand's physical saturation, not a change of the policy's data."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.reset()

    def reset(self) -> None:
        """Target the current finger state."""
        self.target = np.clip(self.scene.finger_state(), 0.0, 1.0)

    def set_command(self, command: Command, dt: float) -> None:
        """Apply a command's finger part over a control period ``dt`` (s)."""
        if command.grasp_type is not None and command.grasp_type != self.scene.grasp_type:
            self.scene.hand.grasp_type(command.grasp_type)
            self.scene.grasp_type = command.grasp_type
        if command.finger_target is not None:
            self.target = np.clip(command.finger_target, 0.0, 1.0)
        elif command.finger_velocity is not None:
            self.target = np.clip(self.target + command.finger_velocity * dt, 0.0, 1.0)
        self.apply()

    def apply(self) -> None:
        """Write the actuator targets of the current finger target and grasp type."""
        s = self.scene
        s.virtual_fingers[:] = self.target
        s.data.ctrl[s.fingers.actuators] = s.fingers.joint_targets(self.target, s.grasp_type)


