"""Small constraint-set problems shared by the svm tests (every kind and combination)."""

import numpy as np
import pytest

from graspds.svm import GradientEquality, GradientInequality, ValueEquality, ValueInequality


def two_class(rng, m=40):
    """Two classes split by x0 = 0 with velocities pointing away from the boundary."""
    X = rng.normal(size=(m, 2))
    y = np.where(X[:, 0] > 0, 1.0, -1.0)
    V = np.column_stack([y, 0.5 * rng.normal(size=m)])
    return X, y, V


def sine(rng, m=8):
    x = np.sort(rng.uniform(-3, 3, m))[:, None]
    return x, 10 * np.sin(x[:, 0]) + rng.normal(size=m), 10 * np.cos(x) + rng.normal(size=(m, 1))


def problem(name, rng):
    """(sets, estimator kwargs) of a named test problem."""
    if name == "classify_soft":
        X, y, V = two_class(rng)
        return [ValueInequality(X, y, C=5.0), GradientInequality(X[y > 0], V[y > 0], C=1.0)], {"gamma": 0.5}
    if name == "asvm_thesis":
        X, y, V = two_class(rng)
        return [
            ValueInequality(X, y, C=None),
            GradientInequality(X[y > 0], V[y > 0], C=2.0),
            GradientEquality([[1.5, 0.0]], [[0.0, 0.0]], epsilon=0.0, C=None),
        ], {"gamma": 0.5}
    if name == "sine_rbf":
        x, v, g = sine(rng)
        return [ValueEquality(x, v, epsilon=0.05, C=50.0), GradientEquality(x, g, epsilon=0.05, C=50.0)], {
            "gamma": 0.5
        }
    if name == "poly_regression":
        X = rng.uniform(-1, 1, size=(15, 2))
        f = X[:, 0] ** 2 - X[:, 1]
        grad = np.column_stack([2 * X[:, 0], -np.ones(15)])
        return [ValueEquality(X, f, epsilon=0.01, C=10.0), GradientEquality(X, grad, epsilon=0.01, C=10.0)], {
            "kernel": "poly", "degree": 3, "gamma": 0.5, "coef0": 1.0
        }
    if name == "poly_3d_blocks":
        X = rng.uniform(-1, 1, size=(10, 3))
        grad = np.column_stack([X[:, 1], X[:, 0], np.ones(10)])
        return [
            ValueEquality(X[:4], X[:4, 0] * X[:4, 1] + X[:4, 2], epsilon=0.0, C=None),
            GradientEquality(X, grad, epsilon=0.02, C=3.0),
        ], {"kernel": "poly", "degree": 2, "gamma": 1.0, "coef0": 1.0}
    if name == "energy_map":
        t = np.linspace(0, 1, 12)[:, None]
        X = np.hstack([2 - 2 * t, np.sin(3 * t)])
        Xdot = np.gradient(X, axis=0)
        return [
            ValueInequality(X, -np.ones(len(X)), C=None),
            GradientInequality(X, -Xdot, C=10.0),
            GradientEquality(X[-1:], np.zeros((1, 2)), epsilon=0.0, C=None),
        ], {"gamma": 2.0, "fit_bias": False, "bias": 0.0}
    if name == "fixed_bias_regression":
        x, v, g = sine(rng)
        return [ValueEquality(x, v, epsilon=0.1, C=20.0)], {"gamma": 0.5, "fit_bias": False, "bias": 1.5}
    if name == "nu_sine":
        x, v, g = sine(rng, m=12)
        return [ValueEquality(x, v, C=50.0), GradientEquality(x, g, C=50.0)], {"gamma": 0.5, "nu": (0.3, 0.6)}
    if name == "nu_classify":
        X, y, V = two_class(rng)
        return [ValueInequality(X, y, C=1.0), GradientInequality(X[y > 0], V[y > 0], C=1.0)], {
            "gamma": 0.5, "nu": (0.4, 0.5)
        }
    raise KeyError(name)


@pytest.fixture
def svm_problem():
    """``svm_problem(name, rng) -> (sets, estimator kwargs)``."""
    return problem


@pytest.fixture
def two_class_data():
    """``two_class_data(rng, m) -> (X, y, V)``."""
    return two_class
