"""One iteration of thesis Algorithm 2.1 (Sec. 2.4.3) and its sub-step rule.

From the joint state ``s = [x, o?, f]`` (hand, optional orientation, fingers; see
:class:`graspds.coupled.CDS`) one iteration with step ``dt`` is::

    xdot   = E[dxi_x | x]                         Update Hand Position (master SEDS)
    x'     = x + dt xdot
    xi~    = E[xi | Psi(x')]                      Infer Finger Joints, Eqs. (2.7)-(2.8)
    xidot  = alpha E[dxi | beta (xi - xi~)]       Update Finger Joints (each slave xi)
    xi'    = xi + dt xidot

for the slaves ``xi = f`` (and ``xi = o``). The compiled path is
:mod:`graspds.coupled._cds_kernels` (``_rates_into``, ``_slave_into`` and
``_slave_rate_into``, the only implementation of the slave update); the plain NumPy
reference is :func:`step_reference`; tests hold the two to 1e-10. The callers:

- :meth:`graspds.coupled.CDS.step` (one state, compiled, allocation-light) and
  :func:`step_rates` (many states, any coupling), on which :meth:`CDS.reproduce`
  and :meth:`CDS.velocity` run;
- :func:`replay_fingers`, the finger slave along a recorded hand path for many
  ``(alpha, beta)`` (the coupling-parameter fit, :mod:`graspds.coupled.parameters`);
- :func:`update_hand`, the master step of a batch of hand positions with an optional
  velocity filter (a robot's speed floor and clip), for planners that predict where
  the policy takes the hand.

Sub-step rule (:func:`substep_count`): explicit Euler is stable for a local linear
system ``xdot = A x`` only while ``|1 + h lambda| < 1`` for its eigenvalues, i.e.
below :meth:`CDS.euler_dt_limit`, which shrinks as ``1 / (alpha beta)``. A period
``dt`` is split into the fewest ``n`` sub-steps with ``dt / n`` at most
``SUBSTEP_SHARE`` of that limit (the replay of the fit and the robot policy's finger
reference, :class:`graspds.sim.coupled_policy.CoupledPolicy`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ._cds_kernels import cds_rates_many, hand_rates_many, replay_fingers as _replay_fingers, slave_rates_many

SUBSTEP_SHARE = 0.5
"""Largest sub-step as a share of the explicit-Euler limit."""


def substep_count(dt: Any, euler_limit: Any, at_least: int = 1) -> Any:
    """Sub-steps ``n = max(at_least, ceil(dt / (SUBSTEP_SHARE limit)))`` of a period.

    Parameters
    ----------
    dt : float or ndarray
        Period (s).
    euler_limit : float or ndarray
        Explicit-Euler limit (s) of the model at its gains (:meth:`CDS.euler_dt_limit`).
    at_least : int
        Smallest count returned.

    Returns
    -------
    int or int64 ndarray
        An int for scalar arguments, otherwise the broadcast array.
    """
    n = np.maximum(at_least, np.ceil(np.asarray(dt, dtype=np.float64) / (SUBSTEP_SHARE * np.asarray(euler_limit))))
    return int(n) if n.ndim == 0 else n.astype(np.int64)


def step_reference(model: Any, S: np.ndarray, dt: float, alpha: float, beta: float) -> np.ndarray:
    """NumPy reference of one iteration: the rates ``sdot`` (n, dim) at states ``S``
    (n, dim) of a fitted CDS ``model``, with ``S + dt * sdot`` the next states."""
    X = S[:, model.hand_slice]
    out = np.empty_like(S)
    out[:, model.hand_slice] = model._hand.predict(X)                               # update hand position
    u = np.asarray(model._psi(X + dt * out[:, model.hand_slice]), dtype=np.float64)[:, None]
    for inference, dynamics, part in model._slaves:
        target = inference.predict(u)                                              # infer slave state
        out[:, part] = alpha * dynamics.predict(beta * (S[:, part] - target))      # update slave
    return out


def step_rates(model: Any, S: np.ndarray, dt: float, alpha: float, beta: float) -> np.ndarray:
    """Compiled rates of one iteration at states ``S`` (n, dim), C-contiguous float64:
    fully compiled for ``Psi = |.|``; a custom coupling is one Python call per batch."""
    if model.coupling is None:
        return cds_rates_many(S, float(dt), model._field, alpha, beta)
    out = np.empty_like(S)
    out[:, model.hand_slice] = hand_rates_many(np.ascontiguousarray(S[:, model.hand_slice]), model._field)
    u = np.asarray(model._psi(S[:, model.hand_slice] + dt * out[:, model.hand_slice]), dtype=np.float64)
    slave_rates_many(S, np.ascontiguousarray(u[:, None]), model._field, alpha, beta, out)
    return out


def replay_fingers(model: Any, X: np.ndarray, h: np.ndarray, f0: np.ndarray, alpha: np.ndarray,
                   beta: np.ndarray) -> np.ndarray:
    """The finger slave of a fitted CDS ``model`` driven by given hand positions.

    Parameters
    ----------
    X : (T, n, d_x) ndarray
        Updated hand positions ``x'`` of the ``n`` sub-steps of each of ``T`` intervals.
    h : (T,) ndarray
        Sub-step length (s) of each interval.
    f0 : (d_f,) ndarray
        Fingers at the start, relative to ``grasp_posture_``.
    alpha, beta : (R,) ndarray
        One gain pair per replay.

    Returns
    -------
    (R, T + 1, d_f) ndarray
        Fingers at the start and after each interval.
    """
    T, n, d = X.shape
    U = np.ascontiguousarray(np.asarray(model.coupling_value(X.reshape(-1, d)), dtype=np.float64).reshape(T, n))
    return _replay_fingers(U, np.ascontiguousarray(h, dtype=np.float64),
                           np.ascontiguousarray(f0, dtype=np.float64), model._field,
                           np.ascontiguousarray(alpha, dtype=np.float64), np.ascontiguousarray(beta, dtype=np.float64))


def update_hand(model: Any, X: np.ndarray, dt: float,
                velocity: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None) -> np.ndarray:
    """Update Hand Position for hand positions ``X`` (k, d_x): ``X + dt V`` with
    ``V = velocity(E[xdot | X], X)`` (``model.hand_ds_``; without ``velocity``, the
    master DS as it is). Returns (k, d_x)."""
    V = np.asarray(model.hand_ds_.velocity(X), dtype=np.float64).reshape(X.shape)
    return X + dt * (V if velocity is None else velocity(V, X))
