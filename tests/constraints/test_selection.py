import numpy as np

from graspds.constraints import ConstraintAwareDS
from graspds.constraints.selection import tracking_score
from graspds.data.synthetic_tool_use import synthetic_tool_use


def test_score_of_the_demonstrated_path_itself_is_zero(demos):
    d = demos.successes[0]
    assert tracking_score(d.robot_position, d.robot_rotation, d.robot_position, d.robot_rotation) < 1e-6
    # staying at the start is close to the path but far from the target
    stay_r = np.repeat(d.robot_position[:1], 10, 0)
    stay_R = np.repeat(d.robot_rotation[:1], 10, 0)
    assert tracking_score(stay_r, stay_R, d.robot_position, d.robot_rotation) > 0.2


def test_cross_validation_picks_the_best_pair_of_its_table():
    demos = synthetic_tool_use(np.random.default_rng(3), 4, 2, n_approach=40, n_transit=50, n_path=90)
    model = ConstraintAwareDS(c_act_grid=(0.5, 1.5), d_thrd_fractions=(0.5, 1.0), cv_max_steps=1500,
                              max_gp_points=150).fit(demos)
    table = model.cv_table_
    assert table.shape == (4, 4)
    np.testing.assert_allclose(table[:, 0], np.repeat([0.5, 1.0], 2) * model.d_bound_)
    chosen = table[(table[:, 0] == model.d_thrd_) & (table[:, 1] == model.c_act_)][0]
    assert chosen[3] == 1.0  # its law, learned from all demos, reaches the target
    better = table[table[:, 2] < chosen[2]]
    assert np.all(better[:, 3] == 0.0)  # every better-scored pair was tried and stalled
    # c_act = 0.5 never activates from the via point (e_cct there is r_act + xi_act)
    assert np.all(table[table[:, 1] == 0.5, 2] > table[table[:, 1] == 1.5, 2])
    assert model.c_act_ == 1.5


def test_given_thresholds_skip_the_cross_validation(model):
    assert model.cv_table_.shape == (0, 4)
