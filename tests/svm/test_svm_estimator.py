"""GradientSVM as an estimator: compiled prediction vs the NumPy expansion, shapes,
support vectors, model files, constraint-set validation."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspds
from graspds.errors import NotFittedError, ParameterError
from graspds.svm import (
    GradientEquality,
    GradientInequality,
    GradientSVM,
    ValueEquality,
    ValueInequality,
    make_kernel,
)
from graspds.svm import expansion


def _fitted(kernel_kw, seed=0, d=3):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1, 1, size=(12, d))
    y = np.where(X[:, 0] > 0, 1.0, -1.0)
    sets = [
        ValueInequality(X, y, C=2.0),
        ValueEquality(X[:4], X[:4, 1], epsilon=0.05, C=2.0),
        GradientInequality(X, rng.normal(size=(12, d)), C=0.5),
        GradientEquality(X[:3], rng.normal(size=(3, d)), epsilon=0.1, C=1.0),
    ]
    return GradientSVM(tol=1e-8, **kernel_kw).fit(sets)


KERNELS = [{"kernel": "rbf", "gamma": 0.9}, {"kernel": "poly", "degree": 3, "gamma": 0.7, "coef0": 0.5}]


def _reference(m, X):
    kern = make_kernel(m.kernel, m.gamma, m.degree, m.coef0)
    args = (m.sv_points_, m.sv_directions_, m.sv_is_value_, m.sv_coef_)
    return (
        expansion.value(kern, X, *args, m.bias_),
        expansion.gradient(kern, X, *args),
        expansion.hessian(kern, X, *args),
    )


@pytest.mark.parametrize("kern", KERNELS, ids=["rbf", "poly"])
def test_compiled_prediction_matches_numpy_reference(kern):
    m = _fitted(kern)
    X = np.random.default_rng(1).uniform(-1.5, 1.5, size=(30, 3))
    v, g, H = _reference(m, X)
    np.testing.assert_allclose(m.decision_function(X), v, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(m.gradient(X), g, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(m.hessian(X), H, rtol=1e-10, atol=1e-10)
    for i in range(3):
        assert isinstance(m.decision_function(X[i]), float)
        assert abs(m.decision_function(X[i]) - v[i]) <= 1e-10 * (1 + abs(v[i]))
        np.testing.assert_allclose(m.gradient(X[i]), g[i], rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(m.hessian(X[i]), H[i], rtol=1e-10, atol=1e-10)
        hv, gv = m.value_and_gradient(X[i])
        assert hv == m.decision_function(X[i])
        np.testing.assert_array_equal(gv, m.gradient(X[i]))
    hb, gb = m.value_and_gradient(X)
    np.testing.assert_array_equal(hb, m.decision_function(X))
    np.testing.assert_array_equal(gb, m.gradient(X))
    np.testing.assert_allclose(m.gradient(X.T.copy().T), g, rtol=1e-10, atol=1e-10)  # non-contiguous input


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-2, 2), min_size=3, max_size=3))
def test_gradient_and_hessian_are_derivatives_of_h(x):
    m = _MODEL
    x = np.array(x)
    h = 1e-6
    eye = np.eye(3)
    fd_g = np.array([(m.decision_function(x + h * e) - m.decision_function(x - h * e)) / (2 * h) for e in eye])
    fd_H = np.array([(m.gradient(x + h * e) - m.gradient(x - h * e)) / (2 * h) for e in eye])
    np.testing.assert_allclose(m.gradient(x), fd_g, atol=1e-6)
    np.testing.assert_allclose(m.hessian(x), fd_H, atol=1e-5)
    np.testing.assert_allclose(m.hessian(x), m.hessian(x).T, atol=1e-12)


_MODEL = _fitted(KERNELS[0], seed=5)


def test_prediction_shapes_and_bad_queries():
    m = _MODEL
    assert m.decision_function(np.zeros((4, 3))).shape == (4,)
    assert m.gradient(np.zeros((4, 3))).shape == (4, 3)
    assert m.hessian(np.zeros((4, 3))).shape == (4, 3, 3)
    assert m.gradient([0.0, 0.0, 0.0]).shape == (3,)
    with pytest.raises(ParameterError, match=r"\(3,\)"):
        m.decision_function(np.zeros(2))
    with pytest.raises(ParameterError):
        m.gradient(np.zeros((2, 2, 3)))


def test_support_vectors_of_each_kind_are_exposed():
    m = _MODEL
    assert len(m.dual_coef_) == 4 and m.set_kinds_[2] == "GradientInequality"
    assert m.dual_coef_[3].shape == (3, 3)
    for k in range(4):
        nz = m.dual_coef_[k] != 0
        idx = np.flatnonzero(nz.any(axis=1) if nz.ndim == 2 else nz)
        np.testing.assert_array_equal(m.support_[k], idx)
        assert m.n_support_[k] == nz.sum()
    assert np.all(m.dual_coef_[0] >= 0) and np.all(m.dual_coef_[0] <= 2.0)
    assert m.n_support_value_ == m.n_support_[0] + m.n_support_[1]
    assert m.n_support_gradient_ == m.n_support_[2] + m.n_support_[3]
    P, U = m.gradient_inequality_support_
    assert P.shape == (m.n_support_[2], 3)
    np.testing.assert_allclose(np.linalg.norm(U, axis=1), 1.0)


def test_save_load_round_trip(tmp_path):
    m = _MODEL
    path = graspds.save(m, tmp_path / "gsvm.npz")
    back = graspds.load(path)
    assert isinstance(back, GradientSVM) and back.get_params() == m.get_params()
    X = np.random.default_rng(3).normal(size=(10, 3))
    np.testing.assert_array_equal(back.decision_function(X), m.decision_function(X))
    np.testing.assert_array_equal(back.hessian(X), m.hessian(X))
    assert back.n_support_ == m.n_support_ and back.dual_objective_ == m.dual_objective_
    np.testing.assert_array_equal(back.gradient_inequality_support_[1], m.gradient_inequality_support_[1])


def test_unfitted_use_raises():
    with pytest.raises(NotFittedError):
        GradientSVM().decision_function(np.zeros(2))
    with pytest.raises(NotFittedError):
        GradientSVM().n_support_value_


def test_zero_directions_are_dropped_and_counted():
    X = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    D = np.array([[1.0, 0.0], [0.0, 5e-5], [0.0, 3.0]])
    gi = GradientInequality(X, D)
    assert gi.n_dropped == 1 and list(gi.dropped) == [1] and list(gi.kept) == [0, 2]
    np.testing.assert_allclose(gi.directions, [[1, 0], [0, 0], [0, 1]])
    m = GradientSVM().fit([ValueInequality(X, [1.0, -1.0, 1.0]), gi])
    assert m.n_dropped_ == [0, 1] and m.dual_coef_[1][1] == 0.0
    with pytest.raises(ParameterError, match="all 3 directions"):
        GradientInequality(X, np.zeros((3, 2)))


@pytest.mark.parametrize(
    "build, match",
    [
        (lambda: ValueInequality(np.zeros((3, 2)), [1, -1, 0]), r"y\[2\]"),
        (lambda: ValueInequality(np.zeros((3, 2)), [1, -1]), "shape"),
        (lambda: ValueEquality([[0.0], [np.nan]], [1.0, 2.0]), r"Z\[1, 0\]"),
        (lambda: ValueEquality(np.zeros((2, 1)), [1.0, 2.0], epsilon=-1), "epsilon"),
        (lambda: GradientEquality(np.zeros((2, 2)), np.zeros((2, 3))), "shape"),
        (lambda: GradientInequality(np.zeros((2, 2)), np.ones((2, 2)), C=0.0), "C must"),
        (lambda: ValueInequality(np.zeros(3), [1, 1, 1]), "2-D"),
    ],
)
def test_constraint_sets_validate_at_construction(build, match):
    with pytest.raises(ParameterError, match=match):
        build()
