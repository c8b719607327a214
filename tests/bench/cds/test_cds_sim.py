import importlib.util
import os

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported
pytest.importorskip("mujoco")
if importlib.util.find_spec("robosuite") is None:
    pytest.skip("robosuite model files not installed", allow_module_level=True)

from graspds.bench.cds.experiments import (ALPHA_FACTORS, PUSH_DISTANCE, PUSH_WINDOW,  # noqa: E402
                                   push_setups)
from graspds.bench.cds.falling import MAX_ALPHA_FACTOR  # noqa: E402
from graspds.bench.cds.demos import POWER_TOP, grasp_pose, home_grasp_pose  # noqa: E402
from graspds.bench.cds.models import (PAIR_DISTANCE, ball_targets,  # noqa: E402
                                          side_by_side_pair)
from graspds.geometry import relative_rotation_vector  # noqa: E402


def test_intercept_alpha_is_capped_at_the_fastest_alpha_experiment_2_ran():
    assert MAX_ALPHA_FACTOR == max(ALPHA_FACTORS)  # no faster than experiment 2 measured


def test_side_by_side_pairs_and_pushes_stay_in_their_ranges():
    rng = np.random.default_rng(0)
    for _ in range(50):
        a, b = side_by_side_pair(rng)
        for ball in (a, b):
            rho = np.hypot(*ball.centre[:2])
            assert PAIR_DISTANCE[0] - 0.021 <= rho <= PAIR_DISTANCE[1] + 0.021
            assert ball.centre[2] == ball.radius
        gap = np.linalg.norm(np.subtract(a.centre, b.centre)) - a.radius - b.radius
        assert gap > 0.05
    for _, pushes in push_setups(30, rng):
        assert 1 <= len(pushes) <= 2
        for p in pushes:
            d = np.asarray(p.displacement)
            assert PUSH_WINDOW[0] <= p.time <= PUSH_WINDOW[1] and d[2] >= 0
            assert PUSH_DISTANCE[0] - 1e-9 <= np.linalg.norm(d) <= PUSH_DISTANCE[1] + 1e-9
        if len(pushes) == 2:
            assert pushes[1].time - pushes[0].time >= 0.8


def test_success_by_radius_counts_each_trial_in_one_bucket():
    from types import SimpleNamespace

    from graspds.bench.cds.trials import success_by_radius

    runs = [SimpleNamespace(success=ok) for ok in (True, False, True, True, False)]
    out = success_by_radius(runs, [0.03, 0.034, 0.035, 0.045, 0.0449])
    assert out == {"3.0-3.5": {"success_rate": 0.5, "trials": 2},
                   "3.5-4.0": {"success_rate": 1.0, "trials": 1},
                   "4.0-4.5": {"success_rate": 0.5, "trials": 2}}
    assert np.isnan(success_by_radius(runs[:1], [0.03])["4.0-4.5"]["success_rate"])


def test_inferred_reference_adds_the_policys_posture_and_stays_in_the_hands_range():
    from types import SimpleNamespace

    from graspds.bench.cds.trials import inferred_reference

    x = np.array([[0.3, 0.0, 0.0], [0.0, 0.0, 0.0]])
    trace = SimpleNamespace(key=np.array([None, None], dtype=object), x=x,
                            posture=np.full((2, 6), 0.55), fingers=np.zeros((2, 6)))
    model = SimpleNamespace(inferred_fingers=lambda X: -np.linalg.norm(X, axis=1)[:, None]
                            * np.full(6, 3.0))
    ref = inferred_reference(trace, lambda key: model)
    np.testing.assert_allclose(ref, [[0.0] * 6, [0.55] * 6])


@pytest.mark.sim
def test_each_ball_gets_a_posture_from_its_size_the_larger_the_more_open():
    from graspds.bench.cds.models import ball_posture

    small, large = ball_posture(0.03), ball_posture(0.045)
    assert small.shape == (6,) and np.all(large < small) and np.all(large > 0.4)


@pytest.mark.sim
def test_robot_demos_start_at_the_home_pose_and_end_at_the_grasp():
    from graspds.bench.cds.demos import robot_demos

    targets = ball_targets(2, np.random.default_rng(1))
    demos = robot_demos(POWER_TOP, targets, 1, 0, start_spread=0.0, orientation_spread=0.0,
                        hand_noise=0.0, orientation_noise=0.0, finger_noise=0.0)
    assert len(demos) == 4 and demos.has_orientation
    p_home, q_home = home_grasp_pose()
    for demo, (centre, hold, *start) in zip(demos, targets):
        p_g, q_g = grasp_pose(POWER_TOP, centre, hold)
        p0, q0 = start[0] if start else (p_home, q_home)
        np.testing.assert_allclose(np.linalg.norm(demo.x[0]), np.linalg.norm(p0 - p_g), atol=1e-9)
        o0 = relative_rotation_vector(q_g, q0)
        np.testing.assert_allclose(demo.channels["orientation"][0], o0, atol=1e-9)
        np.testing.assert_allclose(demo.x[-1], 0.0, atol=1e-6)


