"""Ready-made policies: a DS adapter, a hold policy and a scripted reach-and-grasp.

:class:`DSPolicy` lets any graspds dynamical system (``step(x, dt) -> xdot``, ``dim``,
``attractor``) drive the hand: a 3-D position DS is expressed in a frame attached to the
target object (thesis Ch. 2: "the hand motion is expressed in a coordinate frame
attached to the object to be grasped"), its velocity is rotated back to the world, and
the orientation and fingers are servoed alongside.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from .kinematics import orientation_error
from .robots import FINGER_DIM, _quat_from_axes
from .state import Command, RobotState


def _quat_to_mat(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def _saturate(v: np.ndarray, limit: float) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v * (limit / n) if n > limit else v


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
        return _quat_to_mat(obj.quat).T @ offset if self.rotate_with_object else offset

    def step(self, state: RobotState, dt: float) -> Command:
        obj = state.objects[self.target or state.target]
        x = self.relative_position(state)
        xdot = np.asarray(self.ds.step(x, dt), float)
        if self.rotate_with_object:
            R = _quat_to_mat(obj.quat)
            v = R @ xdot
        else:
            v = xdot
        omega = np.zeros(3)
        if self.orientation is not None:
            goal = self.orientation
            if self.rotate_with_object:
                goal = _quat_mul(obj.quat, goal)
            omega = self.rotation_gain * orientation_error(goal, state.ee_quat)
        fv = None if self.finger_ds is None else np.asarray(self.finger_ds.step(state.fingers, dt))
        return Command(linear_velocity=_saturate(v, self.max_speed), angular_velocity=omega,
                       finger_velocity=fv, finger_target=self.finger_target)


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                     w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def overhand_grasp(pitch: float = np.pi / 4) -> np.ndarray:
    """Grasp-frame orientation (w, x, y, z) of an overhand grasp: fingers pointing along
    +x (away from the robot) tilted down by ``pitch`` rad, palm facing the object below."""
    x = np.array([np.cos(pitch), 0.0, -np.sin(pitch)])
    z = np.array([-np.sin(pitch), 0.0, -np.cos(pitch)])
    return np.array(_quat_from_axes(tuple(x), tuple(z)))


OVERHAND = overhand_grasp()


class ReachGraspPolicy:
    """Scripted reach-and-grasp of the target object: linear attractor dynamics to a
    pre-grasp point above the object, then down to the grasp point, then the fingers
    close; the orientation is servoed to ``orientation`` throughout.

    Parameters
    ----------
    orientation : ndarray (4,)
        Grasp-frame orientation (world frame) at the grasp.
    approach : ndarray (3,)
        Offset (m) of the pre-grasp point from the grasp point (default: 10 cm back
        along the palm normal).
    grasp_offset : ndarray (3,)
        Offset (m) of the grasp point from the object's centre.
    gain : float
        Attractor gain (1/s); speeds are clipped to ``max_speed`` m/s.
    closed : ndarray (6,)
        Finger state of the grasp.
    close_rate : float
        Finger closing speed (1/s).
    tolerance : float
        Distance (m) at which a phase's point counts as reached.
    """

    def __init__(self, orientation=OVERHAND, approach=None, grasp_offset=(0, 0, 0),
                 gain: float = 3.0, max_speed: float = 0.25, closed=None,
                 close_rate: float = 0.5, tolerance: float = 0.006, rotation_gain: float = 3.0):
        self.orientation = np.asarray(orientation, float)
        if approach is None:  # 10 cm back along the palm normal (grasp-frame z)
            approach = -0.1 * _quat_to_mat(self.orientation)[:, 2]
        self.approach = np.asarray(approach, float)
        self.grasp_offset = np.asarray(grasp_offset, float)
        self.gain, self.max_speed = gain, max_speed
        self.closed = np.full(FINGER_DIM, 0.7) if closed is None else np.asarray(closed, float)
        self.close_rate, self.tolerance, self.rotation_gain = close_rate, tolerance, rotation_gain
        self.phase = "approach"
        self._hold: np.ndarray | None = None

    def step(self, state: RobotState, dt: float) -> Command:
        grasp = state.target_state.position + self.grasp_offset
        goal = grasp + self.approach if self.phase == "approach" else grasp
        if self.phase == "close":
            goal = self._hold  # the hand stays put while the fingers close
        error = goal - state.ee_position
        if self.phase == "approach" and np.linalg.norm(error) < self.tolerance:
            self.phase = "descend"
        elif self.phase == "descend" and np.linalg.norm(error) < self.tolerance:
            self.phase, self._hold = "close", goal.copy()
        omega = self.rotation_gain * orientation_error(self.orientation, state.ee_quat)
        if self.phase == "close":
            return Command(linear_velocity=_saturate(self.gain * error, self.max_speed),
                           angular_velocity=omega,
                           finger_velocity=np.where(state.fingers < self.closed,
                                                    self.close_rate, 0.0))
        return Command(linear_velocity=_saturate(self.gain * error, self.max_speed),
                       angular_velocity=omega, finger_target=np.zeros(FINGER_DIM))
