"""Scenes built in code: a robosuite arm with a hand on its flange, a table and objects.

:func:`build_scene` composes the MJCF files of :mod:`graspds.sim.assets` with
:class:`mujoco.MjSpec` (the hand is attached to the arm's ``right_hand`` body with the
mount rotation it needs) and adds the objects of :mod:`graspds.sim.objects`. The
returned :class:`Scene` holds the compiled model, its live data and the index arrays the
controllers, the episode loop and the collision checker use.

World frame: the arm's base is at ``base_position`` (default the origin, on the table
top at z = 0); x points away from the robot, z up.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import ParameterError
from ..geometry import matrix_to_quat
from .assets import arm_file, hand_file
from .contact import apply_contact_model
from .fingers import FingerMap
from .objects import SceneObject, Table
from .robots import ARMS, FINGER_DIM, HANDS, ArmSpec, HandSpec

HAND_PREFIX = "hand/"
GRASP_SITE = HAND_PREFIX + "grasp"


@dataclass(frozen=True)
class ObjectHandle:
    """Indices of one scene object in the compiled model.

    ``qpos_adr``/``dof_adr`` are the free joint's addresses (None for static objects);
    ``weld`` and ``mocap`` the equality and mocap anchor of a held object.
    """

    name: str
    body: int
    qpos_adr: int | None
    dof_adr: int | None
    weld: int | None
    mocap: int | None


def _arm_spec(arm: str | ArmSpec) -> ArmSpec:
    if isinstance(arm, ArmSpec):
        return arm
    if arm not in ARMS:
        raise ParameterError(f"arm={arm!r} is unknown; choose one of {sorted(ARMS)}")
    return ARMS[arm]


def _hand_spec(hand: str | HandSpec) -> HandSpec:
    if isinstance(hand, HandSpec):
        return hand
    if hand not in HANDS:
        raise ParameterError(f"hand={hand!r} is unknown; choose one of {sorted(HANDS)}")
    return HANDS[hand]


def _add_visuals(spec: mujoco.MjSpec, floor_z: float) -> None:
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.5, 0.5, 0.5]
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    spec.visual.quality.shadowsize = 1024
    spec.visual.quality.offsamples = 2
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, rgb1=[0.75, 0.85, 0.95],
                     rgb2=[0.95, 0.95, 0.97], width=256, height=256)
    spec.add_texture(name="floor", type=mujoco.mjtTexture.mjTEXTURE_2D,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, rgb1=[0.8, 0.8, 0.8],
                     rgb2=[0.7, 0.7, 0.72], width=300, height=300)
    spec.add_material(name="floor", textures=["", "floor"], texrepeat=[6, 6])
    spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[3, 3, 0.05],
                            pos=[0, 0, floor_z], material="floor", group=2)
    spec.worldbody.add_light(name="key", pos=[1.0, -1.0, 2.5], dir=[-0.3, 0.3, -1],
                             diffuse=[0.6, 0.6, 0.6], castshadow=True)
    spec.worldbody.add_light(name="fill", pos=[-1.0, 1.0, 2.0], dir=[0.3, -0.3, -1],
                             diffuse=[0.3, 0.3, 0.3], castshadow=False)


def _mount_hand(spec: mujoco.MjSpec, arm: ArmSpec, hand: HandSpec) -> None:
    hspec = mujoco.MjSpec.from_file(str(hand_file(hand.name)))
    # robosuite writes every model file in radians (it merges grippers into robots that
    # declare angle="radian"); files without a <compiler> tag would parse as degrees,
    # which turned the Jaco's 1.51 rad finger range into 1.51 degrees.
    hspec.compiler.degree = False
    for material in hspec.materials:  # the Inspire file colours everything black
        if material.rgba[0] + material.rgba[1] + material.rgba[2] < 0.05:
            material.rgba = [0.22, 0.25, 0.32, 1.0]
    for act in hspec.actuators:
        if hand.kp is not None:
            act.gainprm[0] = hand.kp
            act.biasprm[1] = -hand.kp
        if hand.force_limit is not None:
            act.forcelimited = 1
            act.forcerange = [-hand.force_limit, hand.force_limit]
    if hand.joint_damping is not None:
        for joint in hspec.joints:
            joint.damping = [hand.joint_damping, 0.0, 0.0]
    root = hspec.body(hand.root)
    if root is None:
        raise ParameterError(f"hand {hand.name!r}: root body {hand.root!r} not in its file")
    if hand.mount_quat is not None:
        root.quat = list(hand.mount_quat)
    root.add_site(name="grasp", pos=list(hand.grasp_site_pos), quat=list(hand.grasp_site_quat),
                  size=[0.006, 0, 0], rgba=[1, 0.9, 0, 1], group=3)
    flange = spec.body(arm.flange)
    if flange is None:
        raise ParameterError(f"arm {arm.name!r}: flange body {arm.flange!r} not found")
    flange.add_frame().attach_body(root, HAND_PREFIX, "")
    hand_bodies = [HAND_PREFIX + b for names in hand.fingers.values() for b in names]
    for link in arm.wrist_links:
        for body in hand_bodies:
            spec.add_exclude(bodyname1=link, bodyname2=body)


def _add_held_anchor(spec: mujoco.MjSpec, obj: SceneObject) -> None:
    quat = list(getattr(obj, "quat", (1.0, 0.0, 0.0, 0.0)))
    spec.worldbody.add_body(name=f"{obj.name}/anchor", mocap=True, pos=list(obj.position),
                            quat=quat)
    spec.add_equality(name=f"{obj.name}/hold", type=mujoco.mjtEq.mjEQ_WELD,
                      objtype=mujoco.mjtObj.mjOBJ_BODY, name1=obj.name,
                      name2=f"{obj.name}/anchor",
                      data=[0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0])


def build_scene(
    arm: str | ArmSpec = "panda",
    hand: str | HandSpec = "inspire",
    objects: Sequence[SceneObject] = (),
    table: Table | None = Table(),
    *,
    timestep: float = 0.001,
    base_position: tuple[float, float, float] = (0.0, 0.0, 0.0),
    grasp_type: str | None = None,
    target: str | None = None,
) -> Scene:
    """Compose and compile a scene.

    Parameters
    ----------
    arm, hand : str or spec
        Arm (``"panda"``, ``"iiwa"``) and hand (``"inspire"``, ``"jaco3"``,
        ``"panda_gripper"``) names or descriptions.
    objects : sequence of SceneObject
        Graspable objects and obstacles, each with a unique name.
    table : Table or None
        The table the robot stands on (``None``: no table).
    timestep : float
        Physics time step (s); 0.001 for a 1 kHz servo loop.
    base_position : 3 floats
        World position of the arm's base (m).
    grasp_type : str, optional
        Initial grasp type (default: the hand's first).
    target : str, optional
        Name of the initial target object (default: the first free object).

    Returns
    -------
    Scene
    """
    arm_s, hand_s = _arm_spec(arm), _hand_spec(hand)
    if timestep <= 0:
        raise ParameterError(f"timestep={timestep} must be > 0 s")
    all_objects = ([table] if table is not None else []) + list(objects)
    names = [o.name for o in all_objects]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ParameterError(f"objects: names must be unique, repeated: {duplicates}")
    spec = mujoco.MjSpec.from_file(str(arm_file(arm_s.name)))
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    base = spec.body("base")
    base.pos = list(base_position)
    if arm_s.self_collision:
        for geom in spec.geoms:
            if geom.contype == 0 and geom.conaffinity != 0:
                geom.contype = 1
    for body1, body2 in arm_s.excluded_pairs:
        spec.add_exclude(bodyname1=body1, bodyname2=body2)
    floor_z = (table.position[2] - table.thickness - table.leg_height) if table else -0.75
    _add_visuals(spec, floor_z)
    _mount_hand(spec, arm_s, hand_s)
    for obj in all_objects:
        obj.build(spec)
        if obj.held:
            _add_held_anchor(spec, obj)
    apply_contact_model(spec)
    model = spec.compile()
    return Scene(model, arm_s, hand_s, all_objects, grasp_type=grasp_type, target=target)


class Scene:
    """A compiled scene: model, live data and the indices of robot and objects.

    Parameters are those :func:`build_scene` resolved; build scenes with it.

    Attributes
    ----------
    model : mujoco.MjModel
    data : mujoco.MjData
        The live simulation state.
    arm, hand : ArmSpec, HandSpec
    objects : dict of str to SceneObject
        The object descriptions by name (the table included).
    handles : dict of str to ObjectHandle
    fingers : FingerMap
    arm_qpos, arm_dof, arm_act : ndarray of int, shape (7,)
        qpos/dof addresses and torque actuators of the arm joints.
    lower, upper : ndarray, shape (7,)
        Arm joint limits (rad).
    torque_limit : ndarray, shape (7,)
        Symmetric torque limits of the arm motors (N m).
    joint_speed_limit : ndarray, shape (7,)
        The arm's joint-speed limits (rad/s, :attr:`ArmSpec.joint_speed_limit`; inf if
        the spec gives none).
    joint_acceleration_limit : ndarray, shape (7,)
        Its joint-acceleration limits (rad/s^2; inf if the spec gives none).
    home : ndarray, shape (7,)
    ee_site : int
        Id of the grasp site (the controlled end-effector frame).
    robot_geom : ndarray of bool, shape (ngeom,)
        Collision geoms of the arm and the hand.
    part_of_geom : ndarray of int, shape (ngeom,)
        Index into :attr:`parts` (``arm``, ``palm``, ``thumb``, ...) or -1.
    object_of_geom : ndarray of int, shape (ngeom,)
        Index into :attr:`object_names` or -1.
    grasp_type, target : str
        Current grasp type and target object (perturbation events change them).
    """

    def __init__(self, model: mujoco.MjModel, arm: ArmSpec, hand: HandSpec,
                 objects: Sequence[SceneObject], *, grasp_type: str | None = None,
                 target: str | None = None) -> None:
        self.model = model
        self.data = mujoco.MjData(model)
        self.arm, self.hand = arm, hand
        self.objects = {o.name: o for o in objects}
        joints = [model.joint(name) for name in arm.joints]
        self.arm_qpos = np.array([int(model.jnt_qposadr[j.id]) for j in joints], dtype=np.intp)
        self.arm_dof = np.array([int(model.jnt_dofadr[j.id]) for j in joints], dtype=np.intp)
        self.lower = np.array([model.jnt_range[j.id, 0] for j in joints])
        self.upper = np.array([model.jnt_range[j.id, 1] for j in joints])
        act_of_joint = {int(model.actuator_trnid[a, 0]): a for a in range(model.nu)}
        missing = [j.name for j in joints if j.id not in act_of_joint]
        if missing:
            raise ParameterError(f"arm {arm.name!r}: joints without a motor: {missing}")
        self.arm_act = np.array([act_of_joint[j.id] for j in joints], dtype=np.intp)
        self.torque_limit = np.abs(model.actuator_ctrlrange[self.arm_act]).min(axis=1)
        self.joint_speed_limit = (np.array(arm.joint_speed_limit, dtype=float) if arm.joint_speed_limit
                                  else np.full(len(joints), np.inf))
        self.joint_acceleration_limit = (np.array(arm.joint_acceleration_limit, dtype=float)
                                         if arm.joint_acceleration_limit else np.full(len(joints), np.inf))
        self.home = np.array(arm.home, dtype=float)
        if np.any(self.home < self.lower) or np.any(self.home > self.upper):
            raise ParameterError(f"arm {arm.name!r}: home pose outside the joint limits")
        self.ee_site = model.site(GRASP_SITE).id
        self.fingers = FingerMap(hand, model, HAND_PREFIX)
        self._index_geoms()
        self._index_objects()
        self.grasp_type = grasp_type or hand.grasp_types[0].name
        hand.grasp_type(self.grasp_type)
        free = [n for n, o in self.objects.items() if o.free]
        self.target = target if target is not None else (free[0] if free else None)
        if self.target is not None and self.target not in self.objects:
            raise ParameterError(f"target={self.target!r} is not an object of the scene")
        self.reset()

    def _index_geoms(self) -> None:
        m = self.model
        arm_root = m.body("base").id
        body_part = {}
        self.parts = ("arm",) + tuple(self.hand.fingers)
        for k, names in enumerate(self.hand.fingers.values(), start=1):
            for name in names:
                body_part[m.body(HAND_PREFIX + name).id] = k
        self.robot_geom = np.zeros(m.ngeom, dtype=bool)
        self.part_of_geom = np.full(m.ngeom, -1, dtype=np.intp)
        collides = (m.geom_contype != 0) | (m.geom_conaffinity != 0)
        for g in range(m.ngeom):
            body = int(m.geom_bodyid[g])
            root = body
            while root != 0 and m.body_parentid[root] != 0:
                root = int(m.body_parentid[root])
            if root != arm_root or not collides[g]:
                continue
            self.robot_geom[g] = True
            self.part_of_geom[g] = body_part.get(body, 0)
        self.hand_bodies = np.array(sorted(body_part), dtype=np.intp)

    def _index_objects(self) -> None:
        m = self.model
        self.handles: dict[str, ObjectHandle] = {}
        self.object_names = tuple(self.objects)
        self.object_of_geom = np.full(m.ngeom, -1, dtype=np.intp)
        for k, (name, obj) in enumerate(self.objects.items()):
            qadr = dadr = weld = mocap = None
            body = m.body(name).id
            if obj.free:
                joint = m.joint(f"{name}/free").id
                qadr, dadr = int(m.jnt_qposadr[joint]), int(m.jnt_dofadr[joint])
            if obj.held:
                weld = m.equality(f"{name}/hold").id
                mocap = int(m.body_mocapid[m.body(f"{name}/anchor").id])
            self.handles[name] = ObjectHandle(name, body, qadr, dadr, weld, mocap)
            for g in range(m.ngeom):
                b = int(m.geom_bodyid[g])
                if m.body(b).name == name or m.body(b).name.startswith(name + "_"):
                    if m.geom_contype[g] or m.geom_conaffinity[g]:
                        self.object_of_geom[g] = k
        self.free_objects = tuple(n for n, o in self.objects.items() if o.free)

    # ------------------------------------------------------------------ state
    def reset(self, q: np.ndarray | None = None, fingers: np.ndarray | None = None,
              grasp_type: str | None = None) -> None:
        """Reset time, objects and welds; put the arm at ``q`` (default home) at rest and
        the fingers at ``fingers`` (6,) (default open)."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        if grasp_type is not None:
            self.hand.grasp_type(grasp_type)
            self.grasp_type = grasp_type
        q = self.home if q is None else np.asarray(q, float)
        self.check_q(q)
        d.qpos[self.arm_qpos] = q
        f = np.zeros(FINGER_DIM) if fingers is None else np.asarray(fingers, float)
        self.virtual_fingers = f.copy()
        targets = self.fingers.joint_targets(f, self.grasp_type)
        d.qpos[self.fingers.qpos_adr] = targets
        d.ctrl[self.fingers.actuators] = targets
        mujoco.mj_forward(m, d)

    def check_q(self, q: np.ndarray) -> None:
        """Raise ParameterError unless ``q`` is a (7,) configuration inside the limits."""
        if q.shape != self.lower.shape or not np.all(np.isfinite(q)):
            raise ParameterError(f"q must be a finite array of shape {self.lower.shape}, got "
                                 f"{q.shape}")
        bad = np.flatnonzero((q < self.lower - 1e-9) | (q > self.upper + 1e-9))
        if bad.size:
            j = int(bad[0])
            raise ParameterError(
                f"q[{j}]={q[j]:.4f} rad is outside the joint limits "
                f"[{self.lower[j]:.4f}, {self.upper[j]:.4f}] of {self.arm.joints[j]}"
            )

    @property
    def q(self) -> np.ndarray:
        """Current arm configuration (7,) (a copy)."""
        return self.data.qpos[self.arm_qpos].copy()

    def finger_state(self) -> np.ndarray:
        """Current 6-D finger state (normalised curls)."""
        return self.fingers.read(self.data.qpos, self.virtual_fingers, self.grasp_type)

    def object_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and quaternion (4,) w, x, y, z of object ``name``."""
        body = self._handle(name).body
        return self.data.xpos[body].copy(), self.data.xquat[body].copy()

    def set_object_pose(self, name: str, position, quat=None) -> None:
        """Move free object ``name`` (and its anchor, if held) at rest to a new pose."""
        h = self._handle(name)
        if h.qpos_adr is None:
            raise ParameterError(f"object {name!r} is static and cannot be moved")
        d = self.data
        pos = np.asarray(position, float)
        quat = d.qpos[h.qpos_adr + 3:h.qpos_adr + 7].copy() if quat is None else np.asarray(quat)
        d.qpos[h.qpos_adr:h.qpos_adr + 3] = pos
        d.qpos[h.qpos_adr + 3:h.qpos_adr + 7] = quat / np.linalg.norm(quat)
        d.qvel[h.dof_adr:h.dof_adr + 6] = 0.0
        if h.mocap is not None:
            d.mocap_pos[h.mocap] = pos
            d.mocap_quat[h.mocap] = d.qpos[h.qpos_adr + 3:h.qpos_adr + 7]

    def release(self, name: str) -> None:
        """Release held object ``name`` so it falls freely."""
        h = self._handle(name)
        if h.weld is None:
            raise ParameterError(f"object {name!r} is not held (build it with hold=True)")
        self.data.eq_active[h.weld] = 0

    def site_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and quaternion (4,) of site ``name`` (current data)."""
        site = self.model.site(name).id
        return (self.data.site_xpos[site].copy(),
                matrix_to_quat(self.data.site_xmat[site].reshape(3, 3)))

    def _handle(self, name: str) -> ObjectHandle:
        if name not in self.handles:
            raise ParameterError(f"object {name!r} is not in the scene; objects are "
                                 f"{list(self.handles)}")
        return self.handles[name]