@pytest.mark.sim
@pytest.mark.slow
def test_quick_robot_experiments_report_every_summary_key_and_plot(tmp_path):
    from graspds.bench.cds.experiments import run_sim_experiments

    rows, summary = run_sim_experiments(tmp_path, quick=True)
    for key in ("cds_success_rate_switch", "gmm_success_rate_switch", "cds_success_rate_push",
                "gmm_success_rate_push", "grasp_switch_success_rate", "falling_success_rate"):
        assert 0.0 <= summary[key] <= 1.0, key
    assert summary["falling_gravity"] == 9.81 and summary["falling_trials"] == 4
    assert 0.0 <= summary["falling_reachable_fraction"] <= 1.0
    assert set(summary["falling_success_by_time"]) == {"0.00-0.30", "0.30-0.35", "0.35-0.40",
                                                       "0.40-0.45", "0.45-0.50", "0.50-0.60"}
    assert set(summary["dT_adapt_by_Tp"]) == {"1.2", "1.5", "1.8", "2.1"}
    assert set(summary["dT_reach_by_Tp"]) == {"1.2", "1.5", "1.8", "2.1"}
    assert set(summary["dT_react_by_Tp"]) == {"1.2", "1.5", "1.8", "2.1"}
    assert set(summary["dT_fingers_by_Tp"]) == {"1.2", "1.5", "1.8", "2.1"}
    assert len(summary["dT_adapt_by_alpha"]) == 5
    assert summary["switch_trials"] == 4 and summary["push_trials"] == 2
    from graspds.bench.cds.ablations import ABLATIONS

    measures = {r["measure"]: r for r in rows}
    for name in ABLATIONS:
        for method in ("cds", "gmm"):
            for kind in ("switch", "push"):
                row = measures[f"{method}_success_{kind}_{name}"]
                assert row["trials"] == 1 and 0.0 <= row["value"] <= 1.0
                assert summary[f"{method}_success_rate_{kind}_{name}"] == row["value"]
                assert summary["ablation_table"][name][f"{method}_{kind}"] == row["value"]
    for key in ("cds_success_switch_by_radius", "gmm_success_push_by_radius"):
        buckets = summary[key]
        assert list(buckets) == ["3.0-3.5", "3.5-4.0", "4.0-4.5"]
        assert sum(b["trials"] for b in buckets.values()) == (4 if "switch" in key else 2)
    assert all(isinstance(r["measure"], str) for r in rows)
    assert sorted(p.name for p in tmp_path.glob("*.png")) == [
        "cds_sim_alpha.png", "cds_sim_falling.png", "cds_sim_falling_time.png",
        "cds_sim_grasp_switch.png",
        "cds_sim_push.png", "cds_sim_success.png", "cds_sim_switch.png",
        "cds_sim_switch_Tp.png"]


def test_tp_statistics_means_standard_errors_and_a_paired_spread():
    from graspds.bench.cds.experiments import tp_statistics

    rng = np.random.default_rng(0)
    placement = rng.normal(2.0, 0.5, size=(200, 1))  # common to every T_p
    dts = placement + np.array([0.0, 0.0, 0.1, 0.2]) + rng.normal(0.0, 0.01, size=(200, 4))
    dts[3, 1] = np.nan  # one not recovered
    stats = tp_statistics(dts, np.random.default_rng(1))
    assert list(stats["n"]) == [200, 199, 200, 200]
    np.testing.assert_allclose(stats["mean"], np.nanmean(dts, axis=0))
    np.testing.assert_allclose(stats["se"][0], np.std(dts[:, 0], ddof=1) / np.sqrt(200))
    assert stats["spread"] == pytest.approx(0.2 / np.mean(stats["mean"]), rel=0.05)
    # pairing: the placements' 0.5 s spread cancels, so the spread is resolved to ~0.1 %
    # although each mean's standard error is ~1.7 %
    assert stats["spread_se"] < 0.005 < 0.01 < stats["se"][0] / stats["mean"][0]
