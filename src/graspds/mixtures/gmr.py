"""Gaussian mixture regression: the conditional ``p(y | x)`` of a mixture over ``[x, y]``.

For a split of the mixture's dimensions into inputs ``x`` (``in_idx``) and outputs
``y`` (``out_idx``), each component conditions to the Gaussian
``N(y; B_k x + c_k, Sigma_{y|x}^k)`` with ``B_k = Sigma_yx^k (Sigma_x^k)^{-1}``,
``c_k = mu_y^k - B_k mu_x^k`` and ``Sigma_{y|x}^k = Sigma_y^k - B_k Sigma_xy^k``, and the
mixture conditions to ``sum_k h_k(x) N(...)`` with the responsibilities
``h_k(x) = pi_k N(x; mu_x^k, Sigma_x^k) / sum_i pi_i N(x; mu_x^i, Sigma_x^i)``
(thesis Eqs. (2.5)-(2.6); Eq. (2.5) reads ``A^k xi + b^k`` — the extracted text lost
the ``xi``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ParameterError
from .gaussian import inverse_cholesky, log_gaussians, log_sum_exp
from .gmm import GaussianMixture, as_samples


def _check_indices(in_idx: Any, out_idx: Any, n_dims: int) -> tuple[np.ndarray, np.ndarray]:
    idx = []
    for name, v in (("in_idx", in_idx), ("out_idx", out_idx)):
        a = np.asarray(v).reshape(-1)
        if a.size == 0 or not np.issubdtype(a.dtype, np.integer):
            raise ParameterError(f"GMR: {name} must be a non-empty sequence of integer dimension indices, got {v!r}")
        if a.min() < 0 or a.max() >= n_dims or len(set(a.tolist())) != a.size:
            raise ParameterError(f"GMR: {name}={a.tolist()} must hold distinct indices in 0..{n_dims - 1}")
        idx.append(a.astype(np.intp))
    if set(idx[0].tolist()) & set(idx[1].tolist()):
        raise ParameterError(f"GMR: in_idx {idx[0].tolist()} and out_idx {idx[1].tolist()} overlap")
    return idx[0], idx[1]


class GMR:
    """Conditioning of a fixed Gaussian mixture on a split of its dimensions.

    All per-component quantities are computed once here, so :meth:`predict` costs
    ``O(n K D^2)`` and is vectorised over the query points.

    Parameters
    ----------
    weights : (K,) array_like
        Mixing weights (non-negative, at least one positive; only ratios matter).
    means : (K, D) array_like
        Component means.
    covariances : (K, D, D) array_like
        Component covariances (symmetric positive definite).
    in_idx, out_idx : sequence of int
        Disjoint input and output dimensions (any order; outputs are returned in
        the order of ``out_idx``).

    Attributes
    ----------
    in_means : (K, p) ndarray
        ``mu_x^k``.
    in_inv_chol : (K, p, p) ndarray
        Inverse Cholesky factors of ``Sigma_x^k`` (see :mod:`graspds.mixtures.gaussian`).
    log_weights : (K,) ndarray
        ``log pi_k``.
    slopes : (K, q, p) ndarray
        ``B_k`` (the ``A^k`` of thesis Eq. (2.6)).
    offsets : (K, q) ndarray
        ``c_k`` (the ``b^k`` of Eq. (2.6)).
    cond_covariances : (K, q, q) ndarray
        ``Sigma_{y|x}^k``.
    """

    def __init__(self, weights: Any, means: Any, covariances: Any, in_idx: Any, out_idx: Any) -> None:
        w = np.asarray(weights, dtype=np.float64)
        mu = np.asarray(means, dtype=np.float64)
        cov = np.asarray(covariances, dtype=np.float64)
        if w.ndim != 1 or mu.ndim != 2 or cov.ndim != 3 or mu.shape[0] != w.shape[0] \
                or cov.shape != (w.shape[0], mu.shape[1], mu.shape[1]):
            raise ParameterError(
                f"GMR: need weights (K,), means (K, D), covariances (K, D, D); got {w.shape}, {mu.shape}, {cov.shape}")
        if not (np.all(np.isfinite(w)) and np.all(np.isfinite(mu)) and np.all(np.isfinite(cov))):
            raise ParameterError("GMR: mixture parameters contain NaN or inf")
        if np.any(w < 0) or not np.any(w > 0):
            raise ParameterError("GMR: weights must be non-negative with at least one positive")
        i, o = _check_indices(in_idx, out_idx, mu.shape[1])
        S_ii = cov[:, i[:, None], i[None, :]]
        S_oi = cov[:, o[:, None], i[None, :]]
        S_oo = cov[:, o[:, None], o[None, :]]
        self.in_idx, self.out_idx = i, o
        self.in_means = mu[:, i]
        self.in_inv_chol = inverse_cholesky(S_ii)
        with np.errstate(divide="ignore"):
            self.log_weights = np.log(w)
        self.slopes = np.linalg.solve(S_ii, S_oi.transpose(0, 2, 1)).transpose(0, 2, 1)
        self.offsets = mu[:, o] - np.einsum("kqp,kp->kq", self.slopes, self.in_means)
        self.cond_covariances = S_oo - np.einsum("kqp,krp->kqr", self.slopes, S_oi)

    @property
    def n_components(self) -> int:
        """Number of mixture components ``K``."""
        return int(self.log_weights.shape[0])

    def responsibilities(self, X: Any) -> np.ndarray:
        """``h_k(x_n)`` of thesis Eq. (2.6), shape ``(n, K)``; rows sum to 1."""
        X = as_samples(X, "GMR", n_features=self.in_means.shape[1])
        lj = self.log_weights[None, :] + log_gaussians(X, self.in_means, self.in_inv_chol)
        return np.exp(lj - log_sum_exp(lj)[:, None])

    def predict(self, X: Any, return_cov: bool = False) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
        """Conditional mean ``E[y | x]`` (and covariance) at each query point.

        Parameters
        ----------
        X : (n, p) array_like
            Query inputs, columns ordered as ``in_idx``.
        return_cov : bool
            Also return the conditional covariance of the mixture,
            ``sum_k h_k (Sigma_{y|x}^k + m_k m_k^T) - m m^T``.

        Returns
        -------
        mean : (n, q) ndarray
        cov : (n, q, q) ndarray, only with ``return_cov=True``
        """
        X = as_samples(X, "GMR", n_features=self.in_means.shape[1])
        h = self.responsibilities(X)
        comp = np.einsum("kqp,np->nkq", self.slopes, X) + self.offsets[None, :, :]
        mean = np.einsum("nk,nkq->nq", h, comp)
        if not return_cov:
            return mean
        second = np.einsum("nk,kqr->nqr", h, self.cond_covariances) + np.einsum("nk,nkq,nkr->nqr", h, comp, comp)
        return mean, second - mean[:, :, None] * mean[:, None, :]


def joint_from_conditional(input_means: np.ndarray, input_covariances: np.ndarray, slopes: np.ndarray,
                           offsets: np.ndarray, cond_covariances: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint components over ``[x, y]`` of ``N(x; mu_x^k, Sigma_x^k) N(y; B_k x + c_k, Sigma_{y|x}^k)``.

    The inverse of the conditioning of :class:`GMR` (Eqs. (2.5)-(2.6)):
    ``mu_k = [mu_x^k; B_k mu_x^k + c_k]`` and
    ``Sigma_k = [[Sigma_x^k, Sigma_x^k B_k^T], [B_k Sigma_x^k, B_k Sigma_x^k B_k^T + Sigma_{y|x}^k]]``
    (the output block symmetrised), so ``GMR(weights, *joint_from_conditional(...),
    range(p), range(p, p + q))`` gives back ``B_k``, ``c_k`` and ``Sigma_{y|x}^k``.

    Parameters
    ----------
    input_means : (K, p) ndarray
    input_covariances : (K, p, p) ndarray
    slopes : (K, q, p) ndarray
    offsets : (K, q) ndarray
    cond_covariances : (K, q, q) ndarray

    Returns
    -------
    means : (K, p + q) ndarray
    covariances : (K, p + q, p + q) ndarray
    """
    means = np.hstack([input_means, np.einsum("kqp,kp->kq", slopes, input_means) + offsets])
    S_yx = slopes @ input_covariances
    S_yy = S_yx @ slopes.transpose(0, 2, 1) + cond_covariances
    S_yy = 0.5 * (S_yy + S_yy.transpose(0, 2, 1))
    return means, np.block([[input_covariances, S_yx.transpose(0, 2, 1)], [S_yx, S_yy]])


def gmr(mixture: GaussianMixture, X: Any, in_idx: Any, out_idx: Any,
        return_cov: bool = False) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Gaussian mixture regression of ``out_idx`` on ``in_idx`` with a fitted mixture.

    Shorthand for ``GMR(mixture.weights_, mixture.means_, mixture.covariances_,
    in_idx, out_idx).predict(X, return_cov)``; build a :class:`GMR` once instead when
    querying the same split repeatedly.
    """
    mixture.check_fitted()
    return GMR(mixture.weights_, mixture.means_, mixture.covariances_, in_idx, out_idx).predict(X, return_cov)
