"""Forward kinematics, Jacobians and damped-least-squares inverse kinematics of the arm.

:class:`Kinematics` works on a private :class:`mujoco.MjData`, so planners and IK never
disturb the live simulation. Orientation errors are world-frame rotation vectors
``log(R* R^T)`` (:func:`graspds.geometry.world_rotation_error`), the frame of the
Jacobian's angular rows.

DLS step (Wampler; Nakamura & Hanafusa), with ``e = [p* - p; w * log(R* R^T)]``::

    dq = J^T (J J^T + lambda^2 I)^-1 e + (I - J^+ J) k_post (q_post - q),
    J^+ = J^T (J J^T + lambda^2 I)^-1,

followed by clipping to the joint limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import ParameterError
from ..geometry import matrix_to_quat, world_rotation_error
from .scene import Scene

_FADE_ERROR = 0.05  # weighted task error (m) below which damping and posture fade out
_MIN_DAMPING = 1e-3
_MAX_JOINT_STEP = 0.3  # rad per iteration


def dls_pinv(J: np.ndarray, damping: float) -> np.ndarray:
    """Damped pseudo-inverse ``J^T (J J^T + damping^2 I)^-1`` of J (m, n), shape (n, m)."""
    m = J.shape[0]
    return np.linalg.solve(J @ J.T + (damping * damping) * np.eye(m), J).T


class Kinematics:
    """Forward kinematics and Jacobians of the arm of ``scene`` for any site.

    Parameters
    ----------
    scene : Scene
        The scene; the hand's finger joints and the objects keep the configuration
        they had in ``scene.data`` when this object was made (see :meth:`sync`).
    """

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.model = scene.model
        self.data = mujoco.MjData(scene.model)
        self.lower, self.upper = scene.lower.copy(), scene.upper.copy()
        self.dof = len(scene.arm_qpos)
        self._jacp = np.zeros((3, self.model.nv))
        self._jacr = np.zeros((3, self.model.nv))
        self.sync()

    def sync(self) -> None:
        """Copy the non-arm configuration (fingers, objects) from the live scene data."""
        self.data.qpos[:] = self.scene.data.qpos
        self.data.mocap_pos[:] = self.scene.data.mocap_pos
        self.data.mocap_quat[:] = self.scene.data.mocap_quat
        self._q = None

    def site_id(self, site: str | int | None) -> int:
        """Id of ``site`` (name or id; ``None``: the grasp site)."""
        if site is None:
            return self.scene.ee_site
        if isinstance(site, str):
            try:
                return self.model.site(site).id
            except KeyError:
                raise ParameterError(f"site {site!r} is not in the scene") from None
        return int(site)

    def _set(self, q: np.ndarray) -> None:
        self.data.qpos[self.scene.arm_qpos] = q
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)

    def fk(self, q: np.ndarray, site: str | int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) m and quaternion (4,) w, x, y, z of ``site`` at ``q`` (7,)."""
        self._set(q)
        sid = self.site_id(site)
        return self.data.site_xpos[sid].copy(), self._site_quat(sid)

    def _site_quat(self, sid: int) -> np.ndarray:
        return matrix_to_quat(self.data.site_xmat[sid].reshape(3, 3))

    def jacobian(self, q: np.ndarray, site: str | int | None = None) -> np.ndarray:
        """Geometric Jacobian (6, 7) of ``site`` at ``q``: rows 0-2 linear (m/rad), rows 3-5
        angular (rad/rad), world frame."""
        self._set(q)
        return self._site_jacobian(self.site_id(site))

    def _site_jacobian(self, sid: int) -> np.ndarray:
        mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, sid)
        dof = self.scene.arm_dof
        return np.vstack([self._jacp[:, dof], self._jacr[:, dof]])

    def pose_and_jacobian(self, q: np.ndarray, site: str | int | None = None):
        """(position (3,), quaternion (4,), Jacobian (6, 7)) with one kinematics pass."""
        self._set(q)
        sid = self.site_id(site)
        return self.data.site_xpos[sid].copy(), self._site_quat(sid), self._site_jacobian(sid)


@dataclass(frozen=True)
class IKResult:
    """Outcome of :func:`solve_ik`: the configuration (7,), whether both tolerances were
    met, the iterations used (all restarts) and the final errors (m, rad)."""

    q: np.ndarray
    success: bool
    iterations: int
    position_error: float
    rotation_error: float


