import numpy as np
import pytest

import graspds
from graspds.data.synthetic_planning import TARGETS, synthetic_planning_demos
from graspds.energy import DemonstrationCostMap, EnergyMap
from graspds.errors import DemoError, NotFittedError, ParameterError

GAMMA = 1.0 / (2 * 0.08**2)


@pytest.fixture(scope="module")
def demos():
    return synthetic_planning_demos("simple", n_demos=3, n_samples=25, random_state=0)


@pytest.fixture(scope="module")
def fitted(demos):
    return EnergyMap(gamma=GAMMA, C=10.0, margin=1.0).fit(demos, targets=TARGETS["simple"])


def test_constraints_of_eq_5_1_hold(demos, fitted):
    X, V = demos.positions(), demos.velocities()
    h = fitted.energy(X)
    assert np.all(h <= -1.0 + 1e-6)  # region separation, hard
    g = fitted.gradient(X)
    # Soft (C) rows: the slope must give way next to the target, where grad h = 0.
    away = (np.linalg.norm(V, axis=1) > 1e-4) & (np.linalg.norm(X - TARGETS["simple"], axis=1) > 0.15)
    slope = np.einsum("ij,ij->i", g[away], V[away] / np.linalg.norm(V[away], axis=1)[:, None])
    assert np.mean(slope <= -1.0 + 1e-3) > 0.9
    assert np.linalg.norm(fitted.gradient(np.asarray(TARGETS["simple"]))) < 1e-5  # stability


def test_energy_vanishes_far_from_demonstrations(fitted):
    assert abs(fitted.energy(np.array([5.0, 5.0]))) < 1e-9  # b = 0, RBF vanishes


def test_energy_falls_along_a_demonstration(demos, fitted):
    h = fitted.energy(demos[1].x)
    assert h[-1] < h[0] - 0.3


def test_margin_zero_is_the_thesis_form_and_weaker(demos, fitted):
    thesis = EnergyMap(gamma=GAMMA, C=10.0).fit(demos, targets=TARGETS["simple"])
    h0, h1 = thesis.energy(demos[1].x), fitted.energy(demos[1].x)
    assert (h1[0] - h1[-1]) > (h0[0] - h0[-1])


def test_smo_and_qp_agree_with_a_margin(demos):
    small = demos[:2]
    a = EnergyMap(gamma=GAMMA, C=5.0, margin=0.5, solver="qp", tol=1e-8).fit(small, targets=TARGETS["simple"])
    b = EnergyMap(gamma=GAMMA, C=5.0, margin=0.5, solver="smo", tol=1e-8).fit(small, targets=TARGETS["simple"])
    grid = np.random.default_rng(0).uniform(0, 1, (50, 2))
    np.testing.assert_allclose(a.energy(grid), b.energy(grid), atol=2e-4)


def test_save_load_round_trip(tmp_path, fitted):
    path = tmp_path / "energy.npz"
    graspds.save(fitted, path)
    loaded = graspds.load(path)
    x = np.array([0.3, 0.45])
    assert loaded.energy(x) == pytest.approx(fitted.energy(x), abs=1e-12)
    np.testing.assert_allclose(loaded.targets_, fitted.targets_)


def test_goal_region_without_targets():
    ds = synthetic_planning_demos("goal_line", n_demos=3, n_samples=25, random_state=1)
    m = EnergyMap(gamma=GAMMA, margin=1.0).fit(ds)
    assert m.targets_.shape == (0, 2)
    assert np.all(m.energy(ds.ends()) < -1.0 + 1e-6)


def test_bad_input_is_named(demos):
    with pytest.raises(ParameterError, match="gamma"):
        EnergyMap(gamma=-1.0).fit(demos)
    with pytest.raises(ParameterError, match="margin"):
        EnergyMap(margin=-0.1).fit(demos)
    with pytest.raises(ParameterError, match="targets"):
        EnergyMap().fit(demos, targets=[1.0, 2.0, 3.0])
    with pytest.raises(DemoError, match="demos"):
        EnergyMap().fit([])
    with pytest.raises(NotFittedError):
        EnergyMap().energy(np.zeros(2))


def test_cost_map_is_normalised_distance_with_its_gradient(demos):
    cm = DemonstrationCostMap().fit(demos)
    X = demos.positions()
    assert np.all(cm.cost(X) == 0.0)
    x = np.array([0.37, 0.91])
    eps = 1e-6
    fd = np.array([(cm.cost(x + eps * e) - cm.cost(x - eps * e)) / (2 * eps) for e in np.eye(2)])
    np.testing.assert_allclose(cm.gradient(x), fd, rtol=1e-5)
    lo, hi = X.min(axis=0), X.max(axis=0)
    d = np.min(np.linalg.norm(X - x, axis=1))
    assert cm.cost(x) == pytest.approx(d / np.linalg.norm(hi - lo))
    with pytest.raises(ParameterError, match="scale"):
        DemonstrationCostMap(scale=0.0).fit(demos)
