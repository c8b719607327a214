"""Catching a thrown object with a position DS learned in its frame (thesis Sec. 3.5.4,
Fig. 3.12).

:class:`ObjectFrameCatchPolicy` drives the hand's hold point (the point of the grasp
frame where a held object's grasp point sits, ``x = p_ee + R_ee h``) with a DS ``f``
learned in the object frame (e.g. a :class:`graspds.multi.MultiAttractorDS` whose
attractors are the object's grasp points), through
:func:`graspds.multi.world_velocity`::

    xdot = R f(R^T (x - p)) + v_o,

where ``(p, R, v_o)`` is the *attractor frame*:

``"predicted"``
    until ``t_c - follow_lead`` (``t_c`` the planned catch time), the object's predicted
    pose at ``t_c`` (:func:`graspds.sim.flight.plan_interception`), at rest
    (``v_o = 0``): the hand goes to where the object will be; from then on its current
    pose and velocity, so the hand moves with the arriving object (the feed-forward
    ``v_o``) while the DS closes the gap;
``"current"``
    always the current pose and velocity (the thesis' choice: the attractors move with
    the object);
``"matched"``
    velocity matching at the catch (Kim, Shukla, Billard 2014; thesis Sec. 2.4): a
    moving attractor frame ``(p*(t), R*(t))`` that follows the object's predicted flight
    into the catch and then brakes, used in the moving-target DS form
    ``xdot = R* f(R*^T (x - p*(t))) + pdot*(t)``. With ``s = t - t_c``, ``(c, R_c, v_c,
    omega_c)`` the predicted catch state and ``g`` gravity:

    * ``-match_time <= s <= 0``: the predicted flight backward from the catch,
      ``p* = c + v_c s + g s^2 / 2``, ``pdot* = v_c + g s``, ``R* = exp(omega_c s) R_c``
      (the catch's angular velocity held constant over ``match_time``), so a hand that
      has reached the grasp point arrives at the catch moving with the object;
    * ``s < -match_time``: at rest at the ``s = -match_time`` pose (where the object will
      be ``match_time`` before the catch);
    * ``s > 0``: braking along ``v_c`` at the constant deceleration
      ``a = |v_c|^2 / (2 brake_distance)``, which stops it ``brake_distance`` m past
      ``c``; ``R* = R_c``; at rest after the stop.

    The feed-forward ``pdot*`` is part of the commanded velocity and so is bounded by the
    joint-speed scaling below like the rest: an object faster than the arm arrives at
    (at least) the speed difference. ``R*`` adds no ``omega x`` term (as in the other
    frames).

The commanded speed is scaled down, direction kept, to the fastest the arm can move the
hand along it within its joint-speed limits (:func:`graspds.sim.flight.max_hand_speed`
at the current configuration). The grasp frame is servoed to the grasp orientation
``R*`` the caller derives from the predicted catch pose (``grasp_orientation(catch)``,
fixed for the whole catch), ``omega = k_R log(R* R_ee^T)`` clipped to
``max_angular_speed`` (the grasp frame's origin gets ``xdot - omega x R_ee h``), and the
fingers are commanded closed from ``t_c - close_lead`` on (a lead lets slow fingers
start before the object arrives).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..geometry import exp_so3, matrix_to_quat, quat_to_matrix, world_rotation_error
from ..multi import world_velocity
from .control import clip_norm
from .flight import GRAVITY, FlightState, max_hand_speed
from .kinematics import Kinematics
from .state import Command, RobotState

FRAMES = ("predicted", "current", "matched")


class ObjectFrameCatchPolicy:
    """Catch ``target`` with an object-frame DS (see the module docstring).

    Parameters
    ----------
    field : DynamicalSystem-like
        3-D DS with ``velocity(x)`` over object-frame hold-point positions (m).
    target : str
        The thrown object.
    catch : FlightState
        The object's predicted state at the catch.
    catch_time : float
        Simulation time of the catch, s.
    hold_point : array-like (3,)
        Grasp-frame point (m) that must meet a grasp point.
    grasp_orientation : callable
        ``grasp_orientation(catch) -> R*`` (3, 3): the world grasp orientation for the
        object's predicted catch state.
    kinematics : Kinematics
        The arm's kinematics (the speed bound's Jacobian).
    joint_speed_limit : array-like (7,)
        rad/s.
    closed : array-like (6,)
        Finger target of the closed hand.
    close_lead : float
        How long (s) before ``catch_time`` the fingers start closing.
    frame : {"predicted", "current", "matched"}
    follow_lead : float
        How long (s) before ``catch_time`` a ``"predicted"`` frame turns to the current pose.
    match_time : float
        s before ``catch_time`` a ``"matched"`` frame starts moving along the flight.
    brake_distance : float
        m past the catch point a ``"matched"`` frame stops in.
    gravity : array-like (3,) or float
        m/s^2, the ``"matched"`` frame's flight (a float ``g`` means ``(0, 0, -g)``).
    rotation_gain : float
        k_R, 1/s.
    max_angular_speed : float
        rad/s.

    Attributes
    ----------
    regions : list of int
        The region (``field.region``, the active attractor) of the hold point at every
        step, for fields that have regions.
    """

    def __init__(self, field, target: str, catch: FlightState, catch_time: float, hold_point,
                 grasp_orientation, kinematics: Kinematics, joint_speed_limit, closed, close_lead: float,
                 frame: str = "predicted", follow_lead: float = 0.0, rotation_gain: float = 8.0,
                 max_angular_speed: float = 3.0, match_time: float = 0.1, brake_distance: float = 0.1,
                 gravity=GRAVITY) -> None:
        if frame not in FRAMES:
            raise ParameterError(f"frame={frame!r} is unknown; choose one of {FRAMES}")
        if close_lead < 0 or follow_lead < 0 or match_time < 0 or rotation_gain <= 0 or max_angular_speed <= 0:
            raise ParameterError("close_lead, follow_lead and match_time must be >= 0, rotation_gain and "
                                 "max_angular_speed > 0")
        if brake_distance <= 0:
            raise ParameterError(f"brake_distance={brake_distance} must be > 0 m")
        g = np.array([0.0, 0.0, -float(gravity)]) if np.ndim(gravity) == 0 else np.asarray(gravity, float)
        if g.shape != (3,):
            raise ParameterError(f"gravity must be a float or a (3,) vector (m/s^2), got {gravity!r}")
        self.field, self.target, self.catch, self.catch_time = field, target, catch, float(catch_time)
        self.hold_point = np.asarray(hold_point, float)
        self.grasp_quat = matrix_to_quat(np.asarray(grasp_orientation(catch), float))
        self.kinematics = kinematics
        self.limit = np.asarray(joint_speed_limit, float)
        self.closed = np.asarray(closed, float)
        self.close_lead, self.frame, self.follow_lead = float(close_lead), frame, float(follow_lead)
        self.rotation_gain, self.max_angular_speed = rotation_gain, max_angular_speed
        self.match_time, self.brake_distance, self.gravity = float(match_time), float(brake_distance), g
        self._catch_R = quat_to_matrix(catch.quat)
        self.regions: list[int] = []

    def attractor_frame(self, state: RobotState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Centre (3,) m, rotation (3, 3) and velocity (3,) m/s of the attractor frame now."""
        if self.frame == "matched":
            return self._matched_frame(state.time - self.catch_time)
        if self.frame == "predicted" and state.time < self.catch_time - self.follow_lead:
            return self.catch.position, self._catch_R, np.zeros(3)
        o = state.objects[self.target]
        return o.position, quat_to_matrix(o.quat), o.linear_velocity

    def _matched_frame(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The ``"matched"`` frame (module docstring) ``s`` s after the catch time."""
        c, v_c = self.catch.position, self.catch.linear_velocity
        if s <= 0.0:
            tau = max(s, -self.match_time)
            p = c + v_c * tau + 0.5 * self.gravity * tau * tau
            R = exp_so3(self.catch.angular_velocity * tau) @ self._catch_R
            return p, R, (v_c + self.gravity * tau if s >= -self.match_time else np.zeros(3))
        speed = float(np.linalg.norm(v_c))
        if speed == 0.0:
            return c.copy(), self._catch_R, np.zeros(3)
        a = speed * speed / (2.0 * self.brake_distance)
        tau = min(s, speed / a)
        u = v_c / speed
        return c + u * (speed * tau - 0.5 * a * tau * tau), self._catch_R, u * (speed - a * tau)

    def step(self, state: RobotState, dt: float) -> Command:
        p, R, v_o = self.attractor_frame(state)
        R_ee = quat_to_matrix(state.ee_quat)
        x = state.ee_position + R_ee @ self.hold_point
        x_o = (x - p) @ R
        if hasattr(self.field, "region"):
            self.regions.append(int(self.field.region(x_o)))
        v = world_velocity(self.field, x, p, R, v_o)
        J = self.kinematics.jacobian(state.q)[:3]
        v = clip_norm(v, max_hand_speed(J, v, self.limit))
        omega = clip_norm(self.rotation_gain * world_rotation_error(self.grasp_quat, state.ee_quat),
                          self.max_angular_speed)
        v_ee = v - np.cross(omega, R_ee @ self.hold_point)  # the grasp frame's origin
        closing = state.time >= self.catch_time - self.close_lead
        return Command(linear_velocity=v_ee, angular_velocity=omega,
                       finger_target=self.closed if closing else np.zeros_like(self.closed))
