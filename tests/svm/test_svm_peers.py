"""Peer checks: without gradient constraints and with bounded value multipliers the learned
function equals scikit-learn's SVC / SVR (libsvm) on the same data and hyper-parameters."""

import numpy as np
import pytest
from sklearn.svm import SVC, SVR

from graspds.svm import GradientSVM, ValueEquality, ValueInequality

GRID = np.stack(np.meshgrid(np.linspace(-2.5, 2.5, 15), np.linspace(-2.5, 2.5, 15)), -1).reshape(-1, 2)


@pytest.fixture
def data():
    rng = np.random.default_rng(7)
    X = rng.normal(size=(80, 2))
    y = np.where(X[:, 0] ** 2 + 0.5 * X[:, 1] + 0.3 * rng.normal(size=80) > 0.7, 1.0, -1.0)
    t = np.sin(2 * X[:, 0]) + 0.5 * X[:, 1] + 0.1 * rng.normal(size=80)
    return X, y, t


KERNELS = [
    {"kernel": "rbf", "gamma": 0.8},
    {"kernel": "poly", "degree": 3, "gamma": 0.5, "coef0": 1.0},
]


@pytest.mark.parametrize("kern", KERNELS, ids=["rbf", "poly"])
@pytest.mark.parametrize("solver", ["smo", "qp"])
def test_classification_equals_svc(data, kern, solver):
    X, y, _ = data
    ref = SVC(C=3.0, tol=1e-10, **kern).fit(X, y)
    m = GradientSVM(solver=solver, tol=1e-9, **kern).fit([ValueInequality(X, y, C=3.0)])
    np.testing.assert_allclose(m.decision_function(GRID), ref.decision_function(GRID), atol=1e-4)
    assert m.bias_ == pytest.approx(ref.intercept_[0], abs=1e-4)
    assert sorted(m.support_[0]) == sorted(ref.support_)


@pytest.mark.parametrize("kern", KERNELS, ids=["rbf", "poly"])
@pytest.mark.parametrize("solver", ["smo", "qp"])
def test_regression_equals_svr(data, kern, solver):
    X, _, t = data
    ref = SVR(C=2.0, epsilon=0.1, tol=1e-10, **kern).fit(X, t)
    m = GradientSVM(solver=solver, tol=1e-9, **kern).fit([ValueEquality(X, t, epsilon=0.1, C=2.0)])
    np.testing.assert_allclose(m.decision_function(GRID), ref.predict(GRID), atol=1e-4)
    np.testing.assert_allclose(m.dual_coef_[0][ref.support_], ref.dual_coef_[0], atol=1e-4)
