"""Compiled CDS rates (numba): the 1 kHz path of :class:`graspds.coupled.CDS`.

One flat float64 vector (:func:`pack_cds`) holds every mixture of a CDS, each as a
conditional Gaussian mixture ``E[y | x] = sum_k h_k(x) (B_k x + c_k)``
(thesis Eqs. (2.5)-(2.6)) of input size ``p`` and output size ``q``, packed and
evaluated by the GMR conditioning kernel of :mod:`graspds.mixtures._gmr_kernels`
(:func:`~graspds.mixtures._gmr_kernels.pack_conditional`,
:func:`~graspds.mixtures._gmr_kernels.conditional_into`).

The CDS field starts with the header
``[d_x, d_o, d_f, K_max, start_hand, start_finger_inference, start_fingers,
start_orientation_inference, start_orientation]`` (``d_o = 0``: no orientation;
starts are indices into the vector), followed by the packed mixtures.

:func:`cds_rates` evaluates one iteration of thesis Algorithm 2.1 for the
Euclidean coupling ``Psi(x) = |x|`` (:func:`slave_rates_many` is the part after the
coupling, for any other coupling evaluated in Python; :func:`replay_fingers` the
finger slave along a given hand path). The slave update exists once, in
:func:`_slave_rate_into`. The NumPy reference is
:func:`graspds.coupled.algorithm.step_reference`; tests hold the two to 1e-10.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..mixtures import GMR
from ..mixtures._gmr_kernels import conditional_into as _conditional_into
from ..mixtures._gmr_kernels import pack_conditional

HEADER = 9


def pack_cds(d_x: int, d_o: int, d_f: int, hand: GMR, finger_inference: GMR, fingers: GMR,
             orientation_inference: GMR | None, orientation: GMR | None) -> np.ndarray:
    """The CDS field: header and the packed mixtures (module docstring)."""
    parts = [pack_conditional(g) for g in (hand, finger_inference, fingers)]
    if d_o:
        parts += [pack_conditional(orientation_inference), pack_conditional(orientation)]
    starts = np.cumsum([HEADER] + [len(p) for p in parts])[:-1].tolist()
    starts += [0] * (5 - len(starts))
    k_max = max(int(p[0]) for p in parts)
    return np.concatenate([[d_x, d_o, d_f, k_max] + starts] + parts)


@njit(cache=True, nogil=True)
def _slave_rate_into(xi, target, field, dynamics, alpha, beta, logw, error, rate):
    """"Update Finger Joints" of Algorithm 2.1 for one slave of width ``w``:
    ``rate (w,) = alpha E[dxi | beta (xi - target)]`` with the slave's SEDS packed at
    ``field[dynamics:]``; ``error`` scratch (>= w)."""
    for i in range(xi.shape[0]):
        error[i] = beta * (xi[i] - target[i])
    _conditional_into(error, field, dynamics, logw, rate)
    for i in range(xi.shape[0]):
        rate[i] *= alpha


@njit(cache=True, nogil=True)
def _slave_into(s, u, field, alpha, beta, logw, scratch, out):
    """Slave rates of Algorithm 2.1 given the coupling value ``u`` (1,) of the updated
    hand position: the inferred state ``E[xi | u]`` ("Infer Finger Joints"), then
    :func:`_slave_rate_into`, for the fingers (and the orientation)."""
    d_x = int(field[0])
    d_o = int(field[1])
    d_f = int(field[2])
    slaves = ((int(field[5]), int(field[6]), d_x + d_o, d_f), (int(field[7]), int(field[8]), d_x, d_o))
    for n in range(2 if d_o else 1):
        inference, dynamics, first, width = slaves[n]
        target = scratch[:width]
        _conditional_into(u, field, inference, logw, target)
        _slave_rate_into(s[first:first + width], target, field, dynamics, alpha, beta, logw,
                         scratch[width:2 * width], out[first:first + width])


@njit(cache=True, nogil=True)
def _rates_into(s, dt, field, alpha, beta, logw, scratch, out):
    d_x = int(field[0])
    xdot = out[:d_x]
    _conditional_into(s[:d_x], field, int(field[4]), logw, xdot)
    r = 0.0
    for i in range(d_x):
        xi = s[i] + dt * xdot[i]
        r += xi * xi
    u = scratch[:1]
    u[0] = np.sqrt(r)
    _slave_into(s, u, field, alpha, beta, logw, scratch[1:], out)


@njit(cache=True, nogil=True)
def cds_rates(s, dt, field, alpha, beta):
    """Rates ``sdot`` (dim,) of one Algorithm 2.1 iteration at ``s`` with ``Psi = |.|``:
    hand velocity at ``x``, inference at ``x + dt xdot``, slave velocities times
    ``alpha``. ``s + dt * sdot`` is the algorithm's next state; ``dt = 0`` gives the
    continuous-time field."""
    out = np.empty(s.shape[0])
    logw = np.empty(int(field[3]))
    scratch = np.empty(1 + 2 * s.shape[0])
    _rates_into(s, dt, field, alpha, beta, logw, scratch, out)
    return out


@njit(cache=True, nogil=True)
def cds_rates_many(S, dt, field, alpha, beta):
    """:func:`cds_rates` for each row of ``S`` (n, dim)."""
    out = np.empty_like(S)
    logw = np.empty(int(field[3]))
    scratch = np.empty(1 + 2 * S.shape[1])
    for r in range(S.shape[0]):
        _rates_into(S[r], dt, field, alpha, beta, logw, scratch, out[r])
    return out


@njit(cache=True, nogil=True)
def hand_rates_many(X, field):
    """Hand velocities ``E[xdot | x]`` at rows of ``X`` (n, d_x)."""
    out = np.empty_like(X)
    logw = np.empty(int(field[3]))
    for r in range(X.shape[0]):
        _conditional_into(X[r], field, int(field[4]), logw, out[r])
    return out


@njit(cache=True, nogil=True)
def slave_rates_many(S, U, field, alpha, beta, out):
    """Fill the slave columns of ``out`` (n, dim) for states ``S`` (n, dim) and coupling
    values ``U`` (n, 1) of the updated hand positions (any coupling)."""
    logw = np.empty(int(field[3]))
    scratch = np.empty(2 * S.shape[1])
    for r in range(S.shape[0]):
        _slave_into(S[r], U[r], field, alpha, beta, logw, scratch, out[r])


@njit(cache=True, nogil=True)
def replay_fingers(U, H, f0, field, alpha, beta):
    """The finger slave of Algorithm 2.1 driven by a given hand path, for many gains.

    Parameters
    ----------
    U : (T, n) ndarray
        Coupling values ``Psi(x')`` of the updated hand positions of ``n`` sub-steps
        in each of ``T`` intervals.
    H : (T,) ndarray
        Sub-step length (s) of each interval.
    f0 : (d_f,) ndarray
        Fingers at the start.
    alpha, beta : (R,) ndarray
        Gains, one pair per replay.

    Returns
    -------
    (R, T + 1, d_f) ndarray
        Fingers at the start and after each interval: ``f <- f + h rate`` with the rate
        of :func:`_slave_rate_into` at the inferred state ``E[f | u]`` of each sub-step.
    """
    d_f = int(field[2])
    R = alpha.shape[0]
    out = np.empty((R, U.shape[0] + 1, d_f))
    logw = np.empty(int(field[3]))
    u = np.empty(1)
    target = np.empty(d_f)
    error = np.empty(d_f)
    rate = np.empty(d_f)
    f = np.empty((R, d_f))
    for r in range(R):
        f[r] = f0
        out[r, 0] = f0
    for k in range(U.shape[0]):
        h = H[k]
        for j in range(U.shape[1]):
            u[0] = U[k, j]
            _conditional_into(u, field, int(field[5]), logw, target)
            for r in range(R):
                _slave_rate_into(f[r], target, field, int(field[6]), alpha[r], beta[r], logw, error, rate)
                for i in range(d_f):
                    f[r, i] += h * rate[i]
        for r in range(R):
            out[r, k + 1] = f[r]
    return out
