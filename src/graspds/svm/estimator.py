"""``GradientSVM``: an SVM with equality/inequality constraints on value and gradient.

Thesis Ch. 4 (the general Augmented-SVM): h(x) = w^T phi(x) + b learned by
minimising 1/2 |w|^2 (+ slack penalties) subject to any combination of the four
constraint sets of :mod:`graspds.svm.constraints`. The dual (Eqs. 3.17, 4.6, 4.19)
is laid out by :mod:`graspds.svm.dual` and solved either by the SMO iterates of
:mod:`graspds.svm.smo` (Eqs. 4.13, 4.18, Platt pairs) or by the Clarabel
interior-point backend of :mod:`graspds.svm.qp`. The fitted function is the
expansion of Eq. (4.8) over support bases, evaluated by compiled loops.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..base import Model
from ..errors import ConvergenceWarning, ParameterError
from ..fitted_state import AnyOf, Array, Int, ListOf, Real, Text
from ..io import register_model
from ..params import (
    FINITE_REAL,
    FLAG,
    POSITIVE_INT,
    POSITIVE_REAL,
    RANDOM_STATE,
    ArrayLike,
    Items,
    Options,
    UNIT_INTERVAL,
)
from . import jit_kernels
from .constraints import (
    ConstraintSet,
    GradientEquality,
    GradientInequality,
    ValueEquality,
    ValueInequality,
)
from .dual import (
    DualProblem,
    basis_coefficients,
    build_dual,
    gram,
    intercept,
    kkt_violations,
    objective,
    row_gradient,
)
from .kernels import KERNELS, make_kernel
from .qp import solve_qp
from .smo import CONVERGED, DIVERGED, solve_smo

SET_TYPES = (ValueInequality, ValueEquality, GradientInequality, GradientEquality)
SOLVERS = ("smo", "qp", "osqp")
QP_METHOD = {"qp": "clarabel", "osqp": "osqp"}
"""QP method of :func:`graspds.svm.qp.solve_qp` behind each QP ``solver`` option."""
_QP_NAME = {"qp": "Clarabel", "osqp": "OSQP"}
DIVERGE_LIMIT = 1e10
"""SMO stops when a multiplier exceeds this: the hard constraints of its set cannot be met."""


def _describe(k: int, s: ConstraintSet) -> str:
    c = "C=None, hard" if s.C is None else f"C={s.C:g}"
    return f"constraint set {k} ({type(s).__name__}, {c})"


@register_model
class GradientSVM(Model):
    """Gradient-constrained SVM (the general Augmented-SVM, thesis Ch. 3-4).

    Parameters
    ----------
    kernel : {"rbf", "poly"}
        exp(-gamma |x - z|^2) or (gamma x^T z + coef0)^degree (scikit-learn's
        conventions; the thesis' RBF width sigma is gamma = 1 / (2 sigma^2)).
    gamma, degree, coef0 : kernel parameters.
    fit_bias : bool
        Learn the bias b (the equality constraint of Eq. 3.9 / 4.6). With False, b is
        held at ``bias``; ``fit_bias=False, bias=0`` with a ``ValueInequality`` of
        labels -1 on the data is the energy map of thesis Eq. (5.1): h <= -1 on the
        data and h -> 0 far from it.
    bias : float
        The fixed bias when ``fit_bias`` is False.
    solver : {"smo", "qp", "osqp"}
        SMO iterates (compiled), the Clarabel interior-point backend ("qp", the
        reference) or OSQP (ADMM with polish); both QP backends form the dense Gram.
    tol : float
        SMO stopping tolerance on the largest KKT violation (``kkt_gap_``); the QP
        backends use ``qp_tol`` instead.
    qp_tol : float or None
        QP backends only: Clarabel's gap/feasibility tolerance (None: 1e-9) or
        OSQP's ``eps_abs = eps_rel`` (None: 1e-6). It is not a KKT-violation bound;
        ``kkt_gap_`` reports the KKT violation of every solver's result on the same
        scale as ``tol``.
    max_iter : int or None
        Iteration limit: SMO pair/row/block updates (None: max(10^6, 100 * #rows))
        or QP iterations (None: the solver's default). Reaching it emits a
        :class:`~graspds.errors.ConvergenceWarning` naming the set with the largest
        remaining violation.
    nu : None, float or sequence
        nu-parameterisation (Eq. 4.19 and its value counterparts nu-SVC / nu-SVR):
        ``None`` uses C and epsilon; a float applies to every set; a sequence gives
        one entry per set passed to :meth:`fit` (None, a float in (0, 1], or an
        (N,) array for a gradient-equality set). A nu set has multipliers bounded by
        C/m and summing to C nu, so at least nu * (#rows) multipliers are non-zero
        (Proposition 2); epsilon of a nu equality set is ignored (learned).
    warm_start : bool
        SMO only: solve the value constraints first (plain SVM) and start the full
        problem from that solution (thesis Sec. 3.4.1).
    cache_size : float
        SMO kernel-column cache in MB.
    random_state : int, Generator or None
        Accepted for API symmetry with the other graspds estimators; both solvers
        are deterministic, so it does not change the result.

    Attributes
    ----------
    bias_ : float
    dual_objective_ : float
        Value of the minimised dual, 1/2 a^T K a - c^T lambda (the same number for
        both solvers at their optimum).
    n_iter_ : int
    kkt_gap_ : float
        Largest KKT violation of the returned multipliers.
    dual_coef_ : list of arrays, one per set
        ValueInequality: alpha (m,) >= 0; ValueEquality: alpha - alpha* (m,);
        GradientInequality: beta (m,) >= 0 (0 on dropped rows); GradientEquality:
        beta - beta* (m, N).
    support_ : list of int arrays
        Indices (into the set's points) with a non-zero multiplier.
    n_support_ : list of int
        Number of non-zero scalar multipliers per set (for a gradient-equality set
        the non-zero entries of its (m, N) multipliers, as in Proposition 2).
    n_dropped_ : list of int
        Rows left out per set (gradient inequality directions of norm < 1e-4).
    sv_points_, sv_directions_, sv_is_value_, sv_coef_, sv_set_ : arrays
        The expansion h(x) = sum_b sv_coef_[b] <phi(x), basis_b> + bias_ over the
        support bases (phi(p) if ``sv_is_value_`` else J(p) u), Eq. (4.8), and the
        constraint set each basis comes from.
    n_support_value_, n_support_gradient_ : int
        Totals of ``n_support_`` over the value sets and over the gradient sets.
    gradient_inequality_support_ : tuple of arrays (points (k, d), unit directions (k, d))
        The beta-SVs of the gradient-inequality sets (the arrows of thesis Fig. 4.5).
    set_kinds_ : list of str
        Class name of each constraint set.
    n_features_in_ : int
    """

    _fitted_attributes = (
        "bias_", "dual_objective_", "n_iter_", "kkt_gap_", "dual_coef_", "support_", "n_support_",
        "n_dropped_", "sv_points_", "sv_directions_", "sv_is_value_", "sv_coef_", "sv_set_", "set_kinds_",
        "n_features_in_",
    )

    _parameter_constraints = {
        "kernel": [Options(*KERNELS)],
        "gamma": POSITIVE_REAL,
        "degree": POSITIVE_INT,
        "coef0": FINITE_REAL,
        "fit_bias": FLAG,
        "bias": FINITE_REAL,
        "solver": [Options(*SOLVERS)],
        "tol": POSITIVE_REAL,
        "qp_tol": [None, *POSITIVE_REAL],
        "max_iter": [None, *POSITIVE_INT],
        # per-set entries: their range (0, 1] is checked by build_dual, which names the set
        "nu": [None, *UNIT_INTERVAL, Items([None, *FINITE_REAL, ArrayLike(ndim=1)])],
        "warm_start": FLAG,
        "cache_size": POSITIVE_REAL,
        "random_state": RANDOM_STATE,
    }
    _state_spec = {
        "bias_": Real(),
        "dual_objective_": Real(finite=False),
        "n_iter_": Int(),
        "kkt_gap_": Real(finite=False),
        "dual_coef_": ListOf(AnyOf(Array((None,)), Array((None, "d"))), "S"),
        "support_": ListOf(Array((None,), "int64"), "S"),
        "n_support_": ListOf(Int(), "S"),
        "n_dropped_": ListOf(Int(), "S"),
        "sv_points_": Array(("B", "d")),
        "sv_directions_": Array(("B", "d")),
        "sv_is_value_": Array(("B",), "bool"),
        "sv_coef_": Array(("B",)),
        "sv_set_": Array(("B",), "int64"),
        "set_kinds_": ListOf(Text(tuple(t.__name__ for t in SET_TYPES)), "S"),
        "n_features_in_": Int(dim="d", minimum=1),
    }

    @classmethod
    def _check_state_relations(cls, params: dict[str, Any], state: dict[str, Any], dims: dict[str, int]) -> None:
        sv_set = state["sv_set_"]
        if sv_set.size and (sv_set.min() < 0 or sv_set.max() >= dims["S"]):
            raise ParameterError(f"sv_set_ must index the {dims['S']} constraint sets")

    def __init__(
        self,
        kernel: str = "rbf",
        gamma: float = 1.0,
        degree: int = 3,
        coef0: float = 1.0,
        fit_bias: bool = True,
        bias: float = 0.0,
        solver: str = "smo",
        tol: float = 1e-6,
        qp_tol: float | None = None,
        max_iter: int | None = None,
        nu: Any = None,
        warm_start: bool = True,
        cache_size: float = 200.0,
        random_state: Any = None,
    ) -> None:
        self.kernel = kernel
        self.gamma = gamma
        self.degree = degree
        self.coef0 = coef0
        self.fit_bias = fit_bias
        self.bias = bias
        self.solver = solver
        self.tol = tol
        self.qp_tol = qp_tol
        self.max_iter = max_iter
        self.nu = nu
        self.warm_start = warm_start
        self.cache_size = cache_size
        self.random_state = random_state

    # ------------------------------------------------------------------ fit
    def _validated_sets(self, sets: Sequence[ConstraintSet]) -> list[ConstraintSet]:
        if isinstance(sets, SET_TYPES):
            sets = [sets]
        sets = list(sets)
        if not sets:
            raise ParameterError("fit needs at least one constraint set")
        for k, s in enumerate(sets):
            if not isinstance(s, SET_TYPES):
                raise ParameterError(
                    f"constraint set {k} is a {type(s).__name__}; expected one of "
                    + ", ".join(t.__name__ for t in SET_TYPES)
                )
        dim = sets[0].dim
        for k, s in enumerate(sets[1:], start=1):
            if s.dim != dim:
                raise ParameterError(
                    f"{_describe(k, s)} has points of dimension {s.dim}, but set 0 has {dim}; "
                    "all sets must live in the same space"
                )
        if self.fit_bias and not any(isinstance(s, (ValueInequality, ValueEquality)) for s in sets):
            raise ParameterError(
                "fit_bias=True needs at least one value constraint set (gradients do not "
                "determine b); pass fit_bias=False and the bias to use"
            )
        return sets

    def _nus(self, n_sets: int) -> list[Any]:
        nu = self.nu
        if nu is None:
            return [None] * n_sets
        if np.ndim(nu) == 0:
            return [nu] * n_sets
        nus = list(nu)
        if len(nus) != n_sets:
            raise ParameterError(f"nu has {len(nus)} entries but fit got {n_sets} constraint sets")
        return nus

    def fit(self, sets: Sequence[ConstraintSet]) -> GradientSVM:
        """Learn h from a list of constraint sets (any combination of the four kinds).

        Raises
        ------
        ParameterError
            Bad hyper-parameters, mismatched dimensions, nu infeasible, or a hard
            (C=None) set whose constraints cannot be met (named in the message).

        Warns
        -----
        ConvergenceWarning
            The solver stopped on its iteration limit; the message names the set with
            the largest remaining KKT violation.
        """
        self._validate_params()
        kern = make_kernel(self.kernel, self.gamma, self.degree, self.coef0)
        sets = self._validated_sets(sets)
        problem = build_dual(sets, self._nus(len(sets)), self.fit_bias, self.bias)
        if self.solver == "smo":
            lam, F, n_iter = self._run_smo(problem, sets)
        else:
            lam, F, n_iter = self._run_qp(problem, sets, kern)
        self._store(problem, sets, lam, F, n_iter)
        return self

    def _kernel_args(self) -> tuple[int, float, float, int]:
        return (
            jit_kernels.KERNEL_IDS[self.kernel],
            float(self.gamma),
            float(self.coef0),
            int(self.degree) if self.kernel == "poly" else 1,
        )

    def _run_smo(self, problem: DualProblem, sets: list[ConstraintSet]):
        max_iter = self.max_iter if self.max_iter is not None else max(10**6, 100 * problem.n_rows)
        res = solve_smo(problem, *self._kernel_args(), tol=float(self.tol), max_iter=int(max_iter),
                        cache_size=float(self.cache_size), warm_start=bool(self.warm_start),
                        diverge_limit=DIVERGE_LIMIT)
        if res.status == DIVERGED:
            k = int(problem.row_set[res.worst_row])
            raise ParameterError(
                f"{_describe(k, sets[k])} cannot be satisfied: the SMO multipliers grow without "
                "bound (the dual is unbounded: e.g. non-separable data under a hard margin, or "
                "contradicting hard constraints); give the set a finite C"
            )
        if res.status != CONVERGED:
            k = int(problem.row_set[res.worst_row])
            warnings.warn(
                f"SMO stopped at max_iter={max_iter} with KKT gap {res.gap:.3g} > tol={self.tol:g}; "
                f"the largest violation is in {_describe(k, sets[k])} (point "
                f"{int(problem.row_item[res.worst_row])}); raise max_iter or tol",
                ConvergenceWarning,
                stacklevel=3,
            )
        return res.lam, res.F, res.n_iter

    def _run_qp(self, problem: DualProblem, sets: list[ConstraintSet], kern):
        K = gram(problem, kern)
        res = solve_qp(problem, K, self.max_iter, self.qp_tol, QP_METHOD[self.solver])
        if res.status in ("DualInfeasible", "AlmostDualInfeasible", "PrimalInfeasible",
                          "AlmostPrimalInfeasible"):
            hard = [_describe(k, s) for k, s in enumerate(sets) if s.C is None]
            who = "; ".join(hard) if hard else "the constraint sets"
            raise ParameterError(
                f"the constraints cannot all be met ({_QP_NAME[self.solver]}: {res.status}); "
                f"at fault: {who}. "
                "Give the hard sets a finite C (soft margin)"
            )
        F = K @ basis_coefficients(problem, res.lam)
        if res.status not in ("Solved", "AlmostSolved"):
            _, row = kkt_violations(problem, res.lam, row_gradient(problem, res.lam, F))
            k = int(problem.row_set[row]) if row >= 0 else 0
            warnings.warn(
                f"{_QP_NAME[self.solver]} stopped with status {res.status} after "
                f"{res.n_iter} iterations; the "
                f"largest KKT violation is in {_describe(k, sets[k])}; raise max_iter",
                ConvergenceWarning,
                stacklevel=3,
            )
        return res.lam, F, res.n_iter

    def _store(self, problem: DualProblem, sets, lam: np.ndarray, F: np.ndarray, n_iter: int) -> None:
        G = row_gradient(problem, lam, F)
        self.kkt_gap_ = float(kkt_violations(problem, lam, G)[0])
        self.bias_ = float(intercept(problem, lam, G))
        self.dual_objective_ = objective(problem, lam, F)
        self.n_iter_ = int(n_iter)
        a = basis_coefficients(problem, lam)
        sv = a != 0.0
        self.sv_points_ = problem.points[sv].copy()
        self.sv_directions_ = problem.dirs[sv].copy()
        self.sv_is_value_ = problem.is_value[sv].copy()
        self.sv_coef_ = a[sv].copy()
        base_set = np.zeros(problem.n_bases, dtype=np.int64)
        base_set[problem.base] = problem.row_set
        self.sv_set_ = base_set[sv]
        dual_coef, support, n_support = [], [], []
        for k, s in enumerate(sets):
            rows = problem.row_set == k
            item, comp = problem.row_item[rows], problem.row_comp[rows]
            signed = (problem.sign * lam)[rows]
            if isinstance(s, GradientEquality):
                coef = np.zeros((len(s), s.dim))
                np.add.at(coef, (item, comp), signed)
                nz = coef != 0.0
                support.append(np.flatnonzero(nz.any(axis=1)))
                n_support.append(int(nz.sum()))
            else:
                coef = np.zeros(len(s))
                np.add.at(coef, item, lam[rows] if isinstance(s, (ValueInequality, GradientInequality)) else signed)
                support.append(np.flatnonzero(coef != 0.0))
                n_support.append(int(support[-1].size))
            dual_coef.append(coef)
        self.dual_coef_ = dual_coef
        self.support_ = support
        self.n_support_ = n_support
        self.n_dropped_ = [s.n_dropped if isinstance(s, GradientInequality) else 0 for s in sets]
        self.set_kinds_ = [type(s).__name__ for s in sets]
        self.n_features_in_ = problem.dim
        self._on_loaded()

    def _support_total(self, kinds: tuple[str, ...]) -> int:
        self.check_fitted()
        return int(sum(n for n, k in zip(self.n_support_, self.set_kinds_) if k in kinds))

    @property
    def n_support_value_(self) -> int:
        """Non-zero value multipliers over all value sets."""
        return self._support_total(("ValueInequality", "ValueEquality"))

    @property
    def n_support_gradient_(self) -> int:
        """Non-zero scalar gradient multipliers over all gradient sets (Proposition 2's count)."""
        return self._support_total(("GradientInequality", "GradientEquality"))

    @property
    def gradient_inequality_support_(self) -> tuple[np.ndarray, np.ndarray]:
        """(points, unit directions) of the gradient-inequality support vectors."""
        self.check_fitted()
        gi = np.array([k == "GradientInequality" for k in self.set_kinds_], dtype=bool)
        mask = gi[self.sv_set_] if gi.size else np.zeros(0, dtype=bool)
        return self.sv_points_[mask], self.sv_directions_[mask]

    # ------------------------------------------------------------ prediction
    def _on_loaded(self) -> None:
        self._fast = jit_kernels.pack_expansion(
            self.sv_points_, self.sv_directions_, self.sv_is_value_, self.sv_coef_, self.bias_,
            *self._kernel_args(),
        )
        x = np.zeros(int(self.n_features_in_))
        self.value_and_gradient(x)
        self.decision_function(x)
        self.gradient(x)
        self.hessian(x)

    def _query(self, X: Any) -> np.ndarray:
        try:
            S = self._fast[0]
        except AttributeError:
            self.check_fitted()
            raise
        x = X if type(X) is np.ndarray and X.dtype == np.float64 else np.asarray(X, dtype=float)
        d = (S.shape[1] - 2) // 2
        if x.shape[-1:] != (d,) or x.ndim > 2:
            raise ParameterError(f"expected a point of shape ({d},) or points (n, {d}), got shape {x.shape}")
        return x if x.ndim == 1 or x.flags.c_contiguous else np.ascontiguousarray(x)

    def decision_function(self, X: Any) -> np.ndarray | float:
        """h(x) (Eq. 4.8): a float for one point (d,), an (n,) array for points (n, d)."""
        x = self._query(X)
        if x.ndim == 1:
            return jit_kernels.point_value(x, *self._fast)
        return jit_kernels.batch_value(x, *self._fast)

    def gradient(self, X: Any) -> np.ndarray:
        """grad h(x): (d,) for one point, (n, d) for points."""
        x = self._query(X)
        if x.ndim == 1:
            return jit_kernels.point_gradient(x, *self._fast)
        return jit_kernels.batch_gradient(x, *self._fast)

    def value_and_gradient(self, X: Any) -> tuple[np.ndarray | float, np.ndarray]:
        """(h(x), grad h(x)) in one pass (the per-step path of DS modulation)."""
        x = self._query(X)
        if x.ndim == 1:
            return jit_kernels.point_value_gradient(x, *self._fast)
        return jit_kernels.batch_value(x, *self._fast), jit_kernels.batch_gradient(x, *self._fast)

    def hessian(self, X: Any) -> np.ndarray:
        """Hessian of h: (d, d) for one point, (n, d, d) for points."""
        x = self._query(X)
        if x.ndim == 1:
            return jit_kernels.point_hessian(x, *self._fast)
        return jit_kernels.batch_hessian(x, *self._fast)
