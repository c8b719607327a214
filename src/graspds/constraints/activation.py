"""The activation law of Algorithm 1: follow the CCT when near it, else go to the via point.

Constraint paper (seed 001, Sec. II-D, Eqs. (8)-(14), Algorithm 1). For the current pose
``(r_cur, R_cur)`` and any target ``(r_tar, R_tar)`` (relative states go through the map
T of Eq. (2) with this target):

1. errors to the target: ``r~ = r_tar - r_cur``, ``xi~ = log(R_cur^T R_tar)``;
2. the CCT at the current state (Eq. (6)): ``p_cct = T(GPR(|r~|, |xi~|))`` and its
   distance ``e_cct = |r_cct - r_cur| + |log(R_cur^T R_cct)|``;
3. the bounded step (Eqs. (13)-(14)): ``r+ = r_cur + min(|r~|, dr_max) r~/|r~|``,
   ``R+ = R_cur exp(min(|xi~|, dxi_max) xi~/|xi~|)``, and the CCT one step ahead
   (Eq. (12)): ``p_cct+ = T(GPR(|r+ - r_tar|, |log(R+^T R_tar)|))``;
4. **active** when ``e_cct < c_act (r_act + xi_act)`` and ``|r~| < r_thrd`` (thresholds
   of Eq. (10)): ``rdot = r_cct+ - r_cur``, ``xidot = log(R_cur^T R_cct+)`` (Eq. (11));
   else the via-point attractor ``rdot = -(r_cur - r_via)``, ``xidot = log(R_cur^T R_via)``,
   optionally modulated around the critical regions (:mod:`.obstacles`);
5. Algorithm 1's update ``r_des = r_cur + k dt rdot``, ``R_des = R_cur exp(k dt xidot)``
   is the velocity ``v = k rdot`` (m/s, world frame) and the **body-frame** angular
   velocity ``k xidot``; it is returned in the **world frame**, ``omega = k R_cur xidot``
   (rad/s), so ``R_des = exp(dt omega) R_cur``.

``rdot`` and ``xidot`` are displacements per update (m, rad): the gain ``k`` (1/s) sets
the speed. Reversal (Eq. (7)): every GPR output and the relative via point are negated
(``sign = -1``), the inputs (norms) are unchanged. The reversed task runs to its own
target (the exit pose, e.g. the forward via point, whose reversed via point
``T(-p_via_rel)`` is then the forward target): its CCT is the forward CCT mirrored
through the midpoint of entrance and target (``r = r_tar + r_rel``,
``R = R_tar exp(xi_rel)``), which retraces the forward path when that is point
symmetric (a straight line, a screw motion about a fixed axis) and not otherwise (a
curved path is mirrored onto its other side).

The compiled step uses that the bounded step moves straight towards the target, so the
inputs of Eq. (12) are exactly ``(max(|r~| - dr_max, 0), max(|xi~| - dxi_max, 0))``
(``R+^T R_tar = exp((|xi~| - a) u)`` for ``xi~ = |xi~| u``); the NumPy reference
:func:`desired_velocity_reference` builds ``p+`` as Eq. (13) writes it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..geometry import exp_so3, log_so3, relative_rotation
from ..geometry.exponential import exp_so3_into, log_so3_into
from .motion_gp import MotionGP, gp_inputs, gp_mean_into, gp_predict, pack_gp
from .obstacles import modulate, modulate_into

# layout of the law's parameter vector
R_ACT, XI_ACT, R_THRD, C_ACT, DR_MAX, DXI_MAX, GAIN, XI_WEIGHT = range(8)


@dataclass(frozen=True)
class ActivationLaw:
    """Everything Algorithm 1 needs, for one fitted model.

    Attributes
    ----------
    gp : MotionGP
        The motion constraints (Eq. (6)).
    via_rel : (6,) ndarray
        The relative via point (Eq. (5)).
    r_act, xi_act, r_thrd : float
        Thresholds of Eq. (10) (m, rad, m).
    c_act : float
        Activation constant (Algorithm 1).
    dr_max, dxi_max : float
        Step bounds of Eqs. (13)-(14) (m, rad).
    gain : float
        ``k`` (1/s).
    capsules : (K, 7) ndarray
        Relative critical-region capsules for the via-point branch (K = 0: none).
    """

    gp: MotionGP
    via_rel: np.ndarray
    r_act: float
    xi_act: float
    r_thrd: float
    c_act: float
    dr_max: float
    dxi_max: float
    gain: float
    capsules: np.ndarray

    def vector(self) -> np.ndarray:
        """The scalars in the compiled kernel's layout."""
        return np.array([self.r_act, self.xi_act, self.r_thrd, self.c_act, self.dr_max, self.dxi_max,
                         self.gain, self.gp.input_weight])

    def packed(self) -> tuple:
        """Arguments of :func:`activation_step_into` after the poses."""
        X, alpha, kern, shared = pack_gp(self.gp)
        return (X, alpha, kern, shared, np.ascontiguousarray(self.via_rel, dtype=np.float64),
                self.vector(), np.ascontiguousarray(self.capsules, dtype=np.float64))


