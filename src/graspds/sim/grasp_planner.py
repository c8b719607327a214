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
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from .collision import PlannerRobot
from .grasp_pose import sphere_top_grasp, yaw_candidates
from .kinematics import solve_ik
from .scene import Scene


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
