"""Linear dynamical system ``xdot = A (x - x*)``."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ParameterError
from ..fitted_state import Array
from ..io import register_model
from ..params import FLAG, ArrayLike
from .base import DynamicalSystem


@register_model
class LinearDS(DynamicalSystem):
    """Linear DS ``xdot = A (x - x*)``; globally asymptotically stable when ``A + A^T`` is
    negative definite (the symmetric-part test SEDS uses; a sufficient condition).

    Parameters
    ----------
    A : (d, d) array_like, optional
        System matrix. Default ``-I`` (needs ``x_star`` for the dimension).
    x_star : (d,) array_like, optional
        Attractor ``x*``. Default: the origin.
    stable : bool
        For :meth:`fit`: project the estimate onto the stable set.

    Given ``A`` or ``x_star`` the model is usable without ``fit``; ``fit(X, Xdot)``
    estimates ``A`` by least squares around ``x_star``.
    """

    _fitted_attributes = ("A_", "attractor_")
    _parameter_constraints = {"A": [None, ArrayLike(ndim=2)], "x_star": [None, ArrayLike(ndim=1)], "stable": FLAG}
    _state_spec = {"A_": Array(("d", "d")), "attractor_": Array(("d",))}

    def __init__(self, A: Any = None, x_star: Any = None, stable: bool = True) -> None:
        self.A = A
        self.x_star = x_star
        self.stable = stable
        if A is not None or x_star is not None:
            self._set_from_params()

    def _given_attractor(self, d: int | None) -> np.ndarray:
        if self.x_star is None:
            if d is None:
                raise ParameterError("LinearDS: give A or x_star (the state dimension is unknown)")
            return np.zeros(d)
        xs = np.array(self.x_star, dtype=np.float64).reshape(-1)
        if d is not None and xs.shape[0] != d:
            raise ParameterError(f"LinearDS: x_star has {xs.shape[0]} entries, the data/A have dimension {d}")
        if not np.all(np.isfinite(xs)):
            raise ParameterError("LinearDS: x_star must be finite")
        return xs

    def _set_from_params(self) -> None:
        d = None
        if self.A is not None:
            A = np.array(self.A, dtype=np.float64)
            if A.ndim != 2 or A.shape[0] != A.shape[1] or not np.all(np.isfinite(A)):
                raise ParameterError(f"LinearDS: A must be a finite square (d, d) matrix, got shape {A.shape}")
            d = A.shape[0]
        self.attractor_ = self._given_attractor(d)
        self.A_ = A if self.A is not None else -np.eye(self.attractor_.shape[0])

    def fit(self, X: Any, Xdot: Any) -> LinearDS:
        """Least-squares ``A`` from states ``X (n, d)`` and velocities ``Xdot (n, d)``.

        With ``stable=True`` the eigenvalues of the symmetric part of the estimate are
        clipped to ``<= -1e-6`` (the skew part is kept), which makes ``A + A^T``
        negative definite.
        """
        self._validate_params()
        X = np.asarray(X, dtype=np.float64)
        V = np.asarray(Xdot, dtype=np.float64)
        if X.ndim != 2 or X.shape != V.shape or X.shape[0] < X.shape[1]:
            raise ParameterError(
                f"LinearDS.fit: X and Xdot must both be (n, d) with n >= d; got {X.shape} and {V.shape}")
        xs = self._given_attractor(X.shape[1])
        A = np.linalg.lstsq(X - xs, V, rcond=None)[0].T
        if self.stable:
            w, U = np.linalg.eigh(0.5 * (A + A.T))
            A = (U * np.minimum(w, -1e-6)) @ U.T + 0.5 * (A - A.T)
        self.A_ = A
        self.attractor_ = xs
        return self

    def _velocity_batch(self, X: np.ndarray) -> np.ndarray:
        return (X - self.attractor_) @ self.A_.T

    def _velocity_one(self, x: np.ndarray) -> np.ndarray:
        return self.A_ @ (x - self.attractor_)
