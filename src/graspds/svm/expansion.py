"""The learned function as a kernel expansion over support bases, in NumPy (reference).

Eqs. (3.18) and (4.8)::

    h(x) = sum_{value bases} a_b k(x, p_b) + sum_{gradient bases} a_b u_b^T dk(x, p_b)/dp_b + b

with a_b the basis coefficients (:func:`graspds.svm.dual.basis_coefficients`);
gradient and Hessian follow by differentiating in x. The estimator answers with the
compiled loops of :mod:`graspds.svm.jit_kernels`; this module is the plain reference
they are tested against. Query points are processed in chunks so that memory stays
at about ``CHUNK * n_sv * d^2`` floats.
"""

from __future__ import annotations

import numpy as np

from .kernels import Kernel

CHUNK = 256


def _split(P, U, isv, coef):
    v = isv.astype(bool)
    return (P[v], coef[v]), (P[~v], U[~v], coef[~v])


def value(kernel: Kernel, X, P, U, isv, coef, bias: float) -> np.ndarray:
    """h(x) at each row of X (n, d) -> (n,)."""
    (Pv, cv), (Pd, Ud, cd) = _split(P, U, isv, coef)
    out = np.empty(X.shape[0])
    for s in range(0, X.shape[0], CHUNK):
        Xc = X[s : s + CHUNK]
        h = np.full(Xc.shape[0], bias, dtype=float)
        if cv.size:
            h += kernel(Xc, Pv) @ cv
        if cd.size:
            h += kernel.grad_z_dir(Xc, Pd, Ud) @ cd
        out[s : s + CHUNK] = h
    return out


def gradient(kernel: Kernel, X, P, U, isv, coef) -> np.ndarray:
    """grad h(x) at each row of X -> (n, d)."""
    (Pv, cv), (Pd, Ud, cd) = _split(P, U, isv, coef)
    out = np.zeros(X.shape)
    for s in range(0, X.shape[0], CHUNK):
        Xc = X[s : s + CHUNK]
        if cv.size:
            out[s : s + CHUNK] += np.einsum("nmd,m->nd", kernel.grad_x(Xc, Pv), cv)
        if cd.size:
            out[s : s + CHUNK] += np.einsum("nmd,m->nd", kernel.cross_dot(Xc, Pd, Ud), cd)
    return out


def hessian(kernel: Kernel, X, P, U, isv, coef) -> np.ndarray:
    """Hessian of h at each row of X -> (n, d, d)."""
    (Pv, cv), (Pd, Ud, cd) = _split(P, U, isv, coef)
    d = X.shape[1]
    out = np.zeros((X.shape[0], d, d))
    for s in range(0, X.shape[0], CHUNK):
        Xc = X[s : s + CHUNK]
        if cv.size:
            out[s : s + CHUNK] += np.einsum("nmab,m->nab", kernel.hess_x(Xc, Pv), cv)
        if cd.size:
            out[s : s + CHUNK] += np.einsum("nmab,m->nab", kernel.grad_z_hess_x(Xc, Pd, Ud), cd)
    return out
