"""Compiled GMR velocity kernels (numba): the fast paths of mixture-based DS.

They evaluate ``f(x) = sum_k h_k(x) (A_k x + b_k)`` (thesis Eqs. (2.5)-(2.6)) from
precomputed per-component arrays:

- ``log_norm`` (K,): ``log pi_k + sum_i log W_k[i, i]`` (the ``-d/2 log 2 pi`` term is
  common to all components and cancels in ``h_k``);
- ``means`` (K, d): ``mu_x^k``;
- ``inv_chol`` (K, d, d): lower-triangular ``W_k`` with ``W_k Sigma_x^k W_k^T = I``;
- ``slopes`` (K, d, d): ``A_k``; ``offsets`` (K, d): ``b_k``.

The responsibilities are normalised with log-sum-exp, so states far from every
component still get the velocity of the closest one. The plain NumPy reference is
:meth:`graspds.mixtures.GMR.predict`; tests hold the two to 1e-10.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _velocity_into(x, log_norm, means, inv_chol, slopes, offsets, logw, out):
    K, d = means.shape
    top = -np.inf
    for k in range(K):
        m = 0.0
        for i in range(d):
            s = 0.0
            for j in range(i + 1):
                s += inv_chol[k, i, j] * (x[j] - means[k, j])
            m += s * s
        logw[k] = log_norm[k] - 0.5 * m
        if logw[k] > top:
            top = logw[k]
    for i in range(d):
        out[i] = 0.0
    total = 0.0
    for k in range(K):
        w = np.exp(logw[k] - top)
        total += w
        for i in range(d):
            s = offsets[k, i]
            for j in range(d):
                s += slopes[k, i, j] * x[j]
            out[i] += w * s
    for i in range(d):
        out[i] /= total


@njit(cache=True, nogil=True)
def gmr_velocity_one(x, log_norm, means, inv_chol, slopes, offsets):
    """Velocity at one state ``x`` (d,) -> (d,)."""
    out = np.empty(x.shape[0])
    logw = np.empty(log_norm.shape[0])
    _velocity_into(x, log_norm, means, inv_chol, slopes, offsets, logw, out)
    return out


@njit(cache=True, nogil=True)
def gmr_velocity_many(X, log_norm, means, inv_chol, slopes, offsets):
    """Velocities at states ``X`` (n, d) -> (n, d), one state after the other."""
    n = X.shape[0]
    out = np.empty_like(X)
    logw = np.empty(log_norm.shape[0])
    for r in range(n):
        _velocity_into(X[r], log_norm, means, inv_chol, slopes, offsets, logw, out[r])
    return out
