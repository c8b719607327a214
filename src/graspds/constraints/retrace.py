"""Leaving along the route: the reversed task for curved routes.

Eq. (7) of the constraint paper reverses the motion constraints by negating the GP's
outputs. Through the map T of Eq. (2) that mirrors the route through its midpoint
(:mod:`.activation`), which retraces it only when it is point symmetric (a straight
line, a screw about a fixed axis); a curved route, like the bolt channel of the
paper's experiment, is mirrored onto its other side. The reversal the paper asks for
("constraints learned from a door-closing demonstration ... inverted to perform the
door-opening task") is the same route run backwards, from the forward target towards
the forward via point. With the GP a curve in the distance to the target, that is the
CCT one step *further* from the target:

    d = |r_tar - r_cur|,   x = |log(R_cur^T R_tar)|,
    p_cct^- = T(GPR(min(d + dr_max, d_via), w min(x + dxi_max, x_via)))   (cf. Eq. (12))
    rdot = r_cct^- - r_cur,   xidot = log(R_cur^T R_cct^-)               (cf. Eq. (11))

with ``(d_via, x_via)`` the GP inputs of the relative via point, where the reversed task
ends, and the same gain ``k`` and frames as Algorithm 1 (``v = k rdot``, world frame;
``omega = k R_cur xidot``). ``(r_tar, R_tar)`` is the *forward* target (the pose the
reversed task starts from), so any target pose works, as for the forward law. There is no
activation switch: the reversed task starts on the route.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..geometry import exp_so3, log_so3, relative_rotation
from .activation import (DR_MAX, DXI_MAX, GAIN, XI_WEIGHT, ActivationLaw, _cct_pose, angular_velocity_into,
                         target_distances)
from .motion_gp import gp_inputs, gp_mean_into, gp_predict


@njit(cache=True)
def retrace_step_into(r_cur, R_cur, r_tar, R_tar, X, alpha, kern, shared, via_rel, law, v_out, w_out):
    """Compiled reversed step (module docstring) into ``v_out`` (3,) m/s, ``w_out`` (3,)
    rad/s (world frame)."""
    nr, nx = target_distances(r_cur, R_cur, r_tar, R_tar)
    d_via = math.sqrt(via_rel[0] ** 2 + via_rel[1] ** 2 + via_rel[2] ** 2)
    x_via = math.sqrt(via_rel[3] ** 2 + via_rel[4] ** 2 + via_rel[5] ** 2)
    p = np.empty(6)
    r_c = np.empty(3)
    R_c = np.empty((3, 3))
    gp_mean_into(min(nr + law[DR_MAX], d_via), law[XI_WEIGHT] * min(nx + law[DXI_MAX], x_via),
                 X, alpha, kern, shared, p)
    _cct_pose(p, 1.0, r_tar, R_tar, r_c, R_c)
    k = law[GAIN]
    for j in range(3):
        v_out[j] = k * (r_c[j] - r_cur[j])
    angular_velocity_into(R_cur, R_c, k, w_out)


def retrace_velocity_reference(law: ActivationLaw, r_cur, R_cur, r_tar, R_tar
                               ) -> tuple[np.ndarray, np.ndarray]:
    """NumPy reference of :func:`retrace_step_into` for poses ``r_cur`` (n, 3), ``R_cur``
    (n, 3, 3): ``v`` (n, 3) m/s and ``omega`` (n, 3) rad/s."""
    r_cur, R_cur = np.atleast_2d(r_cur), np.asarray(R_cur).reshape(-1, 3, 3)
    via = gp_inputs(law.via_rel, 1.0)
    x = gp_inputs(np.concatenate([r_tar - r_cur, log_so3(relative_rotation(R_cur, R_tar))], axis=1), 1.0)
    x = np.minimum(x + np.array([law.dr_max, law.dxi_max]), via) * np.array([1.0, law.gp.input_weight])
    p, _ = gp_predict(law.gp, x)
    r_c = r_tar - p[:, :3]
    R_c = R_tar @ np.swapaxes(exp_so3(p[:, 3:]), -1, -2)
    v = law.gain * (r_c - r_cur)
    w = law.gain * np.einsum("nij,nj->ni", R_cur, log_so3(relative_rotation(R_cur, R_c)))
    return v, w


__all__ = ["retrace_step_into", "retrace_velocity_reference"]
