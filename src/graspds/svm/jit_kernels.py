"""Compiled (numba) kernel routines on one pair of bases or one query point.

Scalar counterparts of :mod:`graspds.svm.kernels` (the NumPy reference they are
tested against), used by the SMO solver (Gram columns) and by the per-point
prediction path. A *basis* is a point p with a direction u and a flag ``is_value``:
phi(p) when set, J(p) u otherwise (see :mod:`graspds.svm.dual`). Kernel ids:
``RBF = 0`` (exp(-gamma |x - z|^2)), ``POLY = 1`` ((gamma x^T z + coef0)^degree).
"""

from __future__ import annotations

import numpy as np
from numba import njit

RBF = 0
POLY = 1
KERNEL_IDS = {"rbf": RBF, "poly": POLY}


@njit(cache=True)
def _ipow(t: float, k: int) -> float:
    if k < 0:
        return 0.0
    return t**k


@njit(cache=True)
def poly_derivs(t: float, degree: int, gamma: float) -> tuple:
    """(k, k', k'', k''') of (t)^degree in the inner product, with the gamma factors."""
    p = degree
    k0 = _ipow(t, p)
    k1 = p * gamma * _ipow(t, p - 1)
    k2 = p * (p - 1) * gamma * gamma * _ipow(t, p - 2)
    k3 = p * (p - 1) * (p - 2) * gamma * gamma * gamma * _ipow(t, p - 3)
    return k0, k1, k2, k3


@njit(cache=True)
def basis_pair(kid, gamma, coef0, degree, pa, ua, va, pb, ub, vb) -> float:
    """Inner product of two bases: k, u_b^T dk/dp_b, u_a^T dk/dp_a or u_a^T d2k/dp_a dp_b u_b."""
    d = pa.shape[0]
    if kid == RBF:
        sq = 0.0
        ra = 0.0
        rb = 0.0
        uu = 0.0
        for n in range(d):
            r = pa[n] - pb[n]
            sq += r * r
            ra += r * ua[n]
            rb += r * ub[n]
            uu += ua[n] * ub[n]
        k = np.exp(-gamma * sq)
        if va and vb:
            return k
        if va:
            return 2.0 * gamma * k * rb
        if vb:
            return -2.0 * gamma * k * ra
        return 2.0 * gamma * k * (uu - 2.0 * gamma * ra * rb)
    t = coef0
    ua_pb = 0.0
    pa_ub = 0.0
    uu = 0.0
    for n in range(d):
        t += gamma * pa[n] * pb[n]
        ua_pb += ua[n] * pb[n]
        pa_ub += pa[n] * ub[n]
        uu += ua[n] * ub[n]
    k0, k1, k2, _ = poly_derivs(t, degree, gamma)
    if va and vb:
        return k0
    if va:
        return k1 * pa_ub
    if vb:
        return k1 * ua_pb
    return k1 * uu + k2 * ua_pb * pa_ub


@njit(cache=True)
def fill_column(out, b, points, dirs, isv, kid, gamma, coef0, degree):
    """out[c] = basis_pair(basis c, basis b) for every basis c (one Gram column, tight loop)."""
    n, d = points.shape
    vb = isv[b]
    if kid == RBF:
        for c in range(n):
            sq = 0.0
            ra = 0.0
            rb = 0.0
            uu = 0.0
            vc = isv[c]
            for m in range(d):
                r = points[c, m] - points[b, m]
                sq += r * r
                if not vb:
                    rb += r * dirs[b, m]
                if not vc:
                    ra += r * dirs[c, m]
                    if not vb:
                        uu += dirs[c, m] * dirs[b, m]
            k = np.exp(-gamma * sq)
            if vc and vb:
                out[c] = k
            elif vc:
                out[c] = 2.0 * gamma * k * rb
            elif vb:
                out[c] = -2.0 * gamma * k * ra
            else:
                out[c] = 2.0 * gamma * k * (uu - 2.0 * gamma * ra * rb)
        return
    for c in range(n):
        t = coef0
        ua_pb = 0.0
        pa_ub = 0.0
        uu = 0.0
        vc = isv[c]
        for m in range(d):
            t += gamma * points[c, m] * points[b, m]
            if not vc:
                ua_pb += dirs[c, m] * points[b, m]
            if not vb:
                pa_ub += points[c, m] * dirs[b, m]
                if not vc:
                    uu += dirs[c, m] * dirs[b, m]
        k0, k1, k2, _ = poly_derivs(t, degree, gamma)
        if vc and vb:
            out[c] = k0
        elif vc:
            out[c] = k1 * pa_ub
        elif vb:
            out[c] = k1 * ua_pb
        else:
            out[c] = k1 * uu + k2 * ua_pb * pa_ub


