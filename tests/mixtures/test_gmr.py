import gmr as gmr_package
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.errors import ParameterError
from graspds.mixtures import GMR, GaussianMixture, gmr
from graspds.mixtures.gmr import joint_from_conditional


def _random_mixture(rng, K, D):
    w = rng.uniform(0.2, 1.0, K)
    M = rng.normal(size=(K, D, D))
    return w / w.sum(), rng.normal(size=(K, D)) * 3, M @ M.transpose(0, 2, 1) + 0.3 * np.eye(D)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), K=st.integers(1, 6), D=st.integers(2, 5), data=st.data())
def test_predictions_equal_the_gmr_package(seed, K, D, data):
    rng = np.random.default_rng(seed)
    w, mu, cov = _random_mixture(rng, K, D)
    n_in = data.draw(st.integers(1, D - 1))
    in_idx = sorted(rng.choice(D, n_in, replace=False).tolist())
    out_idx = [i for i in range(D) if i not in in_idx]
    X = rng.normal(size=(40, n_in)) * 4
    ours = GMR(w, mu, cov, in_idx, out_idx).predict(X)
    theirs = gmr_package.GMM(K, w, mu, cov).predict(np.array(in_idx), X)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-8)


def test_conditional_covariance_equals_the_gmr_package():
    rng = np.random.default_rng(3)
    w, mu, cov = _random_mixture(rng, 4, 4)
    in_idx, out_idx = [0, 2], [1, 3]
    X = rng.normal(size=(10, 2)) * 2
    mean, C = GMR(w, mu, cov, in_idx, out_idx).predict(X, return_cov=True)
    ref = gmr_package.GMM(4, w, mu, cov)
    for n in range(10):
        c = ref.condition(np.array(in_idx), X[n])
        m = c.priors @ c.means
        second = sum(p * (S + np.outer(v, v)) for p, v, S in zip(c.priors, c.means, c.covariances))
        np.testing.assert_allclose(mean[n], m, atol=1e-8)
        np.testing.assert_allclose(C[n], second - np.outer(m, m), atol=1e-8)


def test_output_order_follows_out_idx():
    rng = np.random.default_rng(4)
    w, mu, cov = _random_mixture(rng, 3, 3)
    X = rng.normal(size=(5, 1))
    a = GMR(w, mu, cov, [1], [0, 2]).predict(X)
    b = GMR(w, mu, cov, [1], [2, 0]).predict(X)
    np.testing.assert_allclose(a[:, ::-1], b, atol=1e-12)


def test_single_component_is_linear_regression():
    cov = np.array([[[2.0, 0.6], [0.6, 1.0]]])
    mu = np.array([[1.0, -1.0]])
    X = np.array([[0.0], [1.0], [3.0]])
    mean, C = GMR([1.0], mu, cov, [0], [1]).predict(X, return_cov=True)
    np.testing.assert_allclose(mean[:, 0], -1.0 + 0.3 * (X[:, 0] - 1.0))
    np.testing.assert_allclose(C[:, 0, 0], 1.0 - 0.6 * 0.6 / 2.0)


def test_gmr_function_uses_a_fitted_mixture():
    rng = np.random.default_rng(5)
    x = rng.uniform(-3, 3, 400)
    X = np.column_stack([x, np.sin(x) + 0.05 * rng.normal(size=400)])
    g = GaussianMixture(6, random_state=0).fit(X)
    y = gmr(g, x[:, None], [0], [1])
    assert np.sqrt(np.mean((y[:, 0] - np.sin(x)) ** 2)) < 0.1


@pytest.mark.parametrize("in_idx, out_idx, match", [
    ([0], [0], "overlap"),
    ([0, 0], [1], "distinct"),
    ([3], [1], "distinct"),
    ([], [1], "non-empty"),
    ([0.5], [1], "integer"),
])
def test_bad_splits(in_idx, out_idx, match):
    rng = np.random.default_rng(6)
    w, mu, cov = _random_mixture(rng, 2, 3)
    with pytest.raises(ParameterError, match=match):
        GMR(w, mu, cov, in_idx, out_idx)


def test_bad_parameters_and_queries():
    rng = np.random.default_rng(7)
    w, mu, cov = _random_mixture(rng, 2, 3)
    with pytest.raises(ParameterError, match="weights"):
        GMR(-w, mu, cov, [0], [1])
    with pytest.raises(ParameterError, match="covariances"):
        GMR(w, mu, cov[:, :2, :2], [0], [1])
    model = GMR(w, mu, cov, [0, 1], [2])
    with pytest.raises(ParameterError, match="2 features"):
        model.predict(np.zeros((3, 1)))
    with pytest.raises(ParameterError, match="NaN"):
        model.predict(np.array([[0.0, np.inf]]))


def test_joint_from_conditional_is_inverted_by_conditioning():
    rng = np.random.default_rng(7)
    K, p, q = 3, 2, 3
    M = rng.normal(size=(K, p, p))
    S = M @ M.transpose(0, 2, 1) + 0.1 * np.eye(p)
    N = rng.normal(size=(K, q, q))
    L = N @ N.transpose(0, 2, 1) + 0.1 * np.eye(q)
    m, B, c = rng.normal(size=(K, p)), rng.normal(size=(K, q, p)), rng.normal(size=(K, q))
    means, covs = joint_from_conditional(m, S, B, c, L)
    g = GMR(np.full(K, 1.0 / K), means, covs, np.arange(p), np.arange(p, p + q))
    np.testing.assert_allclose(g.in_means, m, atol=1e-12)
    np.testing.assert_allclose(g.slopes, B, atol=1e-10)
    np.testing.assert_allclose(g.offsets, c, atol=1e-10)
    np.testing.assert_allclose(g.cond_covariances, L, atol=1e-10)
