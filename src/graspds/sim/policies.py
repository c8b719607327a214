"""Ready-made policies: a DS adapter, a hold policy and the scripted reach-and-grasp
(:class:`~graspds.sim.scripted_grasp.ReachGraspPolicy`, re-exported here).

:class:`DSPolicy` lets any graspds dynamical system (``step(x, dt) -> xdot``, ``dim``,
``attractor``) drive the hand: a 3-D position DS is expressed in a frame attached to the
target object (thesis Ch. 2: "the hand motion is expressed in a coordinate frame
attached to the object to be grasped"), its velocity is rotated back to the world, and
the orientation and fingers are servoed alongside.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..geometry import quat_from_axes, quat_multiply, quat_to_matrix, world_rotation_error
from .control import clip_norm
from .scripted_grasp import ReachGraspPolicy
from .robots import FINGER_DIM
from .state import Command, RobotState


def _check_ds(ds, dim: int, what: str) -> None:
    for attr in ("step", "dim", "attractor"):
        if not hasattr(ds, attr):
            raise ParameterError(f"{what} must have step(x, dt), dim and attractor; "
                                 f"{type(ds).__name__} has no {attr!r}")
    if ds.dim != dim:
        raise ParameterError(f"{what}.dim = {ds.dim}, expected {dim}")


class HoldPolicy:
    """The trivial policy: zero twist, fingers held."""

    def step(self, state: RobotState, dt: float) -> Command:
        return Command()


class DSPolicy:
    """Drive the grasp frame with a position DS expressed in a target-object frame.

    Parameters
    ----------
    ds : DynamicalSystem-like
        ``dim == 3``; ``ds.step(x, dt)`` is the desired velocity (m/s) at the relative
        position ``x = R_o^T (p_ee - p_o)`` (m), with ``p_o, R_o`` the frame of the target
        object (``R_o = I`` unless ``rotate_with_object``).
    target : str, optional
        Object whose frame the DS lives in; default: the state's current target (so a
        :class:`~graspds.sim.perturbations.SwapTarget` redirects the hand).
    orientation : ndarray (4,), optional
        Grasp-frame orientation (w, x, y, z) to servo to (world frame, or object frame
        with ``rotate_with_object``); ``None`` commands no rotation.
    rotation_gain : float
        Proportional gain of the orientation servo (1/s).
    finger_ds : DynamicalSystem-like, optional
        ``dim == 6`` DS on the finger state (its attractor is the grasp posture).
    finger_target : ndarray (6,), optional
        Constant finger target instead of ``finger_ds``.
    max_speed : float
        Clip of the commanded linear speed (m/s); the DS is not altered, only the command.
    rotate_with_object : bool
        Express the DS (and ``orientation``) in the object's rotating frame.
    """

    def __init__(self, ds, target: str | None = None, orientation=None,
                 rotation_gain: float = 2.0, finger_ds=None, finger_target=None,
                 max_speed: float = 0.5, rotate_with_object: bool = False) -> None:
        _check_ds(ds, 3, "ds")
        if finger_ds is not None:
            _check_ds(finger_ds, FINGER_DIM, "finger_ds")
            if finger_target is not None:
                raise ParameterError("give finger_ds or finger_target, not both")
        self.ds, self.target = ds, target
        self.orientation = None if orientation is None else np.asarray(orientation, float)
        self.rotation_gain, self.max_speed = rotation_gain, max_speed
        self.finger_ds = finger_ds
        self.finger_target = None if finger_target is None else np.asarray(finger_target, float)
        self.rotate_with_object = rotate_with_object

    def relative_position(self, state: RobotState) -> np.ndarray:
        """The DS state: grasp-frame position in the target frame (3,), m."""
        obj = state.objects[self.target or state.target]
        offset = state.ee_position - obj.position
        return quat_to_matrix(obj.quat).T @ offset if self.rotate_with_object else offset

    def step(self, state: RobotState, dt: float) -> Command:
        obj = state.objects[self.target or state.target]
        x = self.relative_position(state)
        xdot = np.asarray(self.ds.step(x, dt), float)
        if self.rotate_with_object:
            R = quat_to_matrix(obj.quat)
            v = R @ xdot
        else:
            v = xdot
        omega = np.zeros(3)
        if self.orientation is not None:
            goal = self.orientation
            if self.rotate_with_object:
                goal = quat_multiply(obj.quat, goal)
            omega = self.rotation_gain * world_rotation_error(goal, state.ee_quat)
        fv = None if self.finger_ds is None else np.asarray(self.finger_ds.step(state.fingers, dt))
        return Command(linear_velocity=clip_norm(v, self.max_speed), angular_velocity=omega,
                       finger_velocity=fv, finger_target=self.finger_target)


def overhand_grasp(pitch: float = np.pi / 4) -> np.ndarray:
    """Grasp-frame orientation (w, x, y, z) of an overhand grasp: fingers pointing along
    +x (away from the robot) tilted down by ``pitch`` rad, the palm facing down and back
    towards the robot (``pitch = 0``: palm straight down)."""
    x = np.array([np.cos(pitch), 0.0, -np.sin(pitch)])
    z = np.array([-np.sin(pitch), 0.0, -np.cos(pitch)])
    return quat_from_axes(x, z)


OVERHAND = overhand_grasp()


__all__ = ["OVERHAND", "DSPolicy", "HoldPolicy", "ReachGraspPolicy", "overhand_grasp"]
