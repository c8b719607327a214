"""Objects a scene is built from: a table, graspable objects and static obstacles.

Every object is a small frozen dataclass whose pose is a parameter; :meth:`build` adds
it to a :class:`mujoco.MjSpec`. Graspable objects are free bodies (a free joint) named
after the object; ``held=True`` welds one to an invisible mocap anchor, so it floats
until a :class:`graspds.sim.perturbations.DropObject` event releases it (free fall).
Named sites ``"<object>/<part>"`` mark graspable parts and task frames (a pitcher's
handle, a tool's grip, a window's centre, a slot's entry).

Obstacles have real thickness (``>= MIN_THICKNESS``): MuJoCo's capsule-box test can miss
a capsule that passes through a very thin box, so thin walls are refused.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import ParameterError
from ..geometry import quat_exp
from .slot_path import SlotPath

MIN_THICKNESS = 0.01  # m
#: Geom group of object geoms (rendered; the robot's collision twins, group 0, are not).
VISIBLE_GROUP = 2
_BOX = mujoco.mjtGeom.mjGEOM_BOX
_SPHERE = mujoco.mjtGeom.mjGEOM_SPHERE
_CYLINDER = mujoco.mjtGeom.mjGEOM_CYLINDER
_CAPSULE = mujoco.mjtGeom.mjGEOM_CAPSULE

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


def _yaw_quat(yaw: float) -> list[float]:
    return quat_exp([0.0, 0.0, float(yaw)]).tolist()


def _check_positive(owner: str, **values: float) -> None:
    for key, value in values.items():
        if not np.all(np.asarray(value, float) > 0):
            raise ParameterError(f"{owner}: {key}={value!r} must be > 0")


def _check_thickness(owner: str, thickness: float) -> None:
    if thickness < MIN_THICKNESS:
        raise ParameterError(
            f"{owner}: thickness={thickness} m is below {MIN_THICKNESS} m; thin boxes can be "
            "tunnelled in collision checks, give the obstacle real thickness"
        )


@dataclass(frozen=True)
class SceneObject:
    """Base of every scene object: a unique ``name`` and a world ``position`` (m)."""

    name: str
    position: Vec3

    #: True for objects with a free joint (graspable, movable).
    free = False

    @property
    def held(self) -> bool:
        """Whether the object starts welded in place (floating) until dropped."""
        return False

    def build(self, spec: mujoco.MjSpec) -> None:
        """Add the object's bodies, geoms and sites to ``spec``."""
        raise NotImplementedError


@dataclass(frozen=True)
class _FreeObject(SceneObject):
    """A graspable rigid body with a free joint: sliding ``friction`` and
    ``rolling_friction`` (m) against whatever it touches.

    ``grasp_point`` (object frame, m; default None: the centre of mass) is the part a
    grasp must hold: the enclosure test of :mod:`graspds.sim.grasp` asks for it to
    lie inside the hand (site ``"<name>/grasp"``), e.g. the pinched part near a tool's
    top rather than its middle."""

    quat: Quat = (1.0, 0.0, 0.0, 0.0)
    mass: float = 0.1
    rgba: tuple[float, float, float, float] = (0.85, 0.2, 0.15, 1.0)
    friction: float = 1.0
    rolling_friction: float = 0.002
    hold: bool = False
    grasp_point: Vec3 | None = None

    free = True

    @property
    def held(self) -> bool:
        return self.hold

    def _body(self, spec: mujoco.MjSpec) -> mujoco.MjsBody:
        _check_positive(self.name, mass=self.mass)
        body = spec.worldbody.add_body(name=self.name, pos=list(self.position),
                                       quat=list(self.quat))
        body.add_freejoint(name=f"{self.name}/free")
        if self.grasp_point is not None:
            point = np.asarray(self.grasp_point, float)
            if point.shape != (3,) or not np.all(np.isfinite(point)):
                raise ParameterError(f"{self.name}: grasp_point must be a finite (3,) point in "
                                     f"the object frame (m), got {self.grasp_point!r}")
            body.add_site(name=f"{self.name}/grasp", pos=point.tolist(), size=[0.005, 0, 0],
                          group=3)
        return body

    def _geom(self, body: mujoco.MjsBody, **kwargs) -> mujoco.MjsGeom:
        kwargs.setdefault("rgba", list(self.rgba))
        return body.add_geom(group=VISIBLE_GROUP, condim=6,
                             friction=[self.friction, 0.01, self.rolling_friction], **kwargs)


