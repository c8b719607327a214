import numpy as np
import pytest

import graspds
from graspds.coupled import CDS
from graspds.coupled import cds as cds_module
from graspds.data import Demo, DemoSet, ReachGraspDemoSet
from graspds.ds import SEDS
from graspds.ds.seds_choose_k import fit_seds_choosing_k
from graspds.ds.reproduction import reproduction_error
from graspds.errors import DemoError, NotFittedError, ParameterError
from graspds.mixtures import GMR


def _states(model, n, seed=0):
    rng = np.random.default_rng(seed)
    S = rng.normal(size=(n, model.dim)) * 0.2
    S[:, model.hand_slice] *= 1.5
    return S


def test_layout(cds3d, posture):
    assert (cds3d.hand_slice, cds3d.orientation_slice, cds3d.finger_slice) == (slice(0, 3), slice(3, 6), slice(6, 12))
    assert cds3d.dim == 12
    np.testing.assert_array_equal(cds3d.attractor, np.zeros(12))
    np.testing.assert_array_equal(cds3d.grasp_posture_, posture)
    np.testing.assert_array_equal(cds3d.grasp_quat_, [1.0, 0.0, 0.0, 0.0])
    assert isinstance(cds3d.hand_ds_, SEDS) and cds3d.hand_ds_.n_components_ == 2
    assert cds3d.finger_inference_.n_components_ == 3 and cds3d.orientation_inference_.n_inputs == 1


@pytest.mark.parametrize("dt", [0.0, 0.001, 0.02])
def test_compiled_rates_equal_the_numpy_reference(cds3d, dt):
    S = _states(cds3d, 50)
    ref = cds3d._rates_reference(S, dt)
    np.testing.assert_allclose(np.array([cds3d.step(s, dt) for s in S]), ref, rtol=0, atol=1e-10)
    np.testing.assert_allclose(cds3d._rates_many(S, dt), ref, rtol=0, atol=1e-10)
    if dt == 0.0:
        np.testing.assert_allclose(cds3d.velocity(S), ref, rtol=0, atol=1e-10)
        np.testing.assert_allclose(cds3d.velocity(S[3]), ref[3], rtol=0, atol=1e-10)


def test_step_is_one_iteration_of_algorithm_2_1(cds3d):
    """Hand first, inference on the UPDATED hand position, slaves times alpha."""
    cds = CDS(**{**cds3d.get_params(), "alpha": 2.5, "beta": 0.7})
    cds._set_state(cds3d._get_state())
    s, dt = _states(cds, 1, seed=3)[0], 0.05
    x, o, f = s[:3], s[3:6], s[6:]

    def cond(mixture, n_in, arg):
        D = mixture.means_.shape[1]
        return GMR(mixture.weights_ if hasattr(mixture, "weights_") else mixture.priors_, mixture.means_,
                   mixture.covariances_, np.arange(n_in), np.arange(n_in, D)).predict(arg[None, :])[0]

    xdot = cond(cds.hand_ds_, 3, x)
    x_next = x + dt * xdot
    f_tilde = cond(cds.finger_inference_, 1, np.array([np.linalg.norm(x_next)]))
    o_tilde = cond(cds.orientation_inference_, 1, np.array([np.linalg.norm(x_next)]))
    fdot = cond(cds.finger_ds_, 6, 0.7 * (f - f_tilde))
    odot = cond(cds.orientation_ds_, 3, 0.7 * (o - o_tilde))
    want = np.concatenate([x_next, o + 2.5 * dt * odot, f + 2.5 * dt * fdot])
    np.testing.assert_allclose(s + dt * cds.step(s, dt), want, rtol=0, atol=1e-12)


def test_inference_is_anchored_and_inferred_shapes(cds3d):
    assert np.abs(cds3d.inferred_fingers(np.zeros(3))).max() < 1e-9
    assert np.abs(cds3d.inferred_orientation(np.zeros(3))).max() < 1e-9
    X = _states(cds3d, 7)[:, :3]
    F = cds3d.inferred_fingers(X)
    assert F.shape == (7, 6) and cds3d.inferred_fingers(X[2]).shape == (6,)
    np.testing.assert_allclose(cds3d.inferred_fingers(X[2]), F[2])
    np.testing.assert_allclose(cds3d.coupling_value(X), np.linalg.norm(X, axis=1))
    with pytest.raises(ParameterError, match="hand positions"):
        cds3d.inferred_fingers(np.zeros(4))


def test_inference_follows_the_demonstrated_coupling(cds3d, demos3d, posture):
    x = demos3d.demos.positions()
    f = demos3d.demos.channel("fingers") - posture
    err = np.abs(cds3d.inferred_fingers(x) - f).mean()
    assert err < 0.05 * np.abs(f).mean() + 0.01


