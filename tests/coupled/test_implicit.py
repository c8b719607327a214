import numpy as np
import pytest

import graspds
from graspds.coupled import ImplicitCouplingDS
from graspds.ds import GMRDS, SEDS
from graspds.ds.reproduction import reproduction_error
from graspds.errors import DemoError, NotFittedError, ParameterError


@pytest.fixture(scope="module")
def implicit3d(demos3d, small_seds):
    return ImplicitCouplingDS(2, seds_options=small_seds, random_state=0).fit(demos3d)


def test_same_layout_as_the_cds(implicit3d, cds3d):
    for name in ("hand_slice", "orientation_slice", "finger_slice", "dim"):
        assert getattr(implicit3d, name) == getattr(cds3d, name)
    np.testing.assert_array_equal(implicit3d.grasp_posture_, cds3d.grasp_posture_)
    np.testing.assert_array_equal(implicit3d.grasp_quat_, cds3d.grasp_quat_)
    assert isinstance(implicit3d.ds_, SEDS) and implicit3d.ds_.dim == 12


def test_step_and_velocity_are_the_joint_mixture_field(implicit3d, demos3d):
    S = demos3d.joint_demos().positions()[::7]
    np.testing.assert_allclose(implicit3d.velocity(S), implicit3d.ds_.velocity(S), atol=1e-12)
    np.testing.assert_allclose(implicit3d.step(S[0], 0.01), implicit3d.ds_._velocity_batch(S[:1])[0], atol=1e-10)
    np.testing.assert_allclose(implicit3d.velocity(S), implicit3d._velocity_batch(S), atol=1e-10)


def test_converges_from_a_demo_start(implicit3d, demos3d):
    tr = implicit3d.rollout(demos3d.joint_demos()[0].x[0], dt=0.01, max_steps=5000, tol=1e-3)
    assert tr.converged


def test_orientation_columns_dropped_and_gmr_estimator(demos3d, tmp_path):
    model = ImplicitCouplingDS(2, estimator="gmr", orientation=False, random_state=0).fit(demos3d)
    assert isinstance(model.ds_, GMRDS) and model.dim == 9 and model.orientation_slice is None
    joint = demos3d.joint_demos().positions()
    # EM keeps the mixture mean at the data mean: the hand and finger columns, no orientation.
    np.testing.assert_allclose(model.ds_.priors_ @ model.ds_.means_[:, :9], joint[:, np.r_[0:3, 6:12]].mean(0),
                               atol=1e-6)
    loaded = graspds.load(graspds.save(model, tmp_path / "imp.npz"))
    s = joint[5, np.r_[0:3, 6:12]]
    np.testing.assert_array_equal(loaded.step(s, 0.01), model.step(s, 0.01))
    assert loaded.finger_slice == slice(3, 9)


@pytest.mark.parametrize("kwargs, match", [
    (dict(estimator="lpv"), "estimator"),
    (dict(seds_options={"stability_margin": 0.1}, estimator="gmr"), "seds_options"),
    (dict(seds_options={"bogus": 1}), "seds_options"), (dict(orientation=1), "orientation"),
])
def test_bad_parameters(demos3d, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        ImplicitCouplingDS(2, **kwargs).fit(demos3d)


def test_bad_demos_and_unfitted(demos3d, make_demos):
    with pytest.raises(DemoError, match="ReachGraspDemoSet"):
        ImplicitCouplingDS(2).fit(demos3d.joint_demos())
    with pytest.raises(DemoError, match="orientation"):
        ImplicitCouplingDS(2).fit(make_demos(orientation=False))
    with pytest.raises(NotFittedError):
        ImplicitCouplingDS().step(np.zeros(12), 0.01)


def test_components_chosen_among_candidates(demos3d, small_seds):
    model = ImplicitCouplingDS((1, 2), seds_options=small_seds, random_state=0).fit(demos3d)
    joint = demos3d.joint_demos()
    errors = {k: reproduction_error(SEDS(k, random_state=0, **small_seds).fit(joint), joint)
              for k in (1, 2)}
    assert model.ds_.n_components_ == min(errors, key=errors.get)


@pytest.mark.parametrize("n_components, estimator, match", [
    ((2, 3), "gmr", "estimator='seds'"), ((2, 2), "seds", "n_components"), (0, "seds", "n_components"),
])
def test_bad_candidates(demos3d, n_components, estimator, match):
    with pytest.raises(ParameterError, match=match):
        ImplicitCouplingDS(n_components, estimator=estimator).fit(demos3d)


def test_inferred_fingers_are_the_joint_mixtures_conditional_mean(implicit3d, demos3d):
    from scipy.stats import multivariate_normal

    S = demos3d.joint_demos().positions()[::11]
    X = S[:, :3]
    ds = implicit3d.ds_
    xs, fs = np.arange(3), np.arange(6, 12)
    expected = np.zeros((len(X), 6))
    dens = np.array([p * multivariate_normal(m[xs], c[np.ix_(xs, xs)]).pdf(X)
                     for p, m, c in zip(ds.priors_, ds.means_, ds.covariances_)])
    h = dens / dens.sum(axis=0)
    for k, (m, c) in enumerate(zip(ds.means_, ds.covariances_)):
        slope = c[np.ix_(fs, xs)] @ np.linalg.inv(c[np.ix_(xs, xs)])
        expected += h[k][:, None] * (m[fs] + (X - m[xs]) @ slope.T)
    np.testing.assert_allclose(implicit3d.inferred_fingers(X), expected, atol=1e-8)
    np.testing.assert_allclose(implicit3d.inferred_fingers(X[0]), expected[0], atol=1e-8)


def test_inferred_fingers_bad_input_and_unfitted(implicit3d):
    with pytest.raises(ParameterError, match="hand positions"):
        implicit3d.inferred_fingers(np.zeros(4))
    with pytest.raises(ParameterError, match="hand positions"):
        implicit3d.inferred_fingers(np.array([0.0, np.nan, 0.0]))
    with pytest.raises(NotFittedError):
        ImplicitCouplingDS().inferred_fingers(np.zeros(3))
