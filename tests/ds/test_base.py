"""The DynamicalSystem contract: shapes, validation, Euler/RK4 rollouts, perturbations."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.ds import LinearDS
from graspds.errors import NotFittedError, ParameterError

SPIRAL = [[-1.0, 2.0], [-2.0, -1.0]]


def test_velocity_shapes():
    ds = LinearDS(A=SPIRAL, x_star=[1.0, 0.0])
    assert ds.velocity([2.0, 0.0]).shape == (2,)
    assert ds.velocity(np.zeros((5, 2))).shape == (5, 2)
    np.testing.assert_allclose(ds.velocity([2.0, 0.0]), [-1.0, -2.0])
    np.testing.assert_allclose(ds.step(np.array([2.0, 0.0]), 0.001), [-1.0, -2.0])


@pytest.mark.parametrize("bad", [np.zeros(3), np.zeros((4, 3)), np.zeros((2, 2, 2)), [np.nan, 0.0]])
def test_velocity_rejects_bad_states(bad):
    with pytest.raises(ParameterError):
        LinearDS(A=SPIRAL).velocity(bad)


def test_unfitted_raises():
    with pytest.raises(NotFittedError):
        LinearDS().velocity([0.0, 0.0])


def test_rk4_is_more_accurate_than_euler():
    """x' = -x: exact x(t) = x0 exp(-t); RK4 error is O(dt^4), Euler O(dt)."""
    ds = LinearDS(A=[[-1.0]], x_star=[0.0])
    exact = np.exp(-1.0)
    e = ds.rollout([1.0], dt=0.1, max_steps=10, tol=0.0, method="euler").x[-1, 0]
    r = ds.rollout([1.0], dt=0.1, max_steps=10, tol=0.0, method="rk4").x[-1, 0]
    assert abs(e - 0.9**10) < 1e-12
    assert abs(r - exact) < 1e-6 < abs(e - exact)


def test_rollout_stops_at_tolerance_and_reports_convergence():
    ds = LinearDS(A=SPIRAL, x_star=[1.0, 1.0])
    tr = ds.rollout([3.0, 4.0], dt=0.01, max_steps=5000, tol=1e-3)
    assert tr.converged
    assert np.linalg.norm(tr.x[-1] - [1.0, 1.0]) <= 1e-3
    assert np.linalg.norm(tr.x[-2] - [1.0, 1.0]) > 1e-3
    assert tr.t.shape == (tr.n_steps + 1,) and tr.x.shape == tr.xdot.shape == (tr.n_steps + 1, 2)
    short = ds.rollout([3.0, 4.0], dt=0.01, max_steps=10, tol=1e-3)
    assert not short.converged and short.n_steps == 10


def test_perturbation_displaces_state_at_scheduled_time():
    ds = LinearDS(A=[[-1.0, 0.0], [0.0, -1.0]], x_star=[0.0, 0.0])

    def push(t, x):
        return x + np.array([5.0, 0.0]) if abs(t - 0.5) < 1e-9 else None

    tr = ds.rollout([1.0, 1.0], dt=0.01, max_steps=2000, tol=1e-3, perturb=push)
    jump = np.diff(tr.x[:, 0])
    assert np.argmax(jump) == 49 and jump[49] > 4.9
    assert tr.converged


def test_rollout_argument_checks():
    ds = LinearDS(A=SPIRAL)
    for kwargs in ({"dt": 0.0}, {"max_steps": 0}, {"tol": -1.0}, {"method": "leapfrog"}):
        with pytest.raises(ParameterError):
            ds.rollout([1.0, 1.0], **kwargs)
    with pytest.raises(ParameterError):
        ds.rollout(np.zeros((3, 2)))


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-50, 50), min_size=2, max_size=2), st.floats(0.05, 3.0), st.floats(-3.0, 3.0))
def test_stable_linear_systems_converge_from_anywhere(x0, damping, twist):
    A = np.array([[-damping, twist], [-twist, -damping]])
    tr = LinearDS(A=A, x_star=[0.5, -0.5]).rollout(x0, dt=0.01, max_steps=20000, tol=1e-2, method="rk4")
    assert tr.converged


def test_batch_rollout_matches_single_rollouts():
    ds = LinearDS(A=SPIRAL, x_star=[1.0, 1.0])
    X0 = np.random.default_rng(1).uniform(-5, 5, size=(7, 2))
    batch = ds.rollout_batch(X0, dt=0.01, max_steps=3000, tol=1e-2, method="rk4", keep_paths=True)
    for i, x0 in enumerate(X0):
        single = ds.rollout(x0, dt=0.01, max_steps=3000, tol=1e-2, method="rk4")
        assert batch.steps[i] == single.n_steps
        np.testing.assert_allclose(batch.x_final[i], single.x[-1], atol=1e-12)
    assert batch.converged.all()
    assert batch.paths.shape[1:] == (7, 2)


def test_linear_fit_recovers_a_stable_matrix():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(200, 2))
    A = np.array(SPIRAL)
    ds = LinearDS(x_star=[0.0, 0.0]).fit(X, X @ A.T)
    np.testing.assert_allclose(ds.A_, A, atol=1e-10)
    unstable = LinearDS(x_star=[0.0, 0.0]).fit(X, X @ np.array([[1.0, 0.0], [0.0, -1.0]]).T)
    assert np.linalg.eigvalsh(unstable.A_ + unstable.A_.T).max() < 0
