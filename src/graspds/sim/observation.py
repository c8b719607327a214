"""Reading a :class:`~graspds.sim.state.RobotState` out of the live MuJoCo data."""

from __future__ import annotations

import mujoco
import numpy as np

from ..geometry import matrix_to_quat
from .robots import FINGER_DIM
from .scene import Scene
from .state import ObjectState, RobotState


class StateReader:
    """Builds the RobotStates of one episode with few allocations.

    Static objects' states are read once; the finger velocity is the finite difference
    of successive reads (zero at the first).

    Parameters
    ----------
    scene : Scene
    """

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        d = scene.data
        self._vel = np.zeros(6)
        self._static = {
            name: ObjectState(d.xpos[h.body].copy(), d.xquat[h.body].copy(), np.zeros(3))
            for name, h in scene.handles.items() if h.qpos_adr is None
        }
        self._free = [(n, h.body, h.dof_adr) for n, h in scene.handles.items()
                      if h.qpos_adr is not None]
        self._table = scene.object_names.index("table") if "table" in scene.objects else -1
        self._prev_fingers: np.ndarray | None = None

    def read(self, dt: float, pairs: set[tuple[int, int]]) -> RobotState:
        """The state now; ``dt`` (s) is the time since the previous read and ``pairs`` the
        current (robot part, object) contacts (:func:`graspds.sim.grasp.contact_pairs`)."""
        s = self.scene
        m, d = s.model, s.data
        ee_quat = matrix_to_quat(d.site_xmat[s.ee_site].reshape(3, 3))
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, s.ee_site, self._vel, 0)
        fingers = s.finger_state()
        prev = self._prev_fingers
        fvel = np.zeros(FINGER_DIM) if prev is None else (fingers - prev) / dt
        self._prev_fingers = fingers
        objects = dict(self._static)
        for name, body, dof in self._free:
            objects[name] = ObjectState(d.xpos[body].copy(), d.xquat[body].copy(),
                                        d.qvel[dof:dof + 3].copy())
        touching = frozenset(s.parts[p] for p, o in pairs if p > 0 and o != self._table)
        return RobotState(
            time=float(d.time), q=d.qpos[s.arm_qpos].copy(), qdot=d.qvel[s.arm_dof].copy(),
            ee_position=d.site_xpos[s.ee_site].copy(), ee_quat=ee_quat,
            ee_linear_velocity=self._vel[3:].copy(), ee_angular_velocity=self._vel[:3].copy(),
            fingers=fingers, finger_velocity=fvel, objects=objects, target=s.target,
            grasp_type=s.grasp_type, contacts=touching,
        )
