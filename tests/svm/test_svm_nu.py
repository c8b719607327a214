"""nu-parameterisation (Eq. 4.19): Proposition 2's lower bounds on support-vector counts."""

import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.svm import GradientEquality, GradientInequality, GradientSVM, ValueEquality, ValueInequality


def _sine(m, seed=0):
    rng = np.random.default_rng(seed)
    x = np.sort(rng.uniform(-3, 3, m))[:, None]
    return x, 10 * np.sin(x[:, 0]) + rng.normal(size=m), 10 * np.cos(x) + rng.normal(size=(m, 1))


@pytest.mark.parametrize("nu_a, nu_b", [(0.1, 0.1), (0.1, 0.9), (0.9, 0.1), (0.9, 0.9)])
@pytest.mark.parametrize("solver", ["smo", "qp"])
def test_equality_sets_meet_proposition_2(nu_a, nu_b, solver):
    # Table 4.1b: 20 points, 1-D, value and gradient equality.
    x, v, g = _sine(20)
    m = GradientSVM(gamma=0.5, solver=solver, tol=1e-9, nu=(nu_a, nu_b)).fit(
        [ValueEquality(x, v, C=100.0), GradientEquality(x, g, C=100.0)]
    )
    assert m.n_support_[0] >= nu_a * 20 - 1e-9
    assert m.n_support_[1] >= nu_b * 1 * 20 - 1e-9  # M_beta >= nu N M_x
    # what carries the bound: sum (beta + beta*) = C nu with each <= C / M
    assert np.abs(m.dual_coef_[1]).sum() <= 100.0 * nu_b * (1 + 1e-9)
    assert np.abs(m.dual_coef_[1]).max() <= 100.0 / 20 * (1 + 1e-9)


@pytest.mark.parametrize("nu_b", [0.2, 0.6])
def test_gradient_inequality_meets_proposition_2(nu_b):
    rng = np.random.default_rng(2)
    X = rng.normal(size=(40, 2))
    y = np.where(X[:, 0] > 0, 1.0, -1.0)
    V = np.column_stack([-y, rng.normal(size=40)])  # directions fighting the classifier
    m = GradientSVM(gamma=0.5, tol=1e-9, nu=(None, nu_b)).fit(
        [ValueInequality(X, y, C=10.0), GradientInequality(X, V, C=1.0)]
    )
    assert m.n_support_[1] >= nu_b * 40 - 1e-9
    assert m.dual_coef_[1].sum() == pytest.approx(nu_b, rel=1e-6)


def test_vector_nu_per_axis():
    rng = np.random.default_rng(4)
    X = rng.uniform(-1, 1, size=(15, 2))
    D = np.column_stack([np.cos(3 * X[:, 0]), X[:, 1]])
    nu = np.array([0.2, 0.8])
    m = GradientSVM(gamma=1.0, tol=1e-9, fit_bias=False, nu=[nu]).fit([GradientEquality(X, D, C=5.0)])
    counts = (m.dual_coef_[0] != 0).sum(axis=0)
    assert np.all(counts >= nu * 15 - 1e-9)
    assert m.n_support_[0] >= nu.sum() * 15 - 1e-9


def test_nu_errors_name_the_set():
    x, v, g = _sine(10)
    with pytest.raises(ParameterError, match=r"set 1 \(GradientEquality\).*\(0, 1\]"):
        GradientSVM(nu=(0.5, 1.5)).fit([ValueEquality(x, v), GradientEquality(x, g)])
    with pytest.raises(ParameterError, match="finite C"):
        GradientSVM(nu=0.5).fit([ValueEquality(x, v, C=None)])
    X = np.array([[0.0], [1.0], [2.0], [3.0]])
    with pytest.raises(ParameterError, match="infeasible"):
        GradientSVM(nu=0.9).fit([ValueInequality(X, [1.0, 1.0, 1.0, -1.0])])
    with pytest.raises(ParameterError, match="only value set"):
        GradientSVM(nu=(0.5, None)).fit([ValueEquality(x, v), ValueEquality(x, v)])
