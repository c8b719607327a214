"""Arm and hand descriptions: which joints move, the home pose, how a hand is mounted and
how the thesis' 6-D finger state drives its joints.

The finger state (thesis Sec. 2.5.1) has six components, each a normalised curl in
``[0, 1]`` (0 = joint at its lower limit, open; 1 = joint at its upper limit, closed):

====  =========================================
 0    thumb curl
 1    index finger, proximal joint
 2    index finger, distal joint
 3    middle finger, proximal joint
 4    middle finger, distal joint
 5    ring + little finger curl (both fingers)
====  =========================================

Each actuated hand joint follows one component (``component[j]``) through an affine
map ``n_j = offset_j + gain_j s[c(j)]`` whose (offset, gain) the current grasp type may
set (default (0, 1)); this is how the Inspire thumb's opposition, which the thesis state
does not name, follows the thumb curl differently in a power and a pinch grasp.
Components a hand lacks (the Jaco has three fingers, the Panda gripper two) are
*virtual*: they are integrated from the command but move no joint, so a finger DS still
sees the state it commands.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry import quat_from_axes

FINGER_COMPONENTS = (
    "thumb_curl",
    "index_proximal",
    "index_distal",
    "middle_proximal",
    "middle_distal",
    "ring_little_curl",
)
FINGER_DIM = len(FINGER_COMPONENTS)


@dataclass(frozen=True)
class ArmSpec:
    """One robot arm from the robosuite model files.

    Attributes
    ----------
    name : str
        Key of :data:`graspds.sim.assets.ARM_FILES`.
    joints : tuple of str
        The 7 arm joints, base to flange.
    home : tuple of float
        Home configuration (rad), inside the joint limits (q = 0 violates the Panda's
        joint-4 limit).
    flange : str
        Body a hand is attached to.
    wrist_links : tuple of str
        Last links whose contacts with the mounted hand are excluded (the convex hulls of
        the hand base overlap them by construction).
    self_collision : bool
        Turn on self-collision of the arm's collision geoms (robosuite's iiwa file
        disables it with ``contype=0``).
    excluded_pairs : tuple of (str, str)
        Body pairs whose contacts are excluded (adjacent links MuJoCo's parent filter
        misses because the parent is welded to the world).
    joint_speed_limit : tuple of float
        Largest joint speeds (rad/s), base to flange, from the maker's datasheet (the
        MJCF files carry no velocity limits).
    joint_acceleration_limit : tuple of float
        Largest joint accelerations (rad/s^2) from the datasheet (empty: not published).
    """

    name: str
    joints: tuple[str, ...]
    home: tuple[float, ...]
    flange: str = "right_hand"
    wrist_links: tuple[str, ...] = ()
    self_collision: bool = False
    excluded_pairs: tuple[tuple[str, str], ...] = ()
    joint_speed_limit: tuple[float, ...] = ()
    joint_acceleration_limit: tuple[float, ...] = ()


@dataclass(frozen=True)
class GraspType:
    """How a grasp type shapes the hand.

    Attributes
    ----------
    name : str
        E.g. ``"power"`` or ``"pinch"``.
    coupling : dict of str to (float, float)
        Hand joint name -> (offset, gain) of its normalised position
        ``n_j = offset + gain * s[c(j)]`` (joints not listed use (0, 1)).
    """

    name: str
    coupling: dict[str, tuple[float, float]] = field(default_factory=dict)


@dataclass(frozen=True)
class HandSpec:
    """One hand from the robosuite gripper files and its finger-state mapping.

    Attributes
    ----------
    name : str
        Key of :data:`graspds.sim.assets.HAND_FILES`.
    root : str
        Root body of the hand in its own file.
    mount_quat : tuple of 4 float or None
        Orientation (w, x, y, z) given to the root body relative to the arm flange;
        ``None`` keeps the file's own orientation.
    component : dict of str to int
        Actuated joint -> finger-state component (index into :data:`FINGER_COMPONENTS`).
    grasp_types : tuple of GraspType
        Available grasp types; the first is the default.
    fingers : dict of str to tuple of str
        Finger name (``thumb``, ``index``, ...) -> its phalanx bodies, used to classify
        contacts; ``"palm"`` lists the palm bodies.
    grasp_site_pos, grasp_site_quat : tuple
        Pose of the grasp frame in the root body frame: x along the fingers, z out of the
        palm (the approach direction); its origin is where a grasped object's centre sits.
    palm_point : tuple of 3 float
        Grasp-frame point (m) on the palm (or between the jaws' bases) that a grasped
        sphere rests against: a sphere of radius r is grasped with its centre at
        ``palm_point + r e_z`` (see :mod:`graspds.sim.grasp_pose`).
    top_grasp_yaw : float
        Default heading (rad) of the grasp frame's x axis in a top grasp, relative to the
        direction from the arm's base to the object.
    grasp_symmetry : int
        The hand grasps the same way after turning by ``2 pi / grasp_symmetry`` about its
        approach axis (2 for a parallel-jaw gripper); a top grasp then takes the
        equivalent heading nearest the hand's current one.
    kp : float or None
        Position gain (N m/rad or N/m) given to every finger actuator; ``None`` keeps the
        file's gains.
    force_limit : float or None
        Largest force (N m or N) of every finger actuator; ``None`` keeps the file's limit.
        Together with ``kp`` this sets how hard a finger presses on what it closes on.
    joint_damping : float or None
        Viscous damping (N m s/rad or N s/m) of every hand joint; ``None`` keeps the
        file's. With the force limit it caps the closing speed (limit / damping).
    open_at_upper : tuple of str
        Actuated joints whose *open* position is the upper limit (curl 0 maps to the
        upper limit, curl 1 to the lower one).
    """

    name: str
    root: str
    component: dict[str, int]
    grasp_types: tuple[GraspType, ...]
    fingers: dict[str, tuple[str, ...]]
    grasp_site_pos: tuple[float, float, float]
    grasp_site_quat: tuple[float, float, float, float]
    palm_point: tuple[float, float, float] = (0.0, 0.0, 0.0)
    top_grasp_yaw: float = 0.0
    grasp_symmetry: int = 1
    mount_quat: tuple[float, float, float, float] | None = None
    kp: float | None = None
    force_limit: float | None = None
    joint_damping: float | None = None
    open_at_upper: tuple[str, ...] = ()

    def grasp_type(self, name: str) -> GraspType:
        """The grasp type called ``name``; raises ``KeyError`` naming the choices."""
        for grasp in self.grasp_types:
            if grasp.name == name:
                return grasp
        raise KeyError(
            f"hand {self.name!r} has no grasp type {name!r}; "
            f"choose one of {[g.name for g in self.grasp_types]}"
        )


ARMS: dict[str, ArmSpec] = {
    "panda": ArmSpec(
        name="panda",
        joints=tuple(f"joint{i}" for i in range(1, 8)),
        home=(0.0, -0.35, 0.0, -2.3, 0.0, 1.95, np.pi / 4),
        wrist_links=("link6", "link7"),
        excluded_pairs=(("link0", "link1"),),
        # Franka Emika Panda datasheet: 150 deg/s (joints 1-4), 180 deg/s (joints 5-7).
        joint_speed_limit=(2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61),
        joint_acceleration_limit=(15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0),
    ),
    "iiwa": ArmSpec(
        name="iiwa",
        joints=tuple(f"joint_{i}" for i in range(1, 8)),
        home=(0.0, 0.5, 0.0, -1.4, 0.0, 1.2, 0.0),
        wrist_links=("link_6", "link_7"),
        self_collision=True,
        excluded_pairs=(("fixed_base_link", "link_1"),),
        # KUKA LBR iiwa 7 R800 datasheet: 98, 98, 100, 130, 140, 180, 180 deg/s.
        joint_speed_limit=tuple(np.deg2rad([98.0, 98.0, 100.0, 130.0, 140.0, 180.0, 180.0]).tolist()),
    ),
}

_INSPIRE = "joint_r_"
HANDS: dict[str, HandSpec] = {
    "inspire": HandSpec(
        name="inspire",
        root="right_hand",
        mount_quat=(-0.5, 0.5, 0.5, -0.5),
        component={
            _INSPIRE + "thumb_proximal_1": 0,
            _INSPIRE + "thumb_proximal_2": 0,
            _INSPIRE + "thumb_middle": 0,
            _INSPIRE + "thumb_distal": 0,
            _INSPIRE + "index_proximal": 1,
            _INSPIRE + "index_distal": 2,
            _INSPIRE + "middle_proximal": 3,
            _INSPIRE + "middle_distal": 4,
            _INSPIRE + "ring_proximal": 5,
            _INSPIRE + "ring_distal": 5,
            _INSPIRE + "pinky_proximal": 5,
            _INSPIRE + "pinky_distal": 5,
        },
        grasp_types=(
            GraspType("power", {_INSPIRE + "thumb_proximal_1": (0.2, 0.8)}),
            GraspType("pinch", {_INSPIRE + "thumb_proximal_1": (0.4, 0.6),
                                _INSPIRE + "thumb_distal": (0.0, 0.5)}),
        ),
        fingers={
            "palm": ("r_palm",),
            "thumb": ("r_thumb_proximal_1", "r_thumb_proximal_2", "r_thumb_middle",
                      "r_thumb_distal"),
            "index": ("r_index_proximal", "r_index_distal"),
            "middle": ("r_middle_proximal", "r_middle_distal"),
            "ring": ("r_ring_proximal", "r_ring_distal"),
            "little": ("r_pinky_proximal", "r_pinky_distal"),
        },
        grasp_site_pos=(-0.045, -0.09, -0.005),
        grasp_site_quat=tuple(quat_from_axes(x=(0.0, -1.0, 0.0), z=(-1.0, 0.0, 0.0)).tolist()),
        palm_point=(0.01, 0.0, -0.033),
        top_grasp_yaw=-np.pi / 3,
        kp=5.0,
        force_limit=0.5,
        joint_damping=0.2,
    ),
    "jaco3": HandSpec(
        name="jaco3",
        root="right_gripper",
        component={"joint_thumb": 0, "joint_index": 1, "joint_pinky": 3},
        grasp_types=(GraspType("power"), GraspType("pinch")),
        fingers={
            "palm": ("palm",),
            "thumb": ("thumb_proximal", "thumb_distal"),
            "index": ("index_proximal", "index_distal"),
            "middle": ("pinky_proximal", "pinky_distal"),
        },
        grasp_site_pos=(0.0, 0.0, 0.16),
        grasp_site_quat=tuple(quat_from_axes(x=(1.0, 0.0, 0.0), z=(0.0, 0.0, 1.0)).tolist()),
        palm_point=(0.0, 0.0, -0.031),
        open_at_upper=("joint_thumb", "joint_index", "joint_pinky"),
    ),
    "panda_gripper": HandSpec(
        name="panda_gripper",
        root="right_gripper",
        component={"finger_joint1": 0, "finger_joint2": 1},
        grasp_types=(GraspType("power"), GraspType("pinch")),
        fingers={
            "palm": ("right_gripper",),
            "thumb": ("leftfinger", "finger_joint1_tip"),
            "index": ("rightfinger", "finger_joint2_tip"),
        },
        grasp_site_pos=(0.0, 0.0, 0.1),
        grasp_site_quat=tuple(quat_from_axes(x=(1.0, 0.0, 0.0), z=(0.0, 0.0, 1.0)).tolist()),
        palm_point=(0.0, 0.0, -0.029),
        top_grasp_yaw=np.pi / 2,
        grasp_symmetry=2,
        open_at_upper=("finger_joint1",),
    ),
}
