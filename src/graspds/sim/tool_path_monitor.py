"""Jam and success detection of the bolt-channel task (constraint paper, Sec. III-B) and
of any task scene with its interface (the plate rack, :mod:`graspds.sim.plate_rack_scene`,
where the "exit" is the plate's target depth in the rack).

Checked once per control period while the policy drives the held tool:

* ``jam_force``: the summed normal force (N) of the tool's contacts with anything but
  the robot (bolts, table, board) exceeds ``contact_force``;
* ``jam_penetration``: one of those contacts penetrates deeper than ``penetration`` (m);
* ``stalled``: within the last ``stall_time`` s the tip's distance to go (remaining
  centreline arc length plus its distance from the centreline) has not shrunk by
  ``stall_progress`` m and the tip has not moved by that much either (the paper's "no
  progress for 2 s": stuck, not merely taking a detour);
* ``tool_lost``: the tool moved in the gripper by more than ``hold_drift`` m or
  ``hold_rotation`` rad since the monitor started;
* ``success``: the tip is within ``exit_tolerance`` m of the channel's exit (and none of
  the above happened first); with ``goal="entry"`` (the reversed task, leaving the
  channel the way it came) the tip is back within ``exit_tolerance`` m of the entry, or
  past it (centreline arc length <= 0), and the distance to go is measured to the entry.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import ParameterError
from .tool_path_scene import ToolPathScene, tool_rotation_error

REASONS = ("success", "jam_force", "jam_penetration", "stalled", "tool_lost")
GOALS = ("exit", "entry")


@dataclass(frozen=True)
class JamThresholds:
    """Thresholds of :class:`ToolPathMonitor` (N, m, s, rad)."""

    contact_force: float = 20.0
    penetration: float = 0.003
    stall_time: float = 2.0
    stall_progress: float = 0.005
    exit_tolerance: float = 0.01
    hold_drift: float = 0.02
    hold_rotation: float = float(np.deg2rad(15.0))

    def __post_init__(self) -> None:
        for key, value in self.__dict__.items():
            if not value > 0:
                raise ParameterError(f"JamThresholds.{key}={value!r} must be > 0")


class ToolPathMonitor:
    """Watches one trial from the hand-over to the policy on (see the module docstring).

    Parameters
    ----------
    tps : ToolPathScene
    thresholds : JamThresholds

    Attributes
    ----------
    max_force, max_penetration : float
        Largest summed tool contact force (N) and penetration (m) seen.
    best_to_go : float
        Smallest distance to go (m) seen.
    """

    def __init__(self, tps: ToolPathScene, thresholds: JamThresholds = JamThresholds(),
                 goal: str = "exit") -> None:
        if goal not in GOALS:
            raise ParameterError(f"goal={goal!r} is unknown; choose one of {GOALS}")
        self.tps, self.th, self.goal = tps, thresholds, goal
        self._is_tool = np.zeros(tps.scene.model.ngeom, dtype=bool)
        self._is_tool[tps.tool_geoms] = True
        self._robot = tps.scene.robot_geom
        self._force = np.zeros(6)
        self._exit = tps.tip_at(tps.path.length if goal == "exit" else 0.0)
        self.reset()

    def reset(self) -> None:
        """Start watching now: the tool's current place in the gripper is the reference."""
        self._rel = self._tool_in_hand()
        self._history: deque[tuple[float, float, np.ndarray]] = deque()
        self.max_force = self.max_penetration = 0.0
        self.best_to_go = np.inf

    def _tool_in_hand(self) -> tuple[np.ndarray, np.ndarray]:
        p_ee, R_ee = self.tps.ee_pose()
        p_t, R_t = self.tps.tool_pose()
        return R_ee.T @ (p_t - p_ee), R_ee.T @ R_t

    def contact_load(self) -> tuple[float, float]:
        """(summed normal force N, deepest penetration m) of the tool's contacts with
        anything but the robot."""
        m, d = self.tps.scene.model, self.tps.scene.data
        total = depth = 0.0
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = c.geom1, c.geom2
            if self._is_tool[g1] == self._is_tool[g2]:
                continue
            other = g2 if self._is_tool[g1] else g1
            if self._robot[other]:
                continue
            mujoco.mj_contactForce(m, d, i, self._force)
            total += abs(self._force[0])
            depth = max(depth, -c.dist)
        return total, depth

    def distance_to_go(self) -> float:
        """Remaining centreline arc length (to the goal) plus lateral distance of the tip (m)."""
        s, lateral = self.tps.tip_progress()
        return (self.tps.path.length - s if self.goal == "exit" else max(s, 0.0)) + lateral

    def update(self, t: float) -> str | None:
        """Check at time ``t`` (s); returns a reason of :data:`REASONS` or None."""
        force, depth = self.contact_load()
        self.max_force = max(self.max_force, force)
        self.max_penetration = max(self.max_penetration, depth)
        if force > self.th.contact_force:
            return "jam_force"
        if depth > self.th.penetration:
            return "jam_penetration"
        p_rel, R_rel = self._tool_in_hand()
        if (np.linalg.norm(p_rel - self._rel[0]) > self.th.hold_drift
                or tool_rotation_error(R_rel, self._rel[1]) > self.th.hold_rotation):
            return "tool_lost"
        to_go = self.distance_to_go()
        self.best_to_go = min(self.best_to_go, to_go)
        if np.linalg.norm(self.tps.tip_position() - self._exit) <= self.th.exit_tolerance:
            return "success"
        if self.goal == "entry" and self.tps.tip_progress()[0] <= 0.0:
            return "success"
        tip = self.tps.tip_position()
        self._history.append((t, self.best_to_go, tip))
        while self._history and self._history[0][0] < t - self.th.stall_time:
            _, best_then, tip_then = self._history.popleft()
            if (best_then - self.best_to_go < self.th.stall_progress
                    and np.linalg.norm(tip - tip_then) < self.th.stall_progress):
                return "stalled"
        return None


__all__ = ["REASONS", "JamThresholds", "ToolPathMonitor"]
