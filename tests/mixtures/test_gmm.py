import warnings

import numpy as np
import pytest
from scipy.special import logsumexp
from scipy.stats import multivariate_normal
from sklearn.mixture import GaussianMixture as SkGaussianMixture

import graspds
from graspds.errors import ConvergenceWarning, NotFittedError, ParameterError
from graspds.mixtures import GaussianMixture


def _blobs(seed=0, n=200):
    rng = np.random.default_rng(seed)
    centres = np.array([[0.0, 0.0, 0.0], [8.0, 0.0, 1.0], [0.0, 8.0, -2.0]])
    scales = [1.0, 0.5, 1.5]
    return np.vstack([rng.normal(size=(n, 3)) * s + c for c, s in zip(centres, scales)])


def test_em_matches_sklearn_on_separated_data():
    X = _blobs()
    ours = GaussianMixture(3, random_state=0).fit(X)
    theirs = SkGaussianMixture(3, random_state=0).fit(X)
    assert ours.converged_
    assert abs(ours.score(X) - theirs.score(X)) < 1e-3
    assert abs(ours.bic(X) - theirs.bic(X)) < 2.0
    order = np.argsort(ours.means_[:, 0] + 10 * ours.means_[:, 1])
    order_sk = np.argsort(theirs.means_[:, 0] + 10 * theirs.means_[:, 1])
    np.testing.assert_allclose(ours.means_[order], theirs.means_[order_sk], atol=1e-2)
    np.testing.assert_allclose(ours.weights_.sum(), 1.0)


def test_densities_are_consistent():
    X = _blobs(1)
    g = GaussianMixture(3, random_state=1).fit(X)
    want = logsumexp(np.stack([np.log(g.weights_[k]) + multivariate_normal(g.means_[k], g.covariances_[k]).logpdf(X)
                               for k in range(3)], axis=1), axis=1)
    np.testing.assert_allclose(g.score_samples(X), want, rtol=1e-12)
    np.testing.assert_allclose(g.predict_proba(X).sum(1), 1.0)
    assert g.predict(X).shape == (X.shape[0],)
    assert g.lower_bound_ == pytest.approx(g.score(X))


def test_bic_mode_picks_the_true_number_of_blobs():
    X = _blobs(2)
    g = GaussianMixture("bic", max_components=6, random_state=0).fit(X)
    assert g.n_components_ == 3
    assert g.bic_scores_.shape == (6,)
    assert g.bic_scores_[2] == pytest.approx(g.bic(X))
    assert GaussianMixture(2, random_state=0).fit(X).bic_scores_ is None


def test_fixed_seed_reproduces():
    X = _blobs(3)
    a = GaussianMixture(4, random_state=7).fit(X)
    b = GaussianMixture(4, random_state=7).fit(X)
    np.testing.assert_array_equal(a.means_, b.means_)


def test_reg_covar_keeps_degenerate_data_positive_definite():
    X = np.vstack([np.zeros((20, 2)), np.ones((20, 2))])
    g = GaussianMixture(2, reg_covar=1e-4, random_state=0).fit(X)
    for S in g.covariances_:
        np.testing.assert_allclose(S, 1e-4 * np.eye(2), atol=1e-12)
    assert np.all(np.isfinite(g.score_samples(X)))


def test_iteration_limit_warns():
    X = _blobs(4)
    with pytest.warns(ConvergenceWarning, match="max_iter=1"):
        g = GaussianMixture(3, max_iter=1, tol=1e-12, random_state=0).fit(X)
    assert not g.converged_


def test_no_warning_when_converged():
    with warnings.catch_warnings():
        warnings.simplefilter("error", ConvergenceWarning)
        GaussianMixture(3, random_state=0).fit(_blobs(5))


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_components=0), "n_components"),
    (dict(n_components="aic"), "n_components"),
    (dict(n_components=2, reg_covar=-1.0), "reg_covar"),
    (dict(n_components=2, tol=0.0), "tol"),
    (dict(n_components=2, max_iter=0), "max_iter"),
])
def test_bad_parameters(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        GaussianMixture(**kwargs).fit(_blobs())


def test_bad_samples():
    X = _blobs()
    X[5, 1] = np.nan
    with pytest.raises(ParameterError, match="sample 5"):
        GaussianMixture(2).fit(X)
    with pytest.raises(ParameterError, match="shape"):
        GaussianMixture(2).fit(np.zeros(10))
    with pytest.raises(ParameterError, match="too few"):
        GaussianMixture(5).fit(np.zeros((3, 2)))
    g = GaussianMixture(2, random_state=0).fit(_blobs())
    with pytest.raises(ParameterError, match="3 features"):
        g.score_samples(np.zeros((4, 2)))


def test_unfitted_use_raises():
    with pytest.raises(NotFittedError):
        GaussianMixture(2).score_samples(np.zeros((3, 2)))


def test_save_load_round_trip(tmp_path):
    X = _blobs()
    g = GaussianMixture("bic", max_components=4, random_state=0).fit(X)
    h = graspds.load(graspds.save(g, tmp_path / "gmm.npz"))
    assert isinstance(h, GaussianMixture)
    assert h.get_params() == g.get_params()
    np.testing.assert_array_equal(h.score_samples(X), g.score_samples(X))
    np.testing.assert_array_equal(h.bic_scores_, g.bic_scores_)
    assert h.n_components_ == g.n_components_