def ik_iteration(kin: Kinematics, q: np.ndarray, position: np.ndarray, quat: np.ndarray | None,
                 site: int, damping: float, rotation_weight: float, q_posture: np.ndarray,
                 posture_gain: float, max_step: float) -> tuple[np.ndarray, float, float]:
    """One DLS iteration: returns (new q (7,), position error m, rotation error rad) where
    the errors are those of the input ``q``."""
    p, cur, J = kin.pose_and_jacobian(q, site)
    ep = position - p
    if quat is None:
        J, e, er = J[:3], ep, 0.0
    else:
        eo = world_rotation_error(quat, cur)
        e = np.concatenate([ep, rotation_weight * eo])
        J = J.copy()
        J[3:] *= rotation_weight
        er = float(np.linalg.norm(eo))
    norm = float(np.linalg.norm(e))
    if norm > max_step:
        e = e * (max_step / norm)
    # Damping and posture pull fade out near the solution, where they would only slow
    # the final convergence (a damped nullspace projector leaks into the task).
    fade = min(1.0, norm / _FADE_ERROR)
    Jp = dls_pinv(J, max(damping * fade, _MIN_DAMPING))
    dq = Jp @ e + (np.eye(len(q)) - Jp @ J) @ (fade * posture_gain * (q_posture - q))
    step = float(np.max(np.abs(dq)))
    if step > _MAX_JOINT_STEP:
        dq *= _MAX_JOINT_STEP / step
    return np.clip(q + dq, kin.lower, kin.upper), float(np.linalg.norm(ep)), er


def solve_ik(
    kin: Kinematics,
    position: np.ndarray,
    quat: np.ndarray | None = None,
    q0: np.ndarray | None = None,
    *,
    site: str | int | None = None,
    tol_position: float = 5e-4,
    tol_rotation: float = np.deg2rad(0.5),
    max_iters: int = 150,
    damping: float = 0.02,
    rotation_weight: float = 0.3,
    posture_gain: float = 0.05,
    max_step: float = 0.2,
    restarts: int = 8,
    random_state: int | np.random.Generator | None = 0,
) -> IKResult:
    """Damped-least-squares IK on position (+ orientation) with a nullspace posture term.

    Parameters
    ----------
    kin : Kinematics
    position : ndarray (3,)
        Target site position (m, world).
    quat : ndarray (4,), optional
        Target orientation (w, x, y, z); ``None`` solves for position only.
    q0 : ndarray (7,), optional
        Seed and nullspace posture (default: the scene's home pose).
    site : str or int, optional
        The site to place (default: the grasp site).
    tol_position, tol_rotation : float
        Success tolerances (m, rad).
    max_iters : int
        Iterations per attempt.
    damping : float
        DLS damping lambda (in the weighted task units).
    rotation_weight : float
        Metres per radian weighting orientation against position in the task error.
    posture_gain : float
        Gain of the nullspace pull towards ``q0`` per iteration.
    max_step : float
        Largest weighted task error followed in one iteration.
    restarts : int
        Further attempts from random configurations if the seed fails.
    random_state : int, Generator or None
        Seeds the restart configurations.

    Returns
    -------
    IKResult
        The best attempt (smallest error) if none met the tolerances.
    """
    position = np.asarray(position, float)
    if position.shape != (3,):
        raise ParameterError(f"position must have shape (3,), got {position.shape}")
    if quat is not None:
        quat = np.asarray(quat, float)
        if quat.shape != (4,) or not np.isclose(np.linalg.norm(quat), 1.0, atol=1e-6):
            raise ParameterError("quat must be a unit quaternion (w, x, y, z) of shape (4,)")
    if max_iters < 1 or restarts < 0:
        raise ParameterError("max_iters must be >= 1 and restarts >= 0")
    seed = kin.scene.home if q0 is None else np.asarray(q0, float)
    kin.scene.check_q(seed)
    sid = kin.site_id(site)
    rng = np.random.default_rng(random_state)
    best, iterations = None, 0
    for attempt in range(restarts + 1):
        q = seed.copy() if attempt == 0 else rng.uniform(kin.lower, kin.upper)
        posture = q.copy()
        for _ in range(max_iters):
            q_next, ep, er = ik_iteration(kin, q, position, quat, sid, damping, rotation_weight,
                                          posture, posture_gain, max_step)
            iterations += 1
            if ep <= tol_position and er <= tol_rotation:
                return IKResult(q, True, iterations, ep, er)
            q = q_next
        p, cur = kin.fk(q, sid)
        ep = float(np.linalg.norm(position - p))
        er = 0.0 if quat is None else float(np.linalg.norm(world_rotation_error(quat, cur)))
        if ep <= tol_position and er <= tol_rotation:
            return IKResult(q, True, iterations, ep, er)
        score = ep + rotation_weight * er
        if best is None or score < best[0]:
            best = (score, q, ep, er)
    return IKResult(best[1], False, iterations, best[2], best[3])
