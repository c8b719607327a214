import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspds
from graspds.errors import ConvergenceWarning, NotFittedError, ParameterError
from graspds.mixtures import GMR, AnchoredGaussianMixture, GaussianMixture
from graspds.mixtures.constrained import anchor_weights, constrained_regressions
from graspds.mixtures.moments import residual_covariances


def _curve(rng, n=300, p=1, q=2, offset=0.0):
    """Samples ``[u, y]`` of a smooth curve ``y(u)`` plus noise; ``y(0) = offset``."""
    U = rng.uniform(0.0, 2.0, size=(n, p))
    a = rng.normal(size=(3, q))
    s = U.sum(axis=1, keepdims=True)
    Y = a[0] * s + a[1] * np.sin(3.0 * s) + a[2] * s ** 2 + offset + 0.1 * rng.normal(size=(n, q))
    return np.hstack([U, Y])


def _anchor_mean(g, p):
    D = g.means_.shape[1]
    return GMR(g.weights_, g.means_, g.covariances_, np.arange(p), np.arange(p, D)).predict(np.zeros((1, p)))[0]


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), K=st.integers(1, 6), p=st.integers(1, 3), q=st.integers(1, 3),
       offset=st.floats(-1.0, 1.0), max_iter=st.integers(1, 30))
def test_constraint_holds_after_every_iteration(seed, K, p, q, offset, max_iter):
    X = _curve(np.random.default_rng(seed), n=120, p=p, q=q, offset=offset)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        g = AnchoredGaussianMixture(K, n_inputs=p, max_iter=max_iter, random_state=seed).fit(X)
    assert np.abs(_anchor_mean(g, p)).max() <= 1e-9
    np.testing.assert_allclose(g.anchor_mean(), _anchor_mean(g, p), atol=1e-12)
    assert g.weights_.sum() == pytest.approx(1.0)


def test_unconstrained_fit_violates_what_the_anchored_one_keeps():
    X = _curve(np.random.default_rng(0), offset=0.5)
    free = GaussianMixture(3, random_state=0).fit(X)
    anchored = AnchoredGaussianMixture(3, random_state=0).fit(X)
    assert np.abs(_anchor_mean(free, 1)).max() > 0.2
    assert np.abs(anchored.anchor_mean()).max() < 1e-12


@pytest.mark.parametrize("K", [1, 2, 3])
def test_likelihood_matches_unconstrained_on_data_that_satisfy_the_constraint(K):
    rng = np.random.default_rng(K)
    u = rng.uniform(0.0, 1.5, size=(400, 1))
    X = np.hstack([u, u * [0.7, -1.2] + 0.05 * rng.normal(size=(400, 2))])
    anchored = AnchoredGaussianMixture(K, tol=1e-6, max_iter=500, random_state=0).fit(X)
    free = GaussianMixture(K, tol=1e-6, max_iter=500, random_state=0).fit(X)
    assert anchored.converged_
    assert abs(free.lower_bound_ - anchored.lower_bound_) < 0.02
    assert anchored.lower_bound_ == pytest.approx(anchored.score(X))


