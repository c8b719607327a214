"""The constraint paper's execution controller: a variable-impedance joint PD law
(seed 001, Sec. III-A, Eqs. 15-16) fed by task twists through the Jacobian inverse.

Per control period the desired end-effector twist ``[v; omega]`` (world frame, m/s and
rad/s) is resolved into joint velocities by the damped pseudo-inverse of the grasp
frame's Jacobian at the measured configuration, with an optional nullspace pull towards
a posture::

    qdot_d = J^+ [v; omega] + (I - J^+ J) k_post (q_post - q),

and at every physics step the joint target integrates it, ``q_d <- q_d + qdot_d h``
(clipped to the joint limits minus a margin; a target at a limit stops its velocity).
The commanded torque is Eq. (15a) plus the gravity/Coriolis compensation the Franka
adds internally (MuJoCo's ``qfrc_bias``)::

    tau = (1 - gamma_h(tau_ext)) (P (q_d - q) + D (qdot_d - qdot)) + bias,
    gamma_h = 0.5 (1 + tanh(max_i |tau_ext,i| / (beta gamma_min) - delta)),   Eq. (15b)

with P and D of Eq. (16), clipped to the motors' torque limits. ``tau_ext`` is the
external joint torque a torque-sensing arm estimates: here the generalised constraint
forces on the arm's dofs (contacts of arm, hand and held tool, joint limits) plus the
generalised force of forces applied to the arm (a push), low-pass filtered with time
constant ``tau_ext_filter`` (s). A large external torque makes ``gamma_h -> 1``: the PD
part fades and the arm, still gravity-compensated, yields; when the torque goes away the
PD part returns and pulls the arm back to its target.
"""

from __future__ import annotations

import mujoco
import numpy as np

from ..errors import ParameterError
from .kinematics import dls_pinv
from .scene import Scene

#: Joint stiffness P (N m/rad), Eq. (16a).
PAPER_STIFFNESS = (1500.0, 1500.0, 1500.0, 1500.0, 170.0, 100.0, 50.0)
#: Joint damping D (N m s/rad), Eq. (16b).
PAPER_DAMPING = (60.0, 60.0, 60.0, 60.0, 25.0, 20.0, 10.0)


def compliance_gain(tau_ext: np.ndarray, beta: float, gamma_min: float,
                    delta: float) -> float:
    """gamma_h of Eq. (15b): ``0.5 (1 + tanh(max|tau_ext| / (beta gamma_min) - delta))``.

    Parameters
    ----------
    tau_ext : ndarray (7,)
        External joint torques (N m).
    beta : float
        Scale (dimensionless) of the minimum external input.
    gamma_min : float
        Minimum external input for adaptation (N m).
    delta : float
        Offset (dimensionless) trading tracking accuracy against compliance: gamma_h is
        ``0.5 (1 - tanh delta)`` without external torque and 0.5 at
        ``max|tau_ext| = beta gamma_min delta``.

    Returns
    -------
    float in (0, 1)
    """
    return 0.5 * (1.0 + np.tanh(float(np.max(np.abs(tau_ext))) / (beta * gamma_min) - delta))


