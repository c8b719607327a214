"""Choosing a collision-free top grasp of a sphere among other objects.

:func:`graspds.sim.grasp_pose.sphere_top_grasp` fixes the grasp up to the heading of the
fingers. With other objects on the table the hand or forearm can land on one of them
(a wrist resting on a neighbouring ball stalls the descent). :class:`TopGraspPlanner` tries
the heading offsets of :func:`~graspds.sim.grasp_pose.yaw_candidates`, nearest the
hand's default first, solves the arm's IK for each
(seeded at the home pose, as the reach starts there) and keeps the first whose arm
configuration is collision free against the other objects, with a clearance
``margin``. The target itself and the table are left out of the check: the open hand
touches the first by design and, over small balls, the second with the thumb.

:func:`sphere_grasp_posture` gives the final finger posture of that grasp for a sphere's
size: the uniform curl at which the closing fingers first touch a sphere resting against
the palm, plus a squeeze. A larger sphere is touched at a smaller curl (for the Inspire
hand's power grasp 0.39 at r = 3 cm, 0.30 at 4.5 cm), so one posture for every size
closes the fingers too early on large spheres and too little on small ones.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache

import mujoco
import numpy as np

from ..errors import ParameterError
from .collision import PlannerRobot
from .grasp_pose import sphere_hold_point, sphere_top_grasp, yaw_candidates
from .kinematics import solve_ik
from .objects import Sphere
from .robots import FINGER_DIM, HANDS, HandSpec
from .scene import Scene, build_scene

#: Curl step (curl units) of the closing search of :func:`sphere_contact_curl`.
CURL_STEP = 0.01


class TopGraspPlanner:
    """Collision-aware heading of a top grasp (see the module docstring).

    Parameters
    ----------
    scene : Scene
        The scene (its model and its free objects; poses are given per call).
    margin : float
        Clearance (m) the arm keeps from the other objects.
    """

    def __init__(self, scene: Scene, margin: float = 0.01) -> None:
        self.scene = scene
        self.margin = margin
        self.base_position = scene.data.xpos[scene.model.body("base").id].copy()
        self._robots: dict[str, PlannerRobot] = {}
        self.candidates = yaw_candidates(scene.hand)

    def _robot(self, target: str) -> PlannerRobot:
        if target not in self._robots:
            ignore = tuple(n for n in (target, "table") if n in self.scene.objects)
            self._robots[target] = PlannerRobot(self.scene, fingers=np.zeros(6),
                                                margin=self.margin, ignore=ignore)
        return self._robots[target]

    def is_clear(self, target: str, centre, radius: float, yaw_offset: float,
                 reference_heading: float | None = None) -> bool:
        """Whether the top grasp of ``target`` with ``yaw_offset`` (rad) is reachable (IK
        within tolerance) and collision free, at the object poses last placed."""
        robot = self._robot(target)
        position, quat = sphere_top_grasp(self.scene.hand, centre, radius, self.base_position,
                                          yaw_offset, reference_heading)
        ik = solve_ik(robot.kinematics, position, quat, restarts=0)
        return ik.success and robot.is_free(ik.q)

    def yaw_offset(self, target: str, centre, radius: float,
                   poses: Mapping[str, tuple[np.ndarray, np.ndarray]],
                   previous: float | None = None,
                   reference_heading: float | None = None) -> float:
        """Heading offset (rad) for grasping ``target`` (centre (3,) m, ``radius`` m) with
        the free objects at ``poses`` (name -> (position (3,), quaternion (4,))).

        ``previous`` is tried first (no flip-flopping between plans); if no candidate is
        clear, the hand's default ``top_grasp_yaw``. ``reference_heading``: see
        :func:`~graspds.sim.grasp_pose.sphere_top_grasp`.
        """
        self._robot(target).place_objects(poses)
        order = self.candidates if previous is None else (previous, *self.candidates)
        for off in order:
            if self.is_clear(target, centre, radius, off, reference_heading):
                return float(off)
        return float(self.scene.hand.top_grasp_yaw)


@lru_cache(maxsize=4)
def _probe_scene(hand: str) -> Scene:
    """A scene of ``hand`` on the Panda with one sphere and no table, for kinematic
    contact queries only (never stepped)."""
    return build_scene("panda", hand, objects=[Sphere("probe", position=(0.5, 0.0, 0.5))],
                       table=None)


def sphere_contact_curl(hand: HandSpec | str, radius: float, grasp_type: str = "power") -> float:
    """Uniform curl (curl units) at which the fingers of ``hand`` closing in
    ``grasp_type`` first touch a sphere of ``radius`` m whose centre sits at the hold
    point ``palm_point + r e_z`` (resting against the palm; kinematics only).

    The curl ``c`` (all six components) rises from 0 in steps of :data:`CURL_STEP`; the
    contact curl is where the smallest signed distance between a finger geom (palm
    excluded) and the sphere first reaches 0, interpolated linearly within the step.

    Raises
    ------
    ParameterError
        ``radius`` not finite and > 0, an unknown hand or grasp type, or fingers that
        close fully without touching the sphere.
    """
    name = hand if isinstance(hand, str) else hand.name
    if name not in HANDS:
        raise ParameterError(f"hand {name!r} is unknown; hands are {sorted(HANDS)}")
    spec = HANDS[name]
    try:
        spec.grasp_type(grasp_type)
    except KeyError as err:
        raise ParameterError(err.args[0]) from None
    if not (np.isfinite(radius) and radius > 0):
        raise ParameterError(f"radius={radius!r} must be a finite number > 0 m")
    scene = _probe_scene(name)
    m, d = scene.model, scene.data
    ball = m.geom("probe/geom").id
    m.geom_size[ball, 0] = m.geom_rbound[ball] = float(radius)
    fingers = np.flatnonzero(scene.part_of_geom > 1)  # 0 arm, 1 palm
    qadr = scene.handles["probe"].qpos_adr
    hold = sphere_hold_point(spec, float(radius))
    previous = None
    for c in np.arange(0.0, 1.0 + CURL_STEP / 2, CURL_STEP):
        d.qpos[scene.fingers.qpos_adr] = scene.fingers.joint_targets(np.full(FINGER_DIM, c),
                                                                     grasp_type)
        mujoco.mj_kinematics(m, d)
        R = d.site_xmat[scene.ee_site].reshape(3, 3)
        d.qpos[qadr:qadr + 3] = d.site_xpos[scene.ee_site] + R @ hold
        mujoco.mj_kinematics(m, d)
        gap = min(mujoco.mj_geomDistance(m, d, int(g), ball, 0.1, None) for g in fingers)
        if gap <= 0.0:
            if previous is None:
                return 0.0
            return float(c - CURL_STEP * gap / (gap - previous))
        previous = gap
    raise ParameterError(f"hand {name!r}, grasp type {grasp_type!r}: the fingers close fully "
                         f"without touching a sphere of radius {radius} m held at the palm")


def sphere_grasp_posture(hand: HandSpec | str, radius: float, squeeze: float,
                         grasp_type: str = "power") -> np.ndarray:
    """Final finger posture (6,) (curl units) of a grasp of a sphere of ``radius`` m:
    :func:`sphere_contact_curl` plus ``squeeze`` curl units, clipped to [0, 1].

    The fingers are position controlled with a force limit
    (:attr:`~graspds.sim.robots.HandSpec.force_limit`), so a posture ``squeeze`` beyond
    first contact presses the sphere with about the same force whatever its size. Use it
    as the object's final posture of a coupled model
    (:class:`graspds.sim.coupled_policy.CoupledPolicy`'s ``grasp_postures``).

    Raises
    ------
    ParameterError
        ``squeeze`` not finite and >= 0, or as :func:`sphere_contact_curl`.
    """
    if not (np.isfinite(squeeze) and squeeze >= 0):
        raise ParameterError(f"squeeze={squeeze!r} must be a finite number >= 0 curl units")
    curl = sphere_contact_curl(hand, radius, grasp_type)
    return np.full(FINGER_DIM, float(np.clip(curl + squeeze, 0.0, 1.0)))
