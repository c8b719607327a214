"""The compiled GMR conditioning against its NumPy reference (graspds.mixtures.GMR).

The kernel is fed by the library's own packing (:func:`pack_conditional`), so a
bug in the packing cannot pass by being repeated here.
"""

import numpy as np
import pytest

from graspds.mixtures import GMR
from graspds.mixtures._gmr_kernels import (conditional_into, conditional_mean_many, conditional_mean_one,
                                           pack_conditional)


def _mixture(rng, K, D):
    M = rng.normal(size=(K, D, D))
    w = rng.uniform(0.1, 1.0, K)
    return w / w.sum(), rng.normal(size=(K, D)) * 3, M @ M.transpose(0, 2, 1) + 0.2 * np.eye(D)


@pytest.mark.parametrize("K, p, q", [(1, 2, 2), (4, 2, 2), (10, 2, 2), (3, 3, 3), (5, 4, 4),
                                     (4, 1, 3), (3, 3, 1), (2, 2, 5)])
def test_kernels_match_reference(K, p, q):
    rng = np.random.default_rng(K * 100 + p * 10 + q)
    g = GMR(*_mixture(rng, K, p + q), np.arange(p), np.arange(p, p + q))
    X = rng.normal(size=(300, p)) * 5
    X[:5] *= 100.0  # far from every component: log-sum-exp keeps the result finite
    ref = g.predict(X)
    field = pack_conditional(g)
    np.testing.assert_allclose(conditional_mean_many(X, field), ref, rtol=1e-10, atol=1e-10)
    for x, r in zip(X[:20], ref[:20]):
        np.testing.assert_allclose(conditional_mean_one(np.ascontiguousarray(x), field), r, rtol=1e-10, atol=1e-10)


def test_packed_mixtures_share_one_vector():
    """Each mixture of a concatenated vector is read from its own start index."""
    rng = np.random.default_rng(3)
    first = GMR(*_mixture(rng, 3, 3), [0], [1, 2])
    second = GMR(*_mixture(rng, 5, 4), [0, 1], [2, 3])
    head = pack_conditional(first)
    field = np.concatenate([head, pack_conditional(second)])
    x = np.array([0.4, -1.2])
    out, logw = np.empty(2), np.empty(5)
    conditional_into(x, field, head.size, logw, out)
    np.testing.assert_allclose(out, second.predict(x[None])[0], rtol=1e-10, atol=1e-10)
    conditional_into(x[:1], field, 0, logw, out)
    np.testing.assert_allclose(out, first.predict(x[None, :1])[0], rtol=1e-10, atol=1e-10)


def test_far_states_follow_the_nearest_component():
    rng = np.random.default_rng(1)
    g = GMR(*_mixture(rng, 3, 4), [0, 1], [2, 3])
    x = np.array([1e4, -1e4])
    v = conditional_mean_one(x, pack_conditional(g))
    assert np.all(np.isfinite(v))
    k = int(np.argmax(g.responsibilities(x[None])[0]))
    np.testing.assert_allclose(v, g.slopes[k] @ x + g.offsets[k], rtol=1e-9)
