"""Responsibility-weighted moments: the building blocks of every M-step.

EM for a Gaussian mixture (thesis Eq. (2.4)) re-estimates each component from the
samples weighted by their responsibilities ``r_nk``; the plain mixture
(:class:`graspds.mixtures.GaussianMixture`), the anchored one
(:mod:`graspds.mixtures.constrained`) and the SEDS initialisation
(:class:`graspds.ds.SEDS`) all use these functions.
"""

from __future__ import annotations

import numpy as np


def component_counts(resp: np.ndarray) -> np.ndarray:
    """Effective sample counts ``N_k = sum_n r_nk`` (+ 10 machine epsilons, so an empty
    component divides safely), shape ``(K,)`` from responsibilities ``(n, K)``."""
    return resp.sum(axis=0) + 10.0 * np.finfo(np.float64).eps


def weighted_covariances(X: np.ndarray, resp: np.ndarray, means: np.ndarray, counts: np.ndarray,
                         reg_covar: float) -> np.ndarray:
    """Weighted covariances ``sum_n r_nk (x_n - mu_k)(x_n - mu_k)^T / N_k + reg_covar I``.

    Parameters
    ----------
    X : (n, D) ndarray
        Samples.
    resp : (n, K) ndarray
        Responsibilities ``r_nk``.
    means : (K, D) ndarray
        Weighted means ``mu_k``.
    counts : (K,) ndarray
        ``N_k`` from :func:`component_counts`.
    reg_covar : float
        Added to every diagonal (squared data units).

    Returns
    -------
    (K, D, D) ndarray
        One component at a time: ``n D`` floats of scratch memory.
    """
    D = X.shape[1]
    covs = np.empty((resp.shape[1], D, D))
    for k in range(resp.shape[1]):
        diff = X - means[k]
        covs[k] = (resp[:, k, None] * diff).T @ diff / counts[k] + reg_covar * np.eye(D)
    return covs


def residual_covariances(U: np.ndarray, Y: np.ndarray, resp: np.ndarray, A: np.ndarray, b: np.ndarray,
                         reg_covar: float, prior: tuple[float, np.ndarray] | None = None) -> np.ndarray:
    """Covariances ``L_k`` of the linear-Gaussian conditionals ``N(y; A_k u + b_k, L_k)``.

    ``L_k = sum_n r_nk R_nk R_nk^T / N_k + reg_covar I`` with the residuals
    ``R_nk = y_n - A_k u_n - b_k``. With ``prior = (nu, Psi)`` the MAP update under an
    inverse-Wishart-type prior worth ``nu`` pseudo-samples of covariance ``Psi``:
    ``L_k = (sum_n r_nk R_nk R_nk^T + nu Psi) / (N_k + nu) + reg_covar I``.

    Parameters
    ----------
    U : (n, p) ndarray
        Inputs.
    Y : (n, q) ndarray
        Outputs.
    resp : (n, K) ndarray
        Responsibilities ``r_nk``.
    A : (K, q, p) ndarray
        Slopes.
    b : (K, q) ndarray
        Offsets.
    reg_covar : float
        Added to every diagonal.
    prior : (float, (q, q) ndarray) or None
        ``(nu, Psi)``.

    Returns
    -------
    (K, q, q) ndarray
        Memory: the ``(n, K, q)`` residuals.
    """
    nk = component_counts(resp)
    R = Y[:, None, :] - np.einsum("kqp,np->nkq", A, U) - b[None, :, :]
    scatter = np.einsum("nk,nki,nkj->kij", resp, R, R)
    if prior is not None:
        nu, Psi = prior
        scatter = scatter + nu * Psi[None, :, :]
        nk = nk + nu
    return scatter / nk[:, None, None] + reg_covar * np.eye(Y.shape[1])
