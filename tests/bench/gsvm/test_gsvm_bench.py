"""Tests for the gsvm bench: problem generators and a quick end-to-end run."""

import json
import math
import sys

import numpy as np
import pytest

from graspds.bench.gsvm.problems import (
    SINE_DOMAIN,
    sine_sample,
    sine_truth,
    two_basin_trajectories,
)
from graspds.bench.gsvm.scaling import _accuracy, bias_equality_residual, scaling_summary
from graspds.bench.gsvm.sine import READINGS, cell_summary
from graspds.cli import main

REQUIRED_KEYS = tuple(
    f"t41_{reading}_{cell}_{tag}_{q}_rmse_{stat}"
    for reading in ("rbf_d", "scaled")
    for cell in ("few_random", "few_stratified", "large_noise_random")
    for tag in ("with", "without") for q in ("value", "slope") for stat in ("mean", "std", "median")
) + (
    "surface_value_err", "surface_grad_err", "smo_vs_clarabel_speedup_at_ref_tol1e-6",
    "smo_vs_clarabel_speedup_at_ref_tol1e-3", "smo_vs_clarabel_speedup_at_ref_matched",
    "smo_vs_osqp_speedup_at_osqp_largest_n_tol1e-6", "osqp_objective_rel_gap_at_osqp_largest_n",
    "smo_value_only_vs_libsvm_slowdown_at_ref_matched", "query_us_p50_20sv",
    "query_us_p50_20sv_vs_numpy", "query_us_p50_20sv_vs_libsvm_predict", "reference_libsvm_2000_s",
    "sine_wall_s_vs_libsvm_2000", "scaling_wall_s_vs_libsvm_2000",
)


def test_sine_sample_noise_and_stratification():
    rng = np.random.default_rng(0)
    s = sine_sample(5, 1.0, 1.0, rng, stratified=True)
    cells = np.floor((s.x - SINE_DOMAIN[0]) / (SINE_DOMAIN[1] - SINE_DOMAIN[0]) * 5)
    np.testing.assert_array_equal(cells, np.arange(5))
    big = sine_sample(20000, 2.0, 0.5, rng, stratified=False)
    h, dh = sine_truth(big.x)
    assert abs(np.std(big.y - h) - 2.0) < 0.05
    assert abs(np.std(big.d - dh) - 0.5) < 0.02
    assert big.x.min() >= SINE_DOMAIN[0] and big.x.max() <= SINE_DOMAIN[1]


def test_two_basin_trajectories_converge_to_their_attractor():
    data = two_basin_trajectories(3, 20, np.random.default_rng(1))
    assert data.X.shape == (120, 2) and data.Xdot.shape == (120, 2)
    for c, target in ((1.0, data.attractors[0]), (-1.0, data.attractors[1])):
        m = data.label == c
        d = np.linalg.norm(data.X[m] - target, axis=1)
        for t in np.unique(data.trajectory[m]):
            dt = d[data.trajectory[m] == t]
            assert dt[-1] < 0.1 * dt[0]  # trajectories end near their attractor
        # velocities point toward the attractor (spiral sink: positive radial component)
        assert np.all(np.sum(data.Xdot[m] * (target - data.X[m]), axis=1) > 0)
    # the basins are separated by x1 = 0
    np.testing.assert_array_equal(np.sign(-data.X[:, 0]), data.label)


@pytest.mark.slow
def test_quick_run_writes_wellformed_report(tmp_path):
    from graspds.bench.gsvm import run

    path = tmp_path / "gsvm.json"
    report = run(path, plots_dir=tmp_path / "plots", quick=True, seed=0)
    on_disk = json.loads(path.read_text())
    assert on_disk["suite"] == "gsvm" and on_disk["summary"] == report["summary"]
    summary = on_disk["summary"]
    for key in REQUIRED_KEYS:
        assert isinstance(summary[key], (int, float)) and math.isfinite(summary[key]), key
    apps = {r["app"] for r in on_disk["rows"]}
    assert apps == {"sine", "sine_nu", "sine_sigma", "surface", "energy", "scaling"}
    for name in ("gsvm_sine.png", "gsvm_table41.png", "gsvm_cup.png", "gsvm_two_basin.png",
                 "gsvm_scaling.png"):
        assert (tmp_path / "plots" / name).stat().st_size > 10_000
    assert summary["seed"] == 0 and summary["seed_is_report_seed"] is False
    # 2 readings x 3 cells x 4 draws x 2 fits
    assert sum(r["app"] == "sine" for r in on_disk["rows"]) == 48
    # every solver at 1e-6 reaches the best objective of its problem; every timing has its reference
    scaling = [r for r in on_disk["rows"] if r["app"] == "scaling"]
    assert all(abs(r["objective_rel_gap"]) < 1e-5 for r in scaling if r["tol"] == 1e-6)
    assert all(r["fit_s_vs_libsvm"] == pytest.approx(r["fit_s"] / r["reference_s"]) for r in scaling)


