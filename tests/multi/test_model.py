"""MultiAttractorDS: constraints, bias, fast path vs NumPy reference, contract, errors, files."""

import numpy as np
import pytest
from sklearn.base import clone

import graspds
from graspds.data import Demo, DemoSet
from graspds.ds import SEDS, DynamicalSystem, LinearDS
from graspds.errors import DemoError, NotFittedError, ParameterError
from graspds.multi import ClassifierModulatedDS, MultiAttractorDS, SVMSwitchingDS, modulate, world_velocity
from graspds.multi import _kernels

from .conftest import grid


def test_constraints_hold_at_the_data(four_spirals, asvm):
    sets, _ = four_spirals
    for m, s in enumerate(sets):
        H = asvm.decision_values(np.concatenate([t.positions() for t in sets]))
        labels = np.concatenate([np.full(t.n_samples, k) for k, t in enumerate(sets)])
        y = np.where(labels == m, 1.0, -1.0)
        assert np.all(y * H[:, m] >= 1.0 - 1e-5)                       # Eq. (3.3), hard
        g = asvm.svms_[m].gradient(s.attractor)
        assert np.linalg.norm(g) < 1e-6                                # Eq. (3.5)
        X, V = s.positions(), s.velocities()
        keep = np.linalg.norm(V, axis=1) > 1e-4
        lyap = np.einsum("nd,nd->n", asvm.svms_[m].gradient(X[keep]), V[keep])
        assert np.mean(lyap >= -1e-6) > 0.95                           # Eq. (3.4), soft (C)


def test_bias_from_alpha_support_vectors(four_spirals, asvm):
    sets, _ = four_spirals
    X = np.concatenate([s.positions() for s in sets])
    labels = np.concatenate([np.full(s.n_samples, m) for m, s in enumerate(sets)])
    for m, svm in enumerate(asvm.svms_):
        sv = svm.support_[0]
        y = np.where(labels[sv] == m, 1.0, -1.0)
        h = asvm.decision_values(X[sv])[:, m]
        assert np.allclose(y * h, 1.0, atol=1e-4)                      # margins exactly +-1 at alpha-SVs
        assert abs(asvm.biases_[m] - svm.bias_) < 1e-4


def test_fast_path_matches_numpy_reference(asvm):
    X = grid(15, -3, 3)
    ref = asvm._velocity_batch(X)
    assert np.allclose(asvm.velocity(X), ref, atol=1e-10)
    for x, r in zip(X[::7], ref[::7]):
        assert np.allclose(asvm.step(np.ascontiguousarray(x), 0.001), r, atol=1e-10)


def test_generic_base_ds_path_matches_compiled(four_spirals, asvm):
    """A base DS without a packed field goes through its own step(); same velocities."""

    class PlainLinear(DynamicalSystem):
        _fitted_attributes = ("attractor_",)

        def __init__(self, A=None, x_star=None):
            self.A = A
            self.x_star = x_star
            self.attractor_ = np.asarray(x_star, dtype=float)

        def _velocity_batch(self, X):
            return (X - self.attractor_) @ np.asarray(self.A).T

    sets, bases = four_spirals
    wrapped = [PlainLinear(b.A_, b.attractor_) for b in bases]
    slow = MultiAttractorDS(gamma=asvm.gamma, C=asvm.C, base_ds=wrapped).fit(sets)
    assert slow._fields is None
    X = grid(9)
    assert np.allclose(slow.velocity(X), asvm.velocity(X), atol=1e-10)


def test_modulation_reference_matches_compiled():
    rng = np.random.default_rng(0)
    V, G = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    ref = modulate(V, G, 0.3)
    for v, g, r in zip(V, G, ref):
        assert np.allclose(_kernels.modulate_one(v, g, 0.3), r)
    climb = np.einsum("nd,nd->n", G, ref)
    assert np.all(climb >= 0.3 * np.einsum("nd,nd->n", G, G) - 1e-12)   # Eq. (3.1) floor
    unchanged = np.einsum("nd,nd->n", G, V) >= 0.3 * np.einsum("nd,nd->n", G, G)
    assert np.allclose(ref[unchanged], V[unchanged])                      # climbing DS left alone


def test_training_velocities_are_reproduced(four_spirals, asvm):
    sets, _ = four_spirals
    for s in sets:
        X, V = s.positions(), s.velocities()
        keep = np.linalg.norm(V, axis=1) > 1e-4
        err = np.linalg.norm(asvm.velocity(X[keep]) - V[keep], axis=1) / np.linalg.norm(V[keep], axis=1)
        assert 100 * err.mean() < 1.0


