"""The convex programs of the LPV-DS: a Lyapunov matrix ``P`` from the data, then stable
local systems ``A_k`` (Figueroa & Billard, CoRL 2018, Eqs. (10)-(13)).

Both work in normalised coordinates with the attractor at the origin, where the LPV-DS
is ``f(x) = sum_k gamma_k(x) A_k x`` (``b_k = -A_k x*`` in data units). With the
quadratic Lyapunov function ``V(x) = x^T P x``,
``dV/dt = sum_k gamma_k(x) x^T (A_k^T P + P A_k) x``, which is negative for every
``x != 0`` when every ``A_k^T P + P A_k`` is negative definite: the system is then
globally asymptotically stable whatever the (non-negative, summing to one)
``gamma_k``.

- **QLF**: ``P = I``, i.e. ``A_k + A_k^T <= -2 eps I``.
- **P-QLF**: ``P`` is learned first (:func:`lyapunov_matrix_from_data`), then
  ``A_k^T P + P A_k <= -2 eps I``. With ``P`` fixed the constraint is a linear matrix
  inequality in ``A_k``, so the problem stays convex (the published toolbox also
  estimates ``P`` first, with a non-convex program and MATLAB's ``fmincon``; here the
  estimation of ``P`` is itself convex, see its docstring).

The programs are solved with cvxpy and the open-source interior-point solver Clarabel
(semidefinite cones), no commercial solver.
"""

from __future__ import annotations

import warnings

import cvxpy as cp
import numpy as np

from ..errors import ConvergenceWarning, ParameterError


def _solve(problem: cp.Problem, what: str) -> None:
    try:
        problem.solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        problem.solve(solver=cp.SCS, eps=1e-9, max_iters=20000)
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise ParameterError(f"LPVDS: the {what} program ended {problem.status!r}; check the data "
                             "(finite, moving towards the attractor)")
    if problem.status == cp.OPTIMAL_INACCURATE:
        warnings.warn(f"LPVDS: the solver reported the {what} program solved inaccurately", ConvergenceWarning,
                      stacklevel=3)


def lyapunov_matrix_from_data(X: np.ndarray, V: np.ndarray, tie_break: float = 1e-3) -> np.ndarray:
    """A Lyapunov matrix ``P`` whose level sets the demonstrations cross inwards.

    Solves the convex program

    ``min_P  1/N sum_n max(0, x_n^T P v_n / (|x_n| |v_n|)) + tie_break |P - I|_F^2 / d``
    ``s.t.   P >= 0.01 I (PSD),  tr P = d``

    The first term is the mean violation of ``dV/dt = 2 x^T P xdot < 0`` along the
    demonstrations (cosine-normalised, so every sample counts alike; ``x^T P v`` is
    linear in ``P``, hence the program is convex, unlike the published one); the trace
    fixes the scale, and the small tie-break prefers ``P = I`` (the QLF) among equally
    good matrices.

    Parameters
    ----------
    X, V : (N, d) ndarray
        Normalised positions (attractor at the origin) and velocities.

    Returns
    -------
    (d, d) ndarray
        Symmetric positive-definite ``P`` with trace ``d``.
    """
    N, d = X.shape
    nx = np.linalg.norm(X, axis=1)
    nv = np.linalg.norm(V, axis=1)
    keep = (nx > 1e-9) & (nv > 1e-9)
    F = np.einsum("ni,nj->nij", X[keep], V[keep]) / (nx[keep] * nv[keep])[:, None, None]
    F = 0.5 * (F + F.transpose(0, 2, 1))
    P = cp.Variable((d, d), symmetric=True)
    rates = sum(F[:, i, j] * P[i, j] for i in range(d) for j in range(d))
    objective = cp.sum(cp.pos(rates)) / max(int(keep.sum()), 1) + tie_break * cp.sum_squares(P - np.eye(d)) / d
    problem = cp.Problem(cp.Minimize(objective), [P - 0.01 * np.eye(d) >> 0, cp.trace(P) == d])
    _solve(problem, "Lyapunov-matrix")
    Pv = 0.5 * (P.value + P.value.T)
    return Pv * (d / np.trace(Pv))


def stable_linear_systems(X: np.ndarray, V: np.ndarray, gamma: np.ndarray, P: np.ndarray, margin: float,
                          ridge: float = 1e-6) -> np.ndarray:
    """Local systems ``A_k`` minimising the velocity error under the Lyapunov LMIs.

    ``min_A  1/N sum_n |sum_k gamma_nk A_k x_n - v_n|^2 + ridge sum_k |A_k|_F^2``
    ``s.t.   A_k^T P + P A_k <= -2 margin I   (k = 1..K)``

    The least-squares term is reduced to its ``(K d) x (K d)`` Gram matrix before it
    reaches cvxpy (the model is linear in the rows of the ``A_k``), so the program
    size does not grow with ``N``; assembling the Gram matrix costs ``O(N K^2 d^2)``.

    Parameters
    ----------
    X, V : (N, d) ndarray
        Normalised positions (attractor at the origin) and velocities.
    gamma : (N, K) ndarray
        Mixing weights at the samples.
    P : (d, d) ndarray
        Lyapunov matrix (the identity for the QLF).
    margin : float
        ``eps > 0`` of the constraint (normalised units, 1/s).

    Returns
    -------
    (K, d, d) ndarray
        ``A_k``; the LMIs hold up to the solver's tolerance (checked by the caller).
    """
    N, d = X.shape
    K = gamma.shape[1]
    Phi = (gamma[:, :, None] * X[:, None, :]).reshape(N, K * d)  # f_n[i] = Phi_n . (rows i of all A_k)
    G = Phi.T @ Phi / N + ridge * np.eye(K * d)
    C = Phi.T @ V / N
    L = np.linalg.cholesky(G)
    target = np.linalg.solve(L, C)  # |L^T M - target|^2 = tr(M^T G M) - 2 tr(C^T M) + const
    M = cp.Variable((K * d, d))  # M[k d + j, i] = A_k[i, j]
    constraints = []
    for k in range(K):
        A = M[k * d:(k + 1) * d, :].T
        constraints.append(-(A.T @ P + P @ A) - 2.0 * margin * np.eye(d) >> 0)
    problem = cp.Problem(cp.Minimize(cp.sum_squares(L.T @ M - target)), constraints)
    _solve(problem, "stable-systems")
    return M.value.reshape(K, d, d).transpose(0, 2, 1).copy()


def lyapunov_rates(A: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Largest eigenvalue of ``A_k^T P + P A_k`` per component, shape ``(K,)`` (negative: stable)."""
    S = A.transpose(0, 2, 1) @ P + P @ A
    return np.linalg.eigvalsh(0.5 * (S + S.transpose(0, 2, 1))).max(axis=1)
