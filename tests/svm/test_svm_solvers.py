"""SMO against the Clarabel QP backend on every kind of problem, and the solvers' failure modes."""

import numpy as np
import pytest
from graspds.errors import ConvergenceWarning, ParameterError
from graspds.svm import GradientEquality, GradientInequality, GradientSVM, ValueEquality, ValueInequality
from graspds.svm.dual import build_dual, gram, kkt_violations, objective, row_gradient

PROBLEMS = (
    "classify_soft", "asvm_thesis", "sine_rbf", "poly_regression", "poly_3d_blocks", "energy_map",
    "fixed_bias_regression", "nu_sine", "nu_classify",
)


@pytest.fixture
def fit(svm_problem):
    def fit(name, solver, seed=3, **extra):
        sets, kw = svm_problem(name, np.random.default_rng(seed))
        return GradientSVM(solver=solver, tol=1e-8, **kw, **extra).fit(sets), sets

    return fit


@pytest.mark.parametrize("name", PROBLEMS)
def test_smo_and_qp_reach_the_same_dual_objective(name, fit):
    smo, _ = fit(name, "smo")
    qp, _ = fit(name, "qp")
    assert smo.kkt_gap_ <= 1e-8
    rel = abs(smo.dual_objective_ - qp.dual_objective_) / max(1.0, abs(qp.dual_objective_))
    assert rel <= 1e-6, (smo.dual_objective_, qp.dual_objective_)


@pytest.mark.parametrize("name", ["classify_soft", "asvm_thesis", "sine_rbf", "energy_map", "nu_sine"])
def test_smo_and_qp_learn_the_same_function(name, fit):
    smo, sets = fit(name, "smo")
    qp, _ = fit(name, "qp")
    X = np.random.default_rng(0).uniform(-3, 3, size=(50, sets[0].dim))
    scale = 1.0 + np.abs(qp.decision_function(X)).max()
    np.testing.assert_allclose(smo.decision_function(X), qp.decision_function(X), atol=1e-4 * scale)
    np.testing.assert_allclose(smo.gradient(X), qp.gradient(X), atol=1e-4 * scale)


@pytest.mark.parametrize("name", ["classify_soft", "asvm_thesis", "sine_rbf"])
def test_warm_start_reaches_the_same_optimum(name, fit):
    cold, _ = fit(name, "smo", warm_start=False)
    warm, _ = fit(name, "smo", warm_start=True)
    assert warm.dual_objective_ == pytest.approx(cold.dual_objective_, rel=1e-9)


def test_reported_objective_and_gap_match_the_dense_reference(svm_problem):
    sets, kw = svm_problem("asvm_thesis", np.random.default_rng(5))
    m = GradientSVM(tol=1e-9, **kw).fit(sets)
    prob = build_dual(sets, [None] * len(sets), True, 0.0)
    from graspds.svm import make_kernel

    K = gram(prob, make_kernel("rbf", kw["gamma"], 3, 1.0))
    # rebuild lambda from the per-set multipliers (value rows: alpha; gradient: beta)
    lam = np.concatenate([m.dual_coef_[0], m.dual_coef_[1], np.maximum(0, m.dual_coef_[2].ravel()),
                          np.maximum(0, -m.dual_coef_[2].ravel())])
    a = np.bincount(prob.base, weights=prob.sign * lam, minlength=prob.n_bases)
    F = K @ a
    assert objective(prob, lam, F) == pytest.approx(m.dual_objective_, rel=1e-10)
    assert kkt_violations(prob, lam, row_gradient(prob, lam, F))[0] <= 1e-9


def test_hard_constraints_hold_at_the_solution(svm_problem):
    sets, kw = svm_problem("asvm_thesis", np.random.default_rng(1))
    for solver in ("smo", "qp"):
        m = GradientSVM(solver=solver, tol=1e-9, **kw).fit(sets)
        vi, gi, ge = sets
        assert np.all(vi.y * m.decision_function(vi.Z) >= 1 - 1e-6)
        np.testing.assert_allclose(m.gradient(ge.X), 0.0, atol=1e-6)
        slack_free = m.dual_coef_[1] < gi.C
        proj = np.einsum("nd,nd->n", m.gradient(gi.X), gi.directions)
        assert np.all(proj[slack_free] >= -1e-6)


def test_exact_gradient_equality_uses_the_vector_update():
    # grad h = d exactly at the points (Eq. 4.18), value fixed at one point.
    X = np.array([[0.0, 0.0], [1.0, 0.5], [-0.5, 1.0]])
    D = np.array([[1.0, -1.0], [0.0, 2.0], [0.5, 0.5]])
    sets = [ValueEquality(X[:1], [0.0], epsilon=0.0, C=None), GradientEquality(X, D, epsilon=0.0, C=None)]
    m = GradientSVM(gamma=0.7, tol=1e-10).fit(sets)
    np.testing.assert_allclose(m.gradient(X), D, atol=1e-8)
    assert abs(m.decision_function(X[0])) < 1e-8


def test_energy_map_variant_of_eq_5_1(svm_problem):
    sets, kw = svm_problem("energy_map", np.random.default_rng(0))
    m = GradientSVM(tol=1e-9, **kw).fit(sets)
    vi, gi, ge = sets
    assert m.bias_ == 0.0
    assert np.all(m.decision_function(vi.Z) <= -1 + 1e-6)
    assert abs(m.decision_function(np.array([40.0, 40.0]))) < 1e-12
    np.testing.assert_allclose(m.gradient(ge.X), 0.0, atol=1e-6)
    # h decreases along the demonstration (d = -xdot) except where slack is paid
    proj = np.einsum("nd,nd->n", m.gradient(gi.X), gi.directions)
    assert np.all(proj[m.dual_coef_[1] < gi.C] >= -1e-6)