def test_constrained_regression_is_the_lagrange_solution():
    """The closed form equals a direct KKT solve of the weighted least squares."""
    rng = np.random.default_rng(4)
    n, p, q, K = 60, 2, 2, 3
    U, Y = rng.normal(size=(n, p)) + 1.0, rng.normal(size=(n, q))
    resp = rng.dirichlet(np.ones(K), size=n)
    nk = resp.sum(0)
    m = resp.T @ U / nk[:, None]
    S = np.stack([(resp[:, k, None] * (U - m[k])).T @ (U - m[k]) / nk[k] for k in range(K)])
    w = anchor_weights(nk / n, m, S)
    noise = np.stack([np.eye(q) * (k + 1.0) for k in range(K)])
    A, b = constrained_regressions(U, Y, resp, m, S, w, noise, 0.0)
    # Direct KKT system over vec(B_k) (row-major) and lambda.
    Z = np.hstack([U, np.ones((n, 1))])
    r = p + 1
    H = np.zeros((K * q * r + q, K * q * r + q))
    rhs = np.zeros(K * q * r + q)
    for k in range(K):
        Li = np.linalg.inv(noise[k])
        G = (resp[:, k, None] * Z).T @ Z
        sl = slice(k * q * r, (k + 1) * q * r)
        H[sl, sl] = np.kron(Li, G)
        rhs[sl] = (Li @ ((resp[:, k, None] * Y).T @ Z)).ravel()
        for i in range(q):
            H[-q + i, k * q * r + i * r + p] = w[k]
            H[k * q * r + i * r + p, -q + i] = w[k]
    sol = np.linalg.solve(H, rhs)
    B = sol[:-q].reshape(K, q, r)
    np.testing.assert_allclose(A, B[:, :, :p], atol=1e-10)
    np.testing.assert_allclose(b, B[:, :, p], atol=1e-10)
    assert np.abs(w @ b).max() < 1e-12


def test_noise_prior_keeps_components_finite_on_violating_data():
    X = _curve(np.random.default_rng(25), offset=0.5)
    fit = dict(tol=1e-8, max_iter=300, random_state=25)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        with pytest.raises(ParameterError, match="not positive definite"):
            AnchoredGaussianMixture(5, noise_prior=0.0, **fit).fit(X)  # L_k diverges (module docstring)
        g = AnchoredGaussianMixture(5, **fit).fit(X)
    assert np.abs(g.anchor_mean()).max() < 1e-9
    assert np.linalg.eigvalsh(g.covariances_).max() < 1e2


def test_residual_covariance_prior_is_a_pseudo_sample_average():
    U = np.zeros((4, 1))
    Y = np.array([[1.0], [-1.0], [1.0], [-1.0]])
    resp = np.ones((4, 1))
    L0 = residual_covariances(U, Y, resp, np.zeros((1, 1, 1)), np.zeros((1, 1)), 0.0)
    L1 = residual_covariances(U, Y, resp, np.zeros((1, 1, 1)), np.zeros((1, 1)), 0.0, (4.0, np.eye(1) * 3.0))
    assert L0[0, 0, 0] == pytest.approx(1.0)
    assert L1[0, 0, 0] == pytest.approx((4.0 + 4.0 * 3.0) / 8.0)


def test_bic_mode_and_parameter_count():
    X = _curve(np.random.default_rng(2), q=2)
    g = AnchoredGaussianMixture("bic", max_components=4, random_state=0).fit(X)
    assert g.bic_scores_.shape == (4,)
    assert g._n_parameters(3, 3) == GaussianMixture._n_parameters(3, 3) - 2
    assert np.abs(g.anchor_mean()).max() < 1e-12


def test_save_load_round_trip(tmp_path):
    X = _curve(np.random.default_rng(3))
    g = AnchoredGaussianMixture(3, random_state=0).fit(X)
    h = graspds.load(graspds.save(g, tmp_path / "agm.npz"))
    assert isinstance(h, AnchoredGaussianMixture) and h.n_inputs == 1
    np.testing.assert_array_equal(h.covariances_, g.covariances_)
    np.testing.assert_allclose(h.score_samples(X), g.score_samples(X), rtol=1e-13)


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_inputs=0), "n_inputs"), (dict(n_inputs=3), "n_inputs"), (dict(n_inputs=1.5), "n_inputs"),
    (dict(noise_prior=-1.0), "noise_prior"), (dict(noise_prior=np.nan), "noise_prior"),
    (dict(reg_covar=-1.0), "reg_covar"),
])
def test_bad_parameters(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        AnchoredGaussianMixture(2, **kwargs).fit(_curve(np.random.default_rng(0)))


def test_unfitted_use():
    with pytest.raises(NotFittedError):
        AnchoredGaussianMixture(2).anchor_mean()
