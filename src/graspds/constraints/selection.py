"""Choice of ``d_thrd`` and ``c_act`` by leave-one-success-out cross-validation.

The paper tunes both by hand and names their automation as future work (Sec. IV). Here,
for every held-out success demonstration ``h`` and candidate ``d_thrd``, the constraints
are learned from the other success demonstrations (:func:`.learning.learn_constraints`;
``d_bound`` and the fail demonstrations enter only through the candidates, which are
fractions of the full data's ``d_bound``); for every candidate ``c_act`` the law is
rolled out kinematically towards ``h``'s target (its last sample) from **one start for
all candidates**: ``h``'s own CC start under the largest candidate (the first sample of
its last run with ``max_j min_n |p_hk - p_jn| <= max d_thrd`` over the training demos
``j``, Eq. (4)). A candidate whose CC is shorter must first reach its via point, so a
short CC is not favoured just for being easy to track. The rollout is scored by

    score = mean_s min_n (|r_s - r_h,n| + |log(R_s^T R_h,n)|) + |r_S - r_tar| + |log(R_S^T R_tar)|,

the mean distance (m + rad) of the rollout's samples to ``h``'s demonstrated path from
that start on, plus the distance of the rollout's end to the target (a rollout that
stalls is close to the path but far from the target). The pair with the lowest mean
score over the folds wins, provided the law learned from **all** success demonstrations
with that pair carries the robot from its via point to the mean demonstrated target
(the pairs are tried in the order of their scores; a law that stalls on the full data,
e.g. where the CC stops approaching the target monotonically, Sec. IV of the paper, is
passed over; if every pair stalls the best score wins). Ties go to the first in grid
order (smaller ``d_thrd``, then smaller ``c_act``). The via-point branch is not modulated around the critical regions
during the cross-validation. Only training data are used.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import DemoError
from ..geometry import exp_so3, matrix_to_quat, rotation_distance
from .activation import ActivationLaw, activation_rollout_into
from .learning import learn_constraints
from .routes import last_run_start, nearest_table, route_distances

MAX_SCORED_SAMPLES = 300
"""Rollout samples scored (evenly spaced) per rollout."""


def _angles(qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
    """Geodesic angles (n, m) between unit quaternions (n, 4) and (m, 4)."""
    return 2.0 * np.arccos(np.clip(np.abs(qa @ qb.T), 0.0, 1.0))


def tracking_score(positions: np.ndarray, rotations: np.ndarray, path_r: np.ndarray, path_R: np.ndarray) -> float:
    """The score of the module docstring for a rollout ``(positions (S, 3), rotations
    (S, 3, 3))`` against a demonstrated path ``(path_r (m, 3), path_R (m, 3, 3))`` whose
    last sample is the target."""
    idx = np.unique(np.linspace(0, len(positions) - 1, min(len(positions), MAX_SCORED_SAMPLES)).astype(int))
    P, Q = positions[idx], matrix_to_quat(rotations[idx])
    Qp = matrix_to_quat(path_R)
    dist = np.linalg.norm(P[:, None] - path_r[None], axis=2) + _angles(Q, Qp)
    final = np.linalg.norm(positions[-1] - path_r[-1]) + _angles(Q[-1:], Qp[-1:])[0, 0]
    return float(dist.min(axis=1).mean() + final)


def rollout_law(law: ActivationLaw, r0, R0, r_tar, R_tar, dt: float, max_steps: int
                ) -> tuple[np.ndarray, np.ndarray]:
    """Positions and rotations of a kinematic rollout of ``law`` (forward task)."""
    S = max_steps + 1
    pos, rot, act = np.empty((S, 3)), np.empty((S, 3, 3)), np.zeros(S, dtype=np.bool_)
    n = activation_rollout_into(np.ascontiguousarray(r0), np.ascontiguousarray(R0), np.ascontiguousarray(r_tar),
                                np.ascontiguousarray(R_tar), 1.0, *law.packed(), dt, 1e-3, 1e-2, pos, rot, act)
    return pos[:n], rot[:n]


def _law(learned, c_act: float, law_options: dict[str, float]) -> ActivationLaw:
    return ActivationLaw(learned.gp, learned.via_rel, learned.r_act, learned.xi_act, learned.r_thrd, float(c_act),
                         law_options["dr_max"], law_options["dxi_max"], law_options["gain"], np.zeros((0, 7)))


def _reaches_target(success_rel, distances, target, d_thrd, c_act, gp_options, law_options, dt, max_steps) -> bool:
    """Whether the law learned from all demos goes from its via point to ``target``."""
    learned = learn_constraints(success_rel, distances, d_thrd, **gp_options)
    r_tar, R_tar = target
    r0 = r_tar - learned.via_rel[:3]
    R0 = R_tar @ exp_so3(learned.via_rel[3:]).T
    pos, rot = rollout_law(_law(learned, c_act, law_options), r0, R0, r_tar, R_tar, dt, max_steps)
    return bool(np.linalg.norm(pos[-1] - r_tar) < 1e-3 and rotation_distance(rot[-1], R_tar) < 1e-2)


def select_thresholds(success_rel: Sequence[np.ndarray], held_out: Sequence[tuple[np.ndarray, np.ndarray]],
                      target: tuple[np.ndarray, np.ndarray], d_candidates: Sequence[float],
                      c_candidates: Sequence[float], gp_options: dict[str, Any], law_options: dict[str, float],
                      dt: float, max_steps: int) -> tuple[float, float, np.ndarray]:
    """Leave-one-success-out choice of ``(d_thrd, c_act)`` (module docstring).

    Parameters
    ----------
    success_rel : sequence of (T_i, 6) ndarray
        Relative states of the success demonstrations from their grasp on.
    held_out : sequence of ((T_i, 3), (T_i, 3, 3)) ndarray pairs
        The same samples as world poses.
    target : ((3,), (3, 3)) ndarray pair
        The mean demonstrated target, for the full-data check.
    d_candidates, c_candidates : sequence of float
    gp_options : dict
        Keyword arguments of :func:`.learning.learn_constraints` after ``d_thrd``.
    law_options : dict
        ``dr_max``, ``dxi_max``, ``gain`` of the law.
    dt, max_steps :
        Rollout time step (s) and step limit.

    Raises
    ------
    DemoError
        Fewer than three success demonstrations.

    Returns
    -------
    d_thrd, c_act : float
    table : (len(d) * len(c), 4) ndarray
        Rows ``(d_thrd, c_act, mean score, full-data check)``; the check is 1 (reaches
        the target), 0 (stalls) or NaN (not tried).
    """
    if len(success_rel) < 3:
        raise DemoError(f"the cross-validation of d_thrd and c_act leaves one of {len(success_rel)} success "
                        "demonstrations out and needs 2 to learn from; record at least 3, or pass both")
    scores = np.zeros((len(d_candidates), len(c_candidates)))
    widest = max(d_candidates)
    table_all = nearest_table(success_rel)
    everyone = list(range(len(success_rel)))
    for h, (path_r, path_R) in enumerate(held_out):
        members = [i for i in everyone if i != h]
        train = [success_rel[i] for i in members]
        distances = route_distances(success_rel, table_all, members)
        start = last_run_start(route_distances(success_rel, table_all, [h, *members])[0] <= widest)
        path_r, path_R = path_r[start:], path_R[start:]
        r_tar, R_tar = path_r[-1], path_R[-1]
        for a, d_thrd in enumerate(d_candidates):
            learned = learn_constraints(train, distances, d_thrd, **gp_options)
            for b, c_act in enumerate(c_candidates):
                pos, rot = rollout_law(_law(learned, c_act, law_options), path_r[0], path_R[0], r_tar, R_tar,
                                       dt, max_steps)
                scores[a, b] += tracking_score(pos, rot, path_r, path_R) / len(held_out)
    table = np.array([(d, c, scores[a, b], np.nan) for a, d in enumerate(d_candidates)
                      for b, c in enumerate(c_candidates)], dtype=np.float64)
    order = np.argsort(table[:, 2], kind="stable")
    best = int(order[0])
    for k in order:
        table[k, 3] = float(_reaches_target(success_rel, route_distances(success_rel, table_all), target,
                                            table[k, 0], table[k, 1], gp_options, law_options, dt, max_steps))
        if table[k, 3] == 1.0:
            best = int(k)
            break
    return float(table[best, 0]), float(table[best, 1]), table


__all__ = ["rollout_law", "select_thresholds", "tracking_score"]
