"""What a policy sees (:class:`RobotState`) and what it answers (:class:`Command`).

The closed-loop contract (DESIGN.md): anything with ``step(state, dt) -> command`` drives
the robot. Units are SI; vectors are in the world frame; quaternions are (w, x, y, z)
(the :mod:`graspds.geometry` convention);
the finger state is the thesis' 6-D one in normalised curls (see
:mod:`graspds.sim.robots`: 0 open, 1 closed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .robots import FINGER_DIM


@dataclass(frozen=True, slots=True)
class ObjectState:
    """Pose and velocity of one scene object.

    Attributes
    ----------
    position : ndarray (3,)
        Body origin, m.
    quat : ndarray (4,)
        Orientation (w, x, y, z).
    linear_velocity : ndarray (3,)
        m/s (zero for static objects).
    """

    position: np.ndarray
    quat: np.ndarray
    linear_velocity: np.ndarray


@dataclass(frozen=True, slots=True)
class RobotState:
    """The robot and its world at one control instant.

    Attributes
    ----------
    time : float
        Simulation time, s.
    q, qdot : ndarray (7,)
        Arm joint positions (rad) and velocities (rad/s).
    ee_position : ndarray (3,)
        Grasp-frame origin (m): where a grasped object's centre sits.
    ee_quat : ndarray (4,)
        Grasp-frame orientation (w, x, y, z): x along the fingers, z out of the palm.
    ee_linear_velocity, ee_angular_velocity : ndarray (3,)
        Grasp-frame twist, m/s and rad/s.
    fingers : ndarray (6,)
        Finger state (thumb curl, index proximal, index distal, middle proximal, middle
        distal, ring + little curl), normalised to [0, 1].
    finger_velocity : ndarray (6,)
        Its rate of change, 1/s.
    objects : dict of str to ObjectState
        Every scene object by name.
    target : str or None
        Name of the current target object (perturbations may swap it).
    grasp_type : str
        Current grasp type (``"power"``, ``"pinch"``, ...).
    contacts : frozenset of str
        Hand parts (``palm``, ``thumb``, ``index``, ...) touching any object other than
        the table.
    """

    time: float
    q: np.ndarray
    qdot: np.ndarray
    ee_position: np.ndarray
    ee_quat: np.ndarray
    ee_linear_velocity: np.ndarray
    ee_angular_velocity: np.ndarray
    fingers: np.ndarray
    finger_velocity: np.ndarray
    objects: dict[str, ObjectState]
    target: str | None
    grasp_type: str
    contacts: frozenset[str]

    @property
    def target_state(self) -> ObjectState:
        """State of the current target object."""
        if self.target is None:
            raise ParameterError("the scene has no target object")
        return self.objects[self.target]


def _vector(name: str, value, size: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (size,):
        raise ParameterError(f"Command.{name} must have shape ({size},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"Command.{name} contains NaN or inf: {arr}")
    return arr


@dataclass(slots=True)
class Command:
    """What a policy asks of the robot for the next control period.

    Attributes
    ----------
    linear_velocity : ndarray (3,)
        Desired grasp-frame linear velocity, m/s, world frame.
    angular_velocity : ndarray (3,)
        Desired grasp-frame angular velocity, rad/s, world frame.
    finger_velocity : ndarray (6,) or None
        Desired finger-state rate, 1/s (integrated into the finger target).
    finger_target : ndarray (6,) or None
        Desired finger state (normalised); at most one of the two finger fields may be
        set, neither keeps the current finger target.
    grasp_type : str or None
        Switch the hand to this grasp type (e.g. pinch -> power); ``None`` keeps it.
    """

    linear_velocity: np.ndarray = None  # type: ignore[assignment]
    angular_velocity: np.ndarray = None  # type: ignore[assignment]
    finger_velocity: np.ndarray | None = None
    finger_target: np.ndarray | None = None
    grasp_type: str | None = None

    def __post_init__(self) -> None:
        self.linear_velocity = (np.zeros(3) if self.linear_velocity is None
                                else _vector("linear_velocity", self.linear_velocity, 3))
        self.angular_velocity = (np.zeros(3) if self.angular_velocity is None
                                 else _vector("angular_velocity", self.angular_velocity, 3))
        if self.finger_velocity is not None and self.finger_target is not None:
            raise ParameterError("Command: set finger_velocity or finger_target, not both")
        if self.finger_velocity is not None:
            self.finger_velocity = _vector("finger_velocity", self.finger_velocity, FINGER_DIM)
        if self.finger_target is not None:
            self.finger_target = _vector("finger_target", self.finger_target, FINGER_DIM)
