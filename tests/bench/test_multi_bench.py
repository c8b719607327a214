"""The multi bench end to end on shrunken problems (wiring, report keys, plots)."""

import json

import numpy as np
import pytest

from graspds.bench import multi
from graspds.bench.multi import catching, four_attractors, lasa_circle, objects3d

pytest.importorskip("mujoco")


@pytest.mark.slow
def test_multi_bench_small(tmp_path, monkeypatch):
    tiny_roa = dict(n_levels=2, resolution=20, max_points=6, dt=0.05, max_steps=200, tol=5e-2)
    tiny_flow = dict(dt=0.05, max_steps=200, tol=5e-2)
    for mod, gammas in ((four_attractors, [1.0]), (lasa_circle, [10.0]), (objects3d, [100.0])):
        monkeypatch.setattr(mod, "GAMMAS", gammas)
        monkeypatch.setattr(mod, "ROA", tiny_roa)
        monkeypatch.setattr(mod, "FLOW", tiny_flow)
    monkeypatch.setattr(four_attractors, "GRID", 6)
    monkeypatch.setattr(lasa_circle, "GRID", 5)
    monkeypatch.setattr(lasa_circle, "SHAPES", ("Angle", "CShape", "GShape"))
    monkeypatch.setattr(catching, "GAMMAS", [25.0])
    monkeypatch.setattr(catching, "ROA", tiny_roa)
    report = multi.run(tmp_path / "multi.json", tmp_path / "plots", seed=1, catch_trials=1)
    s = json.loads((tmp_path / "multi.json").read_text())["summary"]
    for key in ("cv_error_pct_4attr", "n_sv_fraction_4attr", "train_s_4attr", "crossing_rate_naive",
                "crossing_rate_asvm", "r_roa_mean", "catch_success_asvm", "catch_success_naive",
                "query_us_p50_3d", "query_us_p50_3d_vs_numpy", "train_s_4attr_vs_libsvm",
                "train_s_lasa8_vs_libsvm", "query_us_p50_3d_object_pose_vs_numpy", "catch_gravity",
                "catch_success_asvm_reachable", "catch_reachable_fraction", "catch_trials"):
        assert key in s
    assert s["catch_trials"] == 1 and s["catch_gravity"] == 9.81
    assert 0.0 <= s["catch_success_asvm"] <= 1.0
    assert 0.0 <= s["crossing_rate_asvm"] <= s["crossing_rate_naive"] + 1.0
    assert np.isfinite(s["query_us_p50_3d"]) and s["query_us_p50_3d"] > 0
    assert report["suite"] == "multi"
    pngs = sorted(p.name for p in (tmp_path / "plots").glob("*.png"))
    assert pngs == ["multi_4attr_cv.png", "multi_4attr_fields.png", "multi_catch_success.png",
                    "multi_catch_trial.png", "multi_glass_3d.png", "multi_lasa8_fields.png", "multi_pitcher_3d.png"]
