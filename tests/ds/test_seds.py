import warnings

import numpy as np
import pytest
from scipy.special import logsumexp
from scipy.stats import multivariate_normal

import graspds
from graspds.data import load_lasa
from graspds.ds import SEDS
from graspds.ds.reproduction import reproduction_error
from graspds.errors import DemoError, NotFittedError, ParameterError


@pytest.fixture(scope="module")
def sine():
    return load_lasa("Sine")[0:4]


@pytest.fixture(scope="module")
def seds_sine(sine):
    return SEDS(4, max_iter=150, n_init=1, random_state=0).fit(sine)


def _assert_stable_structure(model, margin_rel=0.0):
    A, b = model.local_linear_systems()
    for k in range(model.n_components_):
        assert np.linalg.eigvalsh(A[k] + A[k].T).max() < -margin_rel
        np.testing.assert_allclose(b[k], -A[k] @ model.attractor, atol=1e-9 * (1 + np.abs(A[k]).max()))


def test_fit_satisfies_the_stability_constraints(seds_sine):
    _assert_stable_structure(seds_sine)
    np.testing.assert_allclose(seds_sine.velocity(seds_sine.attractor), 0.0, atol=1e-9)


def test_mse_fit_beats_its_initial_guess_and_fits_the_data(sine, seds_sine):
    start = SEDS(4, max_iter=1, n_init=1, random_state=0).fit(sine)
    assert seds_sine.loss_ < 0.7 * start.loss_
    V = sine.velocities()
    rel = np.sqrt(np.mean((seds_sine.velocity(sine.positions()) - V) ** 2) / np.mean(V ** 2))
    assert rel < 0.4


def test_likelihood_objective(sine):
    start = SEDS(3, objective="likelihood", max_iter=1, n_init=1, random_state=0).fit(sine)
    m = SEDS(3, objective="likelihood", max_iter=150, n_init=1, random_state=0).fit(sine)
    assert m.loss_ < start.loss_
    _assert_stable_structure(m)
    # the stored joint mixture (data units) is the one whose likelihood was optimised
    # (normalised units): the two differ by the log-Jacobian of the normalisation only
    data = np.hstack([sine.positions(), sine.velocities()])
    log_p = logsumexp(np.stack([np.log(m.priors_[k]) + multivariate_normal(m.means_[k], m.covariances_[k]).logpdf(data)
                                for k in range(3)], axis=1), axis=1)
    s_x = np.sqrt(np.mean((sine.positions() - sine.attractor) ** 2))
    s_v = np.sqrt(np.mean(sine.velocities() ** 2))
    assert -log_p.mean() - 2 * (np.log(s_x) + np.log(s_v)) == pytest.approx(m.loss_, rel=1e-8)


def test_fit_on_arrays_puts_the_attractor_at_the_origin(spiral):
    X, V = spiral
    m = SEDS(2, max_iter=300, n_init=1, random_state=0).fit(X, V)
    np.testing.assert_array_equal(m.attractor, [0.0, 0.0])
    _assert_stable_structure(m)
    assert m.converged_
    np.testing.assert_allclose(m.velocity(X), V, atol=1e-5)  # the spiral is a linear SEDS model


def test_fast_paths_match_the_reference(seds_sine):
    Q = np.random.default_rng(0).uniform(-60, 20, size=(400, 2))
    ref = seds_sine._velocity_batch(Q)
    np.testing.assert_allclose(seds_sine.velocity(Q), ref, rtol=1e-10, atol=1e-10)
    for q, r in zip(Q[:10], ref[:10]):
        np.testing.assert_allclose(seds_sine.step(q, 0.01), r, rtol=1e-10, atol=1e-10)


def test_bic_chooses_k_and_seed_reproduces(spiral):
    X, V = spiral
    kw = dict(max_components=4, max_iter=30, random_state=5)
    a, b = SEDS(**kw).fit(X, V), SEDS(**kw).fit(X, V)
    assert 1 <= a.n_components_ <= 4
    np.testing.assert_array_equal(a.means_, b.means_)


