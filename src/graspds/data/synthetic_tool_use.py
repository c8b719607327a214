"""Synthetic tool-use demonstrations: grasp a tool from a board, carry it along a curved path.

A purely kinematic stand-in for the constraint paper's experiment (seed 001, Sec. III-B):
the robot end effector starts at a random pose, reaches the tool lying on a board
(approach), holds it with a fixed grasp and carries it to the entrance of a planar
path (transit), then follows the path to its end (the task target), with the tool's
yaw following the path tangent (the position-orientation coupling a slot lined with
bolts enforces). All motions are minimum-jerk in time; orientations are interpolated
along geodesics of SO(3).

* A **success** demonstration follows the path within a small lateral jitter.
* A **fail** demonstration (footnote 4 of the paper) brings the tool to the path
  entrance yawed by ``fail_yaw`` (rad, random sign) away from the tangent, keeps that
  error along the path and stops (jams) at ``fail_stop`` of the path.
* The tracked tool pose carries a constant perception bias (``tracker_bias``, m, world
  frame) and white noise (``tracker_noise`` m and rad per axis), as a vision tracker
  would; the robot pose is exact (kinesthetic teaching records the robot's own state).

Geometry (world frame {s}, z up): the path is an arc of radius ``path_radius`` turning
by ``path_turn`` rad, followed by a straight segment ``path_straight`` long, lying in
the plane ``z = path_height``, ending at ``path_end`` with the end tangent at yaw
``path_yaw``. The grasp holds the tool ``grasp_offset`` above its origin with the
gripper pointing down (tool z opposite the gripper's).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from ..geometry import exp_so3, log_so3, relative_rotation, rotation_about_z
from .tool_use_demos import ToolUseDemo, ToolUseDemoSet

GRIPPER_DOWN = np.diag([1.0, -1.0, -1.0])
"""Orientation of the gripper relative to the tool: x along the tool, z pointing down."""


@dataclass(frozen=True)
class ToolPath:
    """The planar path the tool follows (module docstring), sampled by arc length.

    Attributes
    ----------
    end : (3,) ndarray
        Last point of the path (m, world).
    yaw : float
        Tangent yaw at the end (rad).
    radius, turn, straight : float
        Arc radius (m), arc turn (rad, positive: counter-clockwise), straight length (m).
    """

    end: np.ndarray
    yaw: float
    radius: float
    turn: float
    straight: float

    @property
    def length(self) -> float:
        return abs(self.turn) * self.radius + self.straight

    def pose(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Points (n, 3) and tangent yaws (n,) at arc lengths ``s`` (n,) from the entrance."""
        s = np.asarray(s, dtype=np.float64)
        arc = abs(self.turn) * self.radius
        sign = 1.0 if self.turn >= 0 else -1.0
        yaw_entry = self.yaw - self.turn
        # entrance point: walk back from the end along the straight and the arc
        d_end = np.array([np.cos(self.yaw), np.sin(self.yaw), 0.0])
        arc_end = self.end - self.straight * d_end
        centre = arc_end + sign * self.radius * np.array([-np.sin(self.yaw), np.cos(self.yaw), 0.0])
        on_arc = s < arc
        u = np.clip(s, 0.0, arc) / self.radius * sign
        yaw = np.where(on_arc, yaw_entry + u, self.yaw)
        phi = yaw_entry + u - sign * np.pi / 2
        p_arc = centre + self.radius * np.stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)], -1)
        p_str = arc_end + np.clip(s - arc, 0.0, None)[:, None] * d_end
        return np.where(on_arc[:, None], p_arc, p_str), yaw


def _min_jerk(n: int) -> np.ndarray:
    u = np.linspace(0.0, 1.0, n)
    return 10 * u**3 - 15 * u**4 + 6 * u**5


