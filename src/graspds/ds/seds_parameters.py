"""Unconstrained parameterisation of SEDS whose every point satisfies the constraints.

SEDS (Khansari-Zadeh & Billard, IEEE T-RO 2011, Theorem 1) requires for every
component ``k``: ``A_k + A_k^T`` negative definite, ``b_k = -A_k x*``, ``Sigma_k``
positive definite and priors on the simplex. In coordinates where ``x* = 0`` these
are kept *exactly* by writing

- ``pi = softmax(w)``;
- ``Sigma_x^k = (W_k^T W_k)^{-1}`` with ``W_k`` lower triangular, diagonal
  ``exp(.)`` (an inverse Cholesky factor, see :mod:`graspds.mixtures.gaussian`);
- ``A_k = -(P_k P_k^T + eps I) + (S_k - S_k^T)`` with ``P_k`` lower triangular and
  ``S_k`` strictly lower triangular: the symmetric part is ``-(P P^T + eps I) <= -eps I``
  and every matrix whose symmetric part is ``<= -eps I`` has this form;
- ``b_k = 0``, i.e. ``mu_xdot^k = A_k mu_x^k``;
- for the likelihood objective, the velocity noise ``Lambda_k = (V_k^T V_k)^{-1}``
  with ``V_k`` like ``W_k``; the joint covariance is then
  ``Sigma_xdot,x = A_k Sigma_x``, ``Sigma_xdot = A_k Sigma_x A_k^T + Lambda_k``.

Any unconstrained vector ``theta`` is thus a feasible SEDS model, and a plain
quasi-Newton method (L-BFGS) can optimise it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class SEDSParameters:
    """Unpacked parameters (normalised units, attractor at the origin).

    Shapes: ``log_pi (K,)``, ``pi (K,)``, ``mu (K, d)``, ``W (K, d, d)``,
    ``P (K, d, d)``, ``A (K, d, d)``, ``V (K, d, d)`` or None.
    """

    log_pi: np.ndarray
    pi: np.ndarray
    mu: np.ndarray
    W: np.ndarray
    P: np.ndarray
    A: np.ndarray
    V: np.ndarray | None


class SEDSLayout:
    """Packing of :class:`SEDSParameters` into one vector and the matching chain rule.

    Layout: ``w (K)``, ``mu (K d)``, ``W (K t)``, ``P (K t)``, ``S (K s)`` and, with
    ``with_noise``, ``V (K t)``, where ``t = d (d + 1) / 2`` (lower triangle, row
    major, diagonals as logarithms for ``W`` and ``V``) and ``s = d (d - 1) / 2``.

    Parameters
    ----------
    n_components, dim : int
        ``K`` and ``d``.
    margin : float
        ``eps``: the symmetric part of every ``A_k`` is ``<= -eps I``.
    with_noise : bool
        Include the velocity-noise factors ``V_k`` (likelihood objective).
    """

    def __init__(self, n_components: int, dim: int, margin: float, with_noise: bool) -> None:
        K, d = n_components, dim
        self.K, self.d, self.margin, self.with_noise = K, d, margin, with_noise
        self.tril = np.tril_indices(d)
        self.strict = np.tril_indices(d, -1)
        self.diag_in_tri = np.flatnonzero(self.tril[0] == self.tril[1])
        t, s = len(self.tril[0]), len(self.strict[0])
        sizes = [("w", K), ("mu", K * d), ("W", K * t), ("P", K * t), ("S", K * s)]
        if with_noise:
            sizes.append(("V", K * t))
        self.slices: dict[str, slice] = {}
        start = 0
        for name, n in sizes:
            self.slices[name] = slice(start, start + n)
            start += n
        self.size = start

    # ----------------------------------------------------------------- helpers
    def _tri(self, packed: np.ndarray, log_diag: bool) -> np.ndarray:
        K, d = self.K, self.d
        vals = packed.reshape(K, -1).copy()
        if log_diag:
            # a line-search trial point may overflow here; the objective then reports
            # inf and L-BFGS-B backs off (seds_kernels), so no warning for the user
            with np.errstate(over="ignore", under="ignore"):
                vals[:, self.diag_in_tri] = np.exp(vals[:, self.diag_in_tri])
        M = np.zeros((K, d, d))
        M[:, self.tril[0], self.tril[1]] = vals
        return M

    def _tri_packed(self, M: np.ndarray, log_diag: bool) -> np.ndarray:
        vals = M[:, self.tril[0], self.tril[1]].copy()
        if log_diag:
            vals[:, self.diag_in_tri] = np.log(vals[:, self.diag_in_tri])
        return vals.ravel()

    def _tri_grad(self, G: np.ndarray, M: np.ndarray, log_diag: bool) -> np.ndarray:
        vals = G[:, self.tril[0], self.tril[1]].copy()
        if log_diag:
            vals[:, self.diag_in_tri] *= M[:, self.tril[0], self.tril[1]][:, self.diag_in_tri]
        return vals.ravel()

    # ----------------------------------------------------------------- public
    def unpack(self, theta: np.ndarray) -> SEDSParameters:
        """Parameters from ``theta`` (``(size,)``)."""
        K, d = self.K, self.d
        w = theta[self.slices["w"]]
        log_pi = w - (w.max() + np.log(np.exp(w - w.max()).sum()))
        P = self._tri(theta[self.slices["P"]], log_diag=False)
        S = np.zeros((K, d, d))
        S[:, self.strict[0], self.strict[1]] = theta[self.slices["S"]].reshape(K, -1)
        A = -(P @ P.transpose(0, 2, 1) + self.margin * np.eye(d)) + (S - S.transpose(0, 2, 1))
        V = self._tri(theta[self.slices["V"]], log_diag=True) if self.with_noise else None
        return SEDSParameters(log_pi=log_pi, pi=np.exp(log_pi), mu=theta[self.slices["mu"]].reshape(K, d),
                              W=self._tri(theta[self.slices["W"]], log_diag=True), P=P, A=A, V=V)

    def pack(self, pi: np.ndarray, mu: np.ndarray, W: np.ndarray, A: np.ndarray,
             V: np.ndarray | None) -> np.ndarray:
        """``theta`` from feasible parameters.

        ``A`` must satisfy ``-(A + A^T)/2 - eps I`` positive definite (see
        :meth:`project_stable`); ``W`` and ``V`` lower triangular with positive diagonals.
        """
        d = self.d
        sym = 0.5 * (A + A.transpose(0, 2, 1))
        skew = 0.5 * (A - A.transpose(0, 2, 1))
        P = np.linalg.cholesky(-sym - self.margin * np.eye(d))
        parts = [np.log(pi), mu.ravel(), self._tri_packed(W, True), self._tri_packed(P, False),
                 skew[:, self.strict[0], self.strict[1]].ravel()]
        if self.with_noise:
            parts.append(self._tri_packed(V, True))
        return np.concatenate(parts)

    def project_stable(self, A: np.ndarray) -> np.ndarray:
        """Nearest matrices (Frobenius) whose symmetric part is ``<= -2 eps I``.

        The eigenvalues of the symmetric part are clipped; the skew part is kept.
        """
        sym = 0.5 * (A + A.transpose(0, 2, 1))
        lam, U = np.linalg.eigh(sym)
        lam = np.minimum(lam, -2.0 * self.margin)
        return (U * lam[:, None, :]) @ U.transpose(0, 2, 1) + 0.5 * (A - A.transpose(0, 2, 1))

    def gradient(self, p: SEDSParameters, g_log_pi: np.ndarray, g_mu: np.ndarray, g_W: np.ndarray,
                 g_A: np.ndarray, g_V: np.ndarray | None) -> np.ndarray:
        """Chain rule from gradients w.r.t. the unpacked parameters to ``d/d theta``."""
        g_w = g_log_pi - p.pi * g_log_pi.sum()
        g_P = -(g_A + g_A.transpose(0, 2, 1)) @ p.P
        g_skew = g_A - g_A.transpose(0, 2, 1)
        parts = [g_w, g_mu.ravel(), self._tri_grad(g_W, p.W, True), self._tri_grad(g_P, p.P, False),
                 g_skew[:, self.strict[0], self.strict[1]].ravel()]
        if self.with_noise:
            parts.append(self._tri_grad(g_V, p.V, True))
        return np.concatenate(parts)
