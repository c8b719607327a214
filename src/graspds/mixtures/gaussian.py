"""Multivariate Gaussian log-densities evaluated through inverse Cholesky factors.

Convention used throughout :mod:`graspds.mixtures` and the compiled DS kernels: for
a covariance ``Sigma = L L^T`` (``L`` lower triangular) the *inverse Cholesky factor*
is ``W = L^{-1}``, so that the Mahalanobis distance is ``|W (x - mu)|^2`` and
``-log|Sigma| / 2 = sum_i log W_ii``.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError

LOG_2PI = float(np.log(2.0 * np.pi))


def inverse_cholesky(covariances: np.ndarray) -> np.ndarray:
    """Inverse Cholesky factors ``W_k = L_k^{-1}`` of stacked covariances.

    Parameters
    ----------
    covariances : (K, D, D) ndarray
        Symmetric positive-definite matrices.

    Returns
    -------
    (K, D, D) ndarray
        Lower-triangular ``W_k`` with ``W_k Sigma_k W_k^T = I``.

    Raises
    ------
    ParameterError
        If a matrix is not positive definite (the message names its index).
    """
    D = covariances.shape[1]
    try:
        L = np.linalg.cholesky(covariances)
    except np.linalg.LinAlgError as exc:
        bad = next(k for k, S in enumerate(covariances) if not _is_positive_definite(S))
        raise ParameterError(
            f"covariance of component {bad} is not positive definite; increase reg_covar"
        ) from exc
    return np.tril(np.linalg.solve(L, np.broadcast_to(np.eye(D), L.shape)))


def _is_positive_definite(S: np.ndarray) -> bool:
    try:
        np.linalg.cholesky(S)
    except np.linalg.LinAlgError:
        return False
    return True


def log_sum_exp(a: np.ndarray) -> np.ndarray:
    """``log sum_k exp(a[n, k])`` for each row of ``a`` ``(n, K)``, without overflow."""
    top = a.max(axis=1)
    return top + np.log(np.exp(a - top[:, None]).sum(axis=1))


def log_gaussians(X: np.ndarray, means: np.ndarray, inv_chol: np.ndarray) -> np.ndarray:
    """``log N(x_n; mu_k, Sigma_k)`` for every sample and component (thesis Eq. (2.4)).

    Parameters
    ----------
    X : (n, D) ndarray
        Samples.
    means : (K, D) ndarray
        Component means.
    inv_chol : (K, D, D) ndarray
        Inverse Cholesky factors from :func:`inverse_cholesky`.

    Returns
    -------
    (n, K) ndarray
        Log-densities (one component at a time: ``n D`` floats of scratch memory).
    """
    D = X.shape[1]
    out = np.empty((X.shape[0], means.shape[0]))
    for k in range(means.shape[0]):
        Z = (X - means[k]) @ inv_chol[k].T
        out[:, k] = np.log(np.diagonal(inv_chol[k])).sum() - 0.5 * (D * LOG_2PI + np.einsum("ni,ni->n", Z, Z))
    return out
