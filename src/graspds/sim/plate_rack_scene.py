"""The second everyday task of the constraint paper (seed 001, Sec. III-C, dishware
collection): a Panda with its gripper takes a plate by its rim from a board and lowers
it into a slot of a plate rack whose pins lean.

The rack is a :class:`~graspds.sim.objects.BoltSlot` with a straight centreline (the
slot between two rows of pins) and ``lean``: every pin is tilted by ``lean`` about the
rows' direction, so the slot is a slanted slab. A plate enters it only tilted by
``lean`` (orientation) while moving down along the pins, i.e. sideways by
``tan(lean)`` per unit of height (position): descent and tilt are coupled in the
vertical plane across the rows, where the bolt channel couples heading and position in
the horizontal plane.

Geometry (defaults of :class:`PlateRackConfig`, m unless stated):

* The plate is a :class:`~graspds.sim.objects.ToolOnBoard` with a hanging fin: the rim
  (handle, radius 0.012, half length 0.05) along the plate's x axis and, hanging from
  its front end, the plate itself, 0.12 long, 0.008 thick and 0.11 tall; it rests on
  two blocks 0.105 tall. The gripper takes the rim from above as it takes the tool.
* The rack's frame has its origin at ``slot_position`` on the table, its x axis (turned
  by ``slot_yaw`` about world z) along the rows; pins (radius 0.005, 0.12 long, every
  0.03 along 0.18 m) lean by ``lean`` = 25 deg towards the frame's +y, with a slot
  ``gap`` = 0.024 wide between their surfaces measured perpendicular to the pins.
* The tip (the plate's front edge, half-way down) follows :attr:`PlateRackScene.path`,
  a line in the rack's cross-section plane (rack (y, z), m) down the slot's mid-plane;
  its arc length ``s`` is the depth of the plate's bottom edge below the pin tops along
  the pins: 0 at the entry, ``depth`` = 0.08 at the target, ``-via_back`` = -0.025 at
  the via pose (the bottom edge 2.5 cm above the pin tops).

Clearances (:meth:`PlateRackScene.clearances`): (gap - thickness) / 2 = 8 mm per side;
a plate inserted ``d`` deep with a tilt error theta needs ``d sin(theta) + t cos(theta)``
across the slot, equal to the gap at theta = 11.5 deg for d = 0.08 (the target depth);
an upright plate (theta = lean) jams once 3.9 cm in, and a correctly tilted plate that
goes straight down instead of along the pins meets a row after 1.9 cm of descent.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry import exp_so3
from .objects import BoltSlot, ToolOnBoard
from .slot_path import SlotPath
from .tool_path_scene import Pose, ToolPathScene, place_tool


def _roll_matrix(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


@dataclass(frozen=True)
class PlateRackConfig:
    """Parameters of the plate-rack scene (m and rad; see the module docstring).

    Attributes
    ----------
    slot_position : (float, float)
        World (x, y) of the rack frame's origin (the centreline's start at the pins'
        base).
    slot_yaw : float
        Heading of the rack frame about world z (its x axis along the rows).
    board_position, board_top, tool_offset, tool_yaw :
        Where the plate rests (as :class:`~graspds.sim.tool_path_scene.ToolPathConfig`).
    gap, bolt_radius, bolt_height, bolt_spacing : float
        Slot width between pin surfaces (perpendicular to the pins), pin radius, length
        and spacing along the rows.
    row_length : float
        Length of the rows (m, along the rack's x).
    lean : float
        Tilt of the pins (rad) towards the rack's +y.
    tip_along : float
        Rack-frame x (m) of the plate's front edge in the slot.
    depth : float
        Depth (m, along the pins) of the plate's bottom edge below the pin tops at the
        target.
    via_back : float
        Height (m, along the pins) of the bottom edge above the pin tops at the via pose.
    grasp_depth : float
        How far below the rim's axis the grasp frame sits in a grasp.
    flip : bool
        Use the gripper's other symmetric top grasp.
    timestep : float
        Physics step (s).
    """

    slot_position: tuple[float, float] = (0.50, -0.10)
    slot_yaw: float = float(np.pi / 2)
    board_position: tuple[float, float] = (0.42, -0.36)
    board_top: float = 0.02
    tool_offset: tuple[float, float] = (0.0, 0.0)
    tool_yaw: float = float(np.pi / 2)
    gap: float = 0.024
    bolt_radius: float = 0.005
    bolt_height: float = 0.12
    bolt_spacing: float = 0.03
    row_length: float = 0.18
    lean: float = float(np.deg2rad(25.0))
    tip_along: float = 0.15
    depth: float = 0.08
    via_back: float = 0.025
    grasp_depth: float = 0.005
    flip: bool = False
    timestep: float = 0.001
    tool: ToolOnBoard = field(default_factory=lambda: ToolOnBoard(
        "plate", position=(0.0, 0.0, 0.0), handle_radius=0.012, handle_half_length=0.05,
        blade_half_size=(0.06, 0.004, 0.055), blade_hangs=True, rest_height=0.105,
        board_half_size=(0.09, 0.12, 0.01), mass=0.15, rgba=(0.92, 0.92, 0.88, 1.0)))

    name = "plate_rack"
    """Task name (demo-set names, bench summaries)."""

    def slot(self) -> BoltSlot:
        """The rack: a straight :class:`BoltSlot` with leaning pins."""
        return BoltSlot("rack", position=(*self.slot_position, 0.0),
                        path=((0.0, 0.0), (self.row_length, 0.0)), gap=self.gap,
                        bolt_radius=self.bolt_radius, bolt_height=self.bolt_height,
                        spacing=self.bolt_spacing, site_height=self.bolt_height / 2,
                        yaw=self.slot_yaw, lean=self.lean)

    def board_tool(self) -> ToolOnBoard:
        """The plate on its board, placed by this configuration."""
        return place_tool(self.tool, self.board_position, self.board_top, self.tool_offset,
                          self.tool_yaw)

    def make_scene(self) -> "PlateRackScene":
        """The compiled scene of this configuration."""
        return PlateRackScene(self)


class PlateRackScene(ToolPathScene):
    """The compiled plate-rack scene and its task geometry (module docstring).

    Parameters
    ----------
    config : PlateRackConfig

    Attributes
    ----------
    path : SlotPath
        The tip's path in the rack's cross-section plane, (rack y, rack z) in m.
    pin_axis : ndarray (3,)
        Unit pin axis (base to top) in the rack frame.
    rack_rotation, rack_origin : ndarray (3, 3), ndarray (3,)
        The rack frame in the world: world = ``rack_rotation @ local + rack_origin``.
    Others as :class:`~graspds.sim.tool_path_scene.ToolPathScene` (``slot`` is the
    rack, ``bolt_geoms`` its pins, ``tool`` the plate, ``fin_length`` the plate's
    length).
    """

    def __init__(self, config: PlateRackConfig = PlateRackConfig()) -> None:
        lean = config.lean
        self.pin_axis = np.array([0.0, np.sin(lean), np.cos(lean)])
        self.rack_rotation = exp_so3(np.array([0.0, 0.0, config.slot_yaw]))
        self.rack_origin = np.array([*config.slot_position, 0.0])
        super().__init__(config)

    def _tip_path(self) -> SlotPath:
        """Down the slot's mid-plane from the entry (bottom edge at the pin tops) to the
        target depth, in (rack y, rack z)."""
        axis = self.pin_axis[1:]
        top = (self.config.bolt_height + self.tool.blade_half_size[2]) * axis
        return SlotPath([top, top - self.config.depth * axis])

    def _to_world(self, local: np.ndarray) -> np.ndarray:
        """Rack-frame point (3,) to world (m)."""
        return self.rack_rotation @ local + self.rack_origin

    def tip_progress(self) -> tuple[float, float]:
        """(depth of the plate's bottom edge below the pin tops along the pins, distance
        of the tip from the slot's mid-line in the cross-section plane) (m), from the
        tip's position."""
        local = self.rack_rotation.T @ (self.tip_position() - self.rack_origin)
        return self.path.project(local[1:])

    def tool_pose_at(self, s: float, heading_offset: float = 0.0,
                     lateral: float = 0.0) -> Pose:
        """Plate pose with its bottom edge ``s`` m below the pin tops along the pins
        (negative: above), the tip on the slot's mid-line shifted ``lateral`` m across
        the slot (perpendicular to the pins, towards the rack's +y at zero lean), rows
        and plate aligned, the plate tilted by ``lean + heading_offset`` (rad) about the
        rows' direction (the rotation is about the tip)."""
        tip_yz = self.path.point(s)
        if lateral:
            t = self.path.tangent(s)
            tip_yz = tip_yz + lateral * np.array([-t[1], t[0]])
        R_tool = self.rack_rotation @ _roll_matrix(-(self.config.lean + heading_offset))
        tip = self._to_world(np.array([self.config.tip_along, *tip_yz]))
        return tip - R_tool @ self._tip, R_tool

    def off_path_tool_poses(self) -> tuple[Pose, Pose]:
        """Start and end plate poses of the ``"off_path"`` fail demonstration: from the
        via pose straight down (the tilt right, the descent not along the pins) to the
        target's height."""
        p0, R0 = self.tool_pose_at(-self.config.via_back)
        drop = (self.config.via_back + self.config.depth) * self.pin_axis[2]
        return (p0, R0), (p0 - np.array([0.0, 0.0, drop]), R0)

    def clearances(self) -> dict[str, float]:
        """Clearances (m) and jamming errors of the plate in the slot (module docstring):
        ``per_side`` (m); ``jam_tilt`` (rad), the tilt error that fills the gap at the
        target depth; ``upright_jam_depth`` (m), the depth at which an untilted plate
        moving along the pins fills it; ``straight_down_jam_drop`` (m), the descent
        after the entry at which a correctly tilted plate going straight down meets a
        row; ``pin_top_to_rim`` (m, along the pins), how far the rim's underside stays
        above the pin tops at the target."""
        t = 2.0 * self.tool.blade_half_size[1]
        g, d, lean = self.config.gap, self.config.depth, self.config.lean
        side = (g - t) / 2.0
        jam = float(np.arcsin(g / np.hypot(d, t)) - np.arctan2(t, d))
        return {"per_side": side, "jam_tilt": jam,
                "upright_jam_depth": float((g - t * np.cos(lean)) / np.sin(lean)),
                "straight_down_jam_drop": float(side / np.sin(lean)),
                "pin_top_to_rim": 2 * self.tool.blade_half_size[2] - d - self.tool.handle_radius}


__all__ = ["PlateRackConfig", "PlateRackScene"]
