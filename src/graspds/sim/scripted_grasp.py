"""A scripted reach-and-grasp of a sphere: the reference "good policy" of the grasp tests.

Four phases, each a linear attractor on the grasp-frame position with the speed clipped,
while the orientation is servoed, ``omega = k_R log(R* R^T)``:

``approach``
    to the pre-grasp point ``p_pre = p_g + a`` (default ``a``: 8 cm back along the
    palm normal, i.e. above the ball for a top grasp), fingers open; a hand that is
    below that level and off to the side (after a target switch) first backs out
    along ``a``;
``descend``
    straight to the grasp point ``p_g`` at most ``descend_speed``; ends within
    ``tolerance`` of it or when the hand stalls (the palm rests on the ball);
``close``
    the hand presses ``press`` m further along the palm normal while the finger target
    ramps from open to ``closed`` at ``close_rate`` 1/s (the fingers stop on the ball
    and squeeze it with their actuators' force limit); ends when the ramp is done and
    the fingers have come to rest (or 0.5 s later);
``hold``
    everything held.

``p_g`` and the orientation come from :func:`graspds.sim.grasp_pose.sphere_top_grasp`
(or a fixed ``orientation``) and are recomputed from the target's current position
until the fingers start closing, so a moved, falling or swapped target is followed: a
target that leaves the descent line by more than ``2 tolerance`` + 1 cm, or a new target
name, sends the hand back to ``approach``.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..errors import ParameterError
from ..geometry import quat_to_matrix, world_rotation_error
from .control import clip_norm
from .grasp_pose import sphere_hold_point, sphere_top_grasp
from .robots import FINGER_DIM, HANDS, HandSpec
from .state import Command, RobotState

PHASES = ("approach", "descend", "close", "hold")
APPROACH_DISTANCE = 0.08  # m of the pre-grasp point back along the palm normal
REPLAN_DISTANCE = 0.02  # m an object moves before the planner is asked again
_STALL_SPEED = 0.01  # m/s below which the descending hand counts as stalled ...
_STALL_TIME = 0.2  # s ... for this long
_MAX_ANGULAR_SPEED = 1.5  # rad/s
_CLEAR_LATERAL = 0.03  # m off the approach axis beyond which the hand first backs out ...
_CLEAR_LEVEL = 0.02  # m ... if it is this far below the pre-grasp level
_SETTLED_FINGER_SPEED = 0.05  # 1/s: fingers at rest on the object ...
_SETTLE_TIMEOUT = 0.5  # s ... or this long after the closing ramp ended


class ReachGraspPolicy:
    """Scripted reach-and-grasp of the state's target sphere (see the module docstring).

    Parameters
    ----------
    orientation : ndarray (4,), optional
        Fixed grasp-frame orientation (w, x, y, z, world); ``None`` (default): the top
        grasp of :func:`~graspds.sim.grasp_pose.sphere_top_grasp` for the target.
    approach : ndarray (3,), optional
        Offset (m, world) of the pre-grasp point from the grasp point (default
        ``APPROACH_DISTANCE`` back along the palm normal).
    grasp_offset : ndarray (3,)
        Offset (m, world) added to the grasp point.
    gain : float
        Attractor gain (1/s).
    max_speed : float
        Speed clip of the approach (m/s).
    closed : ndarray (6,), optional
        Finger state the closing ramps to (default all ones: the actuators' force limits
        set the grip).
    close_rate : float
        Finger ramp rate (1/s).
    tolerance : float
        Distance (m) at which a phase's point counts as reached.
    rotation_gain : float
        Orientation servo gain (1/s).
    radius : float or mapping of str to float
        Radius (m) of the target sphere, or radii by object name.
    hand : str or HandSpec
        The hand (for its ``palm_point``).
    base_position : array-like (3,)
        The arm base's position (m), for the grasp heading.
    yaw_offset : float, optional
        Heading of the grasp frame's x axis relative to the base-to-target direction
        (rad); ``None``: chosen by ``planner``, or the hand's ``top_grasp_yaw`` without
        one. A symmetric hand (``HandSpec.grasp_symmetry``) takes the equivalent heading
        nearest the one it had at the first step.
    planner : TopGraspPlanner, optional
        Picks a heading whose arm configuration clears the other objects
        (:class:`~graspds.sim.grasp_planner.TopGraspPlanner`); asked again when the
        target changes or an object has moved by more than ``REPLAN_DISTANCE``.
    descend_speed : float
        Speed clip of the descent (m/s).
    press : float
        How far (m) beyond the grasp point the hand pushes while closing.
    orientation_tolerance : float
        Orientation error (rad) below which the approach counts as done.

    Attributes
    ----------
    phase : str
        One of :data:`PHASES`.
    """

    def __init__(self, orientation=None, approach=None, grasp_offset=(0.0, 0.0, 0.0),
                 gain: float = 4.0, max_speed: float = 0.3, closed=None,
                 close_rate: float = 0.8, tolerance: float = 0.006,
                 rotation_gain: float = 3.0, *, radius: float | Mapping[str, float] = 0.035,
                 hand: str | HandSpec = "inspire", base_position=(0.0, 0.0, 0.0),
                 yaw_offset: float | None = None, planner=None, descend_speed: float = 0.15,
                 press: float = 0.005, orientation_tolerance: float = 0.05) -> None:
        if isinstance(hand, str):
            if hand not in HANDS:
                raise ParameterError(f"hand={hand!r} is unknown; choose one of {sorted(HANDS)}")
            hand = HANDS[hand]
        for key, value in (("gain", gain), ("max_speed", max_speed), ("close_rate", close_rate),
                           ("tolerance", tolerance), ("descend_speed", descend_speed)):
            if value <= 0:
                raise ParameterError(f"ReachGraspPolicy: {key}={value} must be > 0")
        self.orientation = None if orientation is None else np.asarray(orientation, float)
        self.approach = None if approach is None else np.asarray(approach, float)
        self.grasp_offset = np.asarray(grasp_offset, float)
        self.gain, self.max_speed = gain, max_speed
        self.closed = np.ones(FINGER_DIM) if closed is None else np.asarray(closed, float)
        self.close_rate, self.tolerance, self.rotation_gain = close_rate, tolerance, rotation_gain
        self.radius = radius
        self.hand = hand
        self.base_position = np.asarray(base_position, float)
        self.yaw_offset, self.descend_speed, self.press = yaw_offset, descend_speed, press
        self.planner = planner
        self._yaw_offset: float | None = None
        self._planned: dict[str, np.ndarray] = {}
        self._reference_heading: float | None = None
        self.orientation_tolerance = orientation_tolerance
        self.phase = "approach"
        self._target: str | None = None
        self._phase_start = 0.0
        self._slow_since: float | None = None
        self._grasp = np.zeros(3)
        self._quat = np.array([1.0, 0.0, 0.0, 0.0])

    @classmethod
    def for_scene(cls, scene, **kwargs) -> ReachGraspPolicy:
        """A policy for ``scene``: the radii of its spheres, its hand, its arm's base
        position and, if it has several free objects, a
        :class:`~graspds.sim.grasp_planner.TopGraspPlanner`; ``kwargs`` go to the
        constructor."""
        from .grasp_planner import TopGraspPlanner
        from .objects import Sphere

        radii = {n: o.radius for n, o in scene.objects.items() if isinstance(o, Sphere)}
        base = scene.data.xpos[scene.model.body("base").id].copy()
        kwargs.setdefault("radius", radii)
        if len(scene.free_objects) > 1:
            kwargs.setdefault("planner", TopGraspPlanner(scene))
        kwargs.setdefault("hand", scene.hand)
        kwargs.setdefault("base_position", base)
        return cls(**kwargs)

    def target_radius(self, name: str) -> float:
        """Radius (m) assumed for object ``name``."""
        if isinstance(self.radius, Mapping):
            if name not in self.radius:
                raise ParameterError(f"ReachGraspPolicy: no radius for target {name!r}; "
                                     f"radii are given for {sorted(self.radius)}")
            return float(self.radius[name])
        return float(self.radius)

    def grasp_pose(self, state: RobotState) -> tuple[np.ndarray, np.ndarray]:
        """Grasp-frame position (3,) m and orientation (4,) for the current target."""
        centre = state.target_state.position
        r = self.target_radius(state.target)
        if self.orientation is None:
            if self._reference_heading is None:
                x_axis = quat_to_matrix(state.ee_quat)[:, 0]
                self._reference_heading = float(np.arctan2(x_axis[1], x_axis[0]))
            offset = self.yaw_offset
            if offset is None:
                offset = self._planned_offset(state, centre, r)
            p, quat = sphere_top_grasp(self.hand, centre, r, self.base_position, offset,
                                       self._reference_heading)
        else:
            quat = self.orientation
            p = centre - quat_to_matrix(quat) @ sphere_hold_point(self.hand, r)
        return p + self.grasp_offset, quat

    def _planned_offset(self, state: RobotState, centre: np.ndarray, radius: float) -> float:
        """The planner's heading offset, asked again only when needed."""
        if self.planner is None:
            return float(self.hand.top_grasp_yaw)
        free = self.planner.scene.free_objects
        now = {n: state.objects[n].position for n in free if n in state.objects}
        moved = (self._yaw_offset is None or self._planned.get("__target__") != state.target
                 or any(np.linalg.norm(now[n] - self._planned[n]) > REPLAN_DISTANCE
                        for n in now if n in self._planned))
        if moved:
            poses = {n: (state.objects[n].position, state.objects[n].quat) for n in now}
            self._yaw_offset = self.planner.yaw_offset(
                state.target, centre, radius, poses, previous=self._yaw_offset,
                reference_heading=self._reference_heading)
            self._planned = {n: p.copy() for n, p in now.items()}
            self._planned["__target__"] = state.target
        return self._yaw_offset

    def _enter(self, phase: str, time: float) -> None:
        self.phase, self._phase_start, self._slow_since = phase, time, None

    def _stalled(self, state: RobotState) -> bool:
        if float(np.linalg.norm(state.ee_linear_velocity)) > _STALL_SPEED:
            self._slow_since = None
            return False
        if self._slow_since is None:
            self._slow_since = state.time
        return (state.time - self._phase_start > _STALL_TIME
                and state.time - self._slow_since > _STALL_TIME)

    def _approach_goal(self, x: np.ndarray, approach: np.ndarray) -> np.ndarray:
        """The pre-grasp point, or, while the hand is off to the side and below the
        pre-grasp level (measured along the approach axis), the point straight above it
        at that level: the hand backs out before it travels."""
        pre = self._grasp + approach
        axis = approach / np.linalg.norm(approach)
        rel = x - self._grasp
        level = float(rel @ axis)
        lateral = float(np.linalg.norm(rel - level * axis))
        if lateral > _CLEAR_LATERAL and level < float(np.linalg.norm(approach)) - _CLEAR_LEVEL:
            return x + (float(np.linalg.norm(approach)) - level) * axis
        return pre

    def step(self, state: RobotState, dt: float) -> Command:
        """Next command (see the module docstring for the phases)."""
        if state.target != self._target:
            self._target = state.target
            if self.phase in ("approach", "descend"):
                self._enter("approach", state.time)
        if self.phase in ("approach", "descend"):
            self._grasp, self._quat = self.grasp_pose(state)
        normal = quat_to_matrix(self._quat)[:, 2]
        approach = -APPROACH_DISTANCE * normal if self.approach is None else self.approach
        x = state.ee_position
        rot_error = world_rotation_error(self._quat, state.ee_quat)
        if self.phase == "approach":
            goal, speed = self._approach_goal(x, approach), self.max_speed
            if (np.linalg.norm(self._grasp + approach - x) < self.tolerance
                    and np.linalg.norm(rot_error) < self.orientation_tolerance):
                self._enter("descend", state.time)
        elif self.phase == "descend":
            goal, speed = self._grasp, self.descend_speed
            off_line = self._grasp - x - normal * float(normal @ (self._grasp - x))
            if np.linalg.norm(off_line) > 2 * self.tolerance + 0.01:
                self._enter("approach", state.time)
            elif np.linalg.norm(goal - x) < self.tolerance or self._stalled(state):
                self._enter("close", state.time)
        if self.phase == "close":
            goal, speed = self._grasp + self.press * normal, self.descend_speed
            elapsed = state.time - self._phase_start
            fingers = min(1.0, self.close_rate * elapsed) * self.closed
            settled = float(np.max(np.abs(state.finger_velocity))) < _SETTLED_FINGER_SPEED
            ramp_time = 1.0 / self.close_rate
            if elapsed >= ramp_time and (settled or elapsed >= ramp_time + _SETTLE_TIMEOUT):
                self._enter("hold", state.time)
        elif self.phase == "hold":
            goal, speed = self._grasp + self.press * normal, self.descend_speed
            fingers = self.closed
        else:
            fingers = np.zeros(FINGER_DIM)
        return Command(linear_velocity=clip_norm(self.gain * (goal - x), speed),
                       angular_velocity=clip_norm(self.rotation_gain * rot_error,
                                                  _MAX_ANGULAR_SPEED),
                       finger_target=fingers)
