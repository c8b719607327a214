"""Gradient-constrained SVM (the general Augmented-SVM, thesis Ch. 3-4, App. A.2-A.3).

Public API::

    from graspds.svm import (GradientSVM, ValueInequality, ValueEquality,
                             GradientInequality, GradientEquality)

    sets = [ValueInequality(Z, y, C=1.0),              # y_i h(z_i) >= 1       (C=None: hard)
            ValueEquality(Z, y, epsilon=0.1, C=1.0),   # |h(z_i) - y_i| <= eps
            GradientInequality(X, D, C=1.0),           # d_i^T grad h(x_i) >= 0 (D normalised)
            GradientEquality(X, D, epsilon=0.1, C=1.0)]  # grad h(x_i) = d_i per axis within eps
    svm = GradientSVM(kernel="rbf", gamma=1.0, solver="smo").fit(sets)
    svm.decision_function(X)   # (n,) or float for one point (d,)
    svm.gradient(X)            # (n, d) or (d,)
    svm.hessian(X)             # (n, d, d) or (d, d)
    svm.value_and_gradient(x)  # (h, grad h) in one compiled pass (~2 us for one point)

Fitted attributes: ``bias_``, ``dual_objective_``, ``n_iter_``, ``kkt_gap_``, and per
constraint set (lists in the order of the sets given to ``fit``): ``dual_coef_``,
``support_`` (point indices), ``n_support_`` (non-zero scalar multipliers),
``n_dropped_`` (gradient-inequality rows with |d| < 1e-4, which carry no
constraint), ``set_kinds_``; the expansion itself in ``sv_points_``,
``sv_directions_``, ``sv_is_value_``, ``sv_coef_``. Save/load with
``graspds.save`` / ``graspds.load``.

Notes for users of this API (where it differs from a plain reading of the thesis):

* Kernel parameters follow scikit-learn: RBF exp(-gamma |x - z|^2) (thesis sigma:
  gamma = 1/(2 sigma^2)); polynomial (gamma x^T z + coef0)^degree.
* Every set has its own C; ``C=None`` is the hard form. The thesis' ASVM (value
  multipliers unbounded, gradient multipliers bounded) is
  ``ValueInequality(..., C=None)`` with ``GradientInequality(..., C=C)``.
* Thesis Eq. (5.1) energy map (:class:`graspds.energy.EnergyMap` builds it):
  ``GradientSVM(fit_bias=False, bias=0.0)`` with
  ``ValueInequality(X, -ones, ...)``, ``GradientInequality(X, -Xdot)`` (h decreases
  along the motion) and ``GradientEquality([x*], [0], epsilon=0, C=None)``.
* ``nu`` lives on the estimator (float for all sets, or one entry per set); nu sets
  use the libsvm convention (bounds C/m, sum = C nu), see :func:`dual.build_dual`.
* ``random_state`` is accepted but both solvers are deterministic.
* Hard-margin sets that cannot be satisfied raise :class:`~graspds.errors.ParameterError`
  naming the set; an iteration limit gives a :class:`~graspds.errors.ConvergenceWarning`
  naming the set with the largest remaining KKT violation.

Choosing a solver (``graspds bench gsvm`` times SMO, Clarabel, OSQP and libsvm at matched accuracy):

* SMO is the default: on ASVM-type problems (value and gradient inequalities on
  trajectories) it is much faster than the QP backend and its memory stays at the
  kernel-row cache.
* ``solver="qp"`` is faster where SMO's pair updates converge slowly: nearly random
  labels or directions at the kernel scale, dense-SV regression with strongly coupled
  gradient blocks, and hard-margin one-class problems with narrow kernels (the energy
  maps of :mod:`graspds.energy` default to it).
* ``solver="osqp"`` is a first-order QP peer (ADMM + polish, ``qp_tol`` default 1e-6):
  dense Gram like "qp", moderate accuracy.

Compare solvers by the ``kkt_gap_`` and ``dual_objective_`` of their results (``tol`` is
SMO's KKT-gap bound, ``qp_tol`` the QP solvers' own gap/residual tolerance); on ill-conditioned
gradient problems tol=1e-3 can leave a 1e-4 relative objective error, 1e-6 does not.

Module map: :mod:`.kernels` (NumPy kernels and derivative blocks), :mod:`.jit_kernels`
(compiled pair/point routines), :mod:`.constraints`, :mod:`.dual` (layout, Gram,
objective, KKT gap, bias), :mod:`.smo`, :mod:`.qp`, :mod:`.expansion` (NumPy
reference of h, grad h, Hessian), :mod:`.estimator`.
"""

from .constraints import (
    MIN_DIRECTION_NORM,
    GradientEquality,
    GradientInequality,
    ValueEquality,
    ValueInequality,
)
from .estimator import GradientSVM
from .kernels import PolynomialKernel, RBFKernel, make_kernel

__all__ = [
    "MIN_DIRECTION_NORM",
    "GradientEquality",
    "GradientInequality",
    "GradientSVM",
    "PolynomialKernel",
    "RBFKernel",
    "ValueEquality",
    "ValueInequality",
    "make_kernel",
]
