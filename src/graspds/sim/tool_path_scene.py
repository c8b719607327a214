"""The constraint paper's experiment scene (seed 001, Sec. III-A, Fig. 4): a Panda with
its gripper takes a tool from a board and runs the tool's fin along a curved channel
lined with long bolts.

Geometry (defaults of :class:`ToolPathConfig`, all in m unless stated):

* The tool (:class:`~graspds.sim.objects.ToolOnBoard` with a hanging fin): a handle
  (radius 0.012, half length 0.05) along the tool's x axis and, hanging from its front
  end, a fin 0.10 long, 0.010 thick and 0.07 tall. It rests on two blocks on a board
  with the handle axis at z = 0.102; the tool frame is the handle's centre.
* The gripper takes the handle from above (palm normal down, fingers closing across the
  handle) ``grasp_depth`` below the handle axis; the handle then lies along the grasp
  frame's y axis (``flip``: along -y, the gripper's other symmetric grasp).
* The slot (:class:`~graspds.sim.objects.BoltSlot`): bolts 0.075 tall (radius 0.006,
  0.03 apart) lining a channel of width ``gap`` = 0.034 between their surfaces along a
  centreline that runs 0.10 straight, turns through 50 deg on a 0.25 radius and runs
  0.06 straight to the exit. Carried with the handle axis at ``carry_height`` = 0.10,
  the fin spans z = 0.03-0.10, so its lower 0.045 runs between the bolts while the
  fingers and the handle (bottom at 0.088) pass 0.013 above the bolt tops.

Clearances of the fin in the channel (:meth:`ToolPathScene.clearances`): on the
straight parts (gap - thickness) / 2 = 12 mm per side; on the arc a fin whose two ends
lie on the centreline bulges towards the inside by its sagitta L^2 / (8 R) = 5 mm, leaving
7 mm; a fin turned by a heading error theta on a straight part needs
``L sin(theta) + t cos(theta)`` = the gap at theta = 14.1 deg, so a tool held or carried
more than ~14 deg off the path's chord direction cannot enter (it jams at the entry
bolts), while the correct heading leaves >= 7 mm on each side.

The task target pose is the grasp-frame pose when the fin's tip reaches the slot's exit
with the nominal grasp (:meth:`ToolPathScene.target_pose`); the via pose has the tip
``via_back`` before the entry, heading along the entry tangent.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .objects import BoltSlot, ToolOnBoard
from .scene import build_scene
from .slot_path import SlotPath, curved_channel_path

Pose = tuple[np.ndarray, np.ndarray]


@dataclass(frozen=True)
class ToolPathConfig:
    """Parameters of the experiment scene (m and rad; see the module docstring).

    Attributes
    ----------
    slot_position : (float, float)
        World (x, y) of the channel's entry (the slot frame's origin).
    slot_yaw : float
        Heading of the slot frame about world z; the channel enters along the slot
        frame's +y and turns towards its +x.
    board_position : (float, float)
        World (x, y) of the board's centre; its top is at ``board_top``.
    tool_offset : (float, float)
        Position of the tool on the board (board frame, m).
    tool_yaw : float
        Heading of the tool's x axis (from the handle to the fin) on the board.
    gap, bolt_radius, bolt_height, bolt_spacing : float
        Channel width between bolt surfaces, bolt radius, height and spacing along
        the centreline.
    entry_length, radius, turn, exit_length : float
        The channel centreline (:func:`~graspds.sim.slot_path.curved_channel_path`).
    carry_height : float
        Height of the handle axis while the fin is in the channel.
    grasp_depth : float
        How far below the handle axis the grasp frame sits in a grasp.
    via_back : float
        Arc length before the entry at which the fin's tip is at the via pose.
    flip : bool
        Use the gripper's other symmetric top grasp (grasp-frame y along -x_tool).
    timestep : float
        Physics step (s).
    """

    slot_position: tuple[float, float] = (0.40, -0.06)
    slot_yaw: float = 0.0
    board_position: tuple[float, float] = (0.42, -0.36)
    board_top: float = 0.02
    tool_offset: tuple[float, float] = (0.0, 0.0)
    tool_yaw: float = np.pi / 2
    gap: float = 0.034
    bolt_radius: float = 0.006
    bolt_height: float = 0.075
    bolt_spacing: float = 0.03
    entry_length: float = 0.10
    radius: float = 0.25
    turn: float = float(np.deg2rad(50.0))
    exit_length: float = 0.06
    carry_height: float = 0.10
    grasp_depth: float = 0.005
    via_back: float = 0.04
    flip: bool = False
    timestep: float = 0.001
    tool: ToolOnBoard = field(default_factory=lambda: ToolOnBoard(
        "tool", position=(0.0, 0.0, 0.0), handle_radius=0.012, handle_half_length=0.05,
        blade_half_size=(0.05, 0.005, 0.035), blade_hangs=True, rest_height=0.07,
        board_half_size=(0.09, 0.12, 0.01), mass=0.15))

    def slot(self) -> BoltSlot:
        """The :class:`BoltSlot` of this configuration."""
        path = curved_channel_path(self.entry_length, self.radius, self.turn,
                                   self.exit_length)
        return BoltSlot("slot", position=(*self.slot_position, 0.0), path=path, gap=self.gap,
                        bolt_radius=self.bolt_radius, bolt_height=self.bolt_height,
                        spacing=self.bolt_spacing,
                        site_height=self.carry_height - self.tool.blade_half_size[2],
                        yaw=self.slot_yaw)

    name = "tool_path"
    """Task name (demo-set names, bench summaries)."""

    def board_tool(self) -> ToolOnBoard:
        """The tool on its board, placed by this configuration."""
        return place_tool(self.tool, self.board_position, self.board_top, self.tool_offset,
                          self.tool_yaw)

    def make_scene(self) -> "ToolPathScene":
        """The compiled scene of this configuration."""
        return ToolPathScene(self)


def place_tool(tool: ToolOnBoard, board_position: tuple[float, float], board_top: float,
               offset: tuple[float, float], yaw: float) -> ToolOnBoard:
    """``tool`` on its board with the top centre at (``board_position``, ``board_top``)
    (m, world), lying at ``offset`` (m, board frame) with heading ``yaw`` (rad)."""
    return replace(tool, position=(*board_position, board_top), tool_offset=(*offset, 0.0),
                   tool_yaw=yaw)


def _yaw_matrix(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class ToolPathScene:
    """The compiled experiment scene and its task geometry.

    The base of the tool-held tasks: the robot takes the tool from its board and
    drives a point of it, the tip, along :attr:`path` from arc length ``-via_back``
    (the via pose) to ``path.length`` (the target), with the tool's pose a function of
    the arc length (:meth:`tool_pose_at`). Subclasses (:class:`~graspds.sim.
    plate_rack_scene.PlateRackScene`) change the path and that function; the monitor,
    the trial runner and the scripted teacher use only this interface.

    Parameters
    ----------
    config : ToolPathConfig

    Attributes
    ----------
    scene : Scene
        Panda + panda_gripper + table + tool on its board + slot.
    config : ToolPathConfig
    slot : BoltSlot
    tool : ToolOnBoard
    path : SlotPath
        The tip's path: here the channel centreline (slot frame).
    tool_geoms, bolt_geoms : ndarray of int
        Geom ids of the tool and of the bolts.
    fin_length : float
        Length (m) of the fin, the part that must follow the channel.
    """

    def __init__(self, config: ToolPathConfig = ToolPathConfig()) -> None:
        self.config = config
        self.slot = config.slot()
        self.tool = config.board_tool()
        self.path = self._tip_path()
        self.scene = build_scene("panda", "panda_gripper", objects=[self.tool, self.slot],
                                 timestep=config.timestep, target=self.tool.name)
        m = self.scene.model
        names = [m.geom(g).name for g in range(m.ngeom)]
        self.tool_geoms = np.array([g for g, n in enumerate(names)
                                    if n.startswith(f"{self.tool.name}/")], dtype=np.intp)
        self.bolt_geoms = np.array([g for g, n in enumerate(names)
                                    if n.startswith(f"{self.slot.name}/bolt")], dtype=np.intp)
        self.tool_body = self.scene.handles[self.tool.name].body
        self.tip_site = m.site(f"{self.tool.name}/tip").id
        self.fin_length = 2.0 * self.tool.blade_half_size[0]
        self._tip = self.tool.tip_offset()
        self._R_slot = _yaw_matrix(config.slot_yaw)

    def _tip_path(self) -> SlotPath:
        """The path of the tip (the channel centreline)."""
        return self.slot.slot_path()

    # ---------------------------------------------------------------- live state
    def tool_pose(self) -> Pose:
        """World position (3,) and rotation (3, 3) of the tool frame (handle centre)."""
        d, b = self.scene.data, self.tool_body
        return d.xpos[b].copy(), d.xmat[b].reshape(3, 3).copy()

    def tip_position(self) -> np.ndarray:
        """World position (3,) of the fin's tip."""
        return self.scene.data.site_xpos[self.tip_site].copy()

    def ee_pose(self) -> Pose:
        """World position (3,) and rotation (3, 3) of the grasp frame."""
        d, s = self.scene.data, self.scene.ee_site
        return d.site_xpos[s].copy(), d.site_xmat[s].reshape(3, 3).copy()

    def tip_progress(self) -> tuple[float, float]:
        """(arc length of the tip's nearest centreline point, lateral distance) (m)."""
        local = self._R_slot[:2, :2].T @ (self.tip_position()[:2]
                                          - np.asarray(self.config.slot_position))
        return self.path.project(local)

    # ---------------------------------------------------------------- geometry
    def grasp_transform(self, along: float = 0.0) -> Pose:
        """Tool frame in the grasp frame, (p (3,), R (3, 3)), for a top grasp of the
        handle at ``along`` m from its centre towards the fin."""
        sign = -1.0 if self.config.flip else 1.0
        # grasp frame axes in the tool frame: x across the handle, y along it, z down.
        R_tool_ee = np.array([[0.0, sign, 0.0], [sign, 0.0, 0.0], [0.0, 0.0, -1.0]]).T
        p_tool_ee = np.array([along, 0.0, -self.config.grasp_depth])
        R_ee_tool = R_tool_ee.T
        return -R_ee_tool @ p_tool_ee, R_ee_tool

    def ee_from_tool(self, p_tool: np.ndarray, R_tool: np.ndarray,
                     transform: Pose | None = None) -> Pose:
        """Grasp-frame pose holding the tool at (p_tool, R_tool) with the tool-in-grasp
        ``transform`` (default: the nominal grasp)."""
        p_rel, R_rel = self.grasp_transform() if transform is None else transform
        R_ee = R_tool @ R_rel.T
        return p_tool - R_ee @ p_rel, R_ee

    def rest_tool_pose(self) -> Pose:
        """The tool's pose (p (3,), R (3, 3)) resting on its board."""
        return self.tool.tool_position(), _yaw_matrix(self.tool.tool_yaw)

    def grasp_pose(self, along: float = 0.0) -> Pose:
        """Grasp-frame pose of a top grasp of the resting tool, ``along`` m from the
        handle centre towards the fin."""
        return self.ee_from_tool(*self.rest_tool_pose(), self.grasp_transform(along))

    def tool_pose_at(self, s: float, heading_offset: float = 0.0,
                     lateral: float = 0.0) -> Pose:
        """Tool pose with the fin's tip at centreline arc length ``s`` (m; negative:
        before the entry, along the entry tangent) shifted ``lateral`` m to the left,
        at the carry height, with the fin along the path's chord turned by
        ``heading_offset`` (rad)."""
        heading = self.path.chord_heading(s, self.fin_length) + heading_offset
        tip_local = self.path.point(s)
        if lateral:
            t = self.path.tangent(s)
            tip_local = tip_local + lateral * np.array([-t[1], t[0]])
        R_tool = self._R_slot @ _yaw_matrix(heading)
        tip = np.append(self.slot.to_world(tip_local),
                        self.config.carry_height + self._tip[2])
        return tip - R_tool @ self._tip, R_tool

    def tip_at(self, s: float) -> np.ndarray:
        """World position (3,) of the fin's tip at centreline arc length ``s`` (m), at the
        carry height."""
        p_tool, R_tool = self.tool_pose_at(s)
        return p_tool + R_tool @ self._tip

    def target_pose(self) -> Pose:
        """Task target: grasp-frame pose with the fin's tip at the slot exit (nominal
        grasp)."""
        return self.ee_from_tool(*self.tool_pose_at(self.path.length))

    def via_pose(self) -> Pose:
        """Grasp-frame pose with the tip ``via_back`` m before the entry (nominal grasp)."""
        return self.ee_from_tool(*self.tool_pose_at(-self.config.via_back))

    def off_path_tool_poses(self) -> tuple[Pose, Pose]:
        """Start and end tool poses of the ``"off_path"`` fail demonstration: the fin
        lifted 5 mm over the bolt tops at the via pose and above the exit (it cuts
        across, leaving the channel)."""
        over = self.config.bolt_height + 0.005 - (self.config.carry_height
                                                  - 2 * self.tool.blade_half_size[2])
        up = np.array([0.0, 0.0, over])
        (p0, R0), (p1, R1) = self.tool_pose_at(-self.config.via_back), self.tool_pose_at(self.path.length)
        return (p0 + up, R0), (p1 + up, R1)

    def clearances(self) -> dict[str, float]:
        """Clearances (m) and the jamming heading error (rad) of the fin in the channel
        (see the module docstring)."""
        t = 2.0 * self.tool.blade_half_size[1]
        L, g, R = self.fin_length, self.config.gap, self.config.radius
        side = (g - t) / 2.0
        sagitta = L * L / (8.0 * R)
        # L sin(x) + t cos(x) = g  ->  x = asin(g / h) - atan2(t, L), h = hypot(L, t)
        jam = float(np.arcsin(g / np.hypot(L, t)) - np.arctan2(t, L))
        return {"straight_per_side": side, "arc_inner": side - sagitta,
                "sagitta": sagitta, "jam_heading": jam,
                "bolt_top_to_handle": self.config.carry_height - self.tool.handle_radius
                - self.config.bolt_height}


def tool_rotation_error(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """Angle (rad) between two rotations (3, 3)."""
    c = (np.trace(R_a.T @ R_b) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


__all__ = ["ToolPathConfig", "ToolPathScene", "place_tool", "tool_rotation_error"]
