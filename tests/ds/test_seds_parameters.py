import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.ds.seds_parameters import SEDSLayout


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), K=st.integers(1, 5), d=st.integers(1, 4),
       margin=st.sampled_from([1e-6, 1e-2, 0.5]), noise=st.booleans())
def test_every_vector_is_a_feasible_seds_model(seed, K, d, margin, noise):
    layout = SEDSLayout(K, d, margin, noise)
    theta = np.random.default_rng(seed).normal(size=layout.size) * 3
    p = layout.unpack(theta)
    np.testing.assert_allclose(p.pi.sum(), 1.0)
    assert np.all(p.pi > 0)
    for k in range(K):
        assert np.linalg.eigvalsh(p.A[k] + p.A[k].T).max() <= -2 * margin * (1 - 1e-9)
        assert np.all(np.diag(p.W[k]) > 0) and np.allclose(np.triu(p.W[k], 1), 0)
        if noise:
            assert np.all(np.diag(p.V[k]) > 0)
    assert (p.V is None) != noise


def test_pack_inverts_unpack():
    rng = np.random.default_rng(0)
    layout = SEDSLayout(3, 3, 1e-2, True)
    theta = rng.normal(size=layout.size)
    p = layout.unpack(theta)
    again = layout.unpack(layout.pack(p.pi, p.mu, p.W, p.A, p.V))
    for name in ("pi", "mu", "W", "A", "V"):
        np.testing.assert_allclose(getattr(again, name), getattr(p, name), atol=1e-10)


def test_projection_reaches_the_stable_set_and_keeps_stable_matrices():
    rng = np.random.default_rng(1)
    layout = SEDSLayout(4, 2, 1e-2, False)
    A = rng.normal(size=(4, 2, 2)) * 3
    P = layout.project_stable(A)
    for k in range(4):
        assert np.linalg.eigvalsh(P[k] + P[k].T).max() <= -4e-2 + 1e-12
        np.testing.assert_allclose(P[k] - P[k].T, A[k] - A[k].T)
    stable = np.array([[[-1.0, 2.0], [-2.0, -3.0]]])
    np.testing.assert_allclose(SEDSLayout(1, 2, 1e-2, False).project_stable(stable), stable)
