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
from graspds.cli import main

REQUIRED_KEYS = (
    "sine_few_value_rmse_grad", "sine_few_value_rmse_nograd", "sine_few_grad_rmse_grad",
    "sine_few_grad_rmse_nograd", "sine_large_value_rmse_grad", "sine_large_value_rmse_nograd",
    "surface_value_err", "surface_grad_err", "smo_vs_qp_speedup_at_4000",
    "smo_vs_libsvm_slowdown_value_only", "query_us_p50_20sv",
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
    report = run(path, plots_dir=tmp_path / "plots", quick=True)
    on_disk = json.loads(path.read_text())
    assert on_disk["suite"] == "gsvm" and on_disk["summary"] == report["summary"]
    summary = on_disk["summary"]
    for key in REQUIRED_KEYS:
        assert isinstance(summary[key], (int, float)) and math.isfinite(summary[key]), key
    apps = {r["app"] for r in on_disk["rows"]}
    assert apps == {"sine", "sine_nu", "sine_sigma", "surface", "energy", "scaling"}
    for name in ("gsvm_sine.png", "gsvm_cup.png", "gsvm_two_basin.png", "gsvm_scaling.png"):
        assert (tmp_path / "plots" / name).stat().st_size > 10_000
    # SMO and the QP backend agree on every problem they both solved
    compared = [r for r in on_disk["rows"] if "objective_rel_diff_smo" in r]
    assert compared and all(r["objective_rel_diff_smo"] < 1e-3 for r in compared)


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