@dataclass(frozen=True)
class Sphere(_FreeObject):
    """A ball of ``radius`` (m) and ``mass`` (kg); site ``"<name>/center"``."""

    radius: float = 0.035

    def build(self, spec: mujoco.MjSpec) -> None:
        _check_positive(self.name, radius=self.radius)
        body = self._body(spec)
        self._geom(body, name=f"{self.name}/geom", type=_SPHERE, size=[self.radius, 0, 0],
                   mass=self.mass)
        body.add_site(name=f"{self.name}/center", size=[0.005, 0, 0], group=3)


@dataclass(frozen=True)
class Box(_FreeObject):
    """A free box with half extents ``half_size`` (m); site ``"<name>/center"``."""

    half_size: Vec3 = (0.03, 0.03, 0.03)

    def build(self, spec: mujoco.MjSpec) -> None:
        _check_positive(self.name, half_size=self.half_size)
        body = self._body(spec)
        self._geom(body, name=f"{self.name}/geom", type=_BOX, size=list(self.half_size),
                   mass=self.mass)
        body.add_site(name=f"{self.name}/center", size=[0.005, 0, 0], group=3)


@dataclass(frozen=True)
class Cylinder(_FreeObject):
    """An upright free cylinder (``radius``, ``half_height`` in m), e.g. a glass or a
    screwdriver handle; site ``"<name>/center"``."""

    radius: float = 0.03
    half_height: float = 0.06

    def build(self, spec: mujoco.MjSpec) -> None:
        _check_positive(self.name, radius=self.radius, half_height=self.half_height)
        body = self._body(spec)
        self._geom(body, name=f"{self.name}/geom", type=_CYLINDER,
                   size=[self.radius, self.half_height, 0], mass=self.mass)
        body.add_site(name=f"{self.name}/center", size=[0.005, 0, 0], group=3)


@dataclass(frozen=True)
class Pitcher(_FreeObject):
    """A pitcher/glass-like object with several graspable parts.

    An upright cylindrical body (``radius``, ``half_height``) with a handle on its +x
    side (rotate with ``quat``). Grasp sites (object frame): ``"<name>/body"`` on the
    body's -x side, ``"<name>/handle"`` at the handle's grip bar and ``"<name>/rim"`` at
    the centre of the top rim.
    """

    radius: float = 0.04
    half_height: float = 0.08
    mass: float = 0.25
    rgba: tuple[float, float, float, float] = (0.2, 0.45, 0.85, 1.0)

    HANDLE_REACH = 0.045
    """Distance of the handle's grip bar from the body's surface (m)."""

    def grasp_sites(self) -> dict[str, tuple[float, float, float]]:
        """Object-frame positions (m) of the grasp sites: ``body``, ``handle``, ``rim``."""
        r, h = self.radius, self.half_height
        return {"body": (-r, 0.0, 0.0), "handle": (r + self.HANDLE_REACH, 0.0, 0.0), "rim": (0.0, 0.0, h)}

    def build(self, spec: mujoco.MjSpec) -> None:
        _check_positive(self.name, radius=self.radius, half_height=self.half_height)
        body = self._body(spec)
        r, h = self.radius, self.half_height
        self._geom(body, name=f"{self.name}/body", type=_CYLINDER, size=[r, h, 0],
                   mass=0.8 * self.mass)
        reach, bar = self.HANDLE_REACH, 0.008
        handle = dict(type=_CAPSULE, mass=0.2 * self.mass / 3)
        self._geom(body, name=f"{self.name}/handle_top", size=[bar, 0, 0],
                   fromto=[r - 0.005, 0, 0.6 * h, r + reach, 0, 0.6 * h], **handle)
        self._geom(body, name=f"{self.name}/handle_bottom", size=[bar, 0, 0],
                   fromto=[r - 0.005, 0, -0.6 * h, r + reach, 0, -0.6 * h], **handle)
        self._geom(body, name=f"{self.name}/handle_grip", size=[bar, 0, 0],
                   fromto=[r + reach, 0, -0.6 * h, r + reach, 0, 0.6 * h], **handle)
        for site, pos in self.grasp_sites().items():
            body.add_site(name=f"{self.name}/{site}", pos=list(pos), size=[0.006, 0, 0], group=3)