def test_support_vectors_are_few(four_spirals, asvm):
    sets, _ = four_spirals
    P = sum(s.n_samples for s in sets)
    assert asvm.n_support_.sum() < 0.2 * P


def test_alternatives(four_spirals, asvm):
    sets, bases = four_spirals
    naive = SVMSwitchingDS(gamma=asvm.gamma, base_ds=bases).fit(sets)
    clf = ClassifierModulatedDS(gamma=asvm.gamma, base_ds=bases).fit(sets)
    X = grid(10)
    lab = naive.region(X)
    for m in range(4):                                                 # switching = base DS of the region
        sel = lab == m
        assert np.allclose(naive.velocity(X[sel]), bases[m].velocity(X[sel]))
    assert all(len(s.set_kinds_) == 1 for s in clf.svms_)              # plain classifiers
    assert np.allclose(clf.velocity(X), clf._velocity_batch(X), atol=1e-10)


def test_sklearn_contract(four_spirals, asvm):
    params = asvm.get_params()
    assert params["gamma"] == asvm.gamma and params["C"] == 10.0
    fresh = clone(MultiAttractorDS(gamma=0.7))
    assert fresh.get_params()["gamma"] == 0.7
    with pytest.raises(NotFittedError):
        fresh.velocity(np.zeros(2))
    sets, bases = four_spirals
    assert MultiAttractorDS(gamma=1.0, base_ds=bases).fit(sets) is not None


def test_rollout_stops_at_the_nearest_attractor(asvm):
    tr = asvm.rollout(np.array([-2.0, -1.5]), dt=0.01, max_steps=3000, tol=1e-3)
    assert tr.converged
    assert np.linalg.norm(tr.x[-1] - asvm.attractors_[0]) < 1e-3


def test_save_load_round_trip(tmp_path, asvm):
    path = graspds.save(asvm, tmp_path / "multi.npz")
    back = graspds.load(path)
    assert type(back) is MultiAttractorDS
    X = grid(11, -3, 3)
    assert np.array_equal(back.velocity(X), asvm.velocity(X))
    assert np.array_equal(back.biases_, asvm.biases_)


def test_save_load_with_default_seds_bases(tmp_path, four_spirals):
    sets, _ = four_spirals
    small = [s[:3] for s in sets]
    model = MultiAttractorDS(gamma=1.0, seds_options={"n_components": 1, "n_init": 1, "max_iter": 30},
                             random_state=0).fit(small)
    assert all(isinstance(b, SEDS) for b in model.base_ds_)
    back = graspds.load(graspds.save(model, tmp_path / "seds.npz"))
    X = grid(8)
    assert np.allclose(back.velocity(X), model.velocity(X), atol=1e-12)


def test_object_frame_query(asvm):
    theta = 0.7
    R = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    p = np.array([0.5, -0.2])
    x_obj = np.array([-1.7, -1.2])
    x_world = p + R @ x_obj
    v = world_velocity(asvm, x_world, p, R, linear_velocity=[0.1, 0.0])
    assert np.allclose(v, R @ asvm.velocity(x_obj) + [0.1, 0.0])


def _demo_set(attractor, direction, name=""):
    t = np.linspace(0, 1, 10)
    x = attractor + np.outer(1 - t, direction)
    return DemoSet((Demo.from_positions(t, x),), attractor=attractor, name=name)


def test_bad_input_errors(four_spirals):
    sets, _ = four_spirals
    a = _demo_set(np.zeros(2), np.ones(2))
    b = _demo_set(np.zeros(2), -np.ones(2))
    with pytest.raises(DemoError, match="share the attractor"):
        MultiAttractorDS().fit([a, b])
    with pytest.raises(DemoError, match="at least two"):
        MultiAttractorDS().fit([a])
    with pytest.raises(DemoError, match="list of DemoSets"):
        MultiAttractorDS().fit(a)
    c3 = _demo_set(np.ones(3), np.ones(3))
    with pytest.raises(DemoError, match="dimension"):
        MultiAttractorDS().fit([a, c3])
    t = np.linspace(0, 1, 10)
    still = DemoSet((Demo(t, np.ones((10, 2)), np.zeros((10, 2))),), attractor=np.ones(2))
    with pytest.raises(DemoError, match="no usable velocities"):
        MultiAttractorDS().fit([a, still])
    with pytest.raises(ParameterError, match="gamma"):
        MultiAttractorDS(gamma=-1.0).fit(sets)
    with pytest.raises(ParameterError, match="base_ds has 2"):
        MultiAttractorDS(base_ds=[LinearDS(x_star=np.zeros(2))] * 2).fit(sets)
    with pytest.raises(ParameterError, match="attractor"):
        MultiAttractorDS(base_ds=[LinearDS(x_star=np.zeros(2))] * 4).fit(sets)