class VariableImpedanceController:
    """Twist -> Jacobian inverse -> integrated joint targets -> Eq. (15) torques.

    Parameters
    ----------
    scene : Scene
    stiffness, damping : sequence of 7 floats
        P (N m/rad) and D (N m s/rad) of Eq. (16) (default the paper's).
    beta, gamma_min, delta : float
        Parameters of Eq. (15b) (the paper does not give them; gamma_min in N m).
    dls_damping : float
        Damping of the Jacobian's pseudo-inverse (m); small: it only matters near
        singularities.
    posture_gain : float
        Nullspace pull towards ``posture`` (1/s); 0 gives the plain Jacobian inverse.
    max_joint_speed : float
        Clip of |qdot_d| per joint (rad/s) (the Franka's joint speed limits are
        2.2-2.6 rad/s).
    limit_margin : float
        Distance (rad) the joint target keeps from the joint limits.
    tau_ext_filter : float
        Time constant (s) of the first-order low-pass on the external torque estimate.

    Attributes
    ----------
    q_d, qdot_d : ndarray (7,)
        Joint target (rad) and its velocity (rad/s).
    tau_ext : ndarray (7,)
        Filtered external torque estimate (N m).
    gamma : float
        Current gamma_h.
    tau : ndarray (7,)
        Last commanded torque (N m), after clipping.
    """

    def __init__(self, scene: Scene, stiffness=PAPER_STIFFNESS, damping=PAPER_DAMPING, *,
                 beta: float = 1.0, gamma_min: float = 5.0, delta: float = 3.0,
                 dls_damping: float = 0.01, posture_gain: float = 0.5,
                 max_joint_speed: float = 2.0, limit_margin: float = 0.02,
                 tau_ext_filter: float = 0.01) -> None:
        n = len(scene.arm_dof)
        self.P = np.asarray(stiffness, float)
        self.D = np.asarray(damping, float)
        if self.P.shape != (n,) or self.D.shape != (n,):
            raise ParameterError(f"stiffness and damping must have {n} entries, got "
                                 f"{self.P.shape} and {self.D.shape}")
        if np.any(self.P < 0) or np.any(self.D < 0):
            raise ParameterError("stiffness and damping must be >= 0")
        for key, value in {"beta": beta, "gamma_min": gamma_min, "dls_damping": dls_damping,
                           "max_joint_speed": max_joint_speed,
                           "tau_ext_filter": tau_ext_filter}.items():
            if not value > 0:
                raise ParameterError(f"{key}={value!r} must be > 0")
        if posture_gain < 0 or limit_margin < 0:
            raise ParameterError("posture_gain and limit_margin must be >= 0")
        self.scene = scene
        self.beta, self.gamma_min, self.delta = float(beta), float(gamma_min), float(delta)
        self.dls_damping, self.posture_gain = dls_damping, posture_gain
        self.max_joint_speed, self.tau_ext_filter = max_joint_speed, tau_ext_filter
        self.lo = scene.lower + limit_margin
        self.hi = scene.upper - limit_margin
        m = scene.model
        self._jacp = np.zeros((3, m.nv))
        self._jacr = np.zeros((3, m.nv))
        self._eye = np.eye(n)
        self.reset()

    def reset(self, posture: np.ndarray | None = None) -> None:
        """Hold the current configuration (zero twist, no external torque); the
        nullspace posture is ``posture`` (7,) (default: the current configuration)."""
        s = self.scene
        q = s.data.qpos[s.arm_qpos]
        self.q_d = np.clip(q, self.lo, self.hi)
        self.qdot_d = np.zeros(len(s.arm_dof))
        self.posture = q.copy() if posture is None else np.asarray(posture, float).copy()
        self.tau_ext = np.zeros(len(s.arm_dof))
        self.gamma = compliance_gain(self.tau_ext, self.beta, self.gamma_min, self.delta)
        self.tau = np.zeros(len(s.arm_dof))

    def jacobian(self) -> np.ndarray:
        """Grasp-frame Jacobian (6, 7) at the current data (linear rows first)."""
        s = self.scene
        mujoco.mj_jacSite(s.model, s.data, self._jacp, self._jacr, s.ee_site)
        return np.vstack([self._jacp[:, s.arm_dof], self._jacr[:, s.arm_dof]])

    def set_twist(self, linear: np.ndarray, angular: np.ndarray) -> None:
        """Take a desired twist (world frame, m/s and rad/s); call with current
        kinematics (after ``mj_step1`` or ``mj_forward``)."""
        s = self.scene
        J = self.jacobian()
        Jp = dls_pinv(J, self.dls_damping)
        q = s.data.qpos[s.arm_qpos]
        twist = np.concatenate([linear, angular])
        qdot = Jp @ twist + (self._eye - Jp @ J) @ (self.posture_gain * (self.posture - q))
        self.qdot_d = np.clip(qdot, -self.max_joint_speed, self.max_joint_speed)

    def apply(self, h: float, tau_applied: np.ndarray | None = None) -> None:
        """Advance the joint target by ``h`` (s) and write Eq. (15) torques.

        ``tau_applied`` (7,) is the generalised force (N m) of external forces applied
        to the arm this step (a push), added to the constraint forces in ``tau_ext``.
        """
        s, d = self.scene, self.scene.data
        raw = d.qfrc_constraint[s.arm_dof].copy()
        if tau_applied is not None:
            raw += tau_applied
        a = min(1.0, h / self.tau_ext_filter)
        self.tau_ext += a * (raw - self.tau_ext)
        self.gamma = compliance_gain(self.tau_ext, self.beta, self.gamma_min, self.delta)
        self.q_d = np.minimum(np.maximum(self.q_d + self.qdot_d * h, self.lo), self.hi)
        qdot_d = np.where((self.q_d <= self.lo) | (self.q_d >= self.hi), 0.0, self.qdot_d)
        q, qdot = d.qpos[s.arm_qpos], d.qvel[s.arm_dof]
        pd = self.P * (self.q_d - q) + self.D * (qdot_d - qdot)
        tau = (1.0 - self.gamma) * pd + d.qfrc_bias[s.arm_dof]
        self.tau = np.minimum(np.maximum(tau, -s.torque_limit), s.torque_limit)
        d.ctrl[s.arm_act] = self.tau


__all__ = ["PAPER_DAMPING", "PAPER_STIFFNESS", "VariableImpedanceController",
           "compliance_gain"]
