import json

import numpy as np
import pytest

pytest.importorskip("mujoco")

from graspds.bench import errt  # noqa: E402
from graspds.bench.errt import window as W  # noqa: E402
from graspds.planning import PointGoal, TaskSpaceGoal  # noqa: E402


@pytest.fixture(scope="module")
def narrow():
    _, arm = W.window_scene(0.25)
    return arm


@pytest.mark.sim
def test_scene_frees_the_nominal_pose_and_the_certificate_and_blocks_the_wall(narrow):
    q_nom = W.nominal_pose(narrow)
    assert narrow.is_free(q_nom)
    assert np.allclose(narrow.position(q_nom), W.NOMINAL_HAND, atol=1e-3)
    free, cert = W.ik_certificate(narrow, q_nom)
    assert free and len(cert) == 40
    assert np.linalg.norm(narrow.position(cert[-1]) - np.asarray(W.TARGET)) < W.GOAL_TOL
    # the same hand target 10 cm beside the window (inside the wall panel) collides with the wall
    from graspds.sim.kinematics import solve_ik

    beside = solve_ik(narrow.robot.kinematics, np.array([W.WALL_X, 0.2, W.TARGET[2]]), W.hand_orientation(narrow),
                      q0=cert[-1], restarts=0)
    assert not narrow.is_free(beside.q)
    assert any("wall" in a or "wall" in b for a, b in narrow.robot.contacts(beside.q))
    # the straight joint-space segment from the nominal pose to the goal goes through the wall
    assert not narrow.motion_is_free(q_nom, cert[-1])


@pytest.mark.sim
def test_goal_test_is_on_the_hand_position(narrow):
    _, cert = W.ik_certificate(narrow, W.nominal_pose(narrow))
    goal = TaskSpaceGoal(PointGoal(np.asarray(W.TARGET), W.GOAL_TOL), narrow)
    assert goal.reached(cert[-1]) and not goal.reached(cert[0])


def test_demonstrations_reach_the_target_and_the_energy_falls_along_them():
    demos = W.window_demos(np.random.default_rng(0))
    assert len(demos) == W.N_DEMOS
    for d in demos:
        assert np.allclose(d.x[-1], W.TARGET)
        assert np.all(np.abs(d.x[int(0.6 * len(d.x)):, 1:] - np.asarray(W.TARGET)[1:]) < 1e-9)  # on the axis
    energy = W.fit_energy(demos)
    h = energy.energy(W.mean_hand_path(20))
    assert h[-1] < h[0] and np.all(np.diff(h)[5:] < 0)


@pytest.mark.sim
def test_draw_start_redraws_colliding_configurations(narrow):
    q_nom = W.nominal_pose(narrow)
    redraws = [W.draw_start(narrow, q_nom, np.random.default_rng([5, k]))[1] for k in range(6)]
    starts = [W.draw_start(narrow, q_nom, np.random.default_rng([5, k]))[0] for k in range(6)]
    assert all(narrow.is_free(q) for q in starts)
    assert sum(redraws) > 0  # 20 deg per joint leaves the Panda's joint limits often


@pytest.mark.sim
def test_limit_bound_rule_skips_after_two_runs_at_the_limit_and_the_smallest_window_runs_afresh():
    rows, summary, _ = W.run_window(3, 1e-4, 11, np.random.default_rng(0), sides=(0.6, 0.45, 0.25),
                                    planners=("J+RRT0.4",))
    reasons = {label: [r["reason"] for r in rows if r["problem"] == label]
               for label in ("window060", "window045", "window025")}
    skipped = "not run (limit-bound)"
    assert reasons["window060"] == ["time limit", "time limit", skipped]
    assert reasons["window045"] == [skipped] * 3
    assert reasons["window025"] == ["time limit", "time limit", skipped]
    assert summary["window025_runs_jrrt04"] == 2 and summary["window045_runs_jrrt04"] == 0
    assert summary["window025_success_jrrt04"] == 0.0 and summary["window025_success_jrrt"] == 0.0
    assert "window045_success_jrrt04" not in summary


@pytest.mark.slow
@pytest.mark.sim
def test_quick_window_bench_plans_through_the_wide_window(tmp_path):
    report = errt.run(tmp_path / "errt.json", tmp_path / "plots", quick=True, seed=7, kinds=("window",))
    on_disk = json.loads((tmp_path / "errt.json").read_text())
    assert on_disk["summary"] == report["summary"]
    rows = report["rows"]
    names = errt.available(W.QUICK_WINDOW_PLANNERS)
    assert {r["planner"] for r in rows} == set(names)
    assert len(rows) == 2 * len(names)
    s = report["summary"]
    assert s["window060_success_hybrid_errt"] == 1.0 and s["window060_certificate_free"]
    ours = [r for r in rows if r["planner"] == "hybrid eRRT"]
    assert all(r["hand_error_m"] <= W.GOAL_TOL for r in ours)
    assert s["window060_median_s_hybrid_errt_vs_collision_check"] == pytest.approx(
        s["window060_median_s_hybrid_errt"] / (s["window060_collision_check_us"] * 1e-6))
    if "OMPL-RRTConnect" in names:
        assert s["window060_median_s_hybrid_errt_vs_ompl_rrtconnect"] == pytest.approx(
            s["window060_median_s_hybrid_errt"] / s["window060_median_s_ompl_rrtconnect"])
    assert (tmp_path / "plots" / "errt_window_paths.png").stat().st_size > 10_000
    assert (tmp_path / "plots" / "errt_window.png").stat().st_size > 10_000
