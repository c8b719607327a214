import importlib.util
import os
import json

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported
pytest.importorskip("mujoco")
if importlib.util.find_spec("robosuite") is None:
    pytest.skip("robosuite model files not installed", allow_module_level=True)


@pytest.mark.sim
@pytest.mark.slow
def test_quick_sim_bench_writes_report_and_snapshots(tmp_path):
    from graspds.bench.sim import run

    returned = run(tmp_path / "sim.json", plots_dir=tmp_path / "plots", quick=True)
    summary = returned["summary"]
    for key in ("model_load_s", "mj_step_us", "mj_forward_us", "ik_iteration_us",
                "collision_checks_per_s", "realtime_factor_1khz", "ik_iteration_us_vs_mj_step",
                "collision_check_us_vs_mj_forward", "policy_step_us_vs_mj_step"):
        assert summary[key] > 0, key
    assert summary["ik_iteration_us_vs_mj_step"] == pytest.approx(
        summary["ik_iteration_us"] / summary["mj_step_us"])
    assert summary["scripted_grasp_trials"] >= 2
    assert summary["scripted_grasp_success_rate"] == 1.0
    assert {"scripted_grasp_push_rate", "scripted_grasp_swap_rate",
            "scripted_grasp_drop_rate"} <= set(summary)
    report = json.loads((tmp_path / "sim.json").read_text())
    assert report == returned
    assert report["suite"] == "sim" and len(report["rows"]) >= 6
    assert sorted(p.name for p in (tmp_path / "plots").glob("*.png")) == [
        "sim_scene_front.png", "sim_scene_hand.png", "sim_scene_side.png"]
