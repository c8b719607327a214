"""Compiled GMR velocity kernels against the NumPy reference (graspds.mixtures.GMR)."""

import numpy as np
import pytest

from graspds.ds._gmr_kernels import gmr_velocity_many, gmr_velocity_one, pack_field
from graspds.mixtures import GMR


def _mixture(rng, K, d):
    M = rng.normal(size=(K, 2 * d, 2 * d))
    w = rng.uniform(0.1, 1.0, K)
    return w / w.sum(), rng.normal(size=(K, 2 * d)) * 3, M @ M.transpose(0, 2, 1) + 0.2 * np.eye(2 * d)


def _kernel_args(g):
    log_norm = g.log_weights + np.log(np.diagonal(g.in_inv_chol, axis1=1, axis2=2)).sum(1)
    return pack_field(log_norm, g.in_means, g.in_inv_chol, g.slopes, g.offsets)


@pytest.mark.parametrize("K, d", [(1, 2), (4, 2), (10, 2), (3, 3), (5, 4)])
def test_kernels_match_reference(K, d):
    rng = np.random.default_rng(K * 10 + d)
    g = GMR(*_mixture(rng, K, d), np.arange(d), np.arange(d, 2 * d))
    X = rng.normal(size=(300, d)) * 5
    X[:5] *= 100.0  # far from every component: log-sum-exp keeps the result finite
    ref = g.predict(X)
    args = _kernel_args(g)
    np.testing.assert_allclose(gmr_velocity_many(X, args), ref, rtol=1e-10, atol=1e-10)
    for x, r in zip(X[:20], ref[:20]):
        np.testing.assert_allclose(gmr_velocity_one(np.ascontiguousarray(x), args), r, rtol=1e-10, atol=1e-10)


def test_far_states_follow_the_nearest_component():
    rng = np.random.default_rng(1)
    g = GMR(*_mixture(rng, 3, 2), [0, 1], [2, 3])
    x = np.array([1e4, -1e4])
    v = gmr_velocity_one(x, _kernel_args(g))
    assert np.all(np.isfinite(v))
    k = int(np.argmax(g.responsibilities(x[None])[0]))
    np.testing.assert_allclose(v, g.slopes[k] @ x + g.offsets[k], rtol=1e-9)
