"""Compiled GMR conditioning (numba): the per-state fast path of every mixture-based DS.

:func:`conditional_into` evaluates the conditional mean of a Gaussian mixture
(thesis Eqs. (2.5)-(2.6))::

    E[y | x] = sum_k h_k(x) (B_k x + c_k),
    h_k(x) = pi_k N(x; mu_x^k, Sigma_x^k) / sum_i pi_i N(x; mu_x^i, Sigma_x^i),

for inputs ``x`` of size ``p`` and outputs ``y`` of size ``q`` (``p = q`` for a
velocity field ``xdot = f(x)``, as in :class:`graspds.ds.gmrds.MixtureDS`; any
``p, q`` for the CDS mixtures of :mod:`graspds.coupled._cds_kernels`). The
per-component arrays of a :class:`graspds.mixtures.GMR` are packed by
:func:`pack_conditional` into one flat float64 vector::

    [K, p, q, log_norm (K), means (K p), inv_chol (K p p), slopes (K q p), offsets (K q)]

with ``log_norm_k = log pi_k + sum_i log W_k[i, i]`` (``W_k`` the inverse Cholesky
factor of ``Sigma_x^k``, :mod:`graspds.mixtures.gaussian`; the ``-p/2 log 2 pi`` term
is common to all components and cancels in ``h_k``). One vector per call keeps the
numba dispatch cheap on the 1 kHz path, and several packed mixtures can share one
vector (each call takes the start index of its mixture).

The responsibilities are normalised with log-sum-exp, so states far from every
component get the conditional of the closest one. The NumPy reference is
:meth:`graspds.mixtures.GMR.predict`; ``tests/mixtures/test_gmr_kernels.py`` holds
the two to 1e-10.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .gmr import GMR


def pack_conditional(gmr: GMR) -> np.ndarray:
    """The conditioning of ``gmr`` as one flat float64 vector (layout in the module
    docstring); length ``3 + K (1 + p + p^2 + q p + q)``."""
    return pack_components(gmr.log_weights, gmr.in_means, gmr.in_inv_chol, gmr.slopes, gmr.offsets)


def pack_components(log_weights: np.ndarray, in_means: np.ndarray, in_inv_chol: np.ndarray, slopes: np.ndarray,
                    offsets: np.ndarray) -> np.ndarray:
    """The same vector from per-component arrays: ``log pi_k`` (K,), input means (K, p),
    inverse Cholesky factors of the input covariances (K, p, p), slopes ``B_k`` (K, q, p)
    and offsets ``c_k`` (K, q); for fields that mix local linear systems without a joint
    mixture (:class:`graspds.ds.LPVDS`)."""
    K, p = in_means.shape
    q = offsets.shape[1]
    log_norm = log_weights + np.log(np.diagonal(in_inv_chol, axis1=1, axis2=2)).sum(axis=1)
    return np.concatenate([[K, p, q]] + [np.ascontiguousarray(a, dtype=np.float64).ravel() for a in
                                         (log_norm, in_means, in_inv_chol, slopes, offsets)])


@njit(cache=True, nogil=True)
def _unpack(field, start):
    """Views ``log_norm (K,), means (K, p), inv_chol (K, p, p), slopes (K, q, p),
    offsets (K, q)`` of the mixture packed at ``field[start:]`` (no copy)."""
    K = int(field[start])
    p = int(field[start + 1])
    q = int(field[start + 2])
    o = start + 3
    log_norm = field[o:o + K]
    o += K
    means = field[o:o + K * p].reshape(K, p)
    o += K * p
    inv_chol = field[o:o + K * p * p].reshape(K, p, p)
    o += K * p * p
    slopes = field[o:o + K * q * p].reshape(K, q, p)
    o += K * q * p
    offsets = field[o:o + K * q].reshape(K, q)
    return log_norm, means, inv_chol, slopes, offsets


@njit(cache=True, nogil=True)
def _conditional_mean(x, log_norm, means, inv_chol, slopes, offsets, logw, out):
    """``out (q,) = E[y | x]`` from the unpacked arrays; ``logw`` scratch (>= K)."""
    K, p = means.shape
    q = offsets.shape[1]
    top = -np.inf
    for k in range(K):
        m = 0.0
        for i in range(p):
            s = 0.0
            for j in range(i + 1):
                s += inv_chol[k, i, j] * (x[j] - means[k, j])
            m += s * s
        logw[k] = log_norm[k] - 0.5 * m
        if logw[k] > top:
            top = logw[k]
    for i in range(q):
        out[i] = 0.0
    total = 0.0
    for k in range(K):
        w = np.exp(logw[k] - top)
        total += w
        for i in range(q):
            s = offsets[k, i]
            for j in range(p):
                s += slopes[k, i, j] * x[j]
            out[i] += w * s
    for i in range(q):
        out[i] /= total


@njit(cache=True, nogil=True)
def conditional_into(x, field, start, logw, out):
    """``out (q,) = E[y | x]`` for ``x`` (p,) of the mixture packed at ``field[start:]``;
    ``logw`` is scratch of length >= K. No allocation, no bounds checks."""
    log_norm, means, inv_chol, slopes, offsets = _unpack(field, start)
    _conditional_mean(x, log_norm, means, inv_chol, slopes, offsets, logw, out)


@njit(cache=True, nogil=True)
def conditional_mean_one(x, field):
    """``E[y | x]`` (q,) at one input ``x`` (p,); ``field`` from :func:`pack_conditional`."""
    out = np.empty(int(field[2]))
    logw = np.empty(int(field[0]))
    conditional_into(x, field, 0, logw, out)
    return out


@njit(cache=True, nogil=True)
def conditional_mean_many(X, field):
    """``E[y | x]`` (n, q) at inputs ``X`` (n, p), one row after the other."""
    log_norm, means, inv_chol, slopes, offsets = _unpack(field, 0)
    out = np.empty((X.shape[0], offsets.shape[1]))
    logw = np.empty(log_norm.shape[0])
    for r in range(X.shape[0]):
        _conditional_mean(X[r], log_norm, means, inv_chol, slopes, offsets, logw, out[r])
    return out