def test_iteration_budget_ends_the_fit_quietly(sine):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = SEDS(2, max_iter=2, n_init=1, random_state=0).fit(sine)
    assert not m.converged_ and m.n_iter_ == 2


def test_restarts_keep_the_best_reproduction(sine):
    one = SEDS(3, max_iter=60, n_init=1, random_state=2).fit(sine)
    three = SEDS(3, max_iter=60, n_init=3, random_state=2).fit(sine)
    # restart 0 of the three is the single-restart model
    assert reproduction_error(three, sine) <= reproduction_error(one, sine)


def test_restarts_on_arrays_keep_the_lowest_loss(sine):
    X, V = sine.positions() - sine.attractor, sine.velocities()
    one = SEDS(3, max_iter=40, n_init=1, random_state=4).fit(X, V)
    three = SEDS(3, max_iter=40, n_init=3, random_state=4).fit(X, V)
    assert three.loss_ <= one.loss_


def test_save_load_round_trip(tmp_path, seds_sine):
    loaded = graspds.load(graspds.save(seds_sine, tmp_path / "seds.npz"))
    assert isinstance(loaded, SEDS)
    assert loaded.get_params() == seds_sine.get_params()
    assert loaded.loss_ == seds_sine.loss_ and loaded.n_iter_ == seds_sine.n_iter_
    Q = np.random.default_rng(1).uniform(-40, 10, size=(50, 2))
    np.testing.assert_array_equal(loaded.velocity(Q), seds_sine.velocity(Q))
    np.testing.assert_array_equal(loaded.step(Q[0], 0.01), seds_sine.step(Q[0], 0.01))


@pytest.mark.parametrize("kwargs, match", [
    (dict(objective="l2"), "objective"),
    (dict(n_components=0), "n_components"),
    (dict(n_components=2.5), "n_components"),
    (dict(max_components=0), "max_components"),
    (dict(stability_margin=0.0), "stability_margin"),
    (dict(reg_covar=-1.0), "reg_covar"),
    (dict(tol=float("nan")), "tol"),
    (dict(max_iter=0), "max_iter"),
    (dict(n_init=0), "n_init"),
])
def test_bad_parameters(spiral, kwargs, match):
    X, V = spiral
    with pytest.raises(ParameterError, match=match):
        SEDS(**kwargs).fit(X, V)


def test_bad_data(spiral):
    X, V = spiral
    with pytest.raises(DemoError, match="too few"):
        SEDS(5).fit(X[:3], V[:3])
    bad = V.copy()
    bad[4, 1] = np.inf
    with pytest.raises(DemoError, match="Xdot sample 4"):
        SEDS(2).fit(X, bad)
    with pytest.raises(DemoError, match="same shape"):
        SEDS(2).fit(X, V[:, :1])
    with pytest.raises(DemoError, match="positions all equal the attractor"):
        SEDS(1).fit(np.zeros_like(X), V)


def test_unfitted_raises():
    with pytest.raises(NotFittedError):
        SEDS().step(np.zeros(2), 0.01)


def test_a_diverged_component_width_is_bounded_with_a_warning():
    """LASA Sharpc without training demo 1, K = 7: the optimiser lets one component's
    inverse-Cholesky diagonal underflow (1.7e-8); the fit bounds it, says so, and the
    model is finite (it raised LinAlgError('Singular matrix') before)."""
    from graspds.bench.lasa import split_dsopt
    from graspds.data import DemoSet, load_lasa
    from graspds.errors import ConvergenceWarning

    train, _ = split_dsopt(load_lasa("Sharpc"))
    demos = DemoSet(tuple(train[i] for i in (1, 2, 3)), attractor=train.attractor)
    with pytest.warns(ConvergenceWarning, match=r"component\(s\) \[1\] diverged"):
        model = SEDS(7, random_state=0).fit(demos)
    assert np.all(np.isfinite(model.velocity(train.positions())))
