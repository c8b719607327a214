"""Experiment 4 of the multi bench (catching at real gravity) end to end, quick mode."""

import numpy as np
import pytest

pytest.importorskip("mujoco")

from graspds.bench.multi import catching  # noqa: E402


def test_catch_quick_end_to_end(tmp_path):
    rows, s = catching.run(np.random.default_rng(7), tmp_path, n_trials=2, quick=True)
    throws = [r for r in rows if r.get("kind") == "throw"]
    assert len(throws) == 4
    assert {r["method"] for r in throws} == {"asvm", "naive"}
    for k in range(2):  # the same throw for both methods
        pair = [r for r in throws if r["throw"] == k]
        assert pair[0]["release_z"] == pair[1]["release_z"]
        assert pair[0]["release_vz"] == pair[1]["release_vz"]
        assert pair[0]["reachable"] == pair[1]["reachable"]
    assert s["catch_gravity"] == 9.81
    assert s["catch_trials"] == 2
    for key in ("catch_success_asvm", "catch_success_naive", "catch_reachable_fraction",
                "catch_in_zone_fraction", "catch_slow_reachable_fraction"):
        assert 0.0 <= s[key] <= 1.0
    assert s["catch_policy_step_us_p50_vs_mj_step"] > 0
    assert sorted(p.name for p in tmp_path.glob("*.png")) == ["multi_catch_success.png", "multi_catch_trial.png"]


def test_grasp_orientation_puts_the_bar_across_the_palm():
    from graspds.geometry import quat_exp
    from graspds.sim.flight import FlightState

    for yaw in (0.3, 1.2, 2.0):  # bar directions inside the turn range
        catch = FlightState((0.5, 0.0, 0.4), quat_exp([0.0, 0.0, yaw]), np.zeros(3), np.zeros(3))
        R = catching.grasp_orientation(catch)
        assert R[2, 2] == pytest.approx(1.0)  # palm up
        default = catching.PALM_UP_TURN
        psi = np.arctan2(R[1, 0], R[0, 0])
        turn = (psi - default + np.pi) % (2 * np.pi) - np.pi
        assert abs(turn) <= catching.MAX_TURN + 1e-9
        if abs(turn) < catching.MAX_TURN - 1e-9:  # not clamped: the bar along the hand's y
            bar = np.array([np.cos(yaw), np.sin(yaw), 0.0])
            assert abs(bar @ R[:, 1]) == pytest.approx(1.0)
