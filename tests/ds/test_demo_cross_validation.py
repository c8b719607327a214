"""Leave-one-demo-out model selection: folds, scores, refit, bad input."""

import numpy as np
import pytest

from graspds.data import load_lasa, subsample
from graspds.ds import MeanTrajectoryDS
from graspds.ds.demo_cross_validation import (
    LeaveOneDemoOutSearch,
    held_out_score,
    leave_one_demo_out_fold_scores,
    leave_one_demo_out_score,
    parameter_grid,
)
from graspds.errors import DemoError, ParameterError


@pytest.fixture(scope="module")
def demos():
    return subsample(load_lasa("Angle")[0:4], 2)


def test_grid_lists_every_combination():
    assert parameter_grid({"a": [1, 2], "b": ["x"]}) == [{"a": 1, "b": "x"}, {"a": 2, "b": "x"}]
    with pytest.raises(ParameterError):
        parameter_grid({"a": []})


def test_score_is_the_mean_over_folds(demos):
    model = MeanTrajectoryDS(n_phases=60)
    folds = []
    for i in range(4):
        train = demos[[j for j in range(4) if j != i]]
        folds.append(held_out_score(MeanTrajectoryDS(n_phases=60).fit(train), train, demos[[i]]))
    assert leave_one_demo_out_score(model, demos) == pytest.approx(np.mean(folds))
    assert not hasattr(model, "mean_")  # the template is never fitted


def test_a_model_that_reproduces_its_demo_scores_better():
    demos = subsample(load_lasa("Sshape")[0:4], 2)
    good = MeanTrajectoryDS().fit(demos)
    slow = MeanTrajectoryDS(gain=0.01, n_phases=3).fit(demos)  # a crude 2-segment trajectory
    assert held_out_score(good, demos, demos[[0]]) < held_out_score(slow, demos, demos[[0]])


def test_fold_scores_hold_out_each_demo_in_turn(demos):
    folds = leave_one_demo_out_fold_scores(MeanTrajectoryDS(n_phases=60), demos)
    train = demos[[0, 1, 3]]
    assert folds.shape == (4,)
    assert folds[2] == pytest.approx(held_out_score(MeanTrajectoryDS(n_phases=60).fit(train), train, demos[[2]]))


def test_search_refits_the_best_candidate(demos):
    search = LeaveOneDemoOutSearch(MeanTrajectoryDS(n_phases=80), {"gain": [0.5, 5.0]}).fit(demos)
    assert search.cv_scores_.shape == (2,)
    assert search.fold_scores_.shape == (2, 4)
    np.testing.assert_allclose(search.cv_scores_, search.fold_scores_.mean(axis=1))
    assert search.best_params_ == search.candidates_[int(np.argmin(search.cv_scores_))]
    assert search.best_estimator_.gain == search.best_params_["gain"]
    assert search.best_estimator_.n_phases == 80
    x = np.ascontiguousarray(demos[0].x[5])
    np.testing.assert_array_equal(search.step(x, 0.01), search.best_estimator_.step(x, 0.01))
    np.testing.assert_array_equal(search.velocity(demos.positions()), search.best_estimator_.velocity(demos.positions()))


def test_bad_input(demos):
    with pytest.raises(ParameterError, match="no parameters"):
        LeaveOneDemoOutSearch(MeanTrajectoryDS(), {"K": [1]}).fit(demos)
    with pytest.raises(DemoError, match="at least 2"):
        leave_one_demo_out_score(MeanTrajectoryDS(), demos[[0]])
