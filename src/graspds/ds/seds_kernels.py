"""Compiled (numba) SEDS objectives: the fast paths of :mod:`graspds.ds.seds_objectives`.

Each kernel loops once over the samples and returns the objective and its gradients
with respect to the *unpacked* parameters (``log pi``, ``mu``, ``W``, ``A`` and, for
the likelihood, ``V``); :meth:`SEDSLayout.gradient` then applies the chain rule to
the unconstrained vector. Same formulas as the NumPy reference, which the tests
hold them to (1e-10); memory is ``O(K d^2)``, time ``O(N K d^2)``.

A trial point of the line search can be absurd (a Cholesky diagonal ``exp(.)`` that
underflows to 0, every responsibility underflowing): the kernels then use IEEE
arithmetic (``error_model="numpy"``: inf/NaN, no ZeroDivisionError) and the wrappers
report ``J = inf`` with a zero gradient, so L-BFGS-B backs off instead of the fit
crashing.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..mixtures.gaussian import LOG_2PI
from .seds_parameters import SEDSLayout


@njit(cache=True, nogil=True, error_model="numpy")
def _input_log_weights(x, log_pi, mu, W, half_logdet, z, q, a):
    """Fill ``z_k = x - mu_k``, ``q_k = W_k z_k`` and ``a_k``; return ``max_k a_k``."""
    K, d = mu.shape
    top = -np.inf
    for k in range(K):
        m = 0.0
        for i in range(d):
            z[k, i] = x[i] - mu[k, i]
        for i in range(d):
            s = 0.0
            for j in range(i + 1):
                s += W[k, i, j] * z[k, j]
            q[k, i] = s
            m += s * s
        a[k] = log_pi[k] + half_logdet[k] - 0.5 * (d * LOG_2PI + m)
        if a[k] > top:
            top = a[k]
    return top


@njit(cache=True, nogil=True, error_model="numpy")
def _accumulate_input_gradients(gk, k, W, z, q, g_mu, g_W):
    d = z.shape[1]
    for i in range(d):
        s = 0.0
        for j in range(i, d):
            s += W[k, j, i] * q[k, j]
        g_mu[k, i] += gk * s
        for j in range(i + 1):
            g_W[k, i, j] -= gk * q[k, i] * z[k, j]


@njit(cache=True, nogil=True, error_model="numpy")
def _finish_input_gradients(G, W, g_W):
    K, d = G.shape[0], W.shape[1]
    for k in range(K):
        for i in range(d):
            g_W[k, i, i] += G[k] / W[k, i, i]


@njit(cache=True, nogil=True, error_model="numpy")
def mse_kernel(X, V, log_pi, mu, W, A):
    """SEDS-MSE value and gradients ``(J, g_log_pi, g_mu, g_W, g_A)``."""
    N, d = X.shape
    K = mu.shape[0]
    half_logdet = np.zeros(K)
    for k in range(K):
        for i in range(d):
            half_logdet[k] += np.log(W[k, i, i])
    z = np.empty((K, d))
    q = np.empty((K, d))
    y = np.empty((K, d))
    a = np.empty(K)
    f = np.empty(d)
    r = np.empty(d)
    G = np.zeros(K)
    g_mu = np.zeros((K, d))
    g_W = np.zeros((K, d, d))
    g_A = np.zeros((K, d, d))
    J = 0.0
    for n in range(N):
        x = X[n]
        top = _input_log_weights(x, log_pi, mu, W, half_logdet, z, q, a)
        total = 0.0
        for k in range(K):
            a[k] = np.exp(a[k] - top)
            total += a[k]
        for i in range(d):
            f[i] = 0.0
        for k in range(K):
            a[k] /= total
            for i in range(d):
                s = 0.0
                for j in range(d):
                    s += A[k, i, j] * x[j]
                y[k, i] = s
                f[i] += a[k] * s
        for i in range(d):
            r[i] = f[i] - V[n, i]
            J += 0.5 * r[i] * r[i]
        for k in range(K):
            s = 0.0
            for i in range(d):
                s += r[i] * (y[k, i] - f[i])
                for j in range(d):
                    g_A[k, i, j] += a[k] * r[i] * x[j]
            gk = a[k] * s / N
            G[k] += gk
            _accumulate_input_gradients(gk, k, W, z, q, g_mu, g_W)
    _finish_input_gradients(G, W, g_W)
    return J / N, G, g_mu, g_W, g_A / N


@njit(cache=True, nogil=True, error_model="numpy")
def nll_kernel(X, V, log_pi, mu, W, A, P):
    """SEDS negative log-likelihood value and gradients ``(J, g_log_pi, g_mu, g_W, g_A, g_V)``.

    ``P`` holds the velocity-noise factors ``V_k`` of the layout.
    """
    N, d = X.shape
    K = mu.shape[0]
    half_logdet = np.zeros(K)
    for k in range(K):
        for i in range(d):
            half_logdet[k] += np.log(W[k, i, i]) + np.log(P[k, i, i])
    z = np.empty((K, d))
    q = np.empty((K, d))
    e = np.empty((K, d))
    u = np.empty((K, d))
    a = np.empty(K)
    G = np.zeros(K)
    g_mu = np.zeros((K, d))
    g_W = np.zeros((K, d, d))
    g_A = np.zeros((K, d, d))
    g_P = np.zeros((K, d, d))
    J = 0.0
    for n in range(N):
        x = X[n]
        _input_log_weights(x, log_pi, mu, W, half_logdet, z, q, a)
        top = -np.inf
        for k in range(K):
            m = 0.0
            for i in range(d):
                s = V[n, i]
                for j in range(d):
                    s -= A[k, i, j] * x[j]
                e[k, i] = s
            for i in range(d):
                s = 0.0
                for j in range(i + 1):
                    s += P[k, i, j] * e[k, j]
                u[k, i] = s
                m += s * s
            a[k] -= 0.5 * (d * LOG_2PI + m)
            if a[k] > top:
                top = a[k]
        total = 0.0
        for k in range(K):
            a[k] = np.exp(a[k] - top)
            total += a[k]
        J -= top + np.log(total)
        for k in range(K):
            gk = -a[k] / total / N
            G[k] += gk
            _accumulate_input_gradients(gk, k, W, z, q, g_mu, g_W)
            for i in range(d):
                s = 0.0
                for l in range(i, d):
                    s += P[k, l, i] * u[k, l]
                for j in range(d):
                    g_A[k, i, j] += gk * s * x[j]
                for j in range(i + 1):
                    g_P[k, i, j] -= gk * u[k, i] * e[k, j]
    _finish_input_gradients(G, W, g_W)
    _finish_input_gradients(G, P, g_P)
    return J / N, G, g_mu, g_W, g_A, g_P


def _finite_or_inf(J: float, grad: np.ndarray) -> tuple[float, np.ndarray]:
    """``(J, grad)``, or ``(inf, 0)`` at a point where either is not finite."""
    if np.isfinite(J) and np.all(np.isfinite(grad)):
        return J, grad
    return np.inf, np.zeros_like(grad)


def mse_compiled(theta: np.ndarray, layout: SEDSLayout, X: np.ndarray, V: np.ndarray) -> tuple[float, np.ndarray]:
    """Compiled :func:`graspds.ds.seds_objectives.mse`: ``(J, dJ/dtheta)``."""
    p = layout.unpack(theta)
    J, g_log_pi, g_mu, g_W, g_A = mse_kernel(X, V, p.log_pi, p.mu, p.W, p.A)
    return _finite_or_inf(float(J), layout.gradient(p, g_log_pi, g_mu, g_W, g_A, None))


def nll_compiled(theta: np.ndarray, layout: SEDSLayout, X: np.ndarray, V: np.ndarray) -> tuple[float, np.ndarray]:
    """Compiled :func:`graspds.ds.seds_objectives.negative_log_likelihood`: ``(J, dJ/dtheta)``."""
    p = layout.unpack(theta)
    J, g_log_pi, g_mu, g_W, g_A, g_V = nll_kernel(X, V, p.log_pi, p.mu, p.W, p.A, p.V)
    return _finite_or_inf(float(J), layout.gradient(p, g_log_pi, g_mu, g_W, g_A, g_V))


COMPILED_OBJECTIVES = {"mse": mse_compiled, "likelihood": nll_compiled}
"""Objective name -> compiled ``(theta, layout, X, V) -> (J, grad)`` used by :class:`SEDS`."""