def test_reproduce_reaches_the_grasp_from_a_demo_start(cds3d, demos3d, posture):
    demo = demos3d[1]
    s0 = np.concatenate([demo.x[0], demo.channels["orientation"][0], demo.channels["fingers"][0] - posture])
    tr = cds3d.reproduce(s0, dt=0.01, max_steps=3000, tol=1e-3)
    assert tr.converged and tr.x.shape == tr.xdot.shape == (tr.n_steps + 1, 12)
    assert np.linalg.norm(tr.x[-1]) < 0.01
    np.testing.assert_allclose(tr.x[1:], tr.x[:-1] + 0.01 * tr.xdot[:-1], atol=1e-14)
    assert np.all(np.linalg.norm(tr.xdot[-1][p], axis=-1) <= 1e-3 for p in (slice(0, 3), slice(3, 6), slice(6, 12)))


def test_reproduce_goes_on_while_the_hand_moves_though_the_fingers_are_still(cds1d):
    """The printed `and` of Algorithm 2.1 would stop at step 0 here (fingers on target)."""
    x0, dt = np.array([0.3]), 0.01
    x1 = x0 + dt * cds1d.hand_ds_.velocity(x0)
    s0 = np.concatenate([x0, cds1d.inferred_fingers(x1)])
    assert abs(cds1d.step(s0, dt)[1]) < 1e-12
    tr = cds1d.reproduce(s0, dt=dt)
    assert tr.converged and tr.n_steps > 100 and np.linalg.norm(tr.x[-1]) < 0.01


def test_reproduce_applies_perturbations_and_step_limit(cds1d):
    s0 = np.array([0.3, -0.4])
    pushed = cds1d.reproduce(s0, dt=0.01, perturb=lambda t, s: s + [0.1, 0.0] if abs(t - 0.5) < 1e-9 else None)
    assert pushed.x[50, 0] - pushed.x[49, 0] > 0.09
    short = cds1d.reproduce(s0, dt=0.01, max_steps=5)
    assert not short.converged and short.x.shape == (6, 2) and short.xdot.shape == (6, 2)
    with pytest.raises(ParameterError, match="single state"):
        cds1d.reproduce(s0, perturb=lambda t, s: np.zeros((2, 2)))


def test_rollout_of_the_continuous_field_converges(cds3d):
    tr = cds3d.rollout(_states(cds3d, 1, seed=5)[0], dt=0.02, max_steps=20000, tol=1e-3, method="rk4")
    assert tr.converged


def test_alpha_beta_are_read_at_every_query(cds1d):
    s = np.array([0.2, -0.1])
    base = cds1d.step(s, 0.01)
    cds1d.set_params(alpha=2.0)
    try:
        np.testing.assert_allclose(cds1d.step(s, 0.01)[1], 2.0 * base[1])
        assert cds1d.step(s, 0.01)[0] == base[0]
        cds1d.set_params(alpha=-1.0)
        with pytest.raises(ParameterError, match="alpha"):
            cds1d.step(s, 0.01)
    finally:
        cds1d.set_params(alpha=1.0)


def test_custom_coupling(demos3d, small_seds, tmp_path):
    psi = lambda X: np.linalg.norm(X * [1.0, 1.0, 2.0], axis=1)  # noqa: E731
    cds = CDS(2, 2, 2, n_components_orientation=2, coupling=psi, seds_options=small_seds,
              random_state=0).fit(demos3d)
    S = _states(cds, 20)
    ref = cds._rates_reference(S, 0.01)
    np.testing.assert_allclose(np.array([cds.step(s, 0.01) for s in S]), ref, atol=1e-10)
    np.testing.assert_allclose(cds.velocity(S), cds._rates_reference(S, 0.0), atol=1e-10)
    np.testing.assert_allclose(cds.coupling_value(S[:, :3]), psi(S[:, :3]))
    assert np.abs(cds.inferred_fingers(np.zeros(3))).max() < 1e-9
    with pytest.raises(TypeError, match="coupling"):
        graspds.save(cds, tmp_path / "custom.npz")


def test_save_load_round_trip(cds3d, tmp_path):
    loaded = graspds.load(graspds.save(cds3d, tmp_path / "cds.npz"))
    assert isinstance(loaded, CDS)
    S = _states(cds3d, 10)
    np.testing.assert_array_equal(loaded._rates_many(S, 0.01), cds3d._rates_many(S, 0.01))
    np.testing.assert_array_equal(loaded.step(S[0], 0.01), cds3d.step(S[0], 0.01))
    assert loaded.finger_slice == cds3d.finger_slice and loaded.orientation_slice == slice(3, 6)
    np.testing.assert_array_equal(loaded.grasp_posture_, cds3d.grasp_posture_)


def test_without_orientation(demos3d, tmp_path, small_seds):
    cds = CDS(2, 2, 2, orientation=False, seds_options=small_seds, random_state=0).fit(demos3d)
    assert cds.dim == 9 and cds.orientation_slice is None and cds.finger_slice == slice(3, 9)
    assert cds.orientation_ds_ is None and cds.orientation_inference_ is None
    with pytest.raises(ParameterError, match="no orientation"):
        cds.inferred_orientation(np.zeros(3))
    S = _states(cds, 10)
    np.testing.assert_allclose(cds._rates_many(S, 0.01), cds._rates_reference(S, 0.01), atol=1e-10)
    loaded = graspds.load(graspds.save(cds, tmp_path / "cds.npz"))
    np.testing.assert_array_equal(loaded.step(S[1], 0.01), cds.step(S[1], 0.01))