@dataclass(frozen=True)
class Dumbbell(_FreeObject):
    """Two balls joined by a bar: an object with two grasp points (thesis Fig. 3.12).

    Balls of ``handle_radius`` (m) centred at ``(-half_length, 0, 0)`` and
    ``(+half_length, 0, 0)`` (object frame) on a capsule bar of ``bar_radius`` along x;
    each ball weighs ``0.4 mass``, the bar ``0.2 mass`` (kg). Grasp sites
    ``"<name>/grasp/a"`` (-x ball) and ``"<name>/grasp/b"`` (+x ball) at the balls'
    centres: a grasp of either holds it (:func:`graspds.sim.grasp.enclosure_margin`).
    """

    half_length: float = 0.09
    handle_radius: float = 0.035
    bar_radius: float = 0.008
    mass: float = 0.12
    rgba: tuple[float, float, float, float] = (0.9, 0.55, 0.1, 1.0)

    def grasp_sites(self) -> dict[str, tuple[float, float, float]]:
        """Object-frame centres (m) of the two balls: ``a`` (-x), ``b`` (+x)."""
        return {"a": (-self.half_length, 0.0, 0.0), "b": (self.half_length, 0.0, 0.0)}

    def build(self, spec: mujoco.MjSpec) -> None:
        _check_positive(self.name, half_length=self.half_length, handle_radius=self.handle_radius,
                        bar_radius=self.bar_radius)
        if self.bar_radius >= self.handle_radius:
            raise ParameterError(f"{self.name}: bar_radius={self.bar_radius} must be below "
                                 f"handle_radius={self.handle_radius}")
        body = self._body(spec)
        L = self.half_length
        self._geom(body, name=f"{self.name}/bar", type=_CAPSULE, size=[self.bar_radius, 0, 0],
                   fromto=[-L, 0, 0, L, 0, 0], mass=0.2 * self.mass)
        for site, pos in self.grasp_sites().items():
            self._geom(body, name=f"{self.name}/ball_{site}", type=_SPHERE,
                       size=[self.handle_radius, 0, 0], pos=list(pos), mass=0.4 * self.mass)
            body.add_site(name=f"{self.name}/grasp/{site}", pos=list(pos), size=[0.005, 0, 0], group=3)


