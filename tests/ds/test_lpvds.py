"""LPV-DS: stability by construction (QLF and P-QLF), fast path vs reference, peers, files, bad input."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.mixture import GaussianMixture as SklearnGaussianMixture

import graspds
from graspds.data import load_lasa, subsample
from graspds.ds import LPVDS
from graspds.ds.lpvds_optimisation import lyapunov_matrix_from_data, lyapunov_rates
from graspds.errors import DemoError, NotFittedError, ParameterError

from .conftest import SPIRAL

OPTIONS = [(c, v) for c in ("gmm", "directional") for v in ("qlf", "pqlf")]


@pytest.fixture(scope="module")
def sshape():
    return subsample(load_lasa("Sshape")[0:4], 2)


@pytest.fixture(scope="module")
def fitted(sshape):
    return {opt: LPVDS(6, clustering=opt[0], lyapunov=opt[1], random_state=0).fit(sshape) for opt in OPTIONS}


@pytest.mark.parametrize("option", OPTIONS)
def test_solved_systems_satisfy_the_lyapunov_condition(fitted, option):
    model = fitted[option]
    A, b = model.local_linear_systems()
    assert np.all(lyapunov_rates(A, model.P_) < 0.0)
    assert np.all(np.linalg.eigvalsh(model.P_) > 0.0)
    if option[1] == "qlf":
        np.testing.assert_array_equal(model.P_, np.eye(2))
    np.testing.assert_allclose(b, -np.einsum("kij,j->ki", A, model.attractor), atol=1e-12)
    np.testing.assert_allclose(model.velocity(model.attractor), 0.0, atol=1e-9)


@pytest.mark.parametrize("option", OPTIONS)
def test_fit_follows_the_demonstrations(fitted, sshape, option):
    V = sshape.velocities()
    rel = np.sqrt(np.mean((fitted[option].velocity(sshape.positions()) - V) ** 2) / np.mean(V ** 2))
    assert rel < 0.5


def test_pqlf_fits_no_worse_than_qlf(fitted, sshape):
    """P-QLF's feasible set contains QLF's whenever P = I is optimal; on the S its learned P
    makes room for a better fit."""
    V, X = sshape.velocities(), sshape.positions()
    for c in ("gmm", "directional"):
        e_q = np.mean((fitted[(c, "qlf")].velocity(X) - V) ** 2)
        e_p = np.mean((fitted[(c, "pqlf")].velocity(X) - V) ** 2)
        assert e_p <= 1.05 * e_q


@pytest.mark.slow
@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), scale=st.floats(0.01, 100.0))
def test_lyapunov_function_decreases_everywhere(fitted, sshape, seed, scale):
    """``V = (x - x*)^T P (x - x*)`` decreases along the field at random states of any scale."""
    lo, hi = sshape.positions().min(0), sshape.positions().max(0)
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    X = np.random.default_rng(seed).uniform(centre - scale * half, centre + scale * half, size=(200, 2))
    for model in fitted.values():
        e = X - model.attractor
        assert np.all(np.einsum("ni,ij,nj->n", e, model.P_, model.velocity(X)) < 0.0)


@pytest.mark.slow
@pytest.mark.parametrize("option", [("gmm", "qlf"), ("directional", "pqlf")])
def test_random_starts_all_converge(fitted, sshape, option):
    model = fitted[option]
    lo, hi = sshape.positions().min(0), sshape.positions().max(0)
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    X0 = np.random.default_rng(1).uniform(centre - 3 * half, centre + 3 * half, size=(300, 2))
    out = model.rollout_batch(X0, dt=0.01, max_steps=8000, tol=0.1, method="rk4")
    assert out.converged.all(), f"{(~out.converged).sum()} of 300 starts did not converge"


def test_compiled_path_matches_numpy_reference(fitted):
    rng = np.random.default_rng(3)
    for model in fitted.values():
        X = rng.uniform(-60, 20, size=(200, 2))
        X[:3] *= 1e3  # far from every component
        ref = model._velocity_batch(X)
        np.testing.assert_allclose(model.velocity(X), ref, rtol=1e-10, atol=1e-10)
        for x, r in zip(X[:20], ref[:20]):
            np.testing.assert_allclose(model.step(np.ascontiguousarray(x), 0.01), r, rtol=1e-10, atol=1e-10)


def test_mixing_matches_scikit_learn_posteriors(fitted):
    """Peer check: gamma_k(x) equals scikit-learn's GaussianMixture.predict_proba for the
    same weights, means and covariances."""
    model = fitted[("directional", "pqlf")]
    peer = SklearnGaussianMixture(model.n_components_)
    peer.weights_, peer.means_, peer.covariances_ = model.priors_, model.means_, model.covariances_
    peer.precisions_cholesky_ = np.linalg.inv(np.linalg.cholesky(model.covariances_)).transpose(0, 2, 1)
    X = np.random.default_rng(0).uniform(-50, 10, size=(300, 2))
    np.testing.assert_allclose(model.responsibilities(X), peer.predict_proba(X), atol=1e-10)


def test_recovers_a_stable_linear_system(spiral):
    """One component on data of a stable spiral (inside the QLF set): the least-squares
    optimum is feasible, so the constrained fit returns the system itself."""
    X, V = spiral
    model = LPVDS(1, lyapunov="qlf").fit(X, V)
    np.testing.assert_allclose(model.A_[0], SPIRAL, atol=1e-4)
    np.testing.assert_allclose(model.attractor, 0.0)


def test_learned_lyapunov_matrix_is_normalised_and_positive_definite(sshape):
    X = sshape.positions() - sshape.attractor
    P = lyapunov_matrix_from_data(X, sshape.velocities())
    assert P.shape == (2, 2) and np.allclose(P, P.T)
    assert np.trace(P) == pytest.approx(2.0)
    assert np.linalg.eigvalsh(P).min() > 0.0


def test_bic_chooses_k(sshape):
    model = LPVDS(clustering="gmm", max_components=4, random_state=0).fit(sshape)
    assert 1 <= model.n_components_ <= 4


def test_save_and_load(fitted, tmp_path):
    model = fitted[("directional", "pqlf")]
    path = graspds.save(model, tmp_path / "lpvds.npz")
    loaded = graspds.load(path)
    assert isinstance(loaded, LPVDS) and loaded.get_params() == model.get_params()
    X = np.random.default_rng(0).uniform(-40, 10, size=(50, 2))
    np.testing.assert_array_equal(loaded.velocity(X), model.velocity(X))
    np.testing.assert_array_equal(loaded.step(np.ascontiguousarray(X[0]), 0.01), model.step(X[0], 0.01))


def test_sklearn_contract():
    m = LPVDS(3, lyapunov="qlf", stability_margin=0.05)
    assert m.get_params()["stability_margin"] == 0.05
    with pytest.raises(NotFittedError):
        m.velocity(np.zeros(2))
    with pytest.raises(NotFittedError):
        m.step(np.zeros(2), 0.01)


@pytest.mark.parametrize("kwargs, match", [
    (dict(clustering="kmeans"), "clustering"),
    (dict(lyapunov="sos"), "lyapunov"),
    (dict(stability_margin=-1.0), "stability_margin"),
    (dict(direction_weight=0.0), "direction_weight"),
    (dict(n_components=0), "n_components"),
])
def test_bad_parameters(spiral, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        LPVDS(**kwargs).fit(*spiral)


def test_bad_data(spiral):
    X, V = spiral
    bad = X.copy()
    bad[7, 1] = np.nan
    with pytest.raises(DemoError, match="sample 7"):
        LPVDS(2).fit(bad, V)
    with pytest.raises(DemoError, match="same shape"):
        LPVDS(2).fit(X, V[:-1])
    with pytest.raises(DemoError, match="too few"):
        LPVDS(5).fit(X[:3], V[:3])
    with pytest.raises(DemoError, match="no motion"):
        LPVDS(1).fit(X, np.zeros_like(V))


def test_margin_is_enforced_when_the_solver_misses_it(spiral):
    """A margin the solver cannot meet exactly within its tolerance is restored by the
    documented shift, with a warning (never silently)."""
    X, V = spiral
    model = LPVDS(1, lyapunov="qlf", stability_margin=1e-2).fit(X, V)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        A = model._enforce_margin(np.array([[[0.0, 1.0], [-1.0, 0.0]]]), np.eye(2))
    assert any("margin" in str(w.message) for w in caught)
    assert lyapunov_rates(A, np.eye(2))[0] == pytest.approx(-2e-2)