@njit(cache=True)
def _accumulate(x, P, U, isv, coef, kid, gamma, coef0, degree, grad, hess, want_grad, want_hess) -> float:
    """h(x) - b; adds grad h(x) into ``grad`` and the Hessian into ``hess`` when asked."""
    d = x.shape[0]
    h = 0.0
    for b in range(P.shape[0]):
        c = coef[b]
        p = P[b]
        u = U[b]
        if kid == RBF:
            sq = 0.0
            ru = 0.0
            for n in range(d):
                r = x[n] - p[n]
                sq += r * r
                ru += r * u[n]
            k = np.exp(-gamma * sq)
            if isv[b]:
                h += c * k
                if want_grad:
                    for n in range(d):
                        grad[n] += c * (-2.0 * gamma * (x[n] - p[n]) * k)
                if want_hess:
                    for m in range(d):
                        for n in range(d):
                            e = 4.0 * gamma * gamma * (x[m] - p[m]) * (x[n] - p[n])
                            if m == n:
                                e -= 2.0 * gamma
                            hess[m, n] += c * k * e
            else:
                h += c * 2.0 * gamma * k * ru
                if want_grad:
                    for n in range(d):
                        grad[n] += c * 2.0 * gamma * k * (u[n] - 2.0 * gamma * ru * (x[n] - p[n]))
                if want_hess:
                    s = 4.0 * gamma * gamma * k
                    for m in range(d):
                        rm = x[m] - p[m]
                        for n in range(d):
                            rn = x[n] - p[n]
                            e = 2.0 * gamma * ru * rm * rn - (u[m] * rn + rm * u[n])
                            if m == n:
                                e -= ru
                            hess[m, n] += c * s * e
        else:
            t = coef0
            xu = 0.0
            for n in range(d):
                t += gamma * x[n] * p[n]
                xu += x[n] * u[n]
            k0, k1, k2, k3 = poly_derivs(t, degree, gamma)
            if isv[b]:
                h += c * k0
                if want_grad:
                    for n in range(d):
                        grad[n] += c * k1 * p[n]
                if want_hess:
                    for m in range(d):
                        for n in range(d):
                            hess[m, n] += c * k2 * p[m] * p[n]
            else:
                h += c * k1 * xu
                if want_grad:
                    for n in range(d):
                        grad[n] += c * (k1 * u[n] + k2 * xu * p[n])
                if want_hess:
                    for m in range(d):
                        for n in range(d):
                            hess[m, n] += c * (k3 * xu * p[m] * p[n] + k2 * (p[m] * u[n] + u[m] * p[n]))
    return h


def pack_expansion(P, U, isv, coef, bias, kid, gamma, coef0, degree) -> tuple[np.ndarray, np.ndarray]:
    """Pack an expansion into (S, params) for the compiled queries (few arguments = cheap calls).

    S is (n, 2 d + 2): points, directions, is_value (0/1), coefficient; params is
    [bias, kernel id, gamma, coef0, degree].
    """
    S = np.ascontiguousarray(np.column_stack([P, U, np.asarray(isv, dtype=float), coef]), dtype=float)
    params = np.array([bias, kid, gamma, coef0, degree], dtype=float)
    return S, params


@njit(cache=True)
def _packed(x, S, params, grad, hess, want_grad, want_hess) -> float:
    d = x.shape[0]
    return _accumulate(x, S[:, :d], S[:, d : 2 * d], S[:, 2 * d] != 0.0, S[:, 2 * d + 1], int(params[1]),
                       params[2], params[3], int(params[4]), grad, hess, want_grad, want_hess)


@njit(cache=True)
def point_value(x, S, params) -> float:
    """h(x) for one point x (d,)."""
    return _packed(x, S, params, np.empty(0), np.empty((0, 0)), False, False) + params[0]


@njit(cache=True)
def point_gradient(x, S, params) -> np.ndarray:
    """grad h(x) for one point, (d,)."""
    g = np.zeros(x.shape[0])
    _packed(x, S, params, g, np.empty((0, 0)), True, False)
    return g


@njit(cache=True)
def point_value_gradient(x, S, params) -> tuple:
    """(h(x), grad h(x)) for one point in one pass."""
    g = np.zeros(x.shape[0])
    h = _packed(x, S, params, g, np.empty((0, 0)), True, False) + params[0]
    return h, g


@njit(cache=True)
def point_hessian(x, S, params) -> np.ndarray:
    """Hessian of h at one point, (d, d)."""
    H = np.zeros((x.shape[0], x.shape[0]))
    _packed(x, S, params, np.empty(0), H, False, True)
    return H


@njit(cache=True)
def batch_value(X, S, params) -> np.ndarray:
    """h at each row of X (n, d) -> (n,)."""
    out = np.empty(X.shape[0])
    for i in range(X.shape[0]):
        out[i] = point_value(X[i], S, params)
    return out


@njit(cache=True)
def batch_gradient(X, S, params) -> np.ndarray:
    """grad h at each row of X -> (n, d)."""
    out = np.empty(X.shape)
    for i in range(X.shape[0]):
        out[i] = point_gradient(X[i], S, params)
    return out


@njit(cache=True)
def batch_hessian(X, S, params) -> np.ndarray:
    """Hessian of h at each row of X -> (n, d, d)."""
    out = np.empty((X.shape[0], X.shape[1], X.shape[1]))
    for i in range(X.shape[0]):
        out[i] = point_hessian(X[i], S, params)
    return out