@dataclass(frozen=True)
class ToolOnBoard(_FreeObject):
    """A tool lying on a board (constraint paper, Fig. 4): a cylindrical handle along the
    tool's x axis and a flat blade at its +x end, resting on a static board.

    ``position`` is the board's top-centre; the tool lies on it at ``tool_offset`` (m,
    board frame) with heading ``tool_yaw`` (rad). Sites: ``"<name>/grip"`` (handle centre),
    ``"<name>/tip"`` (blade tip), ``"<name>_board/top"``.

    With ``blade_hangs`` the blade is a vertical fin (half sizes ``blade_half_size`` =
    (half length along x, half thickness, half height)) hanging from the handle's front
    end, its top edge at the handle axis, and the tool rests on two blocks
    ``rest_height`` (m) tall under the handle's ends so that the fin clears the board
    (the tool of the bolt-channel experiment: the hand holds the handle above the bolts
    while the fin runs between them). The tip site is then at the fin's front edge,
    half-way down.
    """

    board_half_size: Vec3 = (0.15, 0.1, 0.01)
    tool_offset: Vec3 = (0.0, 0.0, 0.0)
    tool_yaw: float = 0.0
    handle_radius: float = 0.015
    handle_half_length: float = 0.06
    blade_half_size: Vec3 = (0.04, 0.012, 0.004)
    mass: float = 0.15
    rgba: tuple[float, float, float, float] = (0.95, 0.6, 0.1, 1.0)
    blade_hangs: bool = False
    rest_height: float = 0.0

    def tip_offset(self) -> np.ndarray:
        """Tip site position (3,) in the tool frame (m)."""
        hl, hr = self.handle_half_length, self.handle_radius
        lx, _, lz = self.blade_half_size
        if self.blade_hangs:
            return np.array([hl + 2 * lx, 0.0, -lz])
        return np.array([hl + hr + 2 * lx, 0.0, -hr + lz])

    def _blade_centre(self) -> list[float]:
        hl, hr = self.handle_half_length, self.handle_radius
        lx, _, lz = self.blade_half_size
        return [hl + lx, 0.0, -lz] if self.blade_hangs else [hl + hr + lx, 0.0, -hr + lz]

    def tool_position(self) -> np.ndarray:
        """World position (3,) of the tool frame (handle centre) at rest (m)."""
        ox, oy, oz = self.tool_offset
        px, py, pz = self.position
        return np.array([px + ox, py + oy, pz + oz + self.rest_height + self.handle_radius])

    def build(self, spec: mujoco.MjSpec) -> None:
        if self.blade_hangs:
            clearance = self.rest_height + self.handle_radius - 2 * self.blade_half_size[2]
            if clearance <= 0:
                raise ParameterError(
                    f"{self.name}: the hanging blade reaches {-clearance:.3f} m into the "
                    "board; raise rest_height above 2 blade_half_size[2] - handle_radius")
        elif self.rest_height != 0:
            raise ParameterError(f"{self.name}: rest_height={self.rest_height} needs "
                                 "blade_hangs=True (a flat blade lies on the board)")
        _check_positive(self.name, board_half_size=self.board_half_size,
                        handle_radius=self.handle_radius,
                        handle_half_length=self.handle_half_length,
                        blade_half_size=self.blade_half_size)
        _check_thickness(f"{self.name} board", 2 * self.board_half_size[2])
        bx, by, bz = self.board_half_size
        px, py, pz = self.position
        board = spec.worldbody.add_body(name=f"{self.name}_board", pos=[px, py, pz - bz])
        board.add_geom(name=f"{self.name}_board/geom", group=VISIBLE_GROUP, type=_BOX,
                       size=[bx, by, bz],
                       rgba=[0.55, 0.4, 0.25, 1])
        board.add_site(name=f"{self.name}_board/top", pos=[0, 0, bz], size=[0.006, 0, 0],
                       group=3)
        ox, oy, oz = self.tool_offset
        hr, hl = self.handle_radius, self.handle_half_length
        if self.rest_height > 0:
            rest = self.rest_height / 2
            _check_thickness(f"{self.name} rest", 2 * rest)
            c, sn = np.cos(self.tool_yaw), np.sin(self.tool_yaw)
            for k, u in enumerate((-0.75 * hl, 0.75 * hl)):
                board.add_geom(name=f"{self.name}_board/rest{k}", group=VISIBLE_GROUP,
                               type=_BOX, size=[0.008, 0.025, rest],
                               pos=[ox + c * u, oy + sn * u, bz + oz + rest],
                               quat=_yaw_quat(self.tool_yaw), rgba=[0.45, 0.32, 0.2, 1])
        body = spec.worldbody.add_body(name=self.name, pos=self.tool_position().tolist(),
                                       quat=_yaw_quat(self.tool_yaw))
        body.add_freejoint(name=f"{self.name}/free")
        self._geom(body, name=f"{self.name}/handle", type=_CAPSULE, size=[hr, 0, 0],
                   fromto=[-hl, 0, 0, hl, 0, 0], mass=0.6 * self.mass)
        lx, ly, lz = self.blade_half_size
        self._geom(body, name=f"{self.name}/blade", type=_BOX, size=[lx, ly, lz],
                   pos=self._blade_centre(), mass=0.4 * self.mass,
                   rgba=[0.7, 0.7, 0.75, 1])
        body.add_site(name=f"{self.name}/grip", size=[0.006, 0, 0], group=3)
        body.add_site(name=f"{self.name}/tip", pos=self.tip_offset().tolist(),
                      size=[0.006, 0, 0], group=3)


