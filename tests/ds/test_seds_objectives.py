"""SEDS objectives: analytic gradients against finite differences; compiled kernels
against the NumPy reference; the likelihood against the assembled joint mixture."""

import numpy as np
import pytest
from scipy.optimize import approx_fprime
from scipy.special import logsumexp
from scipy.stats import multivariate_normal

from graspds.ds.seds_kernels import COMPILED_OBJECTIVES
from graspds.ds.seds_objectives import REFERENCE_OBJECTIVES
from graspds.ds.seds_parameters import SEDSLayout


def _problem(objective, K, d, seed):
    rng = np.random.default_rng(seed)
    layout = SEDSLayout(K, d, 1e-2, objective == "likelihood")
    theta = rng.normal(size=layout.size) * 0.5
    X = rng.normal(size=(60, d))
    V = rng.normal(size=(60, d))
    return layout, theta, X, V


@pytest.mark.parametrize("objective", ["mse", "likelihood"])
@pytest.mark.parametrize("K, d", [(1, 2), (3, 2), (4, 3)])
def test_analytic_gradient_matches_finite_differences(objective, K, d):
    layout, theta, X, V = _problem(objective, K, d, seed=K + 7 * d)
    f = REFERENCE_OBJECTIVES[objective]
    _, grad = f(theta, layout, X, V)
    numeric = approx_fprime(theta, lambda t: f(t, layout, X, V)[0], 1e-6)
    np.testing.assert_allclose(grad, numeric, rtol=1e-4, atol=1e-6)
    assert np.abs(grad).max() > 1e-3  # a non-trivial point


@pytest.mark.parametrize("objective", ["mse", "likelihood"])
@pytest.mark.parametrize("K, d", [(1, 2), (6, 2), (3, 4)])
def test_compiled_objective_matches_reference(objective, K, d):
    layout, theta, X, V = _problem(objective, K, d, seed=3 * K + d)
    J, g = REFERENCE_OBJECTIVES[objective](theta, layout, X, V)
    Jc, gc = COMPILED_OBJECTIVES[objective](theta, layout, X, V)
    assert abs(J - Jc) <= 1e-10 * max(1.0, abs(J))
    np.testing.assert_allclose(gc, g, rtol=1e-10, atol=1e-10)


def test_likelihood_is_the_joint_mixture_density():
    layout, theta, X, V = _problem("likelihood", 3, 2, seed=11)
    p = layout.unpack(theta)
    Sx = np.linalg.inv(p.W.transpose(0, 2, 1) @ p.W)
    Lam = np.linalg.inv(p.V.transpose(0, 2, 1) @ p.V)
    log_p = []
    for k in range(3):
        cov = np.block([[Sx[k], Sx[k] @ p.A[k].T], [p.A[k] @ Sx[k], p.A[k] @ Sx[k] @ p.A[k].T + Lam[k]]])
        mean = np.concatenate([p.mu[k], p.A[k] @ p.mu[k]])
        log_p.append(np.log(p.pi[k]) + multivariate_normal(mean, cov).logpdf(np.hstack([X, V])))
    want = -logsumexp(np.stack(log_p, 1), axis=1).mean()
    assert REFERENCE_OBJECTIVES["likelihood"](theta, layout, X, V)[0] == pytest.approx(want, rel=1e-10)


def test_mse_is_half_the_mean_squared_velocity_error():
    layout, theta, X, V = _problem("mse", 2, 2, seed=5)
    p = layout.unpack(theta)
    a = np.stack([np.log(p.pi[k]) + multivariate_normal(p.mu[k], np.linalg.inv(p.W[k].T @ p.W[k])).logpdf(X)
                  for k in range(2)], 1)
    h = np.exp(a - logsumexp(a, axis=1)[:, None])
    f = np.einsum("nk,kij,nj->ni", h, p.A, X)
    want = 0.5 * np.mean(np.sum((f - V) ** 2, axis=1))
    assert REFERENCE_OBJECTIVES["mse"](theta, layout, X, V)[0] == pytest.approx(want, rel=1e-10)


@pytest.mark.parametrize("objective", ["mse", "likelihood"])
def test_compiled_objective_at_an_absurd_trial_point_is_inf_not_an_exception(objective):
    # a line-search trial point whose Cholesky diagonals underflow: exp(-1000) = 0
    layout, theta, X, V = _problem(objective, 3, 2, seed=5)
    bad = theta.copy()
    bad[layout.slices["W"]] = -1000.0
    J, g = COMPILED_OBJECTIVES[objective](bad, layout, X, V)
    assert J == np.inf and np.all(g == 0.0)
