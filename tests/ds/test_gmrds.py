import numpy as np
import pytest

import graspds
from graspds.data import load_lasa
from graspds.ds import GMRDS
from graspds.errors import DemoError, NotFittedError, ParameterError


def test_fit_on_arrays_reproduces_the_training_velocities(spiral):
    X, V = spiral
    m = GMRDS(6, random_state=0).fit(X, V)
    assert m.n_components_ == 6 and m.dim == 2
    np.testing.assert_array_equal(m.attractor, [0.0, 0.0])
    err = np.sqrt(np.mean((m.velocity(X) - V) ** 2)) / np.sqrt(np.mean(V ** 2))
    assert err < 0.1


def test_fast_paths_match_the_reference(spiral):
    X, V = spiral
    m = GMRDS(5, random_state=0).fit(X, V)
    Q = np.random.default_rng(0).uniform(-20, 20, size=(500, 2))
    ref = m._velocity_batch(Q)
    np.testing.assert_allclose(m.velocity(Q), ref, rtol=1e-10, atol=1e-10)
    for q, r in zip(Q[:10], ref[:10]):
        np.testing.assert_allclose(m.step(q, 0.001), r, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(m.velocity(q), r, rtol=1e-10, atol=1e-10)


def test_local_linear_systems_are_the_gmr_of_eq_2_6(spiral):
    X, V = spiral
    m = GMRDS(3, random_state=0).fit(X, V)
    A, b = m.local_linear_systems()
    S = m.covariances_
    for k in range(3):
        np.testing.assert_allclose(A[k], S[k, 2:, :2] @ np.linalg.inv(S[k, :2, :2]), atol=1e-9)
        np.testing.assert_allclose(b[k], m.means_[k, 2:] - A[k] @ m.means_[k, :2], atol=1e-9)
    h = m.responsibilities(X[:7])
    np.testing.assert_allclose(h.sum(1), 1.0)
    np.testing.assert_allclose(m.velocity(X[:7]), np.einsum("nk,nki->ni", h, np.einsum("kij,nj->nki", A, X[:7]) + b),
                               atol=1e-9)


def test_fit_on_a_demoset_uses_its_attractor():
    demos = load_lasa("Sine")[0:2]
    m = GMRDS(random_state=0, max_components=4).fit(demos)
    assert 1 <= m.n_components_ <= 4
    np.testing.assert_array_equal(m.attractor, demos.attractor)


def test_bic_selection_and_seed(spiral):
    X, V = spiral
    a = GMRDS(None, max_components=5, random_state=3).fit(X, V)
    b = GMRDS(None, max_components=5, random_state=3).fit(X, V)
    assert 1 <= a.n_components_ <= 5
    np.testing.assert_array_equal(a.means_, b.means_)


def test_save_load_round_trip(tmp_path, spiral):
    X, V = spiral
    m = GMRDS(4, random_state=0).fit(X, V)
    loaded = graspds.load(graspds.save(m, tmp_path / "gmrds.npz"))
    assert isinstance(loaded, GMRDS)
    assert loaded.get_params() == m.get_params()
    Q = X[::37]
    np.testing.assert_array_equal(loaded.velocity(Q), m.velocity(Q))
    np.testing.assert_array_equal(loaded.step(Q[0], 0.01), m.step(Q[0], 0.01))


def test_bad_input(spiral):
    X, V = spiral
    with pytest.raises(DemoError, match="same shape"):
        GMRDS(2).fit(X, V[:-1])
    with pytest.raises(DemoError, match=r"shape \(N, d\)"):
        GMRDS(2).fit(X[:, 0], V[:, 0])
    bad = X.copy()
    bad[11, 0] = np.nan
    with pytest.raises(DemoError, match="X sample 11"):
        GMRDS(2).fit(bad, V)
    with pytest.raises(DemoError, match="too few"):
        GMRDS(8).fit(X[:5], V[:5])
    with pytest.raises(DemoError, match="velocities are all zero"):
        GMRDS(1).fit(X, np.zeros_like(V))
    with pytest.raises(ParameterError, match="DemoSet"):
        GMRDS(2).fit(X)
    with pytest.raises(ParameterError, match="n_components"):
        GMRDS(0).fit(X, V)
    with pytest.raises(ParameterError, match="not both"):
        GMRDS(2).fit(load_lasa("Sine"), V)


def test_unfitted_raises():
    with pytest.raises(NotFittedError):
        GMRDS().velocity([0.0, 0.0])


def test_step_refuses_a_state_of_the_wrong_length(spiral):
    X, V = spiral
    m = GMRDS(3, random_state=0).fit(X, V)
    with pytest.raises(ParameterError, match=r"shape \(2,\)"):
        m.step(np.zeros(3), 0.001)
