import warnings

import numpy as np
import pytest

import graspds
from graspds.coupled import CouplingFromHandSpeed, fit_coupling_grid, pre_perturbation_speed
from graspds.coupled.parameters import finger_replay
from graspds.data import Demo, DemoSet, ReachGraspDemoSet
from graspds.data.reach_grasp_demos import reopening_stats
from graspds.errors import ConvergenceWarning, DemoError, NotFittedError, ParameterError

DT = 0.01
GRID = [0.25, 0.5, 1.0, 2.0, 4.0]


def _record(cds, s0, k_p, push, alpha, beta):
    """A perturbed 'demonstration' produced by the CDS itself (Algorithm 2.1)."""
    cds.set_params(alpha=alpha, beta=beta)
    try:
        tr = cds.reproduce(s0, dt=DT, max_steps=4000, tol=1e-5,
                           perturb=lambda t, s: s + push if abs(t - k_p * DT) < 1e-9 else None)
    finally:
        cds.set_params(alpha=1.0, beta=1.0)
    assert tr.converged
    hand, fingers = cds.hand_slice, cds.finger_slice
    demo = Demo(tr.t, tr.x[:, hand], tr.xdot[:, hand], {"fingers": tr.x[:, fingers] + cds.grasp_posture_})
    return demo, float(tr.t[k_p])


@pytest.fixture(scope="module")
def recorded(cds1d, demos1d):
    truth = [(2.0, 0.5), (0.5, 2.0), (1.0, 1.0), (4.0, 0.25)]
    demos, times = [], []
    for i, (alpha, beta) in enumerate(truth):
        d = demos1d[i % len(demos1d)]
        s0 = np.array([d.x[0, 0], d.channels["fingers"][0, 0] - cds1d.grasp_posture_[0]])
        demo, t_p = _record(cds1d, s0, 60 + 15 * i, np.array([0.12, 0.0]), alpha, beta)
        demos.append(demo)
        times.append(t_p)
    demos.append(demos1d[0])
    times.append(None)
    data = ReachGraspDemoSet(DemoSet(tuple(demos), np.zeros(1)), cds1d.grasp_posture_, perturbation_times=times)
    return data, truth


def test_grid_search_recovers_the_gains_that_generated_the_data(cds1d, recorded):
    data, truth = recorded
    grid = fit_coupling_grid(cds1d, data, GRID, GRID, refine=False)
    assert grid.errors.shape == (4, 5, 5)
    np.testing.assert_array_equal(grid.demo_index, [0, 1, 2, 3])
    np.testing.assert_array_equal(grid.best_alpha, [a for a, _ in truth])
    np.testing.assert_array_equal(grid.best_beta, [b for _, b in truth])
    for i, (a, b) in enumerate(truth):
        at_truth = grid.errors[i, GRID.index(a), GRID.index(b)]
        assert at_truth < 1e-9
        others = np.delete(grid.errors[i].ravel(), GRID.index(a) * 5 + GRID.index(b))
        assert others.min() > 1e3 * max(at_truth, 1e-12)


def test_continuous_search_finds_gains_between_and_beyond_the_grid(cds1d, recorded):
    data, truth = recorded
    coarse = [0.35, 1.4]  # no truth on it; (4, 0.25) lies beyond its edges
    grid = fit_coupling_grid(cds1d, data, coarse, coarse)
    assert np.all(grid.best_error <= grid.errors.reshape(len(truth), -1).min(axis=1))
    np.testing.assert_allclose(grid.best_alpha, [a for a, _ in truth], rtol=0.05)
    np.testing.assert_allclose(grid.best_beta, [b for _, b in truth], rtol=0.05)
    plain = fit_coupling_grid(cds1d, data, coarse, coarse, refine=False)
    assert set(plain.best_alpha) <= set(coarse)
    np.testing.assert_allclose(plain.best_error, plain.errors.reshape(len(truth), -1).min(axis=1))


def test_replay_runs_on_the_recorded_hand_path(cds1d, recorded):
    data, _ = recorded
    demo, t_p = data[2], data.perturbation_times[2]
    k0 = int(np.searchsorted(demo.t, t_p))
    out = finger_replay(cds1d, demo, t_p, np.array([1.0]), np.array([1.0]))
    assert out.shape == (1, 1, len(demo.t) - k0, 1)
    np.testing.assert_allclose(out[0, 0, :, 0], demo.channels["fingers"][k0:, 0] - cds1d.grasp_posture_[0],
                               atol=1e-10)


def test_replay_substeps_keep_stiff_gains_stable(cds1d, recorded):
    data, _ = recorded
    demo, t_p = data[1], data.perturbation_times[1]
    assert 0.01 > 0.5 * cds1d.set_params(alpha=20.0, beta=20.0).euler_dt_limit()
    cds1d.set_params(alpha=1.0, beta=1.0)
    out = finger_replay(cds1d, demo, t_p, np.array([1.0, 20.0]), np.array([20.0]))
    assert np.all(np.isfinite(out)) and np.abs(out).max() < 1.0
    k0 = int(np.searchsorted(demo.t, t_p))
    np.testing.assert_allclose(out[1, 0, -1], 0.0, atol=0.05)
    assert np.abs(out[1, 0, 1:, 0] - cds1d.inferred_fingers(demo.x[k0 + 1:])[:, 0]).max() < 0.1


