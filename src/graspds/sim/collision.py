"""Collision checking of arm configurations for planners, and the robot protocol object
planners take (DESIGN.md, "Robots for planners").

:class:`PlannerRobot` works on its own copy of the scene's model whose collision bits
are set so that only contacts a planner cares about are generated: arm-arm (self),
arm-hand, arm/hand-environment. Contacts inside the hand (its fingers are held at a
fixed posture) and between environment bodies (an object resting on the table) are not
generated at all, which also makes a check cheap: ``mj_kinematics`` + ``mj_collision``.
Self-collision is on for every arm (robosuite's iiwa file turns it off).

Obstacles are boxes and cylinders of real thickness (see :mod:`graspds.sim.objects`),
checked against the robots' convex collision meshes.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping

import mujoco
import numpy as np

from ..errors import ParameterError
from .kinematics import Kinematics
from .scene import Scene

_ARM, _HAND, _ENV = 1, 4, 2


class PlannerRobot:
    """Forward kinematics, Jacobians, joint limits and collision checks of a scene's arm.

    Parameters
    ----------
    scene : Scene
        The scene; objects keep the poses they have in ``scene.data`` now and the fingers
        the posture ``fingers`` (see :meth:`sync`).
    fingers : ndarray (6,), optional
        Finger state held during planning (default: the scene's current one).
    margin : float
        Clearance (m): configurations closer than this to a collision count as colliding.
    ignore : sequence of str
        Scene objects left out of the checks (e.g. the object about to be grasped).

    Attributes
    ----------
    dof : int
    lower, upper : ndarray (7,)
        Joint limits (rad).
    """

    def __init__(self, scene: Scene, fingers: np.ndarray | None = None, margin: float = 0.0,
                 ignore: tuple[str, ...] = ()) -> None:
        if margin < 0:
            raise ParameterError(f"margin={margin} must be >= 0 m")
        for name in ignore:
            if name not in scene.objects:
                raise ParameterError(f"ignore: {name!r} is not an object of the scene")
        self.scene = scene
        self.model = copy.copy(scene.model)
        m = self.model
        robot = scene.robot_geom
        hand = scene.part_of_geom > 0
        env = (~robot) & ((m.geom_contype != 0) | (m.geom_conaffinity != 0))
        for name in ignore:
            env &= scene.object_of_geom != scene.object_names.index(name)
        if "table" in scene.objects:  # the floor lies under the table: out of reach
            env[m.geom("floor").id] = False
        m.geom_contype[:] = 0
        m.geom_conaffinity[:] = 0
        m.geom_contype[robot & ~hand] = _ARM
        m.geom_conaffinity[robot & ~hand] = _ARM | _HAND | _ENV
        m.geom_contype[hand] = _HAND
        m.geom_conaffinity[hand] = _ARM | _ENV
        m.geom_contype[env] = _ENV
        m.geom_conaffinity[env] = _ARM | _HAND
        m.geom_margin[robot] = margin
        self.data = mujoco.MjData(m)
        self.kinematics = Kinematics(scene)
        self.kinematics.model = m
        self.kinematics.data = self.data
        self.dof = len(scene.arm_qpos)
        self.lower, self.upper = scene.lower.copy(), scene.upper.copy()
        a = scene.arm_qpos
        contiguous = np.array_equal(a, np.arange(a[0], a[0] + len(a)))
        self._qadr = slice(int(a[0]), int(a[0]) + len(a)) if contiguous else a
        self.sync(fingers)

    def sync(self, fingers: np.ndarray | None = None) -> None:
        """Copy object poses from the live scene and set the held finger posture."""
        s = self.scene
        self.data.qpos[:] = s.data.qpos
        self.data.mocap_pos[:] = s.data.mocap_pos
        self.data.mocap_quat[:] = s.data.mocap_quat
        f = s.finger_state() if fingers is None else np.asarray(fingers, float)
        self.data.qpos[s.fingers.qpos_adr] = s.fingers.joint_targets(f, s.grasp_type)

    def place_objects(self, poses: Mapping[str, tuple[np.ndarray, np.ndarray]]) -> None:
        """Put free objects at new poses for the checks: ``poses`` maps an object name to
        (position (3,) m, quaternion (4,)), e.g. from a policy's view of the world."""
        s = self.scene
        for name, (position, quat) in poses.items():
            h = s.handles.get(name)
            if h is None or h.qpos_adr is None:
                raise ParameterError(f"place_objects: {name!r} is not a free object of the "
                                     f"scene; free objects are {list(s.free_objects)}")
            self.data.qpos[h.qpos_adr:h.qpos_adr + 3] = position
            self.data.qpos[h.qpos_adr + 3:h.qpos_adr + 7] = quat

    def fk(self, q: np.ndarray, site: str | int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and quaternion (4,) of ``site`` (default grasp site)."""
        return self.kinematics.fk(q, site)

    def jacobian(self, q: np.ndarray, site: str | int | None = None) -> np.ndarray:
        """Geometric Jacobian (6, 7) of ``site`` at ``q`` (linear rows first)."""
        return self.kinematics.jacobian(q, site)

    def in_limits(self, q: np.ndarray) -> bool:
        """Whether ``q`` is inside the joint limits."""
        return bool(np.all(q >= self.lower) and np.all(q <= self.upper))

    def contacts(self, q: np.ndarray) -> list[tuple[str, str]]:
        """Names of the geom pairs in collision at ``q`` (for diagnostics)."""
        self._collide(q)
        m, d = self.model, self.data
        return [(m.geom(int(c[0])).name or f"geom{int(c[0])}",
                 m.geom(int(c[1])).name or f"geom{int(c[1])}")
                for c in d.contact.geom[:d.ncon]]

    def _collide(self, q: np.ndarray) -> int:
        self.data.qpos[self._qadr] = q
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_collision(self.model, self.data)
        return self.data.ncon

    def is_free(self, q: np.ndarray) -> bool:
        """Whether configuration ``q`` (7,) is inside the joint limits and collision free
        (self and environment, within ``margin``)."""
        if not ((q >= self.lower).all() and (q <= self.upper).all()):
            return False
        d = self.data
        d.qpos[self._qadr] = q
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_collision(self.model, d)
        return d.ncon == 0

    def motion_is_free(self, q0: np.ndarray, q1: np.ndarray, resolution: float = 0.02) -> bool:
        """Whether the straight joint-space segment q0 -> q1 is free, checked at steps of
        at most ``resolution`` rad per joint (both ends included), in bisection order so
        that a collision is usually found early. Obstacles thinner than the distance a
        link moves in one step can be missed: keep ``resolution`` small against them."""
        if resolution <= 0:
            raise ParameterError(f"resolution={resolution} must be > 0 rad")
        q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
        n = max(1, int(np.ceil(np.max(np.abs(q1 - q0)) / resolution)))
        if not (self.is_free(q1) and self.is_free(q0)):
            return False
        for i in _bisection_order(n):
            if not self.is_free(q0 + (q1 - q0) * (i / n)):
                return False
        return True


def _bisection_order(n: int) -> list[int]:
    """Interior indices 1..n-1 ordered coarse to fine (midpoint first)."""
    order, seen = [], set()
    queue = [(0, n)]
    while queue:
        a, b = queue.pop(0)
        if b - a < 2:
            continue
        mid = (a + b) // 2
        if mid not in seen:
            seen.add(mid)
            order.append(mid)
        queue += [(a, mid), (mid, b)]
    return order
