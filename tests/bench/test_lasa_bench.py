"""The LASA bench: protocol split, report shape, and plots on one shape."""

import json

import numpy as np
import pytest

from graspds.bench import lasa
from graspds.data import load_lasa
from graspds.errors import ParameterError


def test_dsopt_split_uses_demos_1_to_4_subsampled_and_5_to_7():
    demos = load_lasa("Angle")
    train, test = lasa.split_dsopt(demos)
    assert len(train) == 4 and len(test) == 3
    np.testing.assert_array_equal(train[0].x, demos[0].x[::2])
    np.testing.assert_array_equal(test[0].x, demos[4].x)


def test_report_on_one_shape(tmp_path):
    report = lasa.run(tmp_path / "lasa.json", tmp_path / "plots", methods=["gmr", "seds"],
                      shapes=["Angle"], show_progress=False)
    on_disk = json.loads((tmp_path / "lasa.json").read_text())
    assert on_disk["suite"] == "lasa" and on_disk["rows"] == report["rows"]
    assert {r["method"] for r in report["rows"]} == {"gmr", "seds"}
    for method in ("gmr", "seds"):
        s = report["summary"][method]
        for key in ("vrmse_test_mean", "edot_test_mean", "dtwd_test_mean", "sea_test_mean",
                    "train_s_median", "query_us_p50", "batch_states_per_s"):
            assert np.isfinite(s[key]) and s[key] >= 0, key
        assert (tmp_path / "plots" / f"Angle_{method}.png").stat().st_size > 10_000
    # SEDS is stable by construction: every test rollout reaches the attractor.
    assert report["summary"]["seds"]["converged_test_mean"] == 1.0


def test_bad_arguments():
    with pytest.raises(ParameterError, match="protocol"):
        lasa.run("x.json", protocol="mine")
    with pytest.raises(ParameterError, match="repeats"):
        lasa.run("x.json", repeats=0)


def test_method_groups_expand_in_order():
    assert lasa.expand_methods(["seds", "lpvds", "mt", "lpvds-gmm-qlf"]) == [
        "seds", "lpvds-gmm-qlf", "lpvds-gmm-pqlf", "lpvds-directional-qlf", "lpvds-directional-pqlf",
        "lpvds-directional-pqlf-lodo", "mt"]
    with pytest.raises(ParameterError, match="unknown methods"):
        lasa.run("x.json", methods=["lpv"])


def test_leaderboard_lists_ours_by_accuracy_beside_the_published_figures():
    row = dict(vrmse_test_mean=5.0, edot_test_mean=0.05, dtwd_test_mean=1500.0, converged_test_mean=1.0,
               train_s_median=0.5, query_us_p50=1.0, query_vs_sklearn_predict_proba_p50=0.01)
    summary = {"mt": dict(row, vrmse_test_mean=6.0), "lpvds-gmm-qlf": dict(row, n_components_counts={"4": 2}),
               "protocol": {}}
    md = lasa.leaderboard_markdown(summary, "graspds bench lasa")
    lines = [line for line in md.splitlines() if line.startswith("| ")]
    assert [line.split(" | ")[0] for line in lines[1:]] == [
        "| lpvds-gmm-qlf", "| mt", "| SEDS (published)", "| LPV-DS PC-GMM + P-QLF (published)"]
    assert "| 5.19 | 0.062 | 1749 |" in md and "4:2" in md


@pytest.mark.slow
def test_baselines_on_one_shape(tmp_path):
    report = lasa.run(tmp_path / "lasa.json", None, methods=["lpvds-directional-pqlf", "mt"], shapes=["Sine"],
                      show_progress=False)
    for method in ("lpvds-directional-pqlf", "mt"):
        s = report["summary"][method]
        assert s["converged_test_mean"] == 1.0
        for key in ("query_vs_numpy_p50", "query_vs_sklearn_predict_proba_p50", "train_s_median"):
            assert np.isfinite(s[key]) and s[key] > 0, key
    assert "gain=" in report["rows"][1]["selected"]
    assert "| mt |" in (tmp_path / "lasa.md").read_text()
