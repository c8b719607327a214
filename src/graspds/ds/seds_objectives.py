"""SEDS objectives with analytic gradients (Khansari-Zadeh & Billard 2011, Sec. IV).

Both work on normalised data with the attractor at the origin (so ``b_k = 0`` and
the model is ``xdot = sum_k h_k(x) A_k x``) and on the unconstrained vector of
:class:`graspds.ds.seds_parameters.SEDSLayout`; each returns ``(J, dJ/dtheta)``.
Per evaluation the cost is ``O(N K d^2)`` time and ``O(N K d)`` memory.

Notation: ``z_nk = x_n - mu_k``, ``q_nk = W_k z_nk`` and the input log-weights
``a_nk = log pi_k + log N(x_n; mu_k, Sigma_x^k)``, whose derivatives are
``d a / d mu_k = W_k^T q_nk``, ``d a / d W_k = -q_nk z_nk^T + diag(1 / W_k,ii)``
(lower triangle) and ``d a / d log pi_k = 1``.
"""

from __future__ import annotations

import numpy as np

from ..mixtures.gaussian import LOG_2PI, log_sum_exp
from .seds_parameters import SEDSLayout, SEDSParameters


def _input_terms(p: SEDSParameters, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``a (N, K)``, ``z (N, K, d)``, ``q (N, K, d)``."""
    d = X.shape[1]
    Z = X[:, None, :] - p.mu[None, :, :]
    Q = np.einsum("kij,nkj->nki", p.W, Z)
    half_logdet = np.log(np.diagonal(p.W, axis1=1, axis2=2)).sum(axis=1)
    a = p.log_pi[None, :] + half_logdet[None, :] - 0.5 * (d * LOG_2PI + np.einsum("nki,nki->nk", Q, Q))
    return a, Z, Q


def input_responsibilities(p: SEDSParameters, X: np.ndarray) -> np.ndarray:
    """``h_k(x_n)`` (thesis Eq. (2.6)), shape ``(N, K)``."""
    a = _input_terms(p, X)[0]
    return np.exp(a - log_sum_exp(a)[:, None])


def _input_gradients(p: SEDSParameters, g: np.ndarray, Z: np.ndarray,
                     Q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gradients w.r.t. ``log pi``, ``mu``, ``W`` given ``g = dJ/da (N, K)``."""
    G = g.sum(axis=0)
    g_mu = np.einsum("kji,nk,nkj->ki", p.W, g, Q)
    g_W = -np.einsum("nk,nki,nkj->kij", g, Q, Z)
    d = p.W.shape[1]
    g_W[:, np.arange(d), np.arange(d)] += G[:, None] / np.diagonal(p.W, axis1=1, axis2=2)
    return G, g_mu, np.tril(g_W)


def mse(theta: np.ndarray, layout: SEDSLayout, X: np.ndarray, V: np.ndarray) -> tuple[float, np.ndarray]:
    """SEDS-MSE: ``J = 1 / (2 N) sum_n |f(x_n) - xdot_n|^2`` and its gradient.

    With ``y_nk = A_k x_n``, ``f_n = sum_k h_nk y_nk`` and ``r_n = f_n - xdot_n``:
    ``dJ/dA_k = 1/N sum_n h_nk r_n x_n^T`` and ``dJ/da_nk = 1/N h_nk r_n . (y_nk - f_n)``.
    """
    p = layout.unpack(theta)
    N = X.shape[0]
    a, Z, Q = _input_terms(p, X)
    h = np.exp(a - log_sum_exp(a)[:, None])
    Y = np.einsum("kij,nj->nki", p.A, X)
    f = np.einsum("nk,nki->ni", h, Y)
    R = f - V
    J = 0.5 * float(np.einsum("ni,ni->", R, R)) / N
    g_A = np.einsum("nk,ni,nj->kij", h, R, X) / N
    g = h * np.einsum("ni,nki->nk", R, Y - f[:, None, :]) / N
    g_log_pi, g_mu, g_W = _input_gradients(p, g, Z, Q)
    return J, layout.gradient(p, g_log_pi, g_mu, g_W, g_A, None)


def negative_log_likelihood(theta: np.ndarray, layout: SEDSLayout, X: np.ndarray,
                            V: np.ndarray) -> tuple[float, np.ndarray]:
    """SEDS-likelihood: ``J = -1/N sum_n log sum_k pi_k N(x_n; mu_k, Sigma_x^k) N(xdot_n; A_k x_n, Lambda_k)``.

    This is the joint mixture density of [x, xdot] with the SEDS covariance
    structure (see :mod:`graspds.ds.seds_parameters`). With ``e_nk = xdot_n - A_k x_n``,
    ``u_nk = V_k e_nk`` and the joint responsibilities ``gamma_nk``:
    ``dJ/dc_nk = -gamma_nk / N``, ``dJ/dA_k = sum_n dJ/dc_nk V_k^T u_nk x_n^T`` and
    ``dJ/dV_k = sum_n dJ/dc_nk (-u_nk e_nk^T + diag(1 / V_k,ii))``.
    """
    p = layout.unpack(theta)
    N, d = X.shape
    a, Z, Q = _input_terms(p, X)
    E = V[:, None, :] - np.einsum("kij,nj->nki", p.A, X)
    U = np.einsum("kij,nkj->nki", p.V, E)
    half_logdet_v = np.log(np.diagonal(p.V, axis1=1, axis2=2)).sum(axis=1)
    c = a + half_logdet_v[None, :] - 0.5 * (d * LOG_2PI + np.einsum("nki,nki->nk", U, U))
    lse = log_sum_exp(c)
    J = -float(lse.mean())
    g = -np.exp(c - lse[:, None]) / N
    g_log_pi, g_mu, g_W = _input_gradients(p, g, Z, Q)
    g_A = np.einsum("kli,nk,nkl,nj->kij", p.V, g, U, X)
    g_V = -np.einsum("nk,nki,nkj->kij", g, U, E)
    g_V[:, np.arange(d), np.arange(d)] += g.sum(axis=0)[:, None] / np.diagonal(p.V, axis1=1, axis2=2)
    return J, layout.gradient(p, g_log_pi, g_mu, g_W, g_A, np.tril(g_V))


REFERENCE_OBJECTIVES = {"mse": mse, "likelihood": negative_log_likelihood}
"""Objective name -> NumPy reference ``(theta, layout, X, V) -> (J, grad)``."""
