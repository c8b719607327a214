import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.planning import IncrementalNearest


@settings(max_examples=30, deadline=None)
@given(st.integers(1, 400), st.integers(1, 4), st.integers(0, 2**31 - 1))
def test_nearest_matches_brute_force_at_every_size(n, d, seed):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(n, d))
    nn = IncrementalNearest(d, capacity=2)
    for k, p in enumerate(pts):
        nn.add(p)
        if k % 37 == 0 or k == n - 1:
            q = rng.normal(size=d)
            i, dist = nn.nearest(q)
            brute = np.linalg.norm(pts[: k + 1] - q, axis=1)
            assert dist == pytest.approx(np.min(brute), rel=1e-12)
            assert brute[i] == pytest.approx(np.min(brute), rel=1e-12)
            kk = nn.k_nearest(q, 5)
            np.testing.assert_allclose(np.sort(brute)[: len(kk)], brute[kk])
    np.testing.assert_array_equal(nn.points, pts)
