"""Running a coupled arm-hand model (CDS, thesis Ch. 2) on the simulated robot.

:class:`CoupledPolicy` drives the grasp frame, its orientation and the 6-D finger state
with any model that has the joint-state layout of :class:`graspds.coupled.CDS`
(``hand_slice``, ``orientation_slice``, ``finger_slice``, ``grasp_posture_``,
``grasp_quat_``, ``step(s, dt) -> sdot``): a CDS, the single-GMM baseline
(``ImplicitCouplingDS``) or a mapping key -> model (a ``CDSSet``) from which the model of
the current target or grasp type is taken at every step (thesis Sec. 2.5.3: switching
target or grasp type is a change of model, not a re-plan).

Each target object has a frame (:class:`HeadingFrame`): its centre ``c`` (m, world) and a
rotation ``R_f`` (heading about the world z axis), in which the model's grasp
orientation ``grasp_quat_`` holds; ``R_g = R_f R(grasp_quat_)`` is the world grasp
orientation and the object's centre sits at the grasp-frame point ``h`` (the hold
point: ``palm_point + r e_z`` for a sphere of radius r, see
:mod:`graspds.sim.grasp_pose`), so the grasp point is ``p_g = c - R_g h``. Per control
step the policy builds the model state (thesis Sec. 2.4.3: hand in the object frame,
finger zero at the grasp posture)::

    x = R_f^T (p_ee - p_g)                     hand position (3,), m
    o = log(R_g^T R_ee)                        orientation (3,), rad (if the model has one)
    f = phi - grasp_posture_                   fingers (6,), curl units

and turns the model's ``sdot`` into the command::

    v = R_f xdot,   omega = R_g J_l(o) odot,   phi <- clip(phi + fdot dt, 0, 1)

with ``J_l`` the left Jacobian of SO(3), so that ``d/dt log(R_g^T R_ee) = odot``
exactly. The finger zero ``grasp_posture_`` is the model's (the posture of its demos)
unless ``grasp_postures`` gives the target its own: the finger state of thesis Eq. 2.8 is
relative to the final posture, so the learned closure then ends at the object's posture,
e.g. :func:`graspds.sim.grasp_planner.sphere_grasp_posture` for a sphere's size (any
model with the layout, the CDS and the single-GMM baseline alike). ``phi`` is the
policy's own finger reference (the commanded finger target,
started at the measured finger state): the fingers are position controlled, as on the
iCub, so the model sees the state it commands even when the fingers are stopped by the
object they close on, and the clip is the hand's joint range (the same clip
:class:`graspds.sim.control.FingerController` applies). With ``substeps = n > 1`` the
finger reference is integrated over the control period in n explicit-Euler steps of
``dt / n`` (the hand and orientation held at their measured values): a large
``alpha`` makes the finger ODE stiff, and one Euler step per 10 ms control period
is unstable once ``|1 + alpha lambda dt| > 1`` for an eigenvalue ``lambda`` of the
finger dynamics. Linear and angular speeds are
clipped to ``max_speed``/``max_angular_speed`` (the command only; the model is not
altered).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from ..coupled.algorithm import substep_count
from ..errors import ParameterError
from ..geometry import (left_jacobian, matrix_to_quat, quat_to_matrix, relative_rotation_vector,
                        rotation_about_z)
from .control import clip_norm
from .robots import FINGER_DIM, HANDS, HandSpec
from .state import Command, RobotState

_LAYOUT = ("hand_slice", "orientation_slice", "finger_slice", "grasp_posture_",
           "grasp_quat_", "step")
SELECT_MODES = ("target", "grasp_type")


class HeadingFrame:
    """Object frames turned about the world z axis towards the arm's base.

    The frame of object ``o`` is centred at its position plus ``offsets[o]`` (m, world;
    default 0) and turned by ``psi = atan2(c_y - b_y, c_x - b_x) + yaw_offset``, the
    heading of :func:`graspds.sim.grasp_pose.sphere_top_grasp`; with the model's grasp
    orientation the top grasp ``top_grasp_quat(0)`` (fingers along x, palm down) this
    frame gives exactly that module's top grasp.

    Parameters
    ----------
    base_position : array-like (3,)
        The arm base's position, m (world).
    yaw_offset : float or mapping of str to float
        Heading offset (rad), or offsets by object name.
    offsets : mapping of str to array-like (3,), optional
        Centre offsets (m, world) by object name, e.g. from a cylinder's body origin to
        the part that is grasped.
    """

    def __init__(self, base_position=(0.0, 0.0, 0.0),
                 yaw_offset: float | Mapping[str, float] = 0.0,
                 offsets: Mapping[str, object] | None = None) -> None:
        self.base_position = np.asarray(base_position, float)
        self.yaw_offset = yaw_offset
        self.offsets = {k: np.asarray(v, float) for k, v in (offsets or {}).items()}

    def centre(self, position: np.ndarray, target: str) -> np.ndarray:
        """Frame centre (3,) m of ``target`` whose body is at ``position`` (3,)."""
        offset = self.offsets.get(target)
        return position if offset is None else position + offset

    def rotation(self, centre: np.ndarray, target: str) -> np.ndarray:
        """Frame rotation (3, 3) of ``target`` centred at ``centre``."""
        offset = self.yaw_offset
        if isinstance(offset, Mapping):
            if target not in offset:
                raise ParameterError(f"HeadingFrame: no yaw_offset for {target!r}; offsets "
                                     f"are given for {sorted(offset)}")
            offset = offset[target]
        rel = centre - self.base_position
        return rotation_about_z(float(np.arctan2(rel[1], rel[0])) + float(offset))

    def __call__(self, state: RobotState, target: str) -> tuple[np.ndarray, np.ndarray]:
        """Centre (3,) m and rotation (3, 3) of the frame of ``target`` in ``state``."""
        c = self.centre(state.objects[target].position, target)
        return c, self.rotation(c, target)


def sphere_hold_points(hand: HandSpec | str, radii: Mapping[str, float],
                       press: float = 0.0) -> dict[str, np.ndarray]:
    """Hold points (3,) m, grasp frame, of spheres by name: ``palm_point + (r - press)
    e_z``.

    ``press`` (m) puts the grasp point that far into the sphere along the approach
    axis, so that a model converging to it rests the palm on the sphere with some
    force instead of creeping towards first contact (as the scripted grasp's ``press``,
    :class:`graspds.sim.scripted_grasp.ReachGraspPolicy`).
    """
    spec = HANDS[hand] if isinstance(hand, str) else hand
    return {name: np.asarray(spec.palm_point, float) + np.array([0.0, 0.0, float(r) - press])
            for name, r in radii.items()}


def check_layout(model, what: str = "model") -> None:
    """Raise ParameterError unless ``model`` has the CDS joint-state layout with a 3-D
    hand and :data:`~graspds.sim.robots.FINGER_DIM` fingers."""
    missing = [a for a in _LAYOUT if not hasattr(model, a)]
    if missing:
        raise ParameterError(f"{what} ({type(model).__name__}) lacks {missing}; CoupledPolicy "
                             "needs the layout of graspds.coupled.CDS")
    hand, fingers = model.hand_slice, model.finger_slice
    if hand.stop - hand.start != 3:
        raise ParameterError(f"{what}: hand_slice {hand} is not 3-D")
    if fingers.stop - fingers.start != FINGER_DIM:
        raise ParameterError(f"{what}: finger_slice {fingers} holds "
                             f"{fingers.stop - fingers.start} fingers, the hand has {FINGER_DIM}")


@dataclass(frozen=True)
class CoupledTrace:
    """What a :class:`CoupledPolicy` saw at each of its n steps.

    Attributes
    ----------
    time : ndarray (n,)
        s.
    key : ndarray of object (n,)
        Model key in use (None for a single model).
    x : ndarray (n, 3)
        Hand position in the object frame, m.
    orientation : ndarray (n, 3)
        Rotation vector o, rad (nan for a model without orientation).
    fingers : ndarray (n, 6)
        Absolute finger reference ``phi`` the step started from.
    finger_state : ndarray (n, 6)
        Model finger state ``f = phi - posture``.
    posture : ndarray (n, 6)
        Final finger posture in use (the finger zero: the model's ``grasp_posture_`` or
        the target's ``grasp_postures`` entry), curl units.
    """

    time: np.ndarray
    key: np.ndarray
    x: np.ndarray
    orientation: np.ndarray
    fingers: np.ndarray
    finger_state: np.ndarray
    posture: np.ndarray


#: Default clip (m/s) of the commanded linear speed of :class:`CoupledPolicy`.
DEFAULT_MAX_SPEED = 0.5


def floor_speed(xdot: np.ndarray, distance, min_speed: float,
                min_speed_radius: float) -> np.ndarray:
    """Hand velocities ``xdot`` (..., 3) rescaled up to the speed floor
    ``min_speed * min(1, distance / min_speed_radius)`` (m/s) at ``distance`` (...,) m
    from the grasp point (see :class:`CoupledPolicy`'s ``min_speed``); faster and
    still velocities are returned as they are."""
    v = np.asarray(xdot, float)
    floor = min_speed * np.minimum(1.0, np.asarray(distance, float) / min_speed_radius)
    speed = np.linalg.norm(v, axis=-1)
    scale = np.where((speed > 0.0) & (speed < floor), floor / np.where(speed > 0.0, speed, 1.0),
                     1.0)
    return v * scale[..., None]


class CoupledPolicy:
    """Drive arm, wrist and fingers with a coupled model (see the module docstring).

    Parameters
    ----------
    model : CDS-like or mapping of key to CDS-like
        One model, or models by key (a ``CDSSet`` or a dict) chosen per step by
        ``select``.
    hold_points : mapping of str to array-like (3,)
        Per object name, the grasp-frame point (m) where its centre sits when grasped
        (:func:`sphere_hold_points`).
    frame : callable ``(state, target) -> (centre (3,), R_f (3, 3))``, optional
        Object frames (default :class:`HeadingFrame` with no offsets).
    select : {"target", "grasp_type"} or callable, optional
        Key of the model to use, for a mapping: the state's target, its grasp type, or
        ``select(state)``. Default "target".
    grasp_types : mapping of key to str, optional
        Grasp type (``"pinch"``, ``"power"``) commanded while the model of that key is
        in use (default: leave the hand's grasp type alone).
    grasp_postures : mapping of str to array-like (6,), optional
        Final finger posture (curl units, in [0, 1]) by target object name, used as the
        finger zero ``f = phi - posture`` in place of the model's ``grasp_posture_``
        (module docstring); targets without an entry keep the model's.
    max_speed : float
        Clip of the commanded linear speed (m/s).
    min_speed : float
        Speed floor of the hand (m/s, default 0: the model's speed as it is). The
        commanded hand velocity is the model's, rescaled to at least
        ``min_speed * min(1, |x| / min_speed_radius)`` (``|x|`` the distance to the
        grasp point) when it is slower. A positive rescaling of the field keeps its
        paths and the sign of the Lyapunov derivative, so the hand still converges, but
        regions the demonstrations never covered (after a switch or a push), where a
        SEDS field is nearly still, are crossed at a useful speed; near the grasp the
        floor fades out and the model's own approach takes over.
    min_speed_radius : float
        Distance (m) inside which the floor shrinks linearly to 0 at the grasp point.
    max_angular_speed : float
        Clip of the commanded angular speed (rad/s).
    substeps : int
        Explicit-Euler steps of the finger reference per control period (>= 1); more
        when the model's ``euler_dt_limit()`` asks for them (:meth:`finger_substeps`).
    record : bool
        Keep a :class:`CoupledTrace` of every step (:meth:`trace`).
    """

    def __init__(self, model, hold_points: Mapping[str, object], frame: Callable | None = None,
                 *, select: str | Callable | None = None,
                 grasp_types: Mapping[object, str] | None = None,
                 grasp_postures: Mapping[str, object] | None = None,
                 max_speed: float = DEFAULT_MAX_SPEED,
                 min_speed: float = 0.0, min_speed_radius: float = 0.05,
                 max_angular_speed: float = 3.0, substeps: int = 1,
                 record: bool = False) -> None:
        self.single = all(hasattr(model, a) for a in _LAYOUT)
        if self.single:
            check_layout(model)
        elif not callable(getattr(model, "__getitem__", None)):
            raise ParameterError(f"model ({type(model).__name__}) must have the CDS layout "
                                 "or map keys to models that do")
        if select is not None and not callable(select) and select not in SELECT_MODES:
            raise ParameterError(f"select={select!r} must be one of {SELECT_MODES} or a "
                                 "callable(state) -> key")
        if max_speed <= 0 or max_angular_speed <= 0:
            raise ParameterError(f"max_speed={max_speed} and max_angular_speed="
                                 f"{max_angular_speed} must be > 0")
        if not (0.0 <= min_speed <= max_speed) or min_speed_radius <= 0:
            raise ParameterError(f"min_speed={min_speed} must be in [0, max_speed] and "
                                 f"min_speed_radius={min_speed_radius} > 0 m")
        if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) \
                or substeps < 1:
            raise ParameterError(f"substeps={substeps!r} must be an integer >= 1")
        self.substeps = int(substeps)
        self.model = model
        self.hold_points = {k: np.asarray(v, float) for k, v in hold_points.items()}
        for name, h in self.hold_points.items():
            if h.shape != (3,) or not np.all(np.isfinite(h)):
                raise ParameterError(f"hold_points[{name!r}] must be a finite (3,) point, "
                                     f"got {h}")
        self.grasp_postures = {k: np.asarray(v, float) for k, v in (grasp_postures or {}).items()}
        for name, p in self.grasp_postures.items():
            if p.shape != (FINGER_DIM,) or not np.all((p >= 0.0) & (p <= 1.0)):
                raise ParameterError(f"grasp_postures[{name!r}] must be a ({FINGER_DIM},) posture "
                                     f"with curls in [0, 1], got {p}")
        self.frame = HeadingFrame() if frame is None else frame
        self.select = "target" if select is None else select
        self.grasp_types = dict(grasp_types or {})
        self.max_speed, self.max_angular_speed = max_speed, max_angular_speed
        self.min_speed, self.min_speed_radius = min_speed, min_speed_radius
        self.record = record
        self._checked: set[int] = set()
        self._phi: np.ndarray | None = None
        self._last_time = -np.inf
        self._log: list[tuple] = []

    def key(self, state: RobotState):
        """Key of the model in use at ``state`` (None for a single model)."""
        if self.single:
            return None
        if callable(self.select):
            return self.select(state)
        return state.target if self.select == "target" else state.grasp_type

    def current_model(self, state: RobotState):
        """The model (and its key) in use at ``state``."""
        key = self.key(state)
        if key is None:
            return self.model, None
        try:
            model = self.model[key]
        except KeyError:
            raise ParameterError(f"CoupledPolicy: no model for key {key!r}") from None
        if id(model) not in self._checked:
            check_layout(model, f"model[{key!r}]")
            self._checked.add(id(model))
        return model, key

    def grasp_frame(self, state: RobotState, model) -> tuple[np.ndarray, np.ndarray,
                                                              np.ndarray]:
        """Grasp point ``p_g`` (3,) m, frame rotation ``R_f`` and grasp orientation
        ``R_g`` (3, 3) of the current target for ``model``."""
        target = state.target
        if target not in self.hold_points:
            raise ParameterError(f"CoupledPolicy: no hold point for target {target!r}; hold "
                                 f"points are given for {sorted(self.hold_points)}")
        centre, R_f = self.frame(state, target)
        R_g = R_f @ quat_to_matrix(np.asarray(model.grasp_quat_, float))
        return centre - R_g @ self.hold_points[target], R_f, R_g

    def posture(self, state: RobotState, model) -> np.ndarray:
        """Final finger posture (6,) of the current target: its ``grasp_postures`` entry,
        else ``model.grasp_posture_``."""
        p = self.grasp_postures.get(state.target)
        return np.asarray(model.grasp_posture_, float) if p is None else p

    def model_state(self, state: RobotState, model) -> tuple[np.ndarray, np.ndarray,
                                                              np.ndarray]:
        """The model's joint state ``s`` (dim,), with ``R_f`` and ``R_g`` (3, 3)."""
        if self._phi is None or state.time < self._last_time:
            self._phi = np.clip(state.fingers, 0.0, 1.0)
        p_g, R_f, R_g = self.grasp_frame(state, model)
        s = np.zeros(model.finger_slice.stop)
        s[model.hand_slice] = R_f.T @ (state.ee_position - p_g)
        if model.orientation_slice is not None:
            s[model.orientation_slice] = relative_rotation_vector(matrix_to_quat(R_g),
                                                                  state.ee_quat)
        s[model.finger_slice] = self._phi - self.posture(state, model)
        return s, R_f, R_g

    def step(self, state: RobotState, dt: float) -> Command:
        """One control step: model state, ``sdot = model.step(s, dt)``, command."""
        model, key = self.current_model(state)
        s, R_f, R_g = self.model_state(state, model)
        self._last_time = state.time
        sdot = np.asarray(model.step(s, dt), float)
        v = R_f @ self.floored(sdot[model.hand_slice], float(np.linalg.norm(s[model.hand_slice])))
        omega = np.zeros(3)
        if model.orientation_slice is not None:
            o = s[model.orientation_slice]
            omega = R_g @ (left_jacobian(o) @ sdot[model.orientation_slice])
        if self.record:
            o = s[model.orientation_slice] if model.orientation_slice is not None else \
                np.full(3, np.nan)
            self._log.append((state.time, key, s[model.hand_slice].copy(), o.copy(),
                              self._phi.copy(), s[model.finger_slice].copy(),
                              self.posture(state, model).copy()))
        n = self.finger_substeps(model, dt)
        h = dt / n
        phi = np.clip(self._phi + sdot[model.finger_slice] * h, 0.0, 1.0)
        posture = self.posture(state, model)
        for _ in range(n - 1):
            s[model.finger_slice] = phi - posture
            phi = np.clip(phi + np.asarray(model.step(s, h), float)[model.finger_slice] * h,
                          0.0, 1.0)
        self._phi = phi
        return Command(linear_velocity=clip_norm(v, self.max_speed),
                       angular_velocity=clip_norm(omega, self.max_angular_speed),
                       finger_target=self._phi.copy(), grasp_type=self.grasp_types.get(key))

    def finger_substeps(self, model, dt: float) -> int:
        """Euler steps of the finger reference in one control period: ``substeps``, or
        more when the model reports an explicit-Euler limit (``euler_dt_limit()``, e.g.
        a CDS with a large ``alpha beta``), by the sub-step rule of Algorithm 2.1
        (:func:`graspds.coupled.algorithm.substep_count`; otherwise the reference would
        chatter)."""
        limit = getattr(model, "euler_dt_limit", None)
        if limit is None:
            return self.substeps
        return substep_count(dt, float(limit()), self.substeps)

    def floored(self, xdot: np.ndarray, distance: float) -> np.ndarray:
        """The hand velocity ``xdot`` (3,) rescaled up to the speed floor at ``distance``
        m from the grasp point (see ``min_speed``); a still model stays still."""
        return floor_speed(xdot, distance, self.min_speed, self.min_speed_radius)

    def trace(self) -> CoupledTrace:
        """The recorded steps (``record=True``) as arrays."""
        if not self.record:
            raise ParameterError("CoupledPolicy: build it with record=True to keep a trace")
        n = len(self._log)
        cols = list(zip(*self._log)) if n else [()] * 7
        key = np.empty(n, dtype=object)
        key[:] = list(cols[1])
        return CoupledTrace(np.array(cols[0], float), key,
                            np.array(cols[2], float).reshape(n, 3),
                            np.array(cols[3], float).reshape(n, 3),
                            np.array(cols[4], float).reshape(n, FINGER_DIM),
                            np.array(cols[5], float).reshape(n, FINGER_DIM),
                            np.array(cols[6], float).reshape(n, FINGER_DIM))
