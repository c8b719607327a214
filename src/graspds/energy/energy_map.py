"""``EnergyMap``: an energy function learned from demonstrations (thesis Sec. 5.4).

The energy h(x) = w^T phi(x) (b = 0) satisfies, for every demonstrated sample x_i with
normalised velocity x^_i and every target x*, Eq. (5.1):

* region separation: h(x_i) <= -1 (h -> 0 away from the demonstrations, since the RBF
  kernel vanishes there and b = 0);
* energy constraint: <grad h(x_i), x^_i> < 0 (h decreases along the demonstrations);
* stability: grad h(x*) = 0 (only when targets are given).

Its dual is the QP of Eq. (5.2) and the fitted function the expansion of Eq. (5.3); both
come from :class:`graspds.svm.GradientSVM` with ``fit_bias=False, bias=0``. Several
targets give several minima; demonstrations ending along a line or a patch without
targets give a connected goal region of low energy (Fig. 5.3).

Memory grows with the number of constraints m (samples + gradient rows + d per
target): the SMO solver caches kernel rows, O(m * cache).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..base import Model
from ..errors import ParameterError
from ..fitted_state import Array, Int, Nested
from ..io import register_model
from ..params import NON_NEGATIVE_REAL, POSITIVE_INT, POSITIVE_REAL, Options
from ..svm import GradientEquality, GradientInequality, GradientSVM, ValueInequality
from ..svm.estimator import SOLVERS
from .demonstrations import demonstration_arrays


def _targets(targets: Any, dim: int) -> np.ndarray:
    if targets is None:
        return np.zeros((0, dim))
    T = np.asarray(targets, dtype=float)
    if T.ndim == 1:
        T = T[None, :]
    if T.ndim != 2 or T.shape[1] != dim:
        raise ParameterError(f"targets must have shape (m, {dim}) or ({dim},), got {T.shape}")
    if not np.all(np.isfinite(T)):
        raise ParameterError("targets contain NaN or inf")
    return T


@register_model
class EnergyMap(Model):
    """Energy function of demonstrations, Eqs. (5.1)-(5.3) of the thesis.

    Parameters
    ----------
    gamma : float, default 1.0
        RBF kernel parameter, k(x, z) = exp(-gamma |x - z|^2) (thesis sigma:
        gamma = 1 / (2 sigma^2)), in 1 / (state unit)^2.
    C : float, default 10.0
        Bound of the energy-constraint multipliers beta (Eq. 5.2: 0 < beta < C).
    margin : float, default 0.0
        Slope required along the demonstrations: <grad h(x_i), x^_i> <= -margin (h units
        per state unit). 0 is the thesis' Eq. (5.1); a positive margin makes h fall
        along the demonstrations instead of being merely non-increasing, which gives
        the planners' gradient steps a direction along a flat valley.
    value_C : float or None, default None
        Bound of the region-separation multipliers alpha; None is the thesis' hard form
        (alpha > 0 unbounded).
    solver : {"qp", "smo"}, default "qp"
        The QP backend converges faster than SMO on these hard-margin one-class
        problems with narrow kernels; "smo" scales further in memory.
    tol : float, default 1e-6
        KKT-gap tolerance of the solver.
    max_iter : int or None
        Solver iteration limit (None: the solver's default).

    Attributes
    ----------
    svm_ : GradientSVM
        The fitted expansion (Eq. 5.3).
    targets_ : ndarray (m, d)
        Targets whose gradient was constrained to zero (m may be 0).
    n_features_in_ : int
    """

    _fitted_attributes = ("svm_", "targets_", "n_features_in_")
    _parameter_constraints = {
        "gamma": POSITIVE_REAL,
        "C": POSITIVE_REAL,
        "margin": NON_NEGATIVE_REAL,
        "value_C": [None, *POSITIVE_REAL],
        "solver": [Options(*SOLVERS)],
        "tol": POSITIVE_REAL,
        "max_iter": [None, *POSITIVE_INT],
    }
    _state_spec = {"svm_": Nested("GradientSVM"), "targets_": Array((None, "d")), "n_features_in_": Int(dim="d", minimum=1)}

    @classmethod
    def _check_state_relations(cls, params: dict[str, Any], state: dict[str, Any], dims: dict[str, int]) -> None:
        if state["svm_"].n_features_in_ != dims["d"]:
            raise ParameterError(f"svm_ is {state['svm_'].n_features_in_}-D, n_features_in_ is {dims['d']}")

    def __init__(self, gamma: float = 1.0, C: float = 10.0, margin: float = 0.0, value_C: float | None = None,
                 solver: str = "qp", tol: float = 1e-6, max_iter: int | None = None) -> None:
        self.gamma = gamma
        self.C = C
        self.margin = margin
        self.value_C = value_C
        self.solver = solver
        self.tol = tol
        self.max_iter = max_iter

    def fit(self, demos: Any, targets: Any = None) -> EnergyMap:
        """Learn h from demonstrations (and optional point targets).

        Parameters
        ----------
        demos : DemoSet, Demo or sequence of them
            Samples (x_i, xdot_i); all of dimension d. Samples with |xdot_i| < 1e-4
            carry no direction and get only the region-separation constraint.
        targets : array_like (m, d) or (d,), optional
            Points where grad h = 0 (Eq. 5.1, third line).

        Raises
        ------
        DemoError
            Malformed demonstrations.
        ParameterError
            Bad hyper-parameters or targets, or constraints the solver cannot meet.
        """
        self._validate_params()
        X, Xdot = demonstration_arrays(demos)
        T = _targets(targets, X.shape[1])
        sets = [
            ValueInequality(X, -np.ones(len(X)), C=self.value_C),
            GradientInequality(X, -Xdot, C=self.C, margin=float(self.margin)),
        ]
        if len(T):
            sets.append(GradientEquality(T, np.zeros_like(T), epsilon=0.0, C=None))
        self.svm_ = GradientSVM(kernel="rbf", gamma=self.gamma, fit_bias=False, bias=0.0,
                                solver=self.solver, tol=self.tol, max_iter=self.max_iter).fit(sets)
        self.targets_ = T
        self.n_features_in_ = X.shape[1]
        return self

    def energy(self, X: Any) -> np.ndarray | float:
        """h(x), Eq. (5.3): float for one state (d,), ndarray (n,) for states (n, d)."""
        self.check_fitted()
        return self.svm_.decision_function(X)

    def gradient(self, X: Any) -> np.ndarray:
        """grad h(x): (d,) for one state, (n, d) for n states."""
        self.check_fitted()
        return self.svm_.gradient(X)

    def value_and_gradient(self, X: Any) -> tuple[np.ndarray | float, np.ndarray]:
        """(h, grad h) in one compiled pass; the per-node query of the planners."""
        self.check_fitted()
        return self.svm_.value_and_gradient(X)
