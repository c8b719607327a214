"""The cds bench: the minimal example and the alpha/beta fit (quick settings), and the
whole bench from ``run`` (slow: it includes the quick simulated trials)."""

import json

import numpy as np
import pytest

from graspds.bench import cds
from graspds.bench.cds.minimal import opening_envelope, minimal_demos, run_minimal


def test_opening_envelope_is_the_least_open_demo_and_closes_at_the_grasp():
    demos = minimal_demos(np.random.default_rng(0), n_demos=5)
    d, opening = opening_envelope(demos)
    assert d[0] == 0.0 and np.all(np.diff(d) > 0)
    assert opening[0] < 0.05  # the fingers are at the grasp posture when the hand is
    for hand, finger in zip(demos.hand_demos(), demos.finger_demos(), strict=True):
        dist, op = np.linalg.norm(hand.x, axis=1), np.linalg.norm(finger.x, axis=1)
        inside = dist <= d[-1]
        assert np.all(op[inside] >= np.interp(dist[inside], d, opening) - 0.02)


def test_minimal_example_cds_closes_with_the_hand_single_gmm_does_not(tmp_path):
    rows, summary = run_minimal(np.random.default_rng(0), tmp_path, quick=True)
    assert summary["premature_closure_cds"] <= 0.05
    assert summary["premature_closure_gmm"] >= summary["premature_closure_cds"] + 0.2
    # a push away from the target reopens the CDS fingers, more with a larger beta (Fig. 2.5)
    assert summary["minimal_reopening_cds"] > 2 * summary["minimal_reopening_gmm"]
    assert summary["minimal_reopening_cds_high_beta"] > summary["minimal_reopening_cds"]
    assert {r["model"] for r in rows} == {"cds_alpha1", "cds_alpha4", "cds_alpha1_beta3", "gmm"}
    for name in ("cds_minimal_streamlines.png", "cds_minimal_grid.png", "cds_minimal_push.png"):
        assert (tmp_path / name).stat().st_size > 20_000


@pytest.mark.slow
def test_cds_bench_end_to_end_quick(tmp_path):
    report = cds.run(tmp_path / "cds.json", tmp_path / "plots", quick=True, seed=0)
    on_disk = json.loads((tmp_path / "cds.json").read_text())
    assert on_disk["suite"] == "cds" and on_disk["summary"] == report["summary"]
    summary = report["summary"]
    for key in ("premature_closure_cds", "premature_closure_gmm", "step_us_p50",
                "fit_error_optimal_median", "fit_error_inferred_median", "target_step_us_met"):
        assert key in summary
    assert summary["fit_error_optimal_median"] <= summary["fit_error_inferred_median"] + 1e-9
    assert summary["step_state_dim"] == 12
    if cds.sim_available():
        for key in ("cds_success_rate_switch", "gmm_success_rate_switch", "cds_success_rate_push",
                    "gmm_success_rate_push", "dT_adapt_by_Tp"):
            assert key in summary
    assert (tmp_path / "plots" / "cds_fit_grid.png").exists()
    # every timing has an in-run reference beside it, as a <name>_vs_<reference> ratio
    references = {"step_reference_us", "implicit_step_reference_us", "sklearn_predict_proba_us",
                  "sklearn_gmm_fit_s", "mj_step_us", "sim_sklearn_gmm_fit_s"}
    timings = [k for k in summary if k.endswith(("_s", "_us", "_us_p50")) and k not in references]
    assert {"cds_fit_s", "step_us_p50", "implicit_step_us_p50"} <= set(timings)
    for key in timings:
        ratios = [k for k in summary if k.startswith(key + "_vs_")]
        assert ratios and all(summary[k] > 0 for k in ratios), key
    assert summary["step_us_p50_vs_numpy_reference"] == pytest.approx(
        summary["step_us_p50"] / summary["step_reference_us"])
