import importlib.util
import os

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported
pytest.importorskip("mujoco")
if importlib.util.find_spec("robosuite") is None:
    pytest.skip("robosuite model files not installed", allow_module_level=True)

from graspds.bench.cds_sim import (ALPHA_FACTORS, PUSH_DISTANCE, PUSH_WINDOW,  # noqa: E402
                                   push_setups)
from graspds.bench.cds_sim_falling import ADAPT_SHARE, MAX_ALPHA_FACTOR, intercept_alpha  # noqa: E402
from graspds.bench.cds_sim_demos import POWER_TOP, grasp_pose, home_grasp_pose  # noqa: E402
from graspds.bench.cds_sim_models import (PAIR_DISTANCE, ball_targets,  # noqa: E402
                                          side_by_side_pair)
from graspds.bench.cds_sim_trials import (ADAPT_FLOOR, ADAPT_TOL, REACH_RADIUS,  # noqa: E402
                                          finger_rejoin_time, reach_time, reaction_time,
                                          recovery_time,
                                          reopening_amplitude)
from graspds.geometry import relative_rotation_vector  # noqa: E402


def test_finger_rejoin_time_waits_until_the_fingers_stay_within_the_tolerance():
    t = np.arange(0.0, 5.0, 0.01)
    ref = np.zeros((t.size, 6))
    err = np.where(t < 1.0, 0.0, 0.4 * np.exp(-(t - 1.0) / 0.5))
    err = err + np.where((t > 2.5) & (t < 3.0), 0.1, 0.0)  # a second excursion
    fingers = ref + err[:, None]
    assert finger_rejoin_time(t, fingers, ref, 1.0) == pytest.approx(2.0, abs=0.011)
    never = ref + np.where(t < 1.0, 0.0, 0.4)[:, None]
    assert np.isnan(finger_rejoin_time(t, never, ref, 1.0))
    assert finger_rejoin_time(t, ref + 0.5 * ADAPT_TOL, ref, 1.0) == 0.0


def test_reaction_time_is_the_90_percent_recovery_after_the_peak():
    t = np.arange(0.0, 5.0, 0.01)
    ref = np.zeros((t.size, 6))
    err = np.where(t < 1.0, 0.0, 0.4 * np.exp(-(t - 1.0) / 0.5))
    fingers = ref + err[:, None]
    assert reaction_time(t, fingers, ref, 1.0) == pytest.approx(0.5 * np.log(10.0), abs=0.011)
    never = ref + np.where(t < 1.0, 0.0, 0.4)[:, None]
    assert np.isnan(reaction_time(t, never, ref, 1.0))
    assert reaction_time(t, ref + 0.5 * ADAPT_FLOOR, ref, 1.0) == 0.0


def test_reopening_amplitude_and_reach_time():
    t = np.arange(0.0, 4.0, 0.01)
    fbar = np.where(t < 2.0, 0.5 + 0.1 * t, 0.7 - 0.3 * np.sin(np.pi * np.clip(t - 2, 0, 1)))
    fingers = np.repeat(fbar[:, None], 6, axis=1)
    assert reopening_amplitude(t, fingers, 1.5) == pytest.approx(0.3, abs=1e-3)
    x = np.zeros((t.size, 3))
    x[:, 2] = np.maximum(0.3 - 0.1 * t, 0.0)
    assert reach_time(t, x, 1.0) == pytest.approx((0.3 - REACH_RADIUS) / 0.1 - 1.0, abs=0.011)
    assert np.isnan(reach_time(t, x + 1.0, 1.0))


def test_recovery_is_the_later_of_fingers_and_reach():
    assert recovery_time(0.1, 3.0) == 3.0
    assert recovery_time(4.5, 3.0) == 4.5
    assert np.isnan(recovery_time(float("nan"), 3.0))
    assert np.isnan(recovery_time(0.1, float("nan")))


def test_intercept_alpha_speeds_up_only_when_the_reaction_is_too_slow():
    assert intercept_alpha(10.0, 0.05, 2.0) == 10.0
    assert intercept_alpha(10.0, 0.6, 2.0) == pytest.approx(10.0 * 0.6 / (ADAPT_SHARE * 2.0))
    assert intercept_alpha(10.0, 100.0, 2.0) == 10.0 * MAX_ALPHA_FACTOR
    assert intercept_alpha(10.0, float("nan"), 2.0) == 10.0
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


@pytest.mark.sim
def test_robot_demos_start_at_the_home_pose_and_end_at_the_grasp():
    from graspds.bench.cds_sim_demos import robot_demos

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
    from graspds.bench.cds_sim import run_sim_experiments

    rows, summary = run_sim_experiments(tmp_path, quick=True)
    for key in ("cds_success_rate_switch", "gmm_success_rate_switch", "cds_success_rate_push",
                "gmm_success_rate_push", "grasp_switch_success_rate", "falling_success_rate"):
        assert 0.0 <= summary[key] <= 1.0, key
    assert set(summary["dT_adapt_by_Tp"]) == {"1.2", "1.5", "1.8", "2.1"}
    assert set(summary["dT_reach_by_Tp"]) == {"1.2", "1.5", "1.8", "2.1"}
    assert set(summary["dT_react_by_Tp"]) == {"1.2", "1.5", "1.8", "2.1"}
    assert set(summary["dT_fingers_by_Tp"]) == {"1.2", "1.5", "1.8", "2.1"}
    assert len(summary["dT_adapt_by_alpha"]) == 5
    assert summary["switch_trials"] == 4 and summary["push_trials"] == 2
    assert all(isinstance(r["measure"], str) for r in rows)
    assert sorted(p.name for p in tmp_path.glob("*.png")) == [
        "cds_sim_alpha.png", "cds_sim_falling.png", "cds_sim_grasp_switch.png",
        "cds_sim_push.png", "cds_sim_success.png", "cds_sim_switch.png",
        "cds_sim_switch_Tp.png"]
