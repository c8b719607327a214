"""Experiment 2: eight LASA shapes placed around a circle, one attractor each (thesis Fig. 3.1).

Five demonstrations per shape (30 samples each) are rotated to start radially
outward and scaled into a disc of radius 0.45 around their attractor on the unit
circle; each class gets a SEDS base DS fitted on its demos. The kernel width is chosen
on the training demos (largest mean r_ROA with every class's CV modulation error
<= 5 %); the modulation error e_m is measured against the base DS (``reference="base"``,
the base DS fixed across folds), the error against the demonstrations is reported
beside it with the base DS' own error, so the two parts are visible. The training time
(median of 3 fits of all eight h_m) has its libsvm reference
(``train_s_lasa8_vs_libsvm``, :mod:`.references`).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from ...data.synthetic_multi_attractor import lasa_on_circle
from ...ds import SEDS
from ...multi import MultiAttractorDS, SVMSwitchingDS, boundary_crossings, region_of_attraction, velocity_error_pct
from ..timing import median_seconds
from .plots import plot_fields
from .references import libsvm_one_vs_all_seconds
from .selection import choose, sigma_of

SHAPES = ("Angle", "CShape", "GShape", "JShape", "LShape", "NShape", "Sshape", "WShape")
"""Eight single-stroke letters, fixed before any run (not chosen from outcomes)."""
GAMMAS = [3.0, 10.0, 30.0]
MAX_ERROR_PCT = 5.0
"""Modulation-error bound of the width choice, set before any run (the 1 % of the
four-attractor target is for exact base DS; SEDS fits of LASA are ~20 % off the data)."""
BOX = (np.array([-1.6, -1.6]), np.array([1.6, 1.6]))
ROA = dict(n_levels=5, resolution=60, max_points=16, dt=0.02, max_steps=1000, tol=2e-2)
GRID = 40
FLOW = dict(dt=0.02, max_steps=1000, tol=2e-2)


def run(rng: np.random.Generator, plots: Path | None) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    sets = lasa_on_circle(SHAPES, n_demos=5, points_per_demo=30)
    t0 = time.perf_counter()
    bases = [SEDS(n_init=1, random_state=int(rng.integers(2**31))).fit(s) for s in sets]
    seds_s = time.perf_counter() - t0
    choice, rows = choose("lasa8", MultiAttractorDS(base_ds=bases), sets, GAMMAS, *BOX, ROA, rng, "base",
                          MAX_ERROR_PCT)
    for r in rows:
        r["seds_fit_s_total"] = seds_s
    gamma = choice.gamma
    cv = choice.cv[list(choice.gammas).index(gamma)]
    asvm = MultiAttractorDS(gamma=gamma, base_ds=bases).fit(sets)
    train_s = median_seconds(lambda: MultiAttractorDS(gamma=gamma, base_ds=bases).fit(sets), repeats=3)
    libsvm_s = libsvm_one_vs_all_seconds(sets, gamma, repeats=3)
    naive = SVMSwitchingDS(gamma=gamma, base_ds=bases).fit(sets)
    roa = [region_of_attraction(asvm, m, *BOX, **ROA) for m in range(len(sets))]
    g = np.linspace(BOX[0][0], BOX[1][0], GRID)
    X0 = np.array(np.meshgrid(g, g)).reshape(2, -1).T
    cross = {name: boundary_crossings(model, X0, **FLOW) for name, model in (("naive", naive), ("asvm", asvm))}
    e_data = velocity_error_pct(asvm, sets, "data")
    e_base_only = velocity_error_pct(naive, sets, "data")  # switching = base DS inside each class's data
    for m, s in enumerate(sets):
        rows.append({"experiment": "lasa8", "kind": "class", "class": m, "shape": s.name, "n_points": s.n_samples,
                     "n_sv": int(asvm.n_support_[m]), "cv_error_pct_modulation": float(cv.test_mean[m]),
                     "train_error_pct_vs_data": float(e_data[m]), "base_ds_error_pct_vs_data": float(e_base_only[m]),
                     "r_roa": roa[m].r_roa, "n_spurious_ends": roa[m].n_spurious})
    summary = {
        "gamma_lasa8": gamma, "sigma_lasa8": float(sigma_of(gamma)), "kernel_width_feasible_lasa8": choice.feasible,
        "n_sv_lasa8": int(asvm.n_support_.sum()), "n_points_lasa8": int(sum(s.n_samples for s in sets)),
        "train_s_lasa8": train_s, "train_s_lasa8_libsvm": libsvm_s, "train_s_lasa8_vs_libsvm": train_s / libsvm_s,
        "error_pct_lasa8_vs_data": float(e_data.mean()), "error_pct_lasa8_base_ds_vs_data": float(e_base_only.mean()),
        "r_roa_mean_lasa8": float(np.mean([r.r_roa for r in roa])),
        "crossing_rate_naive_lasa8": cross["naive"].rate, "crossing_rate_asvm_lasa8": cross["asvm"].rate,
        "converged_rate_asvm_lasa8_grid": float(cross["asvm"].converged.mean()),
    }
    if plots is not None:
        plot_fields(plots / "multi_lasa8_fields.png",
                    [(f"(a) naive SVM switching: {100 * cross['naive'].rate:.1f} % cross", naive,
                      X0[cross["naive"].crossed]),
                     (f"(b) ASVM: {asvm.n_support_.sum()} SVs, {100 * cross['asvm'].rate:.1f} % cross, "
                      f"mean r_ROA {summary['r_roa_mean_lasa8']:.2f}", asvm, X0[cross["asvm"].crossed])],
                    sets, *BOX, f"Eight LASA shapes around a circle (thesis Fig. 3.1), sigma = {sigma_of(gamma):.3g}")
    return rows, summary
