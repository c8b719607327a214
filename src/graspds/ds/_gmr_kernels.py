"""Compiled GMR velocity kernels (numba): the fast paths of mixture-based DS.

They evaluate ``f(x) = sum_k h_k(x) (A_k x + b_k)`` (thesis Eqs. (2.5)-(2.6)) from
precomputed per-component arrays, packed into one vector by :func:`pack_field`:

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


def pack_field(log_norm: np.ndarray, means: np.ndarray, inv_chol: np.ndarray, slopes: np.ndarray,
               offsets: np.ndarray) -> np.ndarray:
    """All per-component arrays in one flat float64 vector ``[K, d, log_norm, means,
    inv_chol, slopes, offsets]`` (C order): one argument per kernel call keeps the
    numba dispatch cheap on the 1 kHz path."""
    K, d = means.shape
    return np.concatenate([[K, d]] + [np.ascontiguousarray(a, dtype=np.float64).ravel()
                                      for a in (log_norm, means, inv_chol, slopes, offsets)])


@njit(cache=True, nogil=True)
def _unpack(field):
    K = int(field[0])
    d = int(field[1])
    o = 2
    log_norm = field[o:o + K]
    o += K
    means = field[o:o + K * d].reshape(K, d)
    o += K * d
    inv_chol = field[o:o + K * d * d].reshape(K, d, d)
    o += K * d * d
    slopes = field[o:o + K * d * d].reshape(K, d, d)
    o += K * d * d
    offsets = field[o:o + K * d].reshape(K, d)
    return log_norm, means, inv_chol, slopes, offsets


@njit(cache=True, nogil=True)
def gmr_velocity_one(x, field):
    """Velocity at one state ``x`` (d,) -> (d,); ``field`` from :func:`pack_field`."""
    log_norm, means, inv_chol, slopes, offsets = _unpack(field)
    out = np.empty(x.shape[0])
    logw = np.empty(log_norm.shape[0])
    _velocity_into(x, log_norm, means, inv_chol, slopes, offsets, logw, out)
    return out


@njit(cache=True, nogil=True)
def gmr_velocity_many(X, field):
    """Velocities at states ``X`` (n, d) -> (n, d), one state after the other."""
    log_norm, means, inv_chol, slopes, offsets = _unpack(field)
    n = X.shape[0]
    out = np.empty_like(X)
    logw = np.empty(log_norm.shape[0])
    for r in range(n):
        _velocity_into(X[r], log_norm, means, inv_chol, slopes, offsets, logw, out[r])
    return out
