import numpy as np
import pytest
from scipy.stats import multivariate_normal

from graspds.errors import ParameterError
from graspds.mixtures.gaussian import inverse_cholesky, log_gaussians


def _random_spd(rng, K, D):
    M = rng.normal(size=(K, D, D))
    return M @ M.transpose(0, 2, 1) + 0.1 * np.eye(D)


def test_inverse_cholesky_whitens_and_is_lower_triangular():
    rng = np.random.default_rng(0)
    S = _random_spd(rng, 4, 3)
    W = inverse_cholesky(S)
    for k in range(4):
        np.testing.assert_allclose(W[k] @ S[k] @ W[k].T, np.eye(3), atol=1e-10)
        assert np.all(W[k][np.triu_indices(3, 1)] == 0.0)


def test_log_gaussians_match_scipy():
    rng = np.random.default_rng(1)
    S = _random_spd(rng, 3, 4)
    mu = rng.normal(size=(3, 4))
    X = rng.normal(size=(20, 4)) * 2
    got = log_gaussians(X, mu, inverse_cholesky(S))
    want = np.stack([multivariate_normal(mu[k], S[k]).logpdf(X) for k in range(3)], axis=1)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-10)


def test_non_positive_definite_covariance_is_named():
    S = np.stack([np.eye(2), np.array([[1.0, 2.0], [2.0, 1.0]])])
    with pytest.raises(ParameterError, match="component 1"):
        inverse_cholesky(S)
