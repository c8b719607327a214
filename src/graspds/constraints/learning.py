"""From relative CC data to the motion constraints: GP training set, via point and the
activation thresholds (Eqs. (4)-(10)), and the CCT traced through the GP.

Shared by :class:`.model.ConstraintAwareDS` and the cross-validation of
:mod:`.selection` (which learns on subsets of the success demonstrations).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..geometry import exp_so3, log_so3
from .centroid import weighted_state_centroid
from .motion_gp import MotionGP, fit_motion_gp, gp_inputs, gp_predict
from .routes import critical_routes

TRACE_MAX_STEPS = 5000
"""Most GP steps :func:`trace_cct` takes."""
TRACE_TOL = 1e-4
"""The trace stops when ``|x|`` (m + rad) falls below this, or a step moves less than it."""


@dataclass(frozen=True)
class LearnedConstraints:
    """Motion constraints learned from the CCs of some success demonstrations.

    Attributes
    ----------
    gp : MotionGP
    via_rel : (6,) ndarray
        Relative via point (Eq. (5) over the first CC samples).
    cc_starts : list of int
        Start of each demonstration's CC in its relative states.
    r_act, xi_act, r_thrd : float
        Eq. (10) (m, rad, m).
    """

    gp: MotionGP
    via_rel: np.ndarray
    cc_starts: list[int]
    r_act: float
    xi_act: float
    r_thrd: float


def gp_training_set(routes: Sequence[np.ndarray], max_points: int, input_weight: float = 1.0
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Inputs (n, 2) and outputs (n, 6) of Eq. (6) from CC states (each (m_i, 6)): each
    sample's distances to the target against the next sample's relative state, thinned
    to evenly spaced pairs when there are more than ``max_points - 1`` of them (the cost
    of the exact GP grows as ``n^3``, and consecutive samples of slow demonstrations are
    nearly repeated), plus one anchor ``(0, 0) -> 0`` at the target (where every CC ends)."""
    X = np.concatenate([gp_inputs(p[:-1], input_weight) for p in routes if len(p) > 1] + [np.zeros((0, 2))])
    Y = np.concatenate([p[1:] for p in routes if len(p) > 1] + [np.zeros((0, 6))])
    if len(X) > max_points - 1:
        keep = np.unique(np.linspace(0, len(X) - 1, max_points - 1).round().astype(int))
        X, Y = X[keep], Y[keep]
    return np.concatenate([X, np.zeros((1, 2))]), np.concatenate([Y, np.zeros((1, 6))])


def activation_thresholds(gp: MotionGP, via_rel: np.ndarray, first_cc: np.ndarray) -> tuple[float, float, float]:
    """``(r_act, xi_act, r_thrd)`` of Eqs. (8)-(10).

    ``p_gpr,via = GPR(|r_via_rel|, |xi_via_rel|)`` (Eq. (8)); under any target,
    ``r_gpr,via - r_via = r_via_rel - r_gpr_rel`` and ``R_via^T R_gpr,via =
    exp(xi_via_rel) exp(xi_gpr_rel)^T`` (Eq. (2)), so the thresholds do not depend on
    the target. ``r_thrd`` is the largest ``|r_rel|`` of the first CC samples ``first_cc``
    (N, 6).
    """
    p, _ = gp_predict(gp, gp_inputs(via_rel, gp.input_weight)[None])
    p = p[0]
    r_act = float(np.linalg.norm(via_rel[:3] - p[:3]))
    xi_act = float(np.linalg.norm(log_so3(exp_so3(via_rel[3:]) @ exp_so3(p[3:]).T)))
    r_thrd = float(np.linalg.norm(first_cc[:, :3], axis=1).max())
    return r_act, xi_act, r_thrd


def learn_constraints(success_rel: Sequence[np.ndarray], distances: Sequence[np.ndarray], d_thrd: float,
                      length_scale: float, signal_variance: float, noise: float, learn: bool, max_points: int,
                      random_state=None, input_weight: float = 1.0) -> LearnedConstraints:
    """CC selection (Eq. (4)), GP fit (Eq. (6)), via point (Eq. (5)) and thresholds
    (Eq. (10)) from the relative states of success demonstrations (each (T_i, 6)) and
    their ``d_{i_k,max}`` (:func:`.routes.route_distances`)."""
    starts = critical_routes(distances, d_thrd)
    routes = [p[s:] for p, s in zip(success_rel, starts)]
    X, Y = gp_training_set(routes, max_points, input_weight)
    gp = replace(fit_motion_gp(X, Y, length_scale, signal_variance, noise, learn, random_state),
                 input_weight=float(input_weight))
    first = np.stack([p[0] for p in routes])
    via_rel = weighted_state_centroid(first)
    return LearnedConstraints(gp, via_rel, starts, *activation_thresholds(gp, via_rel, first))


def trace_cct(gp: MotionGP, start_rel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The CCT from a relative state: ``p_{k+1} = GPR(|r_k|, |xi_k|)`` iterated from
    ``p_0 = start_rel`` until the distance to the target ``|x_k|`` or the step
    ``|p_{k+1} - p_k|`` falls below :data:`TRACE_TOL` (the GP's zero prior mean and the
    anchor at the target make the origin its fixed point) or after
    :data:`TRACE_MAX_STEPS` steps.

    Returns
    -------
    inputs : (m, 2) ndarray
        GP inputs ``x_0 .. x_{m-1}``.
    states : (m, 6) ndarray
        Relative CCT states ``p_1 .. p_m`` (the GP means at those inputs).
    """
    inputs, states = [], []
    p = np.asarray(start_rel, dtype=np.float64)
    for _ in range(TRACE_MAX_STEPS):
        x = gp_inputs(p, gp.input_weight)
        p_next = gp_predict(gp, x[None])[0][0]
        inputs.append(x)
        states.append(p_next)
        if x.sum() < TRACE_TOL or np.linalg.norm(p_next - p) < TRACE_TOL:
            break
        p = p_next
    return np.array(inputs), np.array(states)


__all__ = ["LearnedConstraints", "activation_thresholds", "gp_training_set", "learn_constraints",
           "trace_cct"]