@pytest.mark.parametrize("solver", ["smo", "qp", "osqp"])
def test_non_separable_hard_margin_is_an_error_naming_the_set(solver, two_class_data):
    X = np.array([[0.0, 0.0], [1.0, 1.0], [0.0, 1.0], [1.0, 0.0]])
    y = np.array([1.0, 1.0, -1.0, -1.0])
    rng = np.random.default_rng(0)
    Xg, _, V = two_class_data(rng, 10)
    sets = [GradientInequality(Xg, V, C=1.0), ValueInequality(X, y, C=None)]
    with pytest.raises(ParameterError, match=r"constraint set 1 \(ValueInequality, C=None"):
        GradientSVM(kernel="poly", degree=1, solver=solver).fit(sets)


def test_iteration_limit_warns_with_the_set_at_fault(svm_problem):
    sets, kw = svm_problem("classify_soft", np.random.default_rng(0))
    with pytest.warns(ConvergenceWarning, match=r"max_iter=3 .*constraint set \d \("):
        m = GradientSVM(max_iter=3, **kw).fit(sets)
    assert m.n_iter_ == 3 and m.kkt_gap_ > 1e-6


def test_qp_iteration_limit_warns(svm_problem):
    sets, kw = svm_problem("classify_soft", np.random.default_rng(0))
    with pytest.warns(ConvergenceWarning, match="Clarabel stopped"):
        GradientSVM(solver="qp", max_iter=2, **kw).fit(sets)


def test_bad_estimator_input_is_rejected(two_class_data):
    X, y, V = two_class_data(np.random.default_rng(0), 10)
    vi = ValueInequality(X, y)
    with pytest.raises(ParameterError, match="dimension 3"):
        GradientSVM().fit([vi, GradientInequality(np.ones((2, 3)), np.ones((2, 3)))])
    with pytest.raises(ParameterError, match="fit_bias=True needs"):
        GradientSVM().fit([GradientInequality(X, V)])
    with pytest.raises(ParameterError, match="solver"):
        GradientSVM(solver="cvxopt").fit([vi])
    with pytest.raises(ParameterError, match="nu has 1 entries"):
        GradientSVM(nu=[0.5]).fit([vi, GradientInequality(X, V)])
    with pytest.raises(ParameterError, match="expected one of"):
        GradientSVM().fit([vi, (X, y)])
    with pytest.raises(ParameterError, match="tol"):
        GradientSVM(tol=0.0).fit([vi])


def test_exact_polish_of_the_active_rows_reaches_the_qp_optimum(svm_problem):
    from graspds.svm import make_kernel
    from graspds.svm.jit_kernels import RBF
    from graspds.svm.smo import _polish, solve_smo

    sets, kw = svm_problem("asvm_thesis", np.random.default_rng(2))
    prob = build_dual(sets, [None] * len(sets), True, 0.0)
    kern = make_kernel("rbf", kw["gamma"], 3, 1.0)
    early = solve_smo(prob, RBF, kw["gamma"], 0.0, 1, tol=1e-9, max_iter=5, cache_size=10.0,
                      warm_start=False, diverge_limit=1e10)
    lam, F = early.lam.copy(), early.F.copy()
    f_before = objective(prob, lam, F)
    assert _polish(prob, kern, lam, F, np.arange(prob.n_rows))
    K = gram(prob, kern)
    np.testing.assert_allclose(F, K @ np.bincount(prob.base, weights=prob.sign * lam, minlength=prob.n_bases),
                               atol=1e-9)
    qp = GradientSVM(solver="qp", **kw).fit(sets)
    assert objective(prob, lam, F) < f_before
    assert objective(prob, lam, F) == pytest.approx(qp.dual_objective_, rel=1e-7)


@pytest.mark.parametrize("name", ["classify_soft", "sine_rbf", "poly_regression", "nu_classify"])
def test_osqp_backend_reaches_the_clarabel_objective(name, fit):
    qp, _ = fit(name, "qp")
    peer, _ = fit(name, "osqp", qp_tol=1e-9, max_iter=200_000)
    rel = abs(peer.dual_objective_ - qp.dual_objective_) / max(1.0, abs(qp.dual_objective_))
    assert rel <= 1e-6, (peer.dual_objective_, qp.dual_objective_)


def test_qp_tolerance_sets_the_accuracy_of_the_returned_multipliers(svm_problem):
    sets, kw = svm_problem("sine_rbf", np.random.default_rng(3))
    loose = GradientSVM(solver="qp", qp_tol=1e-2, **kw).fit(sets)
    tight = GradientSVM(solver="qp", **kw).fit(sets)
    assert loose.n_iter_ < tight.n_iter_
    assert loose.dual_objective_ > tight.dual_objective_
    assert tight.kkt_gap_ < loose.kkt_gap_


def test_osqp_iteration_limit_warns(svm_problem):
    sets, kw = svm_problem("sine_rbf", np.random.default_rng(0))
    with pytest.warns(ConvergenceWarning, match="OSQP stopped with status MaxIterations"):
        GradientSVM(solver="osqp", qp_tol=1e-10, max_iter=25, **kw).fit(sets)


def test_unknown_qp_method_is_rejected(svm_problem):
    from graspds.svm.dual import build_dual as build
    from graspds.svm.qp import solve_qp

    sets, kw = svm_problem("classify_soft", np.random.default_rng(0))
    prob = build(sets, [None] * len(sets), True, 0.0)
    with pytest.raises(ParameterError, match="unknown QP method 'gurobi'"):
        solve_qp(prob, np.eye(prob.n_bases), method="gurobi")
