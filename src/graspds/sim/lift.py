"""The lift test that judges a grasp (see :mod:`graspds.sim.grasp`).

After the policy's time is up, :class:`LiftTest` takes over the arm: the grasp frame
follows a vertical ramp ``p*(t) = p_0 + (0, 0, min(LIFT_HEIGHT, LIFT_SPEED (t - t_0)))``
with the orientation held at its start value, then holds still for ``LIFT_HOLD`` s;
the finger target stays where the policy left it. The ramp is tracked in closed loop
(feed-forward velocity plus ``LIFT_GAIN`` times the position error), so a hand that was
pressing on something when the lift began still rises the full 10 cm.
"""

from __future__ import annotations

import numpy as np

from ..geometry import world_rotation_error
from .grasp import LIFT_HEIGHT, GraspOutcome
from .scene import Scene
from .state import Command, RobotState

LIFT_SPEED = 0.1  # m/s
LIFT_HOLD = 0.5  # s
LIFT_GAIN = 5.0  # 1/s
LIFT_DURATION = LIFT_HEIGHT / LIFT_SPEED + LIFT_HOLD  # s


class LiftTest:
    """Scripted lift of the grasped ``target`` starting from ``state``.

    Parameters
    ----------
    state : RobotState
        The state at the start of the lift (time t_0, grasp-frame pose p_0, q_0).
    target : str
        The object whose grasp is judged.
    """

    def __init__(self, state: RobotState, target: str) -> None:
        self.start_time = state.time
        self.start_position = state.ee_position.copy()
        self.start_quat = state.ee_quat.copy()
        self.target = target
        self.object_start_z = float(state.objects[target].position[2])

    def step(self, state: RobotState, dt: float) -> Command:
        """Track the ramp: velocity (3,) m/s and angular velocity (3,) rad/s."""
        elapsed = state.time - self.start_time
        rise = min(LIFT_HEIGHT, LIFT_SPEED * elapsed)
        goal = self.start_position + np.array([0.0, 0.0, rise])
        feed = LIFT_SPEED if rise < LIFT_HEIGHT else 0.0
        v = LIFT_GAIN * (goal - state.ee_position)
        v[2] += feed
        omega = LIFT_GAIN * world_rotation_error(self.start_quat, state.ee_quat)
        return Command(linear_velocity=v, angular_velocity=omega)

    def outcome(self, scene: Scene) -> GraspOutcome:
        """Judge the grasp on the scene's current (forwarded) data."""
        d = scene.data
        hand_rise = float(d.site_xpos[scene.ee_site][2] - self.start_position[2])
        object_rise = float(d.xpos[scene.handles[self.target].body][2] - self.object_start_z)
        return GraspOutcome.evaluate(scene, self.target, object_rise, hand_rise)