@dataclass(frozen=True)
class Table(SceneObject):
    """A static table; ``position`` is the centre of its top surface (m)."""

    name: str = "table"
    position: Vec3 = (0.4, 0.0, 0.0)
    half_size: tuple[float, float] = (0.65, 0.7)
    thickness: float = 0.04
    leg_height: float = 0.7
    rgba: tuple[float, float, float, float] = (0.62, 0.5, 0.38, 1.0)

    def build(self, spec: mujoco.MjSpec) -> None:
        _check_positive(self.name, half_size=self.half_size, leg_height=self.leg_height)
        _check_thickness(self.name, self.thickness)
        hx, hy = self.half_size
        t = self.thickness / 2
        body = spec.worldbody.add_body(name=self.name, pos=list(self.position))
        body.add_geom(name=f"{self.name}/top", group=VISIBLE_GROUP, type=_BOX,
                      size=[hx, hy, t], pos=[0, 0, -t], rgba=list(self.rgba))
        leg = self.leg_height / 2
        for sx in (-1, 1):
            for sy in (-1, 1):
                body.add_geom(type=_BOX, size=[0.025, 0.025, leg], contype=0, conaffinity=0,
                              pos=[sx * (hx - 0.05), sy * (hy - 0.05), -2 * t - leg],
                              rgba=list(self.rgba), group=1)


@dataclass(frozen=True)
class WallWithWindow(SceneObject):
    """A static wall (normal along world x, rotated by ``yaw``) with a rectangular window.

    ``position`` is the centre of the wall's bottom edge; the window centre is at
    ``window_center`` = (lateral, height) (m) in the wall plane. The wall is four boxes
    framing the window. Site ``"<name>/window"`` marks the window centre.
    """

    width: float = 0.9
    height: float = 0.7
    thickness: float = 0.04
    window_center: tuple[float, float] = (0.0, 0.35)
    window_size: tuple[float, float] = (0.3, 0.25)
    yaw: float = 0.0
    rgba: tuple[float, float, float, float] = (0.75, 0.75, 0.7, 1.0)

    def build(self, spec: mujoco.MjSpec) -> None:
        _check_positive(self.name, width=self.width, height=self.height,
                        window_size=self.window_size)
        _check_thickness(self.name, self.thickness)
        (cy, cz), (wy, wz) = self.window_center, self.window_size
        y0, y1, z1 = -self.width / 2, self.width / 2, self.height
        wy0, wy1, wz0, wz1 = cy - wy / 2, cy + wy / 2, cz - wz / 2, cz + wz / 2
        if not (y0 < wy0 and wy1 < y1 and 0 < wz0 and wz1 < z1):
            raise ParameterError(
                f"{self.name}: window (centre {self.window_center}, size {self.window_size})"
                f" must lie strictly inside the {self.width} x {self.height} m wall"
            )
        body = spec.worldbody.add_body(name=self.name, pos=list(self.position),
                                       quat=_yaw_quat(self.yaw))
        t = self.thickness / 2
        panels = {  # name: (y range, z range)
            "left": ((y0, wy0), (0.0, z1)),
            "right": ((wy1, y1), (0.0, z1)),
            "bottom": ((wy0, wy1), (0.0, wz0)),
            "top": ((wy0, wy1), (wz1, z1)),
        }
        for part, ((ya, yb), (za, zb)) in panels.items():
            body.add_geom(name=f"{self.name}/{part}", group=VISIBLE_GROUP, type=_BOX,
                          rgba=list(self.rgba),
                          size=[t, (yb - ya) / 2, (zb - za) / 2],
                          pos=[0, (ya + yb) / 2, (za + zb) / 2])
        body.add_site(name=f"{self.name}/window", pos=[0, cy, cz], size=[0.006, 0, 0],
                      group=3)


