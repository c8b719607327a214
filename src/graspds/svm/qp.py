"""QP backends: the dual of :mod:`graspds.svm.dual` solved by Clarabel (interior point) or OSQP (ADMM).

Clarabel is the reference solver the SMO iterates are checked against (same objective
to 1e-6 relative on the test problems); OSQP is a first-order peer (operator
splitting with a final active-set polish), useful where a moderate accuracy suffices.
To avoid forming the row-by-row Hessian S K[b, b] S (which repeats each Gram block
four times for the two-sided constraints), the QP is posed over the rows lambda and
the basis coefficients a::

    min 1/2 a^T K a - c^T lambda
    s.t. a - M lambda = 0            (M_br = s_r if row r sits on basis b)
         sum_{r in g} y_r lambda_r = rhs_g
         0 <= lambda_r <= U_r        (only finite U_r become constraints)

so P holds the Gram of the bases once (upper triangle, CSC). Memory and time grow
as n_b^2 and roughly n_b^3 per interior-point iteration (dense Gram factorised by
Clarabel's sparse LDL; OSQP factorises the same KKT matrix once per step-size
update): fine for a few thousand bases, the reason SMO exists.
"""

from __future__ import annotations

from dataclasses import dataclass

import clarabel
import numpy as np
import osqp
import scipy.sparse as sp

from ..errors import ParameterError
from .dual import DualProblem

QP_TOLERANCE = 1e-9
"""Clarabel's default gap and feasibility tolerance (absolute and relative)."""
OSQP_TOLERANCE = 1e-6
"""OSQP's default absolute and relative residual tolerance (a first-order method: 1e-9
is out of its reach in any reasonable number of iterations)."""
QP_METHODS = ("clarabel", "osqp")

_OSQP_STATUS = {
    "solved": "Solved",
    "solved inaccurate": "AlmostSolved",
    "primal infeasible": "PrimalInfeasible",
    "primal infeasible inaccurate": "AlmostPrimalInfeasible",
    "dual infeasible": "DualInfeasible",
    "dual infeasible inaccurate": "AlmostDualInfeasible",
    "maximum iterations reached": "MaxIterations",
}
"""OSQP status strings mapped onto Clarabel's status names (anything else is kept)."""


@dataclass(frozen=True)
class QPResult:
    """Outcome of one QP solve.

    Attributes
    ----------
    lam : array (n_r,)
        Row multipliers, clipped into their boxes; a row whose bound multiplier
        (Clarabel's dual z, OSQP's dual y) exceeds its distance to the bound is put
        exactly on that bound, so support-vector counts and free sets are exact.
    status : str
        Clarabel's status names ("Solved", "AlmostSolved", "DualInfeasible",
        "MaxIterations", ...); OSQP's statuses are mapped onto them.
    n_iter : int
        Interior-point (Clarabel) or ADMM (OSQP) iterations.
    """

    lam: np.ndarray
    status: str
    n_iter: int


@dataclass(frozen=True)
class _QPData:
    """The QP of the module docstring in Clarabel's form ``A x + s = b``:
    the first ``n_zero`` rows are equalities (s = 0), the remaining ones
    inequalities (s >= 0)."""

    P: sp.csc_matrix
    q: np.ndarray
    A: sp.csc_matrix
    b: np.ndarray
    n_zero: int
    finite: np.ndarray


def _qp_data(problem: DualProblem, K: np.ndarray) -> _QPData:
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
    return _QPData(P, q, A, b, n_b + n_g, finite)


def _solve_clarabel(data: _QPData, tol: float, max_iter: int | None):
    cones = [clarabel.ZeroConeT(data.n_zero), clarabel.NonnegativeConeT(data.b.size - data.n_zero)]
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = tol
    settings.tol_feas = tol
    if max_iter is not None:
        settings.max_iter = int(max_iter)
    solution = clarabel.DefaultSolver(data.P, data.q, data.A, data.b, cones, settings).solve()
    return (np.array(solution.x, dtype=float), np.array(solution.z, dtype=float),
            str(solution.status), int(solution.iterations))


def _solve_osqp(data: _QPData, tol: float, max_iter: int | None):
    lower = np.concatenate([data.b[:data.n_zero], np.full(data.b.size - data.n_zero, -np.inf)])
    settings = {"verbose": False, "eps_abs": tol, "eps_rel": tol, "polishing": True}
    if max_iter is not None:
        settings["max_iter"] = int(max_iter)
    solver = osqp.OSQP()
    solver.setup(data.P, data.q, data.A, lower, data.b, **settings)
    res = solver.solve(raise_error=False)
    status = _OSQP_STATUS.get(str(res.info.status), str(res.info.status))
    x = np.array(res.x, dtype=float) if res.x is not None else np.full(data.q.size, np.nan)
    y = np.array(res.y, dtype=float) if res.y is not None else np.full(data.b.size, np.nan)
    return x, y, status, int(res.info.iter)


def solve_qp(problem: DualProblem, K: np.ndarray, max_iter: int | None = None,
             tol: float | None = None, method: str = "clarabel") -> QPResult:
    """Solve the dual with an off-the-shelf QP solver.

    Parameters
    ----------
    problem : DualProblem
    K : array (n_b, n_b)
        Gram of the bases (:func:`graspds.svm.dual.gram`).
    max_iter : int, optional
        Iteration limit (the solver's default when None: 200 for Clarabel, 4,000 for OSQP).
    tol : float, optional
        Clarabel: absolute and relative duality-gap and feasibility tolerance
        (default :data:`QP_TOLERANCE`); OSQP: absolute and relative residual
        tolerance ``eps_abs = eps_rel`` (default :data:`OSQP_TOLERANCE`). Neither is
        SMO's KKT-violation tolerance: compare solvers through the KKT gap and
        objective of what they return (:func:`graspds.svm.dual.kkt_violations`).
    method : {"clarabel", "osqp"}
    """
    data = _qp_data(problem, K)
    if method == "clarabel":
        x, z, status, n_iter = _solve_clarabel(data, QP_TOLERANCE if tol is None else tol, max_iter)
    elif method == "osqp":
        x, z, status, n_iter = _solve_osqp(data, OSQP_TOLERANCE if tol is None else tol, max_iter)
    else:
        raise ParameterError(f"unknown QP method {method!r}; expected one of {QP_METHODS}")
    n_r, n_b = problem.n_rows, problem.n_bases
    n_g = data.n_zero - n_b
    lam = x[:n_r]
    if lam.size and np.all(np.isfinite(lam)) and np.all(np.isfinite(z)):
        z_low = z[n_b + n_g : n_b + n_g + n_r]
        z_up = np.zeros(n_r)
        z_up[data.finite] = z[n_b + n_g + n_r :]
        lam = np.clip(lam, 0.0, problem.upper)
        lam[z_low > lam] = 0.0
        at_top = np.isfinite(problem.upper) & (z_up > problem.upper - lam)
        lam[at_top] = problem.upper[at_top]
    return QPResult(lam=lam, status=status, n_iter=n_iter)
