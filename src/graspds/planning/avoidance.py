"""An obstacle-avoidance controller in joint space for hybrid planners (thesis Sec. 5.7.2).

TSRRT and eRRT-OA take task-space steps dx and need a joint step that realises them
without collision. :class:`NullSpaceAvoidance` tries candidates in order: the damped
pseudo-inverse step q_t = q + J^+ dx, then offsets of it in the null space of J
(motions that leave the task point unchanged to first order), k * ``null_step`` along
each null-space basis vector, both signs, k = 1 .. ``n_null_steps``, smallest first.
A candidate is usable when the motion from q is free. With ``lookahead > 0`` each
usable candidate q_c is scored at its probe, the configuration ``lookahead`` further
along dx (q_c + J^+ of that task offset), so the robot turns before it touches an
obstacle instead of at contact, where turning may be impossible (a bar against a
wall): the score is the checker's signed clearance of the probe when the checker has
``clearance(q)`` (e.g. :class:`PlanarBody`), else 1 when the probe is free and 0
when not. The pseudo-inverse step is returned at once when its probe is clear
(score > 0); otherwise every candidate is scored and the best usable one returned
(ties: the smallest offset), or None when none is usable. Without look-ahead the
first usable candidate is returned.

It uses only the robot protocol (``is_free``, ``motion_is_free``, the Jacobian), so
near obstacles it costs up to 1 + 2 (n - m) ``n_null_steps`` motion and probe checks
per step, the "explicit obstacle avoidance computation" the thesis weighs against
eRRT's exploration. For the planar bar (n = 3, m = 2) the null space is the heading
and the search is the line search over it that the thesis describes.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from .problem import ValidityChecker
from .task_space import TaskMap, pseudo_inverse_step


class NullSpaceAvoidance:
    """Map a task step to a collision-free joint step by a null-space line search.

    Parameters
    ----------
    null_step : float
        Offset increment along a null-space unit vector (joint units, e.g. rad).
    n_null_steps : int
        Increments tried per direction and sign.
    lookahead : float, default 0.0
        Task distance of the probe ahead of a candidate (task units); 0 turns the probe
        off (a candidate is taken as soon as its motion is free).
    damping : float
        Damping of the pseudo-inverse (task units squared).
    """

    def __init__(self, null_step: float, n_null_steps: int, lookahead: float = 0.0, damping: float = 1e-6) -> None:
        if not null_step > 0:
            raise ParameterError(f"null_step must be > 0, got {null_step}")
        if not (isinstance(n_null_steps, (int, np.integer)) and n_null_steps >= 1):
            raise ParameterError(f"n_null_steps must be an integer >= 1, got {n_null_steps!r}")
        if not lookahead >= 0:
            raise ParameterError(f"lookahead must be >= 0, got {lookahead}")
        if not damping >= 0:
            raise ParameterError(f"damping must be >= 0, got {damping}")
        self.null_step = float(null_step)
        self.n_null_steps = int(n_null_steps)
        self.lookahead = float(lookahead)
        self.damping = float(damping)
        self.n_null_tries = 0

    def step(self, task: TaskMap, checker: ValidityChecker, q: np.ndarray, dx: np.ndarray) -> np.ndarray | None:
        """The joint configuration after task step ``dx`` (m,) from ``q`` (n,), or None.

        ``n_null_tries`` counts the null-space candidates checked (over the controller's
        life).
        """
        norm = float(np.linalg.norm(dx))
        ahead = dx * (self.lookahead / norm) if self.lookahead > 0 and norm > 0 else None
        clearance = getattr(checker, "clearance", None)

        def score(q_c: np.ndarray) -> float:
            if ahead is None:
                return 1.0
            probe = pseudo_inverse_step(task, q_c, ahead, self.damping)
            return float(clearance(probe)) if clearance is not None else float(checker.is_free(probe))

        q_task = pseudo_inverse_step(task, q, dx, self.damping)
        best, best_score = None, -np.inf
        if checker.motion_is_free(q, q_task):
            best, best_score = q_task, score(q_task)
            if best_score > 0:
                return q_task
        J = task.position_jacobian(q)
        _, s, Vt = np.linalg.svd(J)
        rank = int(np.sum(s > 1e-9 * max(float(s[0]), 1e-300)))
        for k in range(1, self.n_null_steps + 1):
            for v in Vt[rank:]:
                for sign in (1.0, -1.0):
                    q_new = q_task + (sign * k * self.null_step) * v
                    self.n_null_tries += 1
                    if not checker.motion_is_free(q, q_new):
                        continue
                    if ahead is None:
                        return q_new
                    sc = score(q_new)
                    if sc > best_score:
                        best, best_score = q_new, sc
        return best
