"""Gaussian mixture fitted by EM under the anchor constraint ``E[y | u = 0] = 0``.

The inference model of the Coupled Dynamical System (thesis Sec. 2.4.3) is a
mixture over ``[u, y]`` — the coupling value ``u = Psi(xi_x)`` and the finger state
``y = xi_f`` — whose Gaussian mixture regression must return the grasp posture when
the hand is at the target: ``E[y | u = 0] = 0`` (thesis Eq. (2.8)). The thesis only
states the constraint; the constrained M-step used here is derived below.

Parameterisation
----------------
Each component factorises into its input marginal and a linear-Gaussian
conditional::

    N([u; y]; mu_k, Sigma_k) = N(u; m_k, S_k) N(y; A_k u + b_k, L_k)

with ``u`` of dimension ``p`` (``n_inputs``), ``y`` of dimension ``q``. The joint
parameters follow as ``mu_k = [m_k; A_k m_k + b_k]`` and
``Sigma_k = [[S_k, S_k A_k^T], [A_k S_k, A_k S_k A_k^T + L_k]]``, and conditioning
gives back exactly ``A_k`` (slope) and ``b_k`` (offset) of Eq. (2.6). The GMR mean at
``u = 0`` is ``sum_k w_k (A_k 0 + b_k) = sum_k w_k b_k`` with
``w_k = h_k(0) = pi_k N(0; m_k, S_k) / sum_i pi_i N(0; m_i, S_i)``, so the constraint
is the linear equation ``sum_k w_k b_k = 0`` once ``pi, m, S`` are fixed.

Constrained M-step (an ECM step, Meng & Rubin 1993)
---------------------------------------------------
Given responsibilities ``r_nk`` from the E-step and ``N_k = sum_n r_nk``:

1. ``pi_k = N_k / N``, ``m_k`` and ``S_k`` (+ ``reg_covar I``) are the usual
   weighted moments of ``u``. This fixes ``w_k``.
2. ``(A_k, b_k)`` maximise the expected complete-data log-likelihood with ``L_k``
   held at its current value, subject to ``sum_k w_k b_k = 0``. With the regressor
   ``z_n = [u_n; 1]``, ``B_k = [A_k, b_k]`` (``q x (p+1)``),
   ``G_k = sum_n r_nk z_n z_n^T`` (``+ N_k reg_covar`` on the ``u`` block, the ridge
   that matches ``reg_covar`` on ``S_k``) and the unconstrained least-squares
   solution ``B_k^0 = (sum_n r_nk y_n z_n^T) G_k^{-1}``, the objective is
   ``-1/2 sum_k tr(L_k^{-1} (B_k - B_k^0) G_k (B_k - B_k^0)^T)`` + const and
   ``b_k = B_k e`` (``e`` the last unit vector of ``R^{p+1}``). Setting the gradient
   of the Lagrangian with multiplier ``lambda`` (``q``,) to zero,
   ``L_k^{-1} (B_k - B_k^0) G_k + w_k lambda e^T = 0``, gives::

       B_k = B_k^0 - w_k (L_k lambda) c_k^T,   c_k = G_k^{-1} e,   g_k = e^T c_k = [G_k^{-1}]_bb

   so ``b_k = b_k^0 - w_k g_k L_k lambda`` and the slope moves too,
   ``A_k = A_k^0 - w_k L_k lambda c_k[:p]^T``. The constraint then reads
   ``sum_k w_k b_k^0 - M lambda = 0`` with ``M = sum_k w_k^2 g_k L_k``, which is
   symmetric positive definite (``g_k > 0`` as ``G_k`` is, ``L_k`` SPD and some
   ``w_k > 0``), so ``lambda = M^{-1} sum_k w_k b_k^0``. For scalar or vector ``u``
   alike, ``g_k = (1 + m_k^T C_k^{-1} m_k) / N_k`` with ``C_k`` the (regularised)
   weighted covariance of ``u`` (Schur complement of ``G_k``): components whose
   inputs sit far from 0 relative to their spread move their offset more cheaply.
3. ``L_k`` is the weighted covariance of the constrained residuals
   ``y_n - A_k u_n - b_k`` (+ ``reg_covar I``,
   :func:`graspds.mixtures.moments.residual_covariances`); the constraint does not
   involve it. The joint ``mu_k``, ``Sigma_k`` follow from ``m_k, S_k, A_k, b_k, L_k``
   (:func:`graspds.mixtures.gmr.joint_from_conditional`).

The constraint therefore holds, up to rounding, after *every* iteration, and on the fitted ``weights_``, ``means_``, ``covariances_``
through :class:`graspds.mixtures.GMR`.

Degeneracy and the noise prior
------------------------------
Without regularisation the constrained maximum likelihood is degenerate: a
component with vanishing weight can sit at ``u = 0`` and satisfy the constraint
alone. ECM can follow this path when the data violate the constraint: step 2 loads
the correction onto the component with the largest ``w_k g_k L_k``, its residuals
inflate ``L_k`` in step 3, which makes it cheaper still, and ``L_k`` diverges
(with ``noise_prior=0``). The default ``noise_prior = 1`` replaces step 3 by the MAP update under a weak
inverse-Wishart-type prior, one pseudo-sample of the pooled conditional covariance
of the first M-step, which bounds ``L_k`` for components without data and costs
nothing measurable for the others. The objective is then this penalised
likelihood.

Monotonicity
------------
Step 1 moves the ``w_k`` that step 2 must satisfy, so the pair is not a
coordinate ascent on the constrained set and the log-likelihood is not guaranteed
to increase at every iteration; EM stops on the change of the log-likelihood as
for the plain mixture. On data that satisfy the constraint, the constrained
maximum lies below the unconstrained one by about the ``q / (2 N)`` nats per sample
that ``q`` fewer free parameters cost.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ParameterError
from ..io import register_model
from ..params import NON_NEGATIVE_REAL, POSITIVE_INT
from .gaussian import inverse_cholesky, log_gaussians, log_sum_exp
from .gmm import GaussianMixture, as_samples
from .gmr import GMR, joint_from_conditional
from .moments import component_counts, residual_covariances, weighted_covariances


def anchor_weights(weights: np.ndarray, input_means: np.ndarray, input_covariances: np.ndarray) -> np.ndarray:
    """``w_k = h_k(0)``: responsibilities of the input marginals at ``u = 0``, shape ``(K,)``.

    Parameters
    ----------
    weights : (K,) ndarray
        Mixing weights ``pi_k``.
    input_means : (K, p) ndarray
        ``m_k``.
    input_covariances : (K, p, p) ndarray
        ``S_k``.
    """
    with np.errstate(divide="ignore"):
        lj = np.log(weights)[None, :] + log_gaussians(np.zeros((1, input_means.shape[1])), input_means,
                                                      inverse_cholesky(input_covariances))
    return np.exp(lj - log_sum_exp(lj)[:, None])[0]


def constrained_regressions(U: np.ndarray, Y: np.ndarray, resp: np.ndarray, input_means: np.ndarray,
                            input_covariances: np.ndarray, w: np.ndarray, noise: np.ndarray | None,
                            reg_covar: float) -> tuple[np.ndarray, np.ndarray]:
    """Step 2 of the constrained M-step: slopes ``A_k`` and offsets ``b_k`` with
    ``sum_k w_k b_k = 0`` (see the module docstring).

    Uses the closed form of ``G_k^{-1} e`` in centred moments,
    ``c_k = [-S_k^{-1} m_k; 1 + m_k^T S_k^{-1} m_k] / N_k``, and
    ``A_k^0 = C_yu^k S_k^{-1}``, ``b_k^0 = mu_y^k - A_k^0 m_k``, so no ``G_k`` is
    inverted and a component with ``N_k -> 0`` stays finite (``w_k c_k`` is bounded).

    Parameters
    ----------
    U : (n, p) ndarray
        Inputs.
    Y : (n, q) ndarray
        Outputs.
    resp : (n, K) ndarray
        Responsibilities ``r_nk``.
    input_means : (K, p) ndarray
        ``m_k`` of step 1.
    input_covariances : (K, p, p) ndarray
        ``S_k`` of step 1 (including ``reg_covar``; the ridge of ``G_k``).
    w : (K,) ndarray
        Anchor weights ``w_k`` (:func:`anchor_weights`).
    noise : (K, q, q) ndarray or None
        Current conditional covariances ``L_k``; None uses the residual covariances
        of the unconstrained fits (first M-step).
    reg_covar : float
        Added to the diagonal of those first residual covariances.

    Returns
    -------
    A : (K, q, p) ndarray
    b : (K, q) ndarray
    """
    nk = component_counts(resp)
    mu_y = (resp.T @ Y) / nk[:, None]
    C_yu = np.einsum("nk,nki,nkj->kij", resp, Y[:, None, :] - mu_y[None], U[:, None, :] - input_means[None])
    C_yu /= nk[:, None, None]
    S_inv = np.linalg.inv(input_covariances)
    A0 = C_yu @ S_inv
    b0 = mu_y - np.einsum("kqp,kp->kq", A0, input_means)
    if noise is None:
        noise = residual_covariances(U, Y, resp, A0, b0, reg_covar)
    S_inv_m = np.einsum("kij,kj->ki", S_inv, input_means)
    g = (1.0 + np.einsum("ki,ki->k", input_means, S_inv_m)) / nk
    M = np.einsum("k,kij->ij", w * w * g, noise)
    lam = np.linalg.solve(M, w @ b0)
    shift = w[:, None] * np.einsum("kij,j->ki", noise, lam)
    A = A0 + np.einsum("kq,kp->kqp", shift, S_inv_m / nk[:, None])
    b = b0 - shift * g[:, None]
    return A, b


@register_model
class AnchoredGaussianMixture(GaussianMixture):
    """Gaussian mixture over ``[u, y]`` with ``E[y | u = 0] = 0`` (thesis Eq. (2.8)).

    ``u`` is the first ``n_inputs`` columns of the samples, ``y`` the rest. EM as in
    :class:`GaussianMixture` (k-means++ start, ``n_init`` runs, BIC over ``K`` with
    ``n_components="bic"``, stop on ``tol`` or ``max_iter`` with a
    :class:`graspds.errors.ConvergenceWarning`) but with the constrained M-step of
    the module docstring, so the GMR of ``y`` on ``u`` returns ``0`` at ``u = 0``
    after every iteration. The log-likelihood need not increase monotonically (see
    the module docstring). The constraint removes ``q`` free parameters from the
    BIC count.

    Parameters
    ----------
    n_inputs : int
        Number ``p`` of leading input columns (``1 <= p < D``).
    noise_prior : float
        Pseudo-samples ``nu >= 0`` of the prior on the conditional covariances
        ``L_k`` (module docstring); 0 gives the plain ECM step.
    n_components, max_components, reg_covar, tol, max_iter, n_init, random_state
        As for :class:`GaussianMixture`.

    Attributes
    ----------
    weights_, means_, covariances_, n_components_, converged_, n_iter_,
    lower_bound_, bic_scores_
        As for :class:`GaussianMixture`; ``graspds.mixtures.GMR`` works on them.
    """

    def __init__(self, n_components: int | str = 1, *, n_inputs: int = 1, noise_prior: float = 1.0,
                 max_components: int = 10, reg_covar: float = 1e-6, tol: float = 1e-3, max_iter: int = 100,
                 n_init: int = 1, random_state: Any = None) -> None:
        super().__init__(n_components, max_components=max_components, reg_covar=reg_covar, tol=tol,
                         max_iter=max_iter, n_init=n_init, random_state=random_state)
        self.n_inputs = n_inputs
        self.noise_prior = noise_prior

    _parameter_constraints = {
        **GaussianMixture._parameter_constraints,
        "n_inputs": POSITIVE_INT,
        "noise_prior": NON_NEGATIVE_REAL,
    }

    @classmethod
    def _check_state_relations(cls, params: dict[str, Any], state: dict[str, Any], dims: dict[str, int]) -> None:
        super()._check_state_relations(params, state, dims)
        if not params["n_inputs"] < dims["D"]:
            raise ParameterError(f"n_inputs={params['n_inputs']} must be below the mixture's {dims['D']} dimensions")

    def fit(self, X: Any) -> AnchoredGaussianMixture:
        """Fit to samples ``X`` ``(n, D)`` whose first ``n_inputs`` columns are ``u``;
        returns ``self``.

        Raises
        ------
        ParameterError
            On a bad hyper-parameter (including ``n_inputs`` not in ``1..D-1``),
            non-finite samples, or fewer samples than components.
        """
        self._validate_params()
        p = self.n_inputs
        X = as_samples(X, "AnchoredGaussianMixture.fit")
        if not p < X.shape[1]:
            raise ParameterError(f"AnchoredGaussianMixture: n_inputs must be an integer in 1..{X.shape[1] - 1} "
                                 f"(the samples have {X.shape[1]} columns), got {p!r}")
        return super().fit(X)

    def _n_parameters(self, K: int, D: int) -> int:
        return GaussianMixture._n_parameters(K, D) - (D - self.n_inputs)

    def _m_step(self, X: np.ndarray, resp: np.ndarray, state: Any
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, Any]:
        """The constrained M-step (module docstring), the hook of the EM driver
        :meth:`GaussianMixture._em_run`.

        ``state`` is ``(L_k, prior)``: the conditional covariances ``L_k`` of the
        previous M-step, held fixed in step 2, and the noise prior ``(nu, Psi)``:
        ``nu = noise_prior`` pseudo-samples of ``Psi = sum_k pi_k L_k`` of the first
        M-step (``state`` None: ``L_k`` from the unconstrained fits, no prior).
        Returns weights, joint means, joint covariances and the new state.
        """
        noise, prior = (None, None) if state is None else state
        p = self.n_inputs
        U, Y = X[:, :p], X[:, p:]
        nk = component_counts(resp)
        weights = nk / X.shape[0]
        m = (resp.T @ U) / nk[:, None]
        S = weighted_covariances(U, resp, m, nk, self.reg_covar)
        w = anchor_weights(weights, m, S)
        A, b = constrained_regressions(U, Y, resp, m, S, w, noise, self.reg_covar)
        noise = residual_covariances(U, Y, resp, A, b, self.reg_covar, prior)
        means, covs = joint_from_conditional(m, S, A, b, noise)
        if state is None and self.noise_prior > 0:
            prior = (float(self.noise_prior), np.einsum("k,kij->ij", weights, noise))
        return weights, means, covs, (noise, prior)

    def anchor_mean(self) -> np.ndarray:
        """``E[y | u = 0]`` of the fitted mixture by GMR, shape ``(q,)`` (zero up to rounding)."""
        self.check_fitted()
        p = self.n_inputs
        D = self.means_.shape[1]
        return GMR(self.weights_, self.means_, self.covariances_, np.arange(p),
                   np.arange(p, D)).predict(np.zeros((1, p)))[0]
