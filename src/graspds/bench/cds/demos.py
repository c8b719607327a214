"""Training demonstrations for the robot CDS experiments, in the robot's geometry.

There is no human data to ship, so the demos come from
:func:`graspds.data.synthetic_reach_to_grasp` (minimum-jerk transport through a
pre-grasp point, biphasic aperture, subjects, sensor noise), placed where the robot
starts: for each of a few random targets (balls of
:mod:`graspds.sim.grasp_trials`' workspace, or catch points) the demos start around the
Panda's home grasp-frame pose expressed in that target's object frame
(:class:`graspds.sim.coupled_policy.HeadingFrame`: grasp point at 0, rotated by the
grasp heading), position ``x_0 = R_f^T (p_home - p_g)`` and orientation
``o_0 = log(R_g^T R_home)``. Every demo ends at the grasp (hand 0, orientation 0,
fingers at the grasp posture), so models fitted on them converge there.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ...data import DemoSet
from ...data.reach_grasp_demos import ReachGraspDemoSet
from ...data.synthetic_reach_to_grasp import synthetic_reach_to_grasp
from ...geometry import matrix_to_quat, quat_from_axes, quat_to_matrix, relative_rotation_vector
from ...sim.coupled_policy import HeadingFrame
from ...sim.grasp_pose import top_grasp_quat
from ...sim.robots import HANDS

HAND = HANDS["inspire"]
#: Heading frame of every experiment: the Inspire hand's top-grasp heading offset.
FRAME = HeadingFrame(yaw_offset=HAND.top_grasp_yaw)
#: Palm-up grasp orientation in the heading frame: palm up, fingers turned by
#: PALM_UP_TURN rad from the frame's x axis, i.e. 90 degrees left of the base-to-object
#: direction; the Panda reaches palm-up poses from home (IK) only for headings about
#: 30-145 degrees left of that direction.
PALM_UP_TURN = np.pi / 2 - HAND.top_grasp_yaw
PALM_UP_QUAT = quat_from_axes((np.cos(PALM_UP_TURN), np.sin(PALM_UP_TURN), 0.0), (0.0, 0.0, 1.0))


@dataclass(frozen=True)
class RobotGrasp:
    """A grasp the robot learns from demonstrations.

    Attributes
    ----------
    name : str
    grasp_type : str
        Hand grasp type (:attr:`graspds.sim.robots.HandSpec.grasp_types`) while it runs.
    grasp_quat : ndarray (4,)
        Grasp orientation in the heading frame (w, x, y, z).
    grasp_posture : tuple of 6 float
        Commanded finger curls at the grasp (beyond the object's surface, so the
        fingers squeeze it with their force limit).
    approach : tuple of 3 float
        Direction of the last part of the reach, object frame.
    generator : dict
        Further keyword arguments of :func:`synthetic_reach_to_grasp`.
    """

    name: str
    grasp_type: str
    grasp_quat: np.ndarray
    grasp_posture: tuple[float, ...]
    approach: tuple[float, float, float] = (0.0, 0.0, -1.0)
    generator: dict = field(default_factory=dict)


#: Demo settings shared by every grasp: a ~3.3 s reach (the robot reproduces it in
#: ~4 s, the thesis' task duration) from an open hand (the robot's home posture).
GENERATOR_DEFAULTS = dict(start_spread=0.03, approach_distance=0.15, duration=(3.0, 3.6),
                          orientation=True, orientation_spread=0.05, rest_posture=0.05,
                          open_posture=0.0)

POWER_TOP = RobotGrasp("power_top", "power", top_grasp_quat(0.0), (0.8,) * 6)
#: The pinch of a thin tool pre-shapes early (thesis Fig. 2.17: "during the first phase
#: of the motion, the finger closes rapidly so as to yield a pinch grasp"): its demos
#: start half closed and their maximum aperture, for a 1.6 cm tool, is small (chosen by
#: the pinch-only trials: from the power grasp's open hand the fingers closed only in
#: the last centimetres and knocked the tool over).
PINCH_TOP = RobotGrasp("pinch_top", "pinch", top_grasp_quat(0.0),
                       (0.95, 0.95, 0.7, 0.95, 0.7, 0.95),
                       generator=dict(rest_posture=0.45, open_posture=0.4))
#: Catch zone of the palm-up grasp (experiment 5, :mod:`.falling`): the hand waits
#: palm-up at the ready pose, holding (in the grasp sense) a ball centred at CATCH_READY
#: (m, world: in front of the arm, where the Panda turns palm-up by IK), and its demos
#: reach from there to catch points within CATCH_ZONE_HALF (m, per axis) of it.
CATCH_READY = (0.5, 0.1, 0.25)
CATCH_ZONE_HALF = (0.15, 0.15, 0.08)
#: Durations (s) of the catch demos: a human catching movement of a falling object
#: lasts about half a second (a real 0.3-1.5 m fall lasts 0.25-0.55 s); set from
#: that, not from catch outcomes. Their pre-catch approach is 5 cm (the 3 s reaches'
#: 15 cm would be most of a catch).
CATCH_DURATION = (0.5, 0.7)
POWER_PALM_UP = RobotGrasp("power_palm_up", "power", PALM_UP_QUAT, (0.8,) * 6,
                           approach=(0.0, 0.0, 1.0),
                           generator=dict(duration=CATCH_DURATION, approach_distance=0.05))


@lru_cache(maxsize=4)
def home_grasp_pose(arm: str = "panda", hand: str = "inspire") -> tuple[np.ndarray, np.ndarray]:
    """World grasp-frame position (3,) m and quaternion (4,) at the arm's home pose."""
    from ...sim.scene import GRASP_SITE, build_scene

    scene = build_scene(arm, hand)
    return scene.site_pose(GRASP_SITE)


