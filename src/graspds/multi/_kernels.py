"""Compiled single-state path of the multi-attractor DS (numba).

The expansions of all M modulation functions are packed one after the other into
``S`` (rows ``starts[m]:starts[m+1]`` are h_m, layout of
:func:`graspds.svm.jit_kernels.pack_expansion`, one parameter row ``P[m]`` each, its
first entry the alpha-SV bias b_m); the base DS are packed GMR fields
(:func:`graspds.mixtures._gmr_kernels.pack_conditional`, a linear DS as a
one-component mixture) in
``fields[fstarts[m]:fstarts[m+1]]``. The NumPy reference is
:meth:`graspds.multi.MultiAttractorDS._velocity_batch`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..mixtures._gmr_kernels import conditional_mean_one
from ..svm.jit_kernels import point_gradient, point_value


@njit(cache=True, nogil=True)
def active_class(x, S, starts, P):
    """(m, h~(x), k, h_k(x)): the class m of largest h_m (h~ = max_m h_m) and the
    runner-up k (the neighbour across the nearest region boundary)."""
    best = -np.inf
    second = -np.inf
    mb = 0
    kb = 0
    for m in range(starts.shape[0] - 1):
        h = point_value(x, S[starts[m]:starts[m + 1]], P[m])
        if h > best:
            second = best
            kb = mb
            best = h
            mb = m
        elif h > second:
            second = h
            kb = m
    return mb, best, kb, second


@njit(cache=True, nogil=True)
def active_gradient(x, S, starts, P, m):
    """grad h_m(x), (d,)."""
    return point_gradient(x, S[starts[m]:starts[m + 1]], P[m])


@njit(cache=True, nogil=True)
def modulate_one(v, g, epsilon):
    """Eqs. (3.1)-(3.2) for one state (see :mod:`graspds.multi.modulation`)."""
    gg = 0.0
    gv = 0.0
    for i in range(v.shape[0]):
        gg += g[i] * g[i]
        gv += g[i] * v[i]
    out = v.copy()
    if gg > 0.0 and gv < epsilon * gg:
        c = epsilon - gv / gg
        for i in range(v.shape[0]):
            out[i] += c * g[i]
    return out


@njit(cache=True, nogil=True)
def modulation_direction(x, S, starts, P, m, h, k, hk, margin):
    """grad h_m, or grad (h_m - h_k) within ``margin`` of the boundary with the
    runner-up k (the boundary guard of :mod:`graspds.multi.modulation`)."""
    g = active_gradient(x, S, starts, P, m)
    if h - hk < margin:
        gk = active_gradient(x, S, starts, P, k)
        for i in range(g.shape[0]):
            g[i] -= gk[i]
    return g


@njit(cache=True, nogil=True)
def modulate_state(x, v, S, starts, P, epsilon, margin):
    """Modulated velocity at x for the base velocity v of the active class."""
    m, h, k, hk = active_class(x, S, starts, P)
    return modulate_one(v, modulation_direction(x, S, starts, P, m, h, k, hk, margin), epsilon)


@njit(cache=True, nogil=True)
def velocity_one(x, S, starts, P, fields, fstarts, epsilon, margin, modulated):
    """Velocity of the multi-attractor DS at one state: active class, its base DS,
    modulated when ``modulated`` (else plain switching)."""
    m, h, k, hk = active_class(x, S, starts, P)
    v = conditional_mean_one(x, fields[fstarts[m]:fstarts[m + 1]])
    if not modulated:
        return v
    return modulate_one(v, modulation_direction(x, S, starts, P, m, h, k, hk, margin), epsilon)


@njit(cache=True, nogil=True)
def velocity_many(X, S, starts, P, fields, fstarts, epsilon, margin, modulated):
    """:func:`velocity_one` at each row of X (n, d)."""
    out = np.empty_like(X)
    for r in range(X.shape[0]):
        out[r] = velocity_one(X[r], S, starts, P, fields, fstarts, epsilon, margin, modulated)
    return out


@njit(cache=True, nogil=True)
def classify_many(X, S, starts, P):
    """(labels (n,), h~ (n,)) at each row of X."""
    n = X.shape[0]
    lab = np.empty(n, dtype=np.int64)
    val = np.empty(n)
    for r in range(n):
        lab[r], val[r], _, _ = active_class(X[r], S, starts, P)
    return lab, val
