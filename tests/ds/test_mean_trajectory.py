"""Mean-trajectory DS: phase alignment, convergence from random starts, [r, xi] states,
fast path vs reference, files, bad input."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspds
from graspds.data import Demo, DemoSet, load_lasa, subsample
from graspds.ds import MeanTrajectoryDS
from graspds.ds.mean_trajectory import align_demonstrations
from graspds.errors import DemoError, NotFittedError, ParameterError

SHAPES = ("Sshape", "WShape", "Spoon")


@pytest.fixture(scope="module")
def fitted():
    out = {}
    for name in SHAPES:
        demos = subsample(load_lasa(name)[0:4], 2)
        out[name] = (demos, MeanTrajectoryDS().fit(demos))
    return out


def _warped_copies(n=4, T=300):
    """Time-warped copies of one planar curve ending at the origin."""
    s = np.linspace(0.0, 1.0, 400)
    curve = np.column_stack([np.cos(np.pi * s) * (1 - s), np.sin(np.pi * s) * (1 - s)]) * 50.0
    demos = []
    for k in range(n):
        u = np.linspace(0.0, 1.0, T) ** (0.7 + 0.2 * k)  # a different phase profile each
        x = np.column_stack([np.interp(u, s, curve[:, i]) for i in range(2)])
        demos.append(Demo.from_positions(np.linspace(0.0, 3.0, T), x))
    return DemoSet(tuple(demos), attractor=np.zeros(2)), curve


def test_alignment_recovers_the_common_curve():
    demos, curve = _warped_copies()
    states, velocities, mean = align_demonstrations(demos, 100, 3, np.ones(2))
    assert states.shape == (4, 100, 2) and velocities.shape == (4, 100, 2)
    # every phase mean lies on the curve (within its sampling), from the start to the end
    gap = np.min(np.linalg.norm(mean[:, None, :] - curve[None], axis=2), axis=1)
    assert gap.max() < 0.5
    np.testing.assert_allclose(mean[0], curve[0], atol=0.5)
    np.testing.assert_allclose(mean[-1], curve[-1], atol=0.5)


@pytest.mark.parametrize("name", SHAPES)
def test_reproduces_the_training_demonstrations(fitted, name):
    demos, model = fitted[name]
    out = model.rollout_batch(demos.starts(), dt=0.01, max_steps=3000, tol=0.1)
    assert out.converged.all()


@pytest.mark.slow
@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), scale=st.floats(0.5, 3.0))
def test_random_starts_converge(fitted, seed, scale):
    for demos, model in fitted.values():
        lo, hi = demos.positions().min(0), demos.positions().max(0)
        centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        X0 = np.random.default_rng(seed).uniform(centre - scale * half, centre + scale * half, size=(100, 2))
        out = model.rollout_batch(X0, dt=0.01, max_steps=6000, tol=0.1)
        assert out.converged.all(), f"{(~out.converged).sum()} of 100 starts did not converge"


def test_target_is_the_only_rest_point_on_the_trajectory(fitted):
    demos, model = fitted["Sshape"]
    np.testing.assert_allclose(model.velocity(model.attractor), 0.0, atol=1e-12)
    speeds = np.linalg.norm(model.velocity(model.mean_[:-1]), axis=1)
    assert speeds.min() > 0.0


def test_compiled_path_matches_numpy_reference(fitted):
    rng = np.random.default_rng(0)
    for demos, model in fitted.values():
        lo, hi = demos.positions().min(0), demos.positions().max(0)
        X = np.vstack([rng.uniform(lo - 20, hi + 20, size=(300, 2)), model.mean_])  # vertices: the ties
        ref = model._velocity_batch(X)
        np.testing.assert_allclose(model.velocity(X), ref, rtol=1e-9, atol=1e-9)
        for x, r in zip(X[:20], ref[:20]):
            np.testing.assert_allclose(model.step(np.ascontiguousarray(x), 0.01), r, rtol=1e-9, atol=1e-9)


def _pose_demos(n=3, T=200, seed=0):
    """Demos of [r, xi] (metres, exponential coordinates relative to the target) moving to 0."""
    rng = np.random.default_rng(seed)
    demos = []
    t = np.linspace(0.0, 2.0, T)
    for _ in range(n):
        start = np.concatenate([rng.uniform(0.2, 0.4, 3), rng.uniform(0.3, 0.6, 3)])
        bend = np.concatenate([rng.normal(0, 0.02, 3), rng.normal(0, 0.05, 3)])
        s = (t / t[-1])[:, None]
        x = (1 - s) * start + np.sin(np.pi * s) * bend
        demos.append(Demo.from_positions(t, x))
    return DemoSet(tuple(demos), attractor=np.zeros(6))


def test_position_and_orientation_states():
    demos = _pose_demos()
    model = MeanTrajectoryDS(n_position=3, orientation_weight=0.2).fit(demos)
    np.testing.assert_array_equal(model.metric_, [1, 1, 1, 0.2, 0.2, 0.2])
    np.testing.assert_allclose(model.mean_[-1], 0.0)
    out = model.rollout_batch(demos.starts() + 0.01, dt=0.01, max_steps=3000, tol=1e-3)
    assert out.converged.all()
    X = np.random.default_rng(1).uniform(-0.5, 0.6, size=(100, 6))
    np.testing.assert_allclose(model.velocity(X), model._velocity_batch(X), rtol=1e-9, atol=1e-9)


def test_save_and_load(fitted, tmp_path):
    _, model = fitted["WShape"]
    loaded = graspds.load(graspds.save(model, tmp_path / "mt.npz"))
    assert isinstance(loaded, MeanTrajectoryDS) and loaded.get_params() == model.get_params()
    X = np.random.default_rng(0).uniform(-40, 10, size=(50, 2))
    np.testing.assert_array_equal(loaded.velocity(X), model.velocity(X))


def test_sklearn_contract_and_unfitted():
    m = MeanTrajectoryDS(2.0, n_phases=50)
    assert m.get_params()["gain"] == 2.0 and m.get_params()["n_phases"] == 50
    with pytest.raises(NotFittedError):
        m.velocity(np.zeros(2))
    with pytest.raises(NotFittedError):
        m.step(np.zeros(2), 0.01)


def test_bad_input():
    demos = _pose_demos()
    with pytest.raises(DemoError, match="DemoSet"):
        MeanTrajectoryDS().fit(demos.positions())
    with pytest.raises(ParameterError, match="n_position"):
        MeanTrajectoryDS(n_position=2).fit(demos)
    with pytest.raises(ParameterError, match="gain"):
        MeanTrajectoryDS(gain=-1.0).fit(demos)
    with pytest.raises(ParameterError, match="n_phases"):
        MeanTrajectoryDS(n_phases=1).fit(demos)
    still = DemoSet((Demo(np.linspace(0, 1, 10), np.zeros((10, 2)), np.zeros((10, 2))),), attractor=np.zeros(2))
    with pytest.raises(DemoError, match="zero velocity"):
        MeanTrajectoryDS().fit(still)
