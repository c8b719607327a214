"""Gaussian mixture model fitted by EM, with BIC model selection over ``K``."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from ..base import Model
from ..errors import ConvergenceWarning, ParameterError
from ..fitted_state import Array, Flag, Int, Optional, Real
from ..io import register_model
from ..params import (
    NON_NEGATIVE_REAL,
    POSITIVE_INT,
    POSITIVE_REAL,
    RANDOM_STATE,
    Integral,
    Interval,
    Options,
)
from .gaussian import inverse_cholesky, log_gaussians, log_sum_exp
from .kmeans import kmeans_labels
from .moments import component_counts, weighted_covariances


def as_samples(X: Any, owner: str, n_features: int | None = None) -> np.ndarray:
    """Validate samples: a finite float64 ``(n, D)`` array (``D = n_features`` if given)."""
    A = np.asarray(X, dtype=np.float64)
    if A.ndim != 2 or A.shape[0] == 0 or A.shape[1] == 0:
        raise ParameterError(f"{owner}: expected samples of shape (n, D) with n, D >= 1; got {A.shape}")
    if n_features is not None and A.shape[1] != n_features:
        raise ParameterError(f"{owner}: expected {n_features} features per sample; got {A.shape[1]}")
    bad = ~np.isfinite(A).all(axis=1)
    if bad.any():
        raise ParameterError(f"{owner}: sample {int(np.argmax(bad))} contains NaN or inf")
    return A


def check_mixture(weights: np.ndarray, covariances: np.ndarray) -> None:
    """ParameterError unless ``weights (K,)`` are >= 0 summing to 1 and every
    covariance of ``covariances (K, D, D)`` is symmetric positive definite."""
    if np.any(weights < 0) or not np.isclose(weights.sum(), 1.0, rtol=0, atol=1e-6):
        raise ParameterError("mixture weights must be >= 0 and sum to 1")
    if not np.allclose(covariances, covariances.transpose(0, 2, 1), rtol=1e-8, atol=0):
        raise ParameterError("mixture covariances must be symmetric")
    try:
        np.linalg.cholesky(covariances)
    except np.linalg.LinAlgError:
        raise ParameterError("mixture covariances must be positive definite") from None


def _log_joint(X: np.ndarray, weights: np.ndarray, means: np.ndarray, covs: np.ndarray) -> np.ndarray:
    """``log pi_k + log N(x_n; mu_k, Sigma_k)``, shape ``(n, K)``."""
    with np.errstate(divide="ignore"):
        log_w = np.log(weights)
    return log_w[None, :] + log_gaussians(X, means, inverse_cholesky(covs))


@register_model
class GaussianMixture(Model):
    """Gaussian mixture model ``p(x) = sum_k pi_k N(x; mu_k, Sigma_k)`` (thesis Eq. (2.4)).

    Fitted by expectation-maximisation. Each run starts from a k-means clustering
    (k-means++ seeding, then at most 20 Lloyd iterations) whose hard labels give the
    first M-step; EM stops when the mean log-likelihood per sample changes by less
    than ``tol`` or after ``max_iter`` iterations (then a :class:`ConvergenceWarning`
    is issued). All densities are evaluated in the log domain with log-sum-exp.
    The EM loop (:meth:`_em_run`, restarts in :meth:`_em`, BIC in :meth:`fit`) is
    the one of every mixture in the package; a variant changes only the M-step
    hook :meth:`_m_step` (as :class:`graspds.mixtures.AnchoredGaussianMixture` does).

    Parameters
    ----------
    n_components : int or "bic"
        Number of components ``K``, or ``"bic"`` to fit every ``K`` in
        ``1..max_components`` (capped at the number of samples) and keep the model of
        lowest Bayesian information criterion (:meth:`bic`).
    max_components : int
        Largest ``K`` tried in ``"bic"`` mode.
    reg_covar : float
        Added to the diagonal of every covariance after each M-step (in squared data
        units), which keeps them positive definite on degenerate data.
    tol : float
        Convergence threshold on the change of the mean log-likelihood per sample.
    max_iter : int
        EM iteration limit per run.
    n_init : int
        Number of EM runs from different k-means++ seeds; the best likelihood wins.
    random_state : int, Generator or None
        Seed of the k-means++ draws.

    Attributes
    ----------
    weights_ : (K,) ndarray
        Mixing weights ``pi_k`` (sum to 1).
    means_ : (K, D) ndarray
        Component means.
    covariances_ : (K, D, D) ndarray
        Component covariances.
    n_components_ : int
        Number of components of the fitted model.
    converged_ : bool
        Whether EM reached ``tol`` for the kept model.
    n_iter_ : int
        EM iterations of the kept run.
    lower_bound_ : float
        Mean log-likelihood per training sample of the kept model.
    bic_scores_ : (M,) ndarray or None
        In ``"bic"`` mode, the BIC of ``K = 1..M``; otherwise None.
    """

    _fitted_attributes = ("weights_", "means_", "covariances_", "n_components_", "converged_",
                          "n_iter_", "lower_bound_", "bic_scores_")

    def __init__(self, n_components: int | str = 1, *, max_components: int = 10,
                 reg_covar: float = 1e-6, tol: float = 1e-3, max_iter: int = 100,
                 n_init: int = 1, random_state: Any = None) -> None:
        self.n_components = n_components
        self.max_components = max_components
        self.reg_covar = reg_covar
        self.tol = tol
        self.max_iter = max_iter
        self.n_init = n_init
        self.random_state = random_state

    _parameter_constraints = {
        "n_components": [Interval(Integral, 1, None), Options("bic")],
        "max_components": POSITIVE_INT,
        "reg_covar": NON_NEGATIVE_REAL,
        "tol": POSITIVE_REAL,
        "max_iter": POSITIVE_INT,
        "n_init": POSITIVE_INT,
        "random_state": RANDOM_STATE,
    }
    _state_spec = {
        "weights_": Array(("K",)),
        "means_": Array(("K", "D")),
        "covariances_": Array(("K", "D", "D")),
        "n_components_": Int(dim="K", minimum=1),
        "converged_": Flag(),
        "n_iter_": Int(),
        "lower_bound_": Real(finite=False),
        "bic_scores_": Optional(Array((None,), finite=False)),
    }

    @classmethod
    def _check_state_relations(cls, params: dict[str, Any], state: dict[str, Any], dims: dict[str, int]) -> None:
        check_mixture(state["weights_"], state["covariances_"])
        K, n = dims["K"], params["n_components"]
        if (K > params["max_components"]) if n == "bic" else K != n:
            raise ParameterError(f"the mixture has {K} components, but n_components={n!r} "
                                 f"(max_components={params['max_components']})")

    # ----------------------------------------------------------------- fitting
    def _m_step(self, X: np.ndarray, resp: np.ndarray, state: Any
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, Any]:
        """M-step hook of the EM driver :meth:`_em_run`.

        Maximises the expected complete-data log-likelihood of Eq. (2.4) given the
        responsibilities ``resp`` ``(n, K)``: weights ``N_k / n`` ``(K,)``, weighted means
        ``(K, D)`` and weighted covariances ``(K, D, D)`` (+ ``reg_covar I``).
        ``state`` is None on the first M-step (from the k-means labels) and then
        whatever the previous call returned; a subclass whose M-step carries
        quantities between iterations (:class:`graspds.mixtures.AnchoredGaussianMixture`)
        keeps them there. Returns ``(weights, means, covariances, state)``.
        """
        nk = component_counts(resp)
        means = (resp.T @ X) / nk[:, None]
        return nk / X.shape[0], means, weighted_covariances(X, resp, means, nk, self.reg_covar), None

    def _em_run(self, X: np.ndarray, K: int, rng: np.random.Generator) -> dict[str, Any]:
        """One EM run with ``K`` components from a fresh k-means++ seeding.

        E-step (responsibilities and mean log-likelihood, log-sum-exp), M-step
        (:meth:`_m_step`), stop when the mean log-likelihood changed by less than
        ``tol`` or after ``max_iter`` iterations.
        """
        labels = kmeans_labels(X, K, rng)
        resp = np.zeros((X.shape[0], K))
        resp[np.arange(X.shape[0]), labels] = 1.0
        weights, means, covs, state = self._m_step(X, resp, None)
        bound, converged, it = -np.inf, False, 0
        for it in range(1, self.max_iter + 1):
            log_joint = _log_joint(X, weights, means, covs)
            log_norm = log_sum_exp(log_joint)
            new_bound = float(log_norm.mean())
            resp = np.exp(log_joint - log_norm[:, None])
            weights, means, covs, state = self._m_step(X, resp, state)
            converged = abs(new_bound - bound) < self.tol
            bound = new_bound
            if converged:
                break
        bound = float(log_sum_exp(_log_joint(X, weights, means, covs)).mean())
        return dict(weights=weights, means=means, covariances=covs, lower_bound=bound,
                    converged=converged, n_iter=it, K=K)

    def _em(self, X: np.ndarray, K: int, rng: np.random.Generator) -> dict[str, Any]:
        """Best of ``n_init`` EM runs with ``K`` components."""
        runs = [self._em_run(X, K, rng) for _ in range(self.n_init)]
        return max(runs, key=lambda r: r["lower_bound"])

    def fit(self, X: Any) -> GaussianMixture:
        """Fit the mixture to samples ``X``, shape ``(n, D)``; returns ``self``.

        Raises
        ------
        ParameterError
            On a bad hyper-parameter, non-finite samples, or fewer samples than
            components.
        """
        self._validate_params()
        X = as_samples(X, "GaussianMixture.fit")
        n = X.shape[0]
        rng = np.random.default_rng(self.random_state)
        if self.n_components == "bic":
            candidates = range(1, min(self.max_components, n) + 1)
        else:
            if n < self.n_components:
                raise ParameterError(
                    f"GaussianMixture.fit: {n} samples are too few for n_components={self.n_components} "
                    f"(need at least {self.n_components}); lower n_components or add data")
            candidates = [int(self.n_components)]
        with threadpool_limits(limits=1, user_api="blas"):  # tiny matrices: threads only cost
            runs = [self._em(X, K, rng) for K in candidates]
        scores = np.array([-2.0 * n * r["lower_bound"] + self._n_parameters(r["K"], X.shape[1]) * np.log(n)
                           for r in runs])
        best = runs[int(np.argmin(scores))]
        not_converged = [r["K"] for r in runs if not r["converged"]]
        if not_converged:
            warnings.warn(
                f"GaussianMixture: EM hit max_iter={self.max_iter} before tol={self.tol} for K={not_converged}; "
                "increase max_iter or tol", ConvergenceWarning, stacklevel=2)
        self.weights_ = best["weights"]
        self.means_ = best["means"]
        self.covariances_ = best["covariances"]
        self.n_components_ = int(best["K"])
        self.converged_ = bool(best["converged"])
        self.n_iter_ = int(best["n_iter"])
        self.lower_bound_ = float(best["lower_bound"])
        self.bic_scores_ = scores if self.n_components == "bic" else None
        self._on_loaded()
        return self

    def _on_loaded(self) -> None:
        self._inv_chol = inverse_cholesky(np.asarray(self.covariances_, dtype=np.float64))

    # ----------------------------------------------------------------- queries
    @staticmethod
    def _n_parameters(K: int, D: int) -> int:
        """Free parameters: ``K - 1`` weights, ``K D`` means, ``K D (D + 1) / 2`` covariances."""
        return (K - 1) + K * D + K * D * (D + 1) // 2

    def _log_joint(self, X: Any) -> np.ndarray:
        self.check_fitted()
        X = as_samples(X, "GaussianMixture", n_features=self.means_.shape[1])
        with np.errstate(divide="ignore"):
            log_w = np.log(self.weights_)
        return log_w[None, :] + log_gaussians(X, self.means_, self._inv_chol)

    def score_samples(self, X: Any) -> np.ndarray:
        """Log-density ``log p(x_n)`` of each sample, shape ``(n,)``."""
        return log_sum_exp(self._log_joint(X))

    def score(self, X: Any, y: Any = None) -> float:
        """Mean log-likelihood per sample of ``X``."""
        return float(self.score_samples(X).mean())

    def predict_proba(self, X: Any) -> np.ndarray:
        """Posterior responsibilities ``p(k | x_n)``, shape ``(n, K)``."""
        lj = self._log_joint(X)
        return np.exp(lj - log_sum_exp(lj)[:, None])

    def predict(self, X: Any) -> np.ndarray:
        """Most responsible component of each sample, shape ``(n,)``."""
        return self._log_joint(X).argmax(axis=1)

    def bic(self, X: Any) -> float:
        """Bayesian information criterion ``-2 log L + p log n`` on ``X`` (lower is better)."""
        X = as_samples(X, "GaussianMixture.bic")
        n = X.shape[0]
        return float(-2.0 * n * self.score(X) + self._n_parameters(self.n_components_, X.shape[1]) * np.log(n))