def test_fits_on_unperturbed_demos_only_by_default(monkeypatch, demos3d, posture, small_seds):
    perturbed = ReachGraspDemoSet(demos3d.demos, posture, perturbation_times=(None, None, 0.5, None))
    seen = []
    original = SEDS.fit
    monkeypatch.setattr(SEDS, "fit", lambda self, d, *a: seen.append(len(d)) or original(self, d, *a))
    CDS(1, 1, 1, seds_options=small_seds).fit(perturbed)
    CDS(1, 1, 1, include_perturbed=True, seds_options=small_seds).fit(perturbed)
    assert seen == [3, 3, 3, 4, 4, 4]


@pytest.fixture
def no_fitting(monkeypatch):
    """Make any sub-model fit fail loudly: errors must come before fitting starts."""
    def fail(*args, **kwargs):
        raise AssertionError("fitting started before the parameters were checked")
    monkeypatch.setattr(cds_module.SEDS, "fit", fail)
    monkeypatch.setattr(cds_module, "fit_inference", fail)


@pytest.mark.parametrize("kwargs, match", [
    (dict(alpha=0.0), "alpha"), (dict(alpha=-1.0), "alpha"), (dict(beta=0.0), "beta"),
    (dict(beta=np.inf), "beta"), (dict(alpha=np.nan), "alpha"), (dict(alpha="fast"), "alpha"),
    (dict(alpha=True), "alpha"),
    (dict(coupling=lambda X: np.linalg.norm(X, axis=1) + 1.0), r"Psi\(0\)"),
    (dict(coupling=lambda X: np.cos(np.linalg.norm(X, axis=1)) - 1.0), "monotonic"),
    (dict(coupling=42), "callable"),
    (dict(n_components_hand=0), "n_components_hand"), (dict(n_components_hand=(2, 2)), "n_components_hand"),
    (dict(n_components_fingers=(3, 0)), "n_components_fingers"), (dict(n_components_inference=1.5), "n_components_inference"),
    (dict(n_components_inference=(2, 3)), "n_components_inference"),
    (dict(max_components=0), "max_components"), (dict(reg_covar=0.0), "reg_covar"),
    (dict(orientation="yes"), "orientation"), (dict(seds_options={"n_components": 3}), "seds_options"),
])
def test_bad_parameters_fail_before_fitting(no_fitting, demos3d, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        CDS(**kwargs).fit(demos3d)


def test_bad_demos_fail_before_fitting(no_fitting, demos3d, make_demos, posture):
    with pytest.raises(DemoError, match="ReachGraspDemoSet"):
        CDS().fit(demos3d.demos)
    with pytest.raises(DemoError, match="orientation"):
        CDS().fit(make_demos(orientation=False))
    only_perturbed = ReachGraspDemoSet(demos3d.demos, posture, perturbation_times=(0.5,) * 4)
    with pytest.raises(DemoError, match="every demo is perturbed"):
        CDS().fit(only_perturbed)


def test_mismatched_hand_and_finger_demos():
    t = np.linspace(0.0, 1.0, 20)
    x = np.outer(1.0 - t, [0.3, 0.0, 0.0])
    with pytest.raises(DemoError, match="fingers"):
        Demo(t, x, np.gradient(x, t, axis=0), {"fingers": np.zeros((19, 6))})
    demos = DemoSet((Demo(t, x, np.gradient(x, t, axis=0)),), np.zeros(3))
    with pytest.raises(DemoError, match="fingers"):
        ReachGraspDemoSet(demos)


def test_unfitted_use():
    cds = CDS()
    with pytest.raises(NotFittedError):
        cds.step(np.zeros(12), 0.01)
    with pytest.raises(NotFittedError):
        cds.inferred_fingers(np.zeros(3))
    with pytest.raises(NotFittedError):
        cds.hand_slice


def test_hand_components_chosen_among_candidates(demos3d, small_seds, tmp_path):
    cds = CDS((1, 2), 2, 2, n_components_orientation=2, seds_options=small_seds,
              random_state=0).fit(demos3d)
    hand = demos3d.hand_demos()
    fits = {k: fit_seds_choosing_k(k, hand, max_components=cds.max_components,
                                   random_state=cds.hand_ds_.random_state, **small_seds)
            for k in (1, 2)}
    errors = {k: reproduction_error(m, hand) for k, m in fits.items()}
    assert cds.hand_ds_.n_components_ == min(errors, key=errors.get)
    loaded = graspds.load(graspds.save(cds, tmp_path / "cds.npz"))
    assert list(loaded.n_components_hand) == [1, 2]
    S = _states(cds, 5)
    np.testing.assert_array_equal(loaded._rates_many(S, 0.01), cds._rates_many(S, 0.01))
