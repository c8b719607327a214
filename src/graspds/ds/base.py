"""The ``DynamicalSystem`` contract and the one place where integration lives.

A dynamical system is a time-invariant map ``x -> f(x)`` from a state ``x`` of
dimension ``d`` to a velocity (thesis Eq. (2.1)), with a single attractor ``x*``
towards which every trajectory should flow (Eq. (2.2)). Subclasses implement

- :meth:`DynamicalSystem._velocity_batch` — the NumPy reference, ``(n, d) -> (n, d)``;
- optionally :meth:`DynamicalSystem._velocity_one` — the allocation-light per-state
  fast path used by :meth:`step` (compiled with numba where it matters), and
  :meth:`DynamicalSystem._velocity_many` — a fast batch path;

and everything else (input checks, rollouts with Euler or RK4, perturbations,
convergence) comes from this base class.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..base import Model
from ..errors import ParameterError

StatePerturbation = Callable[[float, np.ndarray], "np.ndarray | None"]
"""``perturb(t, x) -> x_new | None``: called after every integration step with the
time (s) and state; returning an array displaces the state to it (same shape)."""


@dataclass(frozen=True)
class Trajectory:
    """A rollout of a dynamical system.

    Attributes
    ----------
    t : (T,) ndarray
        Time stamps in seconds, ``t[0] = 0``.
    x : (T, d) ndarray
        States; ``x[0]`` is the initial state.
    xdot : (T, d) ndarray
        Velocity ``f(x)`` at each state.
    converged : bool
        True when ``|x[-1] - x*| <= tol`` was reached before the step limit.
    """

    t: np.ndarray
    x: np.ndarray
    xdot: np.ndarray
    converged: bool

    @property
    def n_steps(self) -> int:
        """Number of integration steps taken (``T - 1``)."""
        return len(self.t) - 1


@dataclass(frozen=True)
class BatchRollout:
    """Rollouts of many initial states integrated together.

    Attributes
    ----------
    x_final : (n, d) ndarray
        Last state of each rollout.
    converged : (n,) bool ndarray
        Whether each rollout reached ``tol`` of the attractor.
    steps : (n,) int ndarray
        Steps each rollout took until it converged (or ``max_steps``).
    paths : (T, n, d) ndarray or None
        All states, when requested with ``keep_paths=True``; rows after a rollout
        converged repeat its final state.
    """

    x_final: np.ndarray
    converged: np.ndarray
    steps: np.ndarray
    paths: np.ndarray | None


class DynamicalSystem(Model):
    """Base class of every first-order autonomous DS ``xdot = f(x)`` (Eq. (2.1))."""

    @property
    def dim(self) -> int:
        """State dimension ``d``."""
        self.check_fitted()
        return int(self.attractor_.shape[0])

    @property
    def attractor(self) -> np.ndarray:
        """The attractor ``x*``, shape ``(d,)``."""
        self.check_fitted()
        return self.attractor_

    # ----------------------------------------------------------------- subclass hooks
    def _velocity_batch(self, X: np.ndarray) -> np.ndarray:
        """NumPy reference ``(n, d) -> (n, d)``; subclasses must implement it."""
        raise NotImplementedError

    def _velocity_one(self, x: np.ndarray) -> np.ndarray:
        """Per-state fast path ``(d,) -> (d,)``; default goes through the batch path."""
        return self._velocity_batch(x[None, :])[0]

    def _velocity_many(self, X: np.ndarray) -> np.ndarray:
        """Fast batch path ``(n, d) -> (n, d)`` used by rollouts; default: reference."""
        return self._velocity_batch(X)

    def _attractor_distance(self, X: np.ndarray) -> np.ndarray | float:
        """Distance of state(s) ``(d,)`` or ``(n, d)`` to the attractor (a float or ``(n,)``).

        Rollouts stop when it reaches ``tol``; a DS with several attractors overrides
        it with the distance to the nearest one.
        """
        return np.linalg.norm(X - self.attractor_, axis=-1)

    # ----------------------------------------------------------------- public queries
    def _checked_states(self, x: Any) -> np.ndarray:
        self.check_fitted()
        X = np.asarray(x, dtype=np.float64)
        if X.ndim not in (1, 2) or X.shape[-1] != self.dim:
            raise ParameterError(
                f"{type(self).__name__} expects states of shape ({self.dim},) or "
                f"(n, {self.dim}); got {X.shape}"
            )
        if not np.all(np.isfinite(X)):
            raise ParameterError(f"{type(self).__name__}: states contain NaN or inf")
        return X

    def velocity(self, x: Any) -> np.ndarray:
        """Velocity ``f(x)``.

        Parameters
        ----------
        x : (d,) or (n, d) array_like
            State(s), in the units of the training data.

        Returns
        -------
        (d,) or (n, d) ndarray
            Velocity at each state (same shape as ``x``).
        """
        X = self._checked_states(x)
        if X.ndim == 1:
            return self._velocity_one(np.ascontiguousarray(X))
        return self._velocity_many(np.ascontiguousarray(X))

    def step(self, state: np.ndarray, dt: float) -> np.ndarray:
        """Closed-loop policy step: the commanded velocity at ``state``, shape ``(d,)``.

        The 1 kHz fast path: no validation beyond what the compiled kernel needs, so
        pass a contiguous float64 array of shape ``(d,)``. ``dt`` is unused by a
        first-order DS and kept for the policy contract ``step(state, dt)``.
        """
        return self._velocity_one(state)

    def _step_field(self, state: np.ndarray) -> Any:
        """``self._field`` (the packed arrays of a compiled kernel) for :meth:`step`, after
        the only checks the 1 kHz path makes: fitted, and ``state`` of shape ``(d,)``
        (compiled kernels do no bounds checks)."""
        try:
            field = self._field
        except AttributeError:
            self.check_fitted()
            raise
        if state.ndim != 1 or state.shape[0] != self.attractor_.shape[0]:
            raise ParameterError(f"{type(self).__name__}.step takes one state of shape ({self.attractor_.shape[0]},), "
                                 f"got {state.shape}")
        return field

    # ----------------------------------------------------------------- integration
    def _check_rollout_args(self, dt: float, max_steps: int, tol: float, method: str) -> None:
        if not (np.isfinite(dt) and dt > 0):
            raise ParameterError(f"dt must be a positive number of seconds, got {dt}")
        if int(max_steps) != max_steps or max_steps < 1:
            raise ParameterError(f"max_steps must be a positive integer, got {max_steps}")
        if not (np.isfinite(tol) and tol >= 0):
            raise ParameterError(f"tol must be >= 0, got {tol}")
        if method not in ("euler", "rk4"):
            raise ParameterError(f"method must be 'euler' or 'rk4', got {method!r}")

    def _increment(self, f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, dt: float,
                   method: str) -> np.ndarray:
        """One explicit integration step ``x_{k+1} - x_k`` (Euler or classic RK4)."""
        k1 = f(x)
        if method == "euler":
            return dt * k1
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        return dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)

    def rollout(
        self,
        x0: Any,
        dt: float = 0.01,
        max_steps: int = 3000,
        tol: float = 1e-3,
        method: str = "euler",
        perturb: StatePerturbation | None = None,
    ) -> Trajectory:
        """Integrate ``xdot = f(x)`` from ``x0`` until ``|x - x*| <= tol`` or ``max_steps``.

        Parameters
        ----------
        x0 : (d,) array_like
            Initial state.
        dt : float
            Integration step in seconds.
        max_steps : int
            Step limit.
        tol : float
            Convergence radius around the attractor (units of the state).
        method : {"euler", "rk4"}
            Explicit Euler or classic fourth-order Runge-Kutta.
        perturb : callable, optional
            ``perturb(t, x) -> x_new | None`` called after each step (see
            :data:`StatePerturbation`); a returned state replaces ``x``.
        """
        x = self._checked_states(x0)
        if x.ndim != 1:
            raise ParameterError(f"rollout takes one initial state of shape ({self.dim},); use rollout_batch for many")
        self._check_rollout_args(dt, max_steps, tol, method)
        f = self._velocity_one
        xs = [x.copy()]
        converged = bool(self._attractor_distance(x) <= tol)
        k = 0
        while not converged and k < max_steps:
            x = x + self._increment(f, x, dt, method)
            k += 1
            if perturb is not None:
                displaced = perturb(k * dt, x.copy())
                if displaced is not None:
                    x = self._checked_states(displaced)
                    if x.ndim != 1:
                        raise ParameterError("perturb must return a single state of shape (d,)")
            xs.append(x)
            converged = bool(self._attractor_distance(x) <= tol)
        X = np.asarray(xs)
        return Trajectory(t=dt * np.arange(len(X)), x=X, xdot=self._velocity_many(X), converged=converged)

    def rollout_batch(
        self,
        X0: Any,
        dt: float = 0.01,
        max_steps: int = 3000,
        tol: float = 1e-3,
        method: str = "euler",
        keep_paths: bool = False,
    ) -> BatchRollout:
        """Integrate many initial states together (vectorised; no perturbations).

        Rollouts that reach ``tol`` stop moving; the others go on until ``max_steps``.

        Parameters
        ----------
        X0 : (n, d) array_like
            Initial states.
        keep_paths : bool
            Also return every state, ``(max_steps + 1, n, d)`` floats (memory grows
            as ``8 n d max_steps`` bytes).
        """
        X = self._checked_states(X0)
        if X.ndim != 2:
            raise ParameterError(f"rollout_batch takes initial states of shape (n, {self.dim})")
        self._check_rollout_args(dt, max_steps, tol, method)
        X = X.copy()
        n = X.shape[0]
        steps = np.zeros(n, dtype=np.int64)
        done = self._attractor_distance(X) <= tol
        paths = [X.copy()] if keep_paths else None
        for k in range(1, max_steps + 1):
            active = ~done
            if not active.any():
                break
            Xa = X[active]
            X[active] = Xa + self._increment(self._velocity_many, Xa, dt, method)
            steps[active] = k
            done[active] = self._attractor_distance(X[active]) <= tol
            if keep_paths:
                paths.append(X.copy())
        P = np.asarray(paths) if keep_paths else None
        return BatchRollout(x_final=X, converged=done, steps=steps, paths=P)