@dataclass(frozen=True)
class BoltSlot(SceneObject):
    """A slot lined with bolts (constraint paper, Fig. 4b): two rows of upright bolts
    along a centreline, leaving a channel of width ``gap`` (m, between the bolts'
    surfaces) for a tool.

    ``path`` holds centreline vertices (x, y) in the slot frame, whose origin is
    ``position`` (the base of the bolts, m) and whose x axis is turned by ``yaw`` (rad)
    about the world z axis; a finely sampled curve (:func:`graspds.sim.slot_path.
    curved_channel_path`) makes a curved channel, in which a long straight tool must
    turn its heading with the path. Bolts stand every ``spacing`` m of centreline arc
    length on both offset curves. Sites ``"<name>/entry"`` and ``"<name>/exit"`` mark
    the path ends at ``site_height`` above the base.

    ``lean`` (rad) tilts every bolt about the centreline's local tangent, its top towards
    the left of the direction of travel (a plate rack's pins: the channel is then a
    slanted slab that a plate enters only tilted by ``lean`` and moving down along the
    bolts, :mod:`graspds.sim.plate_rack_scene`); ``gap`` is measured perpendicular to
    the bolts, so the rows' bases stand ``(gap / 2 + bolt_radius) / cos(lean)`` m from
    the centreline.
    """

    path: tuple[tuple[float, float], ...] = ((0.0, -0.15), (0.0, 0.0), (0.1, 0.12))
    gap: float = 0.05
    bolt_radius: float = 0.006
    bolt_height: float = 0.12
    spacing: float = 0.035
    site_height: float = 0.06
    yaw: float = 0.0
    lean: float = 0.0
    rgba: tuple[float, float, float, float] = (0.6, 0.6, 0.65, 1.0)

    def slot_path(self) -> SlotPath:
        """The centreline as a :class:`~graspds.sim.slot_path.SlotPath` (slot frame)."""
        try:
            return SlotPath(self.path)
        except ParameterError as err:
            raise ParameterError(f"{self.name}: {err}") from None

    def to_world(self, xy: np.ndarray) -> np.ndarray:
        """Slot-frame points (..., 2) to world (x, y) (..., 2) (m)."""
        c, s = np.cos(self.yaw), np.sin(self.yaw)
        rot = np.array([[c, -s], [s, c]])
        return np.asarray(xy, float) @ rot.T + np.asarray(self.position[:2], float)

    def bolt_positions(self) -> np.ndarray:
        """Bolt axis positions (n, 2) at the base, in the slot frame (m)."""
        path = self.slot_path()
        offset = (self.gap / 2 + self.bolt_radius) / np.cos(self.lean)
        return np.concatenate([path.offset(side * offset, self.spacing) for side in (-1, 1)])

    def bolt_axes(self) -> np.ndarray:
        """Unit bolt axes (n, 3), base to top, in the slot frame (same order as
        :meth:`bolt_positions`): ``cos(lean)`` up and ``sin(lean)`` along the left
        normal of the centreline's nearest tangent."""
        path = self.slot_path()
        base = self.bolt_positions()
        normals = []
        for p in base:
            t = path.tangent(path.project(p)[0])
            normals.append([-t[1], t[0]])
        normals = np.asarray(normals)
        return np.column_stack([np.sin(self.lean) * normals, np.full(len(base), np.cos(self.lean))])

    def build(self, spec: mujoco.MjSpec) -> None:
        _check_positive(self.name, gap=self.gap, bolt_radius=self.bolt_radius,
                        bolt_height=self.bolt_height, spacing=self.spacing)
        _check_thickness(f"{self.name} bolt", 2 * self.bolt_radius)
        if not abs(self.lean) < np.deg2rad(60.0):
            raise ParameterError(f"{self.name}: lean={self.lean!r} rad must be within +-60 deg")
        body = spec.worldbody.add_body(name=self.name, pos=list(self.position),
                                       quat=_yaw_quat(self.yaw))
        h = self.bolt_height / 2
        for i, ((x, y), axis) in enumerate(zip(self.bolt_positions(), self.bolt_axes())):
            body.add_geom(name=f"{self.name}/bolt{i}", group=VISIBLE_GROUP, type=_CYLINDER,
                          rgba=list(self.rgba), size=[self.bolt_radius, h, 0],
                          fromto=[x, y, 0.0, *(np.array([x, y, 0.0]) + 2 * h * axis)])
        (x0, y0), (x1, y1) = self.path[0], self.path[-1]
        body.add_site(name=f"{self.name}/entry", pos=[x0, y0, self.site_height],
                      size=[0.006, 0, 0], group=3)
        body.add_site(name=f"{self.name}/exit", pos=[x1, y1, self.site_height],
                      size=[0.006, 0, 0], group=3)


