"""SEDS: Stable Estimator of Dynamical Systems (Khansari-Zadeh & Billard, IEEE T-RO 2011)."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from scipy.optimize import minimize
from threadpoolctl import threadpool_limits

from ..data import DemoSet
from ..errors import ConvergenceWarning, ParameterError
from ..fitted_state import Flag, Int, Real
from ..io import register_model
from ..mixtures import GaussianMixture
from ..mixtures.gaussian import inverse_cholesky
from ..mixtures.gmr import joint_from_conditional
from ..mixtures.moments import residual_covariances
from ..params import POSITIVE_INT, POSITIVE_REAL, RANDOM_STATE, Options
from .gmrds import DataScaling, MixtureDS, check_n_components, training_data
from .seds_kernels import COMPILED_OBJECTIVES
from .seds_objectives import input_responsibilities
from .seds_parameters import SEDSLayout
from .reproduction import reproduction_error

MIN_PRECISION_FACTOR = 1e-6
"""Smallest diagonal entry of a component's inverse Cholesky factor ``W`` (normalised
units) that :class:`SEDS` keeps: the optimiser can let a component's width diverge
(``exp`` of its log-diagonal underflows to 0 and ``W^T W`` is singular); such a
component is given a standard deviation of 1e6 normalised units, with a
:class:`graspds.errors.ConvergenceWarning`."""


def _bounded_precision_factor(W: np.ndarray) -> np.ndarray:
    """``W`` (K, d, d) with its diagonal raised to :data:`MIN_PRECISION_FACTOR`, warning
    when that changed it."""
    diag = np.einsum("kii->ki", W)
    low = diag < MIN_PRECISION_FACTOR
    if not low.any():
        return W
    warnings.warn(f"SEDS: the width of component(s) {sorted(set(np.nonzero(low)[0].tolist()))} diverged "
                  f"in the optimiser (inverse-Cholesky diagonal down to {diag.min():.1e}); bounded at a "
                  f"standard deviation of {1 / MIN_PRECISION_FACTOR:g} normalised units. Fewer components "
                  "(n_components) avoid it.", ConvergenceWarning, stacklevel=3)
    W = W.copy()
    idx = np.arange(W.shape[1])
    W[:, idx, idx] = np.maximum(diag, MIN_PRECISION_FACTOR)
    return W


@register_model
class SEDS(MixtureDS):
    """Globally asymptotically stable GMR dynamical system (SEDS).

    The velocity is ``f(x) = sum_k h_k(x) A_k (x - x*)`` — the GMR of a joint Gaussian
    mixture over ``[x, xdot]`` (thesis Eqs. (2.4)-(2.6)) — whose parameters satisfy
    the sufficient stability conditions of SEDS Theorem 1: ``A_k + A_k^T`` negative
    definite and ``b_k = -A_k x*``, so ``V(x) = |x - x*|^2`` is a Lyapunov function and
    every trajectory converges to ``x*``.

    Fitting:

    1. Data are normalised (:class:`graspds.ds.gmrds.DataScaling`: positions minus
       ``x*`` over their RMS, velocities over theirs). A scalar scale per block maps
       the stable set onto itself, so the constraints hold in data units too.
    2. A Gaussian mixture is fitted by EM to ``[x, xdot]`` (``K`` by BIC over
       ``1..max_components`` when ``n_components`` is None). It gives the priors,
       position means and covariances; each ``A_k`` starts as the least-squares fit
       ``xdot ~ A_k x`` weighted by the component's responsibilities, projected onto
       ``sym(A_k) <= -2 margin I``.
    3. The objective — ``"mse"`` (mean squared velocity error, SEDS Eq. (11)) or
       ``"likelihood"`` (negative log-likelihood of the joint mixture) — is minimised
       with L-BFGS and analytic gradients over the unconstrained parameterisation of
       :mod:`graspds.ds.seds_parameters`, in which every point is feasible (the
       constraints hold exactly at every iterate, so no penalty or SQP solver is
       needed and the optimiser cannot end infeasible). The iteration budget
       ``max_iter`` is part of the method (early stopping), so reaching it ends a fit
       normally and is not warned about. The defaults of ``max_iter`` and
       ``stability_margin`` were chosen by leave-one-demo-out on LASA training demos
       only (``graspds bench lasa-select``, :mod:`graspds.bench.lasa_selection`).
    4. Steps 2-3 are repeated ``n_init`` times from different EM seeds (``K`` is chosen
       once, by the first). Fitted on a :class:`graspds.data.DemoSet`, the restart
       whose rollouts from the demonstrations' starts best reproduce them
       (:func:`graspds.ds.reproduction.reproduction_error`) is kept; fitted on bare
       arrays (no demonstration boundaries), the one of lowest objective.

    Parameters
    ----------
    n_components : int or None
        Number of Gaussians ``K``; None chooses it by BIC of the initial mixture.
    objective : {"mse", "likelihood"}
        SEDS-MSE or SEDS-likelihood.
    max_components : int
        Largest ``K`` tried by BIC.
    reg_covar : float
        Added to the covariance diagonals of the initial EM and of the velocity
        noise ``Lambda_k`` (normalised units).
    stability_margin : float
        ``eps`` in ``sym(A_k) <= -eps I`` (normalised units: ``1 / s`` per
        ``s_x / s_v`` seconds); the contraction rate of ``|x - x*|^2`` is at least
        ``2 eps s_v / s_x``.
    max_iter : int
        L-BFGS iteration budget per restart (see step 3).
    tol : float
        L-BFGS stopping tolerance on the relative decrease of the objective.
    n_init : int
        Number of restarts (see step 4); the fit time grows linearly with it.
    random_state : int, Generator or None
        Seed of the EM initialisations.

    Attributes
    ----------
    priors_, means_, covariances_ : the stable joint mixture over ``[x, xdot]`` in
        data units (``Sigma_xdot,x = A_k Sigma_x``, ``mu_xdot = A_k (mu_x - x*)``).
    attractor_ : (d,) ndarray
    n_components_ : int
    loss_ : float
        Final objective value of the kept restart (normalised units).
    n_iter_ : int
        L-BFGS iterations of the kept restart.
    converged_ : bool
        Whether L-BFGS stopped on ``tol`` (or a stationary point) before ``max_iter``.
    """

    _fitted_attributes = MixtureDS._fitted_attributes + ("loss_", "n_iter_", "converged_")
    _parameter_constraints = {
        "n_components": [None, *POSITIVE_INT],
        "objective": [Options(*sorted(COMPILED_OBJECTIVES))],
        "max_components": POSITIVE_INT,
        "reg_covar": POSITIVE_REAL,
        "stability_margin": POSITIVE_REAL,
        "max_iter": POSITIVE_INT,
        "tol": POSITIVE_REAL,
        "n_init": POSITIVE_INT,
        "random_state": RANDOM_STATE,
    }
    _state_spec = {**MixtureDS._state_spec, "loss_": Real(finite=False), "n_iter_": Int(), "converged_": Flag()}

    def __init__(self, n_components: int | None = None, *, objective: str = "mse",
                 max_components: int = 10, reg_covar: float = 1e-4, stability_margin: float = 5e-2,
                 max_iter: int = 200, tol: float = 1e-9, n_init: int = 3, random_state: Any = None) -> None:
        self.n_components = n_components
        self.objective = objective
        self.max_components = max_components
        self.reg_covar = reg_covar
        self.stability_margin = stability_margin
        self.max_iter = max_iter
        self.tol = tol
        self.n_init = n_init
        self.random_state = random_state

    def fit(self, demos: Any, Xdot: Any = None) -> SEDS:
        """Fit on a :class:`graspds.data.DemoSet`, or on ``X (N, d)``, ``Xdot (N, d)``
        with the attractor at the origin; returns ``self``.

        Raises
        ------
        DemoError
            Malformed data (shapes, NaN/inf, no motion, fewer samples than ``K``).
        ParameterError
            A bad hyper-parameter.
        """
        self._validate_params()
        X, V, attractor = training_data("SEDS", demos, Xdot)
        check_n_components("SEDS", self.n_components, X.shape[0])
        with threadpool_limits(limits=1, user_api="blas"):  # tiny matrices: BLAS threads only cost
            self._fit(X, V, attractor, demos if isinstance(demos, DemoSet) else None)
        return self

    def _fit(self, X: np.ndarray, V: np.ndarray, attractor: np.ndarray, demos: DemoSet | None) -> None:
        scaling = DataScaling("SEDS", X, V, attractor)
        data = scaling.joint(X, V)
        d = X.shape[1]
        Xn, Vn = data[:, :d], data[:, d:]
        rng = np.random.default_rng(self.random_state)
        K = self.n_components
        best = None
        for restart in range(self.n_init):
            gmm = GaussianMixture("bic" if K is None else K, max_components=self.max_components,
                                  reg_covar=self.reg_covar, random_state=rng).fit(data)
            K = gmm.n_components_
            layout = SEDSLayout(K, d, float(self.stability_margin), with_noise=self.objective == "likelihood")
            result = minimize(COMPILED_OBJECTIVES[self.objective], self._initial_theta(layout, gmm, Xn, Vn),
                              args=(layout, Xn, Vn), jac=True, method="L-BFGS-B",
                              options={"maxiter": int(self.max_iter), "ftol": float(self.tol),
                                       "gtol": 1e-10, "maxcor": 20})
            if not np.isfinite(result.fun):
                raise ParameterError("SEDS: the optimisation diverged (non-finite objective); "
                                     "check the data or raise reg_covar")
            self._store(layout, result, Xn, Vn, scaling)
            score = result.fun if demos is None or self.n_init == 1 else reproduction_error(self, demos)
            if best is None or score < best[0]:
                best = (score, restart, layout, result)
        _, restart, layout, result = best
        if restart != self.n_init - 1:
            self._store(layout, result, Xn, Vn, scaling)

    def _initial_theta(self, layout: SEDSLayout, gmm: GaussianMixture, Xn: np.ndarray,
                       Vn: np.ndarray) -> np.ndarray:
        d = layout.d
        resp = gmm.predict_proba(np.hstack([Xn, Vn]))
        XX = np.einsum("nk,ni,nj->kij", resp, Xn, Xn) + self.reg_covar * np.eye(d)
        VX = np.einsum("nk,ni,nj->kij", resp, Vn, Xn)
        A = layout.project_stable(np.linalg.solve(XX, VX.transpose(0, 2, 1)).transpose(0, 2, 1))
        W = inverse_cholesky(gmm.covariances_[:, :d, :d])
        noise = None
        if layout.with_noise:
            noise = inverse_cholesky(residual_covariances(Xn, Vn, resp, A, np.zeros((layout.K, d)), self.reg_covar))
        return layout.pack(np.maximum(gmm.weights_, 1e-12), gmm.means_[:, :d], W, A, noise)

    def _store(self, layout: SEDSLayout, result: Any, Xn: np.ndarray, Vn: np.ndarray,
               scaling: DataScaling) -> None:
        """Assemble the joint mixture of an optimiser ``result`` (normalised units),
        unscale it and store it with the optimiser's figures."""
        self.loss_ = float(result.fun)
        self.n_iter_ = int(result.nit)
        self.converged_ = bool(result.status == 0)
        p = layout.unpack(result.x)
        W = _bounded_precision_factor(p.W)
        Sx = np.linalg.inv(W.transpose(0, 2, 1) @ W)
        Sx = 0.5 * (Sx + Sx.transpose(0, 2, 1))
        if p.V is not None:
            noise = np.linalg.inv(p.V.transpose(0, 2, 1) @ p.V)
        else:
            noise = residual_covariances(Xn, Vn, input_responsibilities(p, Xn), p.A, np.zeros_like(p.mu),
                                         self.reg_covar)
        means, cov = scaling.unscale_mixture(*joint_from_conditional(p.mu, Sx, p.A, np.zeros_like(p.mu), noise))
        self._set_mixture(p.pi, means, cov, scaling.attractor)
