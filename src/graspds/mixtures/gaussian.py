"""Multivariate Gaussian log-densities evaluated through inverse Cholesky factors.

Convention used throughout :mod:`graspds.mixtures` and the compiled DS kernels: for
a covariance ``Sigma = L L^T`` (``L`` lower triangular) the *inverse Cholesky factor*
is ``W = L^{-1}``, so that the Mahalanobis distance is ``|W (x - mu)|^2`` and
``-log|Sigma| / 2 = sum_i log W_ii``.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_triangular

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
    K, D, _ = covariances.shape
    W = np.empty_like(covariances)
    eye = np.eye(D)
    for k in range(K):
        try:
            L = np.linalg.cholesky(covariances[k])
        except np.linalg.LinAlgError as exc:
            raise ParameterError(
                f"covariance of component {k} is not positive definite; increase reg_covar"
            ) from exc
        W[k] = solve_triangular(L, eye, lower=True)
    return W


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
        Log-densities. Memory: ``n K D`` floats for the whitened residuals.
    """
    D = X.shape[1]
    Z = np.einsum("kij,nkj->nki", inv_chol, X[:, None, :] - means[None, :, :])
    half_logdet = np.log(np.diagonal(inv_chol, axis1=1, axis2=2)).sum(axis=1)
    return half_logdet[None, :] - 0.5 * (D * LOG_2PI + np.einsum("nki,nki->nk", Z, Z))
