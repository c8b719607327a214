"""The four kinds of constraint set a :class:`~graspds.svm.GradientSVM` learns from.

Thesis Sec. 4.3.2 lists them (superscripts '>' and '=' there):

======================  ===============================================  ==================
set                     primal constraint on h(x) = w^T phi(x) + b        multipliers
======================  ===============================================  ==================
``ValueInequality``     y_i h(z_i) >= 1 - xi_i                            alpha_i in [0, C]
``ValueEquality``       |h(z_i) - y_i| <= epsilon + xi_i                  alpha_i in [-C, C]
``GradientInequality``  d_i^T grad h(x_i) >= -xi_i  (d_i unit)            beta_i in [0, C]
``GradientEquality``    |grad h(x_i) - d_i| <= epsilon + xi_i (per axis)  beta_i in [-C, C]^N
======================  ===============================================  ==================

``C=None`` removes the slack (hard constraints, unbounded multipliers: the thesis'
form for the value constraints, Eq. 3.17). Every set is validated when it is built
(frozen dataclasses holding read-only float64 copies), so a malformed set fails
where it is written, with the field and index named.

Gradient-inequality directions are normalised (Eq. 3.4 uses x_dot / |x_dot|); rows
whose direction has norm below :data:`MIN_DIRECTION_NORM` carry no direction
(a demonstration at rest) and are left out of the problem. They are *recorded*:
``n_dropped`` and ``dropped`` say how many and which rows, and the fitted estimator
reports them again in ``n_dropped_``. A set in which every row is dropped is an error.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ParameterError

MIN_DIRECTION_NORM = 1e-4
"""Directions shorter than this (thesis: near-zero demonstrated velocity) are dropped."""


def _points(value: Any, name: str, kind: str) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.ndim != 2 or arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ParameterError(f"{kind}: {name} must be a non-empty 2-D array (m, d), got shape {arr.shape}")
    bad = np.argwhere(~np.isfinite(arr))
    if bad.size:
        i, j = bad[0]
        raise ParameterError(f"{kind}: {name}[{i}, {j}] is not finite ({arr[i, j]})")
    arr.setflags(write=False)
    return arr


def _targets(value: Any, m: int, name: str, kind: str) -> np.ndarray:
    arr = np.array(value, dtype=float)
    if arr.shape != (m,):
        raise ParameterError(f"{kind}: {name} must have shape ({m},) to match the points, got {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ParameterError(f"{kind}: {name}[{bad[0]}] is not finite ({arr[bad[0]]})")
    arr.setflags(write=False)
    return arr


def _penalty(C: Any, kind: str) -> float | None:
    if C is None:
        return None
    C = float(C)
    if not np.isfinite(C) or C <= 0.0:
        raise ParameterError(f"{kind}: C must be a positive finite number or None (hard constraints), got {C}")
    return C


def _tube(epsilon: Any, kind: str) -> float:
    epsilon = float(epsilon)
    if not np.isfinite(epsilon) or epsilon < 0.0:
        raise ParameterError(f"{kind}: epsilon must be a finite number >= 0, got {epsilon}")
    return epsilon


@dataclass(frozen=True, eq=False)
class ValueInequality:
    """Classification constraints y_i h(z_i) >= 1 (thesis Eq. 3.3, first row of Eq. 4.5).

    Parameters
    ----------
    Z : array (m, d)
        Points.
    y : array (m,)
        Labels in {-1, +1}.
    C : float or None
        Slack penalty; ``None`` = hard margin (unbounded multipliers, Eq. 3.17).
    """

    Z: np.ndarray
    y: np.ndarray
    C: float | None = 1.0

    def __post_init__(self) -> None:
        kind = type(self).__name__
        Z = _points(self.Z, "Z", kind)
        y = _targets(self.y, Z.shape[0], "y", kind)
        bad = np.flatnonzero((y != 1.0) & (y != -1.0))
        if bad.size:
            raise ParameterError(f"{kind}: y[{bad[0]}] = {y[bad[0]]}; labels must be -1 or +1")
        object.__setattr__(self, "Z", Z)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "C", _penalty(self.C, kind))

    @property
    def dim(self) -> int:
        return int(self.Z.shape[1])

    def __len__(self) -> int:
        return int(self.Z.shape[0])


@dataclass(frozen=True, eq=False)
class ValueEquality:
    """Regression constraints h(z_i) = y_i within an epsilon tube (Eq. 4.1; SVR).

    Parameters
    ----------
    Z : array (m, d)
        Points.
    y : array (m,)
        Target values.
    epsilon : float
        Tube half-width (>= 0); ``0`` with ``C=None`` is exact interpolation.
    C : float or None
        Slack penalty; ``None`` = hard tube.
    """

    Z: np.ndarray
    y: np.ndarray
    epsilon: float = 0.1
    C: float | None = 1.0

    def __post_init__(self) -> None:
        kind = type(self).__name__
        Z = _points(self.Z, "Z", kind)
        object.__setattr__(self, "Z", Z)
        object.__setattr__(self, "y", _targets(self.y, Z.shape[0], "y", kind))
        object.__setattr__(self, "epsilon", _tube(self.epsilon, kind))
        object.__setattr__(self, "C", _penalty(self.C, kind))

    @property
    def dim(self) -> int:
        return int(self.Z.shape[1])

    def __len__(self) -> int:
        return int(self.Z.shape[0])


@dataclass(frozen=True, eq=False)
class GradientInequality:
    """Direction constraints d_i^T grad h(x_i) >= margin (Lyapunov constraint, Eq. 3.4).

    Parameters
    ----------
    X : array (m, d)
        Points.
    D : array (m, d)
        Directions (e.g. demonstrated velocities); normalised to unit length here.
        Rows with norm < ``MIN_DIRECTION_NORM`` are dropped and recorded in
        ``dropped`` / ``n_dropped``.
    C : float or None
        Slack penalty (thesis: C bounds these multipliers, Eq. 3.11).
    margin : float, default 0.0
        Required slope of h along the unit directions (h units per state unit); the
        thesis' form is 0. A positive margin gives the rows the linear dual term
        ``margin`` (like the 1 of a value-inequality row).

    Attributes
    ----------
    directions : array (m, d)
        Unit directions (zero rows where dropped).
    kept : array of int (m_kept,)
        Rows that carry a constraint.
    dropped : array of int
        Rows left out because their direction is (near) zero.
    """

    X: np.ndarray
    D: np.ndarray
    C: float | None = 1.0
    margin: float = 0.0
    directions: np.ndarray = field(init=False, repr=False)
    kept: np.ndarray = field(init=False, repr=False)
    dropped: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        kind = type(self).__name__
        X = _points(self.X, "X", kind)
        D = _points(self.D, "D", kind)
        if D.shape != X.shape:
            raise ParameterError(f"{kind}: D must have the shape of X {X.shape}, got {D.shape}")
        if not (np.isfinite(self.margin) and self.margin >= 0):
            raise ParameterError(f"{kind}: margin must be a finite number >= 0, got {self.margin!r}")
        norms = np.linalg.norm(D, axis=1)
        keep = norms >= MIN_DIRECTION_NORM
        if not keep.any():
            raise ParameterError(
                f"{kind}: all {X.shape[0]} directions have norm < {MIN_DIRECTION_NORM}; "
                "a gradient-inequality set needs at least one non-zero direction"
            )
        unit = np.zeros_like(D)
        unit[keep] = D[keep] / norms[keep, None]
        unit.setflags(write=False)
        object.__setattr__(self, "X", X)
        object.__setattr__(self, "D", D)
        object.__setattr__(self, "C", _penalty(self.C, kind))
        object.__setattr__(self, "directions", unit)
        object.__setattr__(self, "kept", np.flatnonzero(keep))
        object.__setattr__(self, "dropped", np.flatnonzero(~keep))

    @property
    def n_dropped(self) -> int:
        return int(self.dropped.size)

    @property
    def dim(self) -> int:
        return int(self.X.shape[1])

    def __len__(self) -> int:
        return int(self.X.shape[0])


@dataclass(frozen=True, eq=False)
class GradientEquality:
    """Gradient constraints grad h(x_i) = d_i within an epsilon tube per axis (Eq. 4.1).

    One vector multiplier beta_i in R^N per point (Eq. 4.18). ``d_i = 0`` is a valid
    constraint (a stationary point, e.g. the attractor, Eq. 3.5).

    Parameters
    ----------
    X : array (m, d)
        Points.
    D : array (m, d)
        Target gradients (not normalised).
    epsilon : float
        Tube half-width per axis (>= 0).
    C : float or None
        Slack penalty; ``None`` = hard (with ``epsilon=0``: exact, Eq. 3.5 / 4.18).
    """

    X: np.ndarray
    D: np.ndarray
    epsilon: float = 0.1
    C: float | None = 1.0

    def __post_init__(self) -> None:
        kind = type(self).__name__
        X = _points(self.X, "X", kind)
        D = _points(self.D, "D", kind)
        if D.shape != X.shape:
            raise ParameterError(f"{kind}: D must have the shape of X {X.shape}, got {D.shape}")
        object.__setattr__(self, "X", X)
        object.__setattr__(self, "D", D)
        object.__setattr__(self, "epsilon", _tube(self.epsilon, kind))
        object.__setattr__(self, "C", _penalty(self.C, kind))

    @property
    def dim(self) -> int:
        return int(self.X.shape[1])

    def __len__(self) -> int:
        return int(self.X.shape[0])


ConstraintSet = ValueInequality | ValueEquality | GradientInequality | GradientEquality