def grasp_pose(grasp: RobotGrasp, centre, hold_point) -> tuple[np.ndarray, np.ndarray]:
    """World grasp-frame position (3,) m and quaternion (4,) of ``grasp`` on a target
    at ``centre`` (3,) m held at the grasp-frame point ``hold_point`` (3,)."""
    c = np.asarray(centre, float)
    R_g = FRAME.rotation(c, "") @ quat_to_matrix(grasp.grasp_quat)
    return c - R_g @ np.asarray(hold_point, float), matrix_to_quat(R_g)


def catch_ready_pose(hold_point) -> tuple[np.ndarray, np.ndarray]:
    """World grasp-frame position (3,) m and quaternion (4,) of the palm-up ready pose:
    the :data:`POWER_PALM_UP` grasp of a ball centred at :data:`CATCH_READY` held at the
    grasp-frame point ``hold_point`` (3,)."""
    return grasp_pose(POWER_PALM_UP, CATCH_READY, hold_point)


def start_state(grasp: RobotGrasp, centre, hold_point, start=None) -> tuple[np.ndarray,
                                                                          np.ndarray]:
    """A start pose (default: home) in the object frame of a target at ``centre`` (3,)
    m held at the grasp-frame point ``hold_point`` (3,): hand position ``x_0`` (3,) m
    and orientation ``o_0`` (3,) rad. ``start`` is a world (position, quaternion)."""
    p_home, q_home = home_grasp_pose() if start is None else start
    c = np.asarray(centre, float)
    R_f = FRAME.rotation(c, "")
    R_g = R_f @ quat_to_matrix(grasp.grasp_quat)
    p_g = c - R_g @ np.asarray(hold_point, float)
    return R_f.T @ (p_home - p_g), relative_rotation_vector(matrix_to_quat(R_g), q_home)


def robot_demos(grasp: RobotGrasp, targets: Sequence[tuple[np.ndarray, np.ndarray]],
                per_target: int, random_state: int | np.random.Generator | None = 0,
                **generator) -> ReachGraspDemoSet:
    """Demonstrations of ``grasp`` from the home pose, ``per_target`` for each target.

    Parameters
    ----------
    grasp : RobotGrasp
    targets : sequence of (centre (3,), hold_point (3,)[, start])
        Target centres (m, world), their hold points (m, grasp frame) and optionally
        the world start pose (position, quaternion) of the hand (default: home).
    per_target : int
        Demos per target (each by a different simulated subject).
    random_state : int, Generator or None
    **generator
        Overrides of :data:`GENERATOR_DEFAULTS` and ``grasp.generator``.

    Returns
    -------
    ReachGraspDemoSet
        ``len(targets) * per_target`` demos, posture ``grasp.grasp_posture``,
        orientation ``grasp.grasp_quat``.
    """
    rng = np.random.default_rng(random_state)
    kwargs = {**GENERATOR_DEFAULTS, **grasp.generator, **generator}
    demos = []
    for centre, hold, *start in targets:
        x0, o0 = start_state(grasp, centre, hold, start[0] if start else None)
        part = synthetic_reach_to_grasp(
            per_target, random_state=rng, start_mean=x0, start_orientation=o0,
            approach=grasp.approach, grasp_posture=grasp.grasp_posture,
            grasp_quat=grasp.grasp_quat, n_subjects=per_target, **kwargs)
        demos.extend(part.demos)
    demo_set = DemoSet(tuple(demos), np.zeros(3), "object", f"robot_{grasp.name}")
    return ReachGraspDemoSet(demo_set, np.asarray(grasp.grasp_posture, float), grasp.grasp_quat)
