"""Interior-point backend: the dual of :mod:`graspds.svm.dual` solved with Clarabel.

The reference solver the SMO iterates are checked against (same objective to 1e-6
relative on the test problems). To avoid forming the row-by-row Hessian
S K[b, b] S (which repeats each Gram block four times for the two-sided
constraints), the QP is posed over the rows lambda and the basis coefficients a::

    min 1/2 a^T K a - c^T lambda
    s.t. a - M lambda = 0            (M_br = s_r if row r sits on basis b)
         sum_{r in g} y_r lambda_r = rhs_g
         0 <= lambda_r <= U_r        (only finite U_r become constraints)

so P holds the Gram of the bases once (upper triangle, CSC). Memory and time grow
as n_b^2 and roughly n_b^3 per interior-point iteration (dense Gram factorised by
Clarabel's sparse LDL): fine for a few thousand bases, the reason SMO exists.
"""

from __future__ import annotations

from dataclasses import dataclass

import clarabel
import numpy as np
import scipy.sparse as sp

from .dual import DualProblem

QP_TOLERANCE = 1e-9
"""Clarabel's gap and feasibility tolerances (absolute and relative)."""


@dataclass(frozen=True)
class QPResult:
    """Outcome of one Clarabel solve.

    Attributes
    ----------
    lam : array (n_r,)
        Row multipliers, clipped into their boxes; a row whose bound multiplier
        (Clarabel's dual z) exceeds its distance to the bound is put exactly on
        that bound, so support-vector counts and free sets are exact.
    status : str
        Clarabel's status name ("Solved", "AlmostSolved", "DualInfeasible", ...).
    n_iter : int
        Interior-point iterations.
    """

    lam: np.ndarray
    status: str
    n_iter: int


def solve_qp(problem: DualProblem, K: np.ndarray, max_iter: int | None = None) -> QPResult:
    """Solve the dual with Clarabel.

    Parameters
    ----------
    problem : DualProblem
    K : array (n_b, n_b)
        Gram of the bases (:func:`graspds.svm.dual.gram`).
    max_iter : int, optional
        Interior-point iteration limit (Clarabel's default, 200, when None).
    """
    n_r, n_b = problem.n_rows, problem.n_bases
    P = sp.block_diag((sp.csc_matrix((n_r, n_r)), sp.csc_matrix(np.triu(K))), format="csc")
    q = np.concatenate([-problem.lin, np.zeros(n_b)])

    rows = np.arange(n_r)
    M = sp.csc_matrix((problem.sign, (problem.base, rows)), shape=(n_b, n_r))
    A_link = sp.hstack([-M, sp.identity(n_b, format="csc")])
    n_g = problem.group_rhs.size
    in_group = problem.group >= 0
    E = sp.csc_matrix(
        (problem.gcoef[in_group], (problem.group[in_group], rows[in_group])), shape=(n_g, n_r)
    )
    A_eq = sp.hstack([E, sp.csc_matrix((n_g, n_b))])
    finite = np.flatnonzero(np.isfinite(problem.upper))
    lower = sp.hstack([-sp.identity(n_r, format="csc"), sp.csc_matrix((n_r, n_b))])
    upper = sp.hstack([
        sp.csc_matrix((np.ones(finite.size), (np.arange(finite.size), finite)), shape=(finite.size, n_r)),
        sp.csc_matrix((finite.size, n_b)),
    ])
    A = sp.vstack([A_link, A_eq, lower, upper], format="csc")
    b = np.concatenate([np.zeros(n_b), problem.group_rhs, np.zeros(n_r), problem.upper[finite]])
    cones = [clarabel.ZeroConeT(n_b + n_g), clarabel.NonnegativeConeT(n_r + finite.size)]

    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = QP_TOLERANCE
    settings.tol_feas = QP_TOLERANCE
    if max_iter is not None:
        settings.max_iter = int(max_iter)
    solution = clarabel.DefaultSolver(P, q, A, b, cones, settings).solve()
    status = str(solution.status)
    lam = np.array(solution.x[:n_r], dtype=float)
    z = np.array(solution.z, dtype=float)
    if lam.size and np.all(np.isfinite(lam)) and np.all(np.isfinite(z)):
        z_low = z[n_b + n_g : n_b + n_g + n_r]
        z_up = np.zeros(n_r)
        z_up[finite] = z[n_b + n_g + n_r :]
        lam = np.clip(lam, 0.0, problem.upper)
        lam[z_low > lam] = 0.0
        at_top = np.isfinite(problem.upper) & (z_up > problem.upper - lam)
        lam[at_top] = problem.upper[at_top]
    return QPResult(lam=lam, status=status, n_iter=int(solution.iterations))