@njit(cache=True)
def _cct_pose(p, sign, r_tar, R_tar, r_out, R_out):
    """``T(sign p)`` of Eq. (2): ``r_tar - sign r_rel``, ``R_tar exp(sign xi_rel)^T``."""
    xi = np.empty(3)
    for j in range(3):
        r_out[j] = r_tar[j] - sign * p[j]
        xi[j] = sign * p[3 + j]
    E = np.empty((3, 3))
    exp_so3_into(xi, E)
    for i in range(3):
        for j in range(3):
            R_out[i, j] = R_tar[i, 0] * E[j, 0] + R_tar[i, 1] * E[j, 1] + R_tar[i, 2] * E[j, 2]


@njit(cache=True)
def _log_rel(Ra, Rb, out):
    """``log(Ra^T Rb)`` (3,) into ``out``."""
    M = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            M[i, j] = Ra[0, i] * Rb[0, j] + Ra[1, i] * Rb[1, j] + Ra[2, i] * Rb[2, j]
    log_so3_into(M, out)


@njit(cache=True)
def target_distances(r_cur, R_cur, r_tar, R_tar):
    """``(|r_tar - r_cur|, |log(R_cur^T R_tar)|)`` (m, rad): the GP inputs of Eq. (6)."""
    xi_t = np.empty(3)
    _log_rel(R_cur, R_tar, xi_t)
    nr = 0.0
    nx = 0.0
    for j in range(3):
        d = r_tar[j] - r_cur[j]
        nr += d * d
        nx += xi_t[j] * xi_t[j]
    return math.sqrt(nr), math.sqrt(nx)


@njit(cache=True)
def angular_velocity_into(R_cur, R_c, k, w_out):
    """World-frame ``omega = k R_cur log(R_cur^T R_c)`` (3,) into ``w_out`` (Algorithm 1's
    body-frame update, step 5 of the module docstring)."""
    tmp = np.empty(3)
    _log_rel(R_cur, R_c, tmp)
    for i in range(3):
        w_out[i] = k * (R_cur[i, 0] * tmp[0] + R_cur[i, 1] * tmp[1] + R_cur[i, 2] * tmp[2])


@njit(cache=True)
def activation_step_into(r_cur, R_cur, r_tar, R_tar, sign, X, alpha, kern, shared, via_rel, law, caps,
                         v_out, w_out):
    """Compiled Algorithm 1 (module docstring): write ``v`` (3,) m/s and the world-frame
    ``omega`` (3,) rad/s into ``v_out``, ``w_out``; return whether the CCT is active."""
    nr, nx = target_distances(r_cur, R_cur, r_tar, R_tar)
    p = np.empty(6)
    r_c = np.empty(3)
    R_c = np.empty((3, 3))
    tmp = np.empty(3)
    gp_mean_into(nr, law[XI_WEIGHT] * nx, X, alpha, kern, shared, p)
    _cct_pose(p, sign, r_tar, R_tar, r_c, R_c)
    e_r = 0.0
    for j in range(3):
        e_r += (r_c[j] - r_cur[j]) ** 2
    _log_rel(R_cur, R_c, tmp)
    e = math.sqrt(e_r) + math.sqrt(tmp[0] ** 2 + tmp[1] ** 2 + tmp[2] ** 2)
    active = e < law[C_ACT] * (law[R_ACT] + law[XI_ACT]) and nr < law[R_THRD]
    k = law[GAIN]
    if active:
        gp_mean_into(max(nr - law[DR_MAX], 0.0), law[XI_WEIGHT] * max(nx - law[DXI_MAX], 0.0), X, alpha,
                     kern, shared, p)
        _cct_pose(p, sign, r_tar, R_tar, r_c, R_c)
        for j in range(3):
            v_out[j] = k * (r_c[j] - r_cur[j])
    else:
        _cct_pose(via_rel, sign, r_tar, R_tar, r_c, R_c)
        for j in range(3):
            tmp[j] = r_c[j] - r_cur[j]
        modulate_into(r_cur, tmp, caps, r_tar, sign, v_out)
        for j in range(3):
            v_out[j] *= k
    angular_velocity_into(R_cur, R_c, k, w_out)
    return active


def _unit_step(err: np.ndarray, bound: float) -> np.ndarray:
    """Eqs. (13)-(14): ``alpha * bound * err / |err|`` = ``min(|err|, bound) err / |err|`` (n, 3)."""
    n = np.linalg.norm(err, axis=-1, keepdims=True)
    scale = np.where(n > 0, np.minimum(n, bound) / np.where(n > 0, n, 1.0), 0.0)
    return scale * err


