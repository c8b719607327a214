"""``graspds bench constrained`` end to end at its smallest size: recorded demos read back
from their file, the proposed method and one baseline fitted, every experiment run, the
report and the figures written."""

import importlib.util
import json
import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported
pytest.importorskip("mujoco")
if importlib.util.find_spec("robosuite") is None:
    pytest.skip("robosuite model files not installed", allow_module_level=True)


@pytest.mark.sim
@pytest.mark.slow
def test_quick_constrained_bench_writes_report_and_figures(tmp_path):
    from graspds.bench import constrained
    from graspds.data import load_tool_use_demos

    report = constrained.run(tmp_path / "c.json", tmp_path / "plots", seed=0, trials=2, perturbed=1,
                             reversed_trials=1, second_trials=1, quick=True, methods=("proposed", "mt"))
    summary = report["summary"]
    assert json.loads((tmp_path / "c.json").read_text()) == report
    demos = load_tool_use_demos(tmp_path / "plots" / "demos.npz")
    assert (len(demos.successes), len(demos.failures)) == (3, 1)
    assert (summary["n_demos_success"], summary["n_demos_fail"]) == (3, 1)
    for key in ("success_proposed_2", "success_mt_2", "success_proposed_1_perturbed", "success_reversed",
                "success_retrace", "success_second_task_proposed", "success_second_task_mt"):
        assert isinstance(summary[key], int), key
    assert 0.0 <= summary["smoothness_proposed"] <= 1.0
    assert summary["step_us_p50"] > 0 and summary["step_vs_numpy"] > 0 and summary["fit_s"] > 0
    experiments = [r["experiment"] for r in report["rows"]]
    assert experiments.count("table3") == 4 and experiments.count("perturbed") == 1
    assert experiments.count("reversed") == 2
    assert experiments.count("second_task") == 2 and summary["second_task"] == "plate_rack"
    second = load_tool_use_demos(tmp_path / "plots" / "second_task_demos.npz")
    assert (len(second.successes), len(second.failures)) == (3, 1) and second.name == "plate_rack_seed" + str(
        summary["second_task_demo_seed"])
    assert sorted(p.name for p in (tmp_path / "plots").glob("*.png")) == [
        "constrained_demos.png", "constrained_second_task.png", "constrained_table3.png"]
