import numpy as np
import pytest

from graspds.constraints.graspable import graspable_configurations
from graspds.constraints.routes import critical_routes, last_run_start, route_distances, threshold_bound
from graspds.errors import DemoError
from graspds.geometry import relative_state


def _brute_bound(success, fail):
    return max(min(np.linalg.norm(a - b) for a in s for b in f) for s in success for f in fail)


def test_threshold_bound_is_eq3():
    rng = np.random.default_rng(1)
    success = [rng.normal(size=(7, 6)) for _ in range(3)]
    fail = [rng.normal(size=(5, 6)) + 2.0 for _ in range(2)]
    assert threshold_bound(success, fail) == pytest.approx(_brute_bound(success, fail), rel=1e-12)


def test_route_distance_maxes_over_the_other_success_demos_only():
    line = np.zeros((5, 6))
    line[:, 0] = np.linspace(1.0, 0.0, 5)
    far = line.copy()
    far[:3, 1] = 0.5  # the third demo leaves the common route early on
    d = route_distances([line, line.copy(), far])
    # the far demo's own points would be at distance 0 from themselves; they are not compared
    np.testing.assert_allclose(d[2][:3], [0.5, 0.5, 0.5])
    np.testing.assert_allclose(d[0][:3], [0.5, 0.5, 0.25])  # the third demo is far from it there
    np.testing.assert_allclose(d[0][3:], 0.0)
    assert critical_routes(d, 0.1) == [3, 3, 3]
    # a subset reuses the table of nearest distances
    np.testing.assert_allclose(route_distances([line, line.copy(), far], members=[0, 2])[0][:3], [0.5, 0.5, 0.25])


def test_the_route_is_the_last_run_of_critical_samples():
    assert last_run_start(np.array([True, False, True, True])) == 2
    assert last_run_start(np.array([True, True])) == 0


def test_errors_without_fail_or_with_one_success():
    with pytest.raises(DemoError, match="fail demonstration"):
        threshold_bound([np.zeros((3, 6))], [])
    with pytest.raises(DemoError, match="at least 2"):
        route_distances([np.zeros((3, 6))])


def test_synthetic_routes_cover_the_path_phase(demos, model):
    # the CC of every demo contains its whole path phase (the last 140 samples)
    rel = []
    for d in demos.successes:
        _, s = graspable_configurations(d, 20, 0.015, 21)
        rel.append(relative_state(d.robot_position[s:], d.robot_rotation[s:], d.robot_position[-1],
                                  d.robot_rotation[-1]))
    for p, s in zip(rel, critical_routes(route_distances(rel), model.d_thrd_)):
        assert len(p) - s >= 140