def desired_velocity_reference(law: ActivationLaw, r_cur, R_cur, r_tar, R_tar, reverse: bool = False
                               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """NumPy reference of Algorithm 1 for poses ``r_cur`` (n, 3), ``R_cur`` (n, 3, 3) and
    one target: ``v`` (n, 3) m/s, world-frame ``omega`` (n, 3) rad/s, ``active`` (n,)."""
    r_cur = np.atleast_2d(np.asarray(r_cur, dtype=np.float64))
    R_cur = np.asarray(R_cur, dtype=np.float64).reshape(-1, 3, 3)
    r_tar = np.asarray(r_tar, dtype=np.float64)
    R_tar = np.asarray(R_tar, dtype=np.float64)
    sign = -1.0 if reverse else 1.0

    def cct(p_rel):
        p_rel = sign * p_rel
        return r_tar - p_rel[..., :3], R_tar @ np.swapaxes(exp_so3(p_rel[..., 3:]), -1, -2)

    r_err = r_tar - r_cur
    xi_err = log_so3(relative_rotation(R_cur, R_tar))
    p_now, _ = gp_predict(law.gp, gp_inputs(np.concatenate([r_err, xi_err], axis=1), law.gp.input_weight))
    r_c, R_c = cct(p_now)
    e = np.linalg.norm(r_c - r_cur, axis=1) + np.linalg.norm(log_so3(relative_rotation(R_cur, R_c)), axis=1)
    active = (e < law.c_act * (law.r_act + law.xi_act)) & (np.linalg.norm(r_err, axis=1) < law.r_thrd)
    r_plus = r_cur + _unit_step(r_err, law.dr_max)
    R_plus = R_cur @ exp_so3(_unit_step(xi_err, law.dxi_max))
    x_plus = np.stack([np.linalg.norm(r_plus - r_tar, axis=1),
                       law.gp.input_weight * np.linalg.norm(log_so3(relative_rotation(R_plus, R_tar)), axis=1)],
                      axis=1)
    p_plus, _ = gp_predict(law.gp, x_plus)
    r_cp, R_cp = cct(p_plus)
    r_via, R_via = cct(law.via_rel)
    f_via = np.stack([modulate(x, r_via - x, law.capsules, r_tar, sign) for x in r_cur])
    rdot = np.where(active[:, None], r_cp - r_cur, f_via)
    R_goal = np.where(active[:, None, None], R_cp, R_via[None])
    xidot = log_so3(relative_rotation(R_cur, R_goal))
    return law.gain * rdot, law.gain * np.einsum("nij,nj->ni", R_cur, xidot), active


@njit(cache=True)
def activation_rollout_into(r0, R0, r_tar, R_tar, sign, X, alpha, kern, shared, via_rel, law, caps, dt,
                            tol_r, tol_xi, positions, rotations, active):
    """Kinematic integration of :func:`activation_step_into`: ``r += dt v``,
    ``R = exp(dt omega) R``, from ``(r0, R0)`` for at most ``len(positions) - 1`` steps,
    stopping once ``|r - r_tar| < tol_r`` and ``|log(R^T R_tar)| < tol_xi``. Fills
    ``positions`` (S, 3), ``rotations`` (S, 3, 3), ``active`` (S,) and returns the
    number of samples written."""
    v = np.empty(3)
    w = np.empty(3)
    dw = np.empty(3)
    E = np.empty((3, 3))
    err = np.empty(3)
    positions[0] = r0
    rotations[0] = R0
    n = positions.shape[0]
    for s in range(n):
        r = positions[s]
        R = rotations[s]
        _log_rel(R, R_tar, err)
        dr = math.sqrt((r_tar[0] - r[0]) ** 2 + (r_tar[1] - r[1]) ** 2 + (r_tar[2] - r[2]) ** 2)
        de = math.sqrt(err[0] ** 2 + err[1] ** 2 + err[2] ** 2)
        active[s] = activation_step_into(r, R, r_tar, R_tar, sign, X, alpha, kern, shared, via_rel, law, caps,
                                         v, w)
        if (dr < tol_r and de < tol_xi) or s == n - 1:
            return s + 1
        for j in range(3):
            positions[s + 1, j] = r[j] + dt * v[j]
            dw[j] = dt * w[j]
        exp_so3_into(dw, E)
        for i in range(3):
            for j in range(3):
                rotations[s + 1, i, j] = E[i, 0] * R[0, j] + E[i, 1] * R[1, j] + E[i, 2] * R[2, j]
    return n


__all__ = ["ActivationLaw", "activation_rollout_into", "activation_step_into", "desired_velocity_reference"]