def _geodesic(R0: np.ndarray, R1: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Rotations ``R0 exp(s log(R0^T R1))`` (n, 3, 3) for phases ``s`` (n,)."""
    xi = log_so3(relative_rotation(R0, R1))
    return R0 @ exp_so3(s[:, None] * xi)


def synthetic_tool_use(
    rng: np.random.Generator,
    n_success: int = 6,
    n_fail: int = 3,
    *,
    n_approach: int = 80,
    n_transit: int = 80,
    n_path: int = 140,
    dt: float = 0.02,
    path_end: tuple[float, float, float] = (0.55, 0.10, 0.25),
    path_yaw: float = 0.0,
    path_radius: float = 0.15,
    path_turn: float = np.pi / 2,
    path_straight: float = 0.08,
    grasp_offset: float = 0.02,
    jitter: float = 0.002,
    fail_yaw: float = 0.35,
    fail_stop: float = 0.6,
    tracker_bias: tuple[float, float, float] = (0.004, -0.003, 0.0),
    tracker_noise: float = 0.0005,
) -> ToolUseDemoSet:
    """Success and fail demonstrations of the path-following tool task (module docstring).

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of every random choice (start poses, tool poses on the board, jitter,
        speeds, fail yaw signs, tracker noise).
    n_success, n_fail : int
        Numbers of success (first) and fail demonstrations.
    n_approach, n_transit, n_path : int
        Samples of the approach (tool on the board), transit (tool held, to the path
        entrance) and path phases; a demo has ``n_approach + n_transit + n_path``
        samples (fail demos as many, their path phase ends at ``fail_stop``).
    dt : float
        Sample period (s).
    path_end, path_yaw, path_radius, path_turn, path_straight :
        The path (module docstring); m and rad.
    grasp_offset : float
        Height (m) of the grasp above the tool origin.
    jitter : float
        Lateral deviation (m) of a success demo from the path, drawn once per demo.
    fail_yaw : float
        Yaw error (rad) of a fail demo on the path.
    fail_stop : float
        Fraction of the path where a fail demo jams.
    tracker_bias, tracker_noise :
        Constant bias (m, world) and white-noise level (m and rad) of the tracked tool pose.

    Returns
    -------
    ToolUseDemoSet
        ``n_success`` success demos named ``success_i`` then ``n_fail`` fail demos
        ``fail_i``; all end-effector targets are the grasp pose at ``path_end``.
    """
    if n_success < 1 or n_fail < 0 or min(n_approach, n_transit, n_path) < 3:
        raise ParameterError("synthetic_tool_use needs n_success >= 1, n_fail >= 0 and >= 3 samples per phase")
    if not 0.0 < fail_stop <= 1.0 or dt <= 0:
        raise ParameterError(f"fail_stop must be in (0, 1] and dt > 0, got {fail_stop}, {dt}")
    path = ToolPath(np.asarray(path_end, dtype=np.float64), float(path_yaw), float(path_radius),
                    float(path_turn), float(path_straight))
    grip_r = np.array([0.0, 0.0, grasp_offset])
    bias = np.asarray(tracker_bias, dtype=np.float64)
    demos = []
    for k in range(n_success + n_fail):
        success = k < n_success
        # tool on the board, in front of the path entrance
        board = path.pose(np.zeros(1))[0][0] + np.array([-0.15, -0.2, -0.2])
        tool_r0 = board + rng.uniform(-0.03, 0.03, 3) * [1, 1, 0]
        tool_R0 = rotation_about_z(rng.uniform(-0.4, 0.4))
        grasp_r, grasp_R = tool_r0 + tool_R0 @ grip_r, tool_R0 @ GRIPPER_DOWN
        start_r = grasp_r + rng.uniform([-0.15, -0.15, 0.1], [0.15, 0.15, 0.25])
        start_R = grasp_R @ exp_so3(rng.uniform(-0.4, 0.4, 3))
        # path phase: tool pose along the path (fail: yawed off and stopped early)
        speed_phase = _min_jerk(n_path) * (1.0 if success else fail_stop)
        pts, yaw = path.pose(speed_phase * path.length)
        normal = np.stack([-np.sin(yaw), np.cos(yaw), np.zeros_like(yaw)], -1)
        lateral = rng.uniform(-jitter, jitter) * np.sin(np.pi * speed_phase)
        tool_path_r = pts + lateral[:, None] * normal
        yaw_error = 0.0 if success else rng.choice([-1.0, 1.0]) * fail_yaw
        tool_path_R = rotation_about_z(yaw + yaw_error)
        # transit: held tool from the board to the path entrance
        s_tr = _min_jerk(n_transit)
        tool_tr_r = tool_r0 + s_tr[:, None] * (tool_path_r[0] - tool_r0)
        tool_tr_R = _geodesic(tool_R0, tool_path_R[0], s_tr)
        held_r = np.concatenate([tool_tr_r, tool_path_r[1:]])
        held_R = np.concatenate([tool_tr_R, tool_path_R[1:]])
        robot_held_r = held_r + held_R @ grip_r
        robot_held_R = held_R @ GRIPPER_DOWN
        # approach: free end effector to the grasp pose, tool still on the board
        s_ap = _min_jerk(n_approach + 1)[:-1]
        robot_ap_r = start_r + s_ap[:, None] * (grasp_r - start_r)
        robot_ap_R = _geodesic(start_R, grasp_R, s_ap)
        robot_r = np.concatenate([robot_ap_r, robot_held_r])
        robot_R = np.concatenate([robot_ap_R, robot_held_R])
        tool_r = np.concatenate([np.repeat(tool_r0[None], n_approach, 0), held_r])
        tool_R = np.concatenate([np.repeat(tool_R0[None], n_approach, 0), held_R])
        n = len(robot_r)
        tracked_r = tool_r + bias + tracker_noise * rng.standard_normal((n, 3))
        tracked_R = tool_R @ exp_so3(tracker_noise * rng.standard_normal((n, 3)))
        name = f"success_{k}" if success else f"fail_{k - n_success}"
        demos.append(ToolUseDemo(np.arange(n) * dt, robot_r, robot_R, tracked_r, tracked_R,
                                 success=success, name=name))
    return ToolUseDemoSet(demos, "synthetic_tool_use")


__all__ = ["GRIPPER_DOWN", "ToolPath", "synthetic_tool_use"]