@dataclass(frozen=True)
class Stand(SceneObject):
    """A static post with a three-point cup on top, to present a ball above the table
    (the thesis' reach-to-grasp balls). ``position`` is the post's base (m); a sphere of
    radius r rests on it with its centre at about ``position + (0, 0, height + 0.6 r)``
    for ``cup_radius`` = 0.6 r (see :meth:`ball_position`)."""

    height: float = 0.12
    cup_radius: float = 0.025
    post_radius: float = 0.008
    rgba: tuple[float, float, float, float] = (0.35, 0.35, 0.4, 1.0)

    def ball_position(self, radius: float) -> tuple[float, float, float]:
        """Resting centre of a ball of ``radius`` (m) on the cup."""
        pin = 0.005
        dz = np.sqrt(max((radius + pin) ** 2 - self.cup_radius ** 2, 0.0))
        x, y, z = self.position
        return (x, y, z + self.height + dz)

    def build(self, spec: mujoco.MjSpec) -> None:
        _check_positive(self.name, height=self.height, cup_radius=self.cup_radius,
                        post_radius=self.post_radius)
        body = spec.worldbody.add_body(name=self.name, pos=list(self.position))
        body.add_geom(name=f"{self.name}/post", group=VISIBLE_GROUP, type=_CYLINDER,
                      size=[self.post_radius, self.height / 2, 0], pos=[0, 0, self.height / 2],
                      rgba=list(self.rgba))
        for i in range(3):
            a = 2 * np.pi * i / 3
            body.add_geom(name=f"{self.name}/pin{i}", group=VISIBLE_GROUP, type=_CAPSULE,
                          size=[0.005, 0, 0], rgba=list(self.rgba),
                          fromto=[0, 0, self.height, self.cup_radius * np.cos(a),
                                  self.cup_radius * np.sin(a), self.height])


@dataclass(frozen=True)
class StaticBox(SceneObject):
    """A static box obstacle (half extents ``half_size``, m) with heading ``yaw``."""

    half_size: Vec3 = (0.05, 0.05, 0.05)
    yaw: float = 0.0
    rgba: tuple[float, float, float, float] = (0.5, 0.5, 0.55, 1.0)

    def build(self, spec: mujoco.MjSpec) -> None:
        _check_positive(self.name, half_size=self.half_size)
        _check_thickness(self.name, 2 * min(self.half_size))
        body = spec.worldbody.add_body(name=self.name, pos=list(self.position),
                                       quat=_yaw_quat(self.yaw))
        body.add_geom(name=f"{self.name}/geom", group=VISIBLE_GROUP, type=_BOX,
                      size=list(self.half_size), rgba=list(self.rgba))


__all__ = [
    "MIN_THICKNESS",
    "BoltSlot",
    "Box",
    "Cylinder",
    "Pitcher",
    "SceneObject",
    "Sphere",
    "Stand",
    "StaticBox",
    "Table",
    "ToolOnBoard",
    "WallWithWindow",
]