def test_pre_perturbation_speed_matches_the_data_module(recorded):
    data, _ = recorded
    stats = reopening_stats(data)
    ours = [pre_perturbation_speed(data[i], data.perturbation_times[i]) for i in stats.index]
    np.testing.assert_allclose(ours, stats.mean_hand_speed, rtol=1e-12)
    assert pre_perturbation_speed(data[0], float(data[0].t[0])) == 0.0


def test_grid_errors(cds1d, recorded, demos3d):
    data, _ = recorded
    with pytest.raises(ParameterError, match="alphas"):
        fit_coupling_grid(cds1d, data, [], GRID)
    with pytest.raises(ParameterError, match="betas"):
        fit_coupling_grid(cds1d, data, GRID, [1.0, -1.0])
    with pytest.raises(DemoError, match="no demo has a perturbation"):
        fit_coupling_grid(cds1d, data.unperturbed(), GRID, GRID)
    with pytest.raises(DemoError, match="hand dimension"):
        fit_coupling_grid(cds1d, demos3d, GRID, GRID)
    with pytest.raises(DemoError, match="ReachGraspDemoSet"):
        fit_coupling_grid(cds1d, data.demos, GRID, GRID)


def test_linear_relation_to_the_hand_speed(tmp_path):
    v = np.array([0.1, 0.2, 0.3, 0.4])
    model = CouplingFromHandSpeed(form="linear").fit(v, 1.0 + 2.0 * v, 3.0 - 4.0 * v)
    np.testing.assert_allclose(model.alpha_coef_, [1.0, 2.0])
    np.testing.assert_allclose(model.beta_coef_, [3.0, -4.0])
    assert model.alpha_r_ == pytest.approx(1.0) and model.beta_r_ == pytest.approx(-1.0)
    alpha, beta = model.predict(0.25)
    assert float(alpha) == pytest.approx(1.5) and float(beta) == pytest.approx(2.0)
    a, b = model.predict([0.1, 0.3])
    np.testing.assert_allclose(a, [1.2, 1.6])
    with pytest.warns(ConvergenceWarning, match="floor"):
        _, b = model.predict(1.0)
    assert float(b) == pytest.approx(1e-3)
    loaded = graspds.load(graspds.save(model, tmp_path / "speed.npz"))
    np.testing.assert_array_equal(loaded.beta_coef_, model.beta_coef_)


def test_linear_relation_from_a_grid(cds1d, recorded):
    data, _ = recorded
    grid = fit_coupling_grid(cds1d, data, GRID, GRID)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        model = CouplingFromHandSpeed(form="linear").fit(grid.hand_speed, grid.best_alpha, grid.best_beta)
        alpha, beta = model.predict(grid.hand_speed)
    np.testing.assert_allclose(alpha, model.alpha_coef_[0] + model.alpha_coef_[1] * grid.hand_speed)
    assert np.all(alpha > 0) and np.all(beta > 0)


def test_log_linear_relation_stays_positive(tmp_path):
    """The default form fits log alpha, log beta: exact on exponential data, and positive
    far outside the fitted speeds, where the straight line has gone negative."""
    v = np.array([0.1, 0.2, 0.3, 0.4])
    alpha, beta = 2.0 * np.exp(1.5 * v), 3.0 * np.exp(-4.0 * v)
    model = CouplingFromHandSpeed().fit(v, alpha, beta)
    np.testing.assert_allclose(model.alpha_coef_, [np.log(2.0), 1.5])
    np.testing.assert_allclose(model.beta_coef_, [np.log(3.0), -4.0])
    a, b = model.predict([0.25, 3.0])
    np.testing.assert_allclose(a, 2.0 * np.exp(1.5 * np.array([0.25, 3.0])))
    assert np.all(b > 0)
    linear = CouplingFromHandSpeed(form="linear").fit(v, alpha, beta)
    with pytest.warns(ConvergenceWarning, match="floor"):
        linear.predict(3.0)
    loaded = graspds.load(graspds.save(model, tmp_path / "log.npz"))
    assert loaded.form == "log-linear"
    np.testing.assert_allclose(loaded.predict(0.3)[1], model.predict(0.3)[1])
    with pytest.raises(ParameterError, match="form"):
        CouplingFromHandSpeed(form="cubic").fit(v, alpha, beta)


@pytest.mark.parametrize("args, match", [
    (([0.1], [1.0], [1.0]), "n >= 2"), (([0.1, 0.2], [1.0], [1.0, 1.0]), "n >= 2"),
    (([0.1, 0.1], [1.0, 2.0], [1.0, 1.0]), "equal"), (([0.1, np.nan], [1.0, 2.0], [1.0, 1.0]), "finite"),
    (([0.1, 0.2], [1.0, 0.0], [1.0, 1.0]), "alpha"), (([0.1, 0.2], [1.0, 1.0], [1.0, -2.0]), "beta"),
])
def test_linear_relation_errors(args, match):
    with pytest.raises(ParameterError, match=match):
        CouplingFromHandSpeed().fit(*args)


def test_linear_relation_bad_floor_and_unfitted():
    with pytest.raises(ParameterError, match="floor"):
        CouplingFromHandSpeed(floor=0.0).fit([0.1, 0.2], [1.0, 1.0], [1.0, 1.0])
    with pytest.raises(NotFittedError):
        CouplingFromHandSpeed().predict(0.2)