def test_without_scikit_image_the_cli_names_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "skimage", None)
    monkeypatch.setitem(sys.modules, "skimage.measure", None)
    monkeypatch.delitem(sys.modules, "graspds.bench.gsvm.surface", raising=False)
    monkeypatch.setattr(sys, "argv", ["graspds", "bench", "gsvm", "--quick",
                                      "--json", str(tmp_path / "gsvm.json")])
    monkeypatch.setenv("COLUMNS", "200")
    with pytest.raises(SystemExit) as exc:
        main()
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert 'pip install "graspds[bench]"' in err and len(err.splitlines()) == 1
    assert not (tmp_path / "gsvm.json").exists()


def test_both_readings_of_the_thesis_width():
    assert READINGS["rbf_d"] == 0.3  # App. A.3.1: exp(-d |x - z|^2), d = 0.3
    sigma_x = 0.3 * (SINE_DOMAIN[1] - SINE_DOMAIN[0])
    assert READINGS["scaled"] == pytest.approx(1.0 / (2.0 * sigma_x**2))


def test_cell_summary_statistics_and_paired_fraction():
    errors = {True: np.array([[1.0, 2.0], [3.0, 2.0], [2.0, 5.0]]),
              False: np.array([[2.0, 1.0], [6.0, 3.0], [4.0, 6.0]])}
    s = cell_summary("c", errors)
    assert s["c_with_value_rmse_mean"] == 2.0 and s["c_with_value_rmse_median"] == 2.0
    assert s["c_with_value_rmse_std"] == pytest.approx(1.0)
    assert s["c_value_ratio_without_over_with"] == pytest.approx(2.0)
    assert s["c_value_with_better_frac"] == 1.0
    assert s["c_slope_with_better_frac"] == pytest.approx(2 / 3)


def _row(method, tol, n, fit_s, objective, residual=0.0):
    return {"method": method, "tol": tol, "n_constraints": n, "fit_s": fit_s,
            "objective": objective, "equality_residual": residual}


def test_an_infeasible_objective_below_the_optimum_is_not_the_reference():
    rows = [_row("smo", 1e-6, 10, 1.0, -10.0), _row("clarabel", 1e-3, 10, 1.0, -10.001, 1e-4)]
    _accuracy(rows)
    assert rows[0]["objective_rel_gap"] == 0.0
    assert rows[1]["objective_rel_gap"] == pytest.approx(-1e-4)
    assert bias_equality_residual(np.array([1.0, 1.0, 2.0]), np.array([1.0, 1.0, -1.0])) == 0.0


def test_matched_speedup_takes_each_solvers_fastest_accurate_run():
    n = 4000
    rows = [_row("smo", 1e-3, n, 0.5, -9.99), _row("smo", 1e-6, n, 2.0, -10.0),
            _row("clarabel", 1e-3, n, 30.0, -9.999), _row("clarabel", 1e-6, n, 40.0, -10.0),
            _row("osqp", 1e-6, n, None, None),
            _row("smo_value_only", 1e-3, n, 1.0, -5.0), _row("smo_value_only", 1e-6, n, 1.5, -5.0),
            _row("libsvm_value_only", 1e-3, n, 0.5, -5.0),
            _row("libsvm_value_only", 1e-6, n, 0.6, -5.0)]
    _accuracy(rows[:5])
    _accuracy(rows[5:])
    s = scaling_summary(rows, (n,))
    assert s["smo_vs_clarabel_speedup_at_ref_matched"] == pytest.approx(40.0 / 2.0)
    assert s["smo_vs_clarabel_speedup_at_ref_tol1e-3"] == pytest.approx(60.0)
    assert s["smo_value_only_vs_libsvm_slowdown_at_ref_matched"] == pytest.approx(2.0)
    assert s["osqp_largest_n"] is None and s["osqp_tol1e-6_fit_s_at_ref"] is None


def test_cli_default_is_the_report_seed(tmp_path, monkeypatch):
    from graspds.bench import gsvm

    seen = {}

    def fake_run(json_path, plots, quick, seed):
        seen["seed"] = seed
        return {"suite": "gsvm", "summary": {"seed": seed}}

    monkeypatch.setattr(gsvm, "run", fake_run)
    monkeypatch.setattr(sys, "argv", ["graspds", "bench", "gsvm", "--json", str(tmp_path / "g.json")])
    with pytest.raises(SystemExit) as exc:
        main()
    assert exc.value.code == 0
    assert seen["seed"] == gsvm.REPORT_SEED and gsvm.REPORT_SEED not in gsvm.DEVELOPMENT_SEEDS
