"""Experiment 1: four attractors from four closed-form spirals (thesis Figs. 3.2-3.3, 3.6-3.8).

Each class has 10 trajectories x 16 points (160 points, as in the thesis) of its
closed-form spiral; the base DS are those closed forms (``graspds.ds.LinearDS``), so
e_m measures the error the modulation introduces (Sec. 3.5.2). The kernel width is
chosen on the training data by :func:`graspds.multi.choose_kernel_width` (largest mean
r_ROA with every class's 5-fold, 2:3 CV error <= 1 %); the model then gets its SV
count, training time (median of 5 fits of all four h_m; ``train_s_4attr_vs_libsvm``
against libsvm's value-only one-vs-all fits, :mod:`.references`), r_ROA per class and the
boundary-crossing rate of flows from a 100 x 100 grid of starts (Euler, dt = 0.01 s;
starts that cross are re-integrated at dt / 4 and count when the crossing persists,
see :func:`graspds.multi.boundary_crossings`; the first-pass rates are reported too),
next to the naive SVM switching and the classifier-only modulation (same data, same
SVM solver, same width; the classifier-only field on every 4th start). The thesis' own setting (SEDS base DS) is cross-validated at the chosen width
too (``cv_error_pct_4attr_seds_base``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ...data.synthetic_multi_attractor import synthetic_four_attractors
from ...ds import LinearDS
from ...multi import (
    ClassifierModulatedDS,
    MultiAttractorDS,
    SVMSwitchingDS,
    boundary_crossings,
    cross_validate,
    region_of_attraction,
    velocity_error_pct,
)
from ..timing import median_seconds
from .plots import plot_cv, plot_fields
from .references import libsvm_one_vs_all_seconds
from .selection import choose, sigma_of

TURN = 2.5
START_RADIUS = 0.9
"""Spiral turn rate and start radius: chosen on development seed 100 so that the naive
switching crosses region boundaries (turn 1.0 gave 0.1 % crossings) while every
training trajectory stays inside its quadrant (start radius 1.0 touched the axes).

Also chosen from outcomes on development data: the boundary guard of
:mod:`graspds.multi.modulation` (``boundary_margin=0.5``), added after the thesis'
modulation let 3.2 % of a 30 x 30 grid cross on seed 100; the bench reports the ASVM
without it (``crossing_rate_asvm_no_guard``, every 4th grid start). The re-integration
of crossing starts at dt / 4 (:func:`graspds.multi.boundary_crossings`) was added after
one demo start (seed 0 of the demo data) crossed at dt = 0.02 s and not at 0.005 s;
first-pass rates are reported beside."""
GAMMAS = [0.25, 0.5, 1.0, 2.0, 4.0]
BOX = (np.array([-2.5, -2.5]), np.array([2.5, 2.5]))
ROA = dict(n_levels=5, resolution=60, max_points=24, dt=0.02, max_steps=1000, tol=2e-2)
GRID = 100
FLOW = dict(dt=0.01, max_steps=1000, tol=2e-2)
SEDS_OPTIONS = {"n_init": 1}


def run(rng: np.random.Generator, plots: Path | None) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    sets, mats = synthetic_four_attractors(n_trajectories=10, points_per_trajectory=16, turn=TURN,
                                           start_radius=START_RADIUS, random_state=int(rng.integers(2**31)))
    bases = [LinearDS(mats[m], s.attractor) for m, s in enumerate(sets)]
    template = MultiAttractorDS(base_ds=bases)
    choice, rows = choose("4attr", template, sets, GAMMAS, *BOX, ROA, rng, "data", 1.0)
    gamma = choice.gamma
    k = list(choice.gammas).index(gamma)
    cv = choice.cv[k]
    asvm = MultiAttractorDS(gamma=gamma, base_ds=bases).fit(sets)
    train_s = median_seconds(lambda: MultiAttractorDS(gamma=gamma, base_ds=bases).fit(sets), repeats=5)
    libsvm_s = libsvm_one_vs_all_seconds(sets, gamma)
    naive = SVMSwitchingDS(gamma=gamma, base_ds=bases).fit(sets)
    clf = ClassifierModulatedDS(gamma=gamma, base_ds=bases).fit(sets)
    P = sum(s.n_samples for s in sets)
    g = np.linspace(BOX[0][0], BOX[1][0], GRID)
    X0 = np.array(np.meshgrid(g, g)).reshape(2, -1).T
    crossings = {name: boundary_crossings(model, X0, **FLOW) for name, model in (("naive", naive), ("asvm", asvm))}
    crossings["classifier"] = boundary_crossings(clf, X0[::4], **FLOW)  # every 4th start: it rarely converges
    no_guard = MultiAttractorDS(gamma=gamma, base_ds=bases, boundary_margin=0.0).fit(sets)
    crossings["asvm_no_guard"] = boundary_crossings(no_guard, X0[::4], **FLOW)
    roa = [region_of_attraction(asvm, m, *BOX, **ROA) for m in range(4)]
    roa_clf = [region_of_attraction(clf, m, *BOX, **ROA) for m in range(4)]
    seds_cv = cross_validate(MultiAttractorDS(gamma=gamma, seds_options=SEDS_OPTIONS,
                                              random_state=int(rng.integers(2**31))),
                             sets, 5, 2, int(rng.integers(2**31)))
    for m in range(4):
        rows.append({"experiment": "4attr", "kind": "class", "class": m, "n_points": sets[m].n_samples,
                     "n_sv": int(asvm.n_support_[m]), "cv_error_pct": float(cv.test_mean[m]),
                     "cv_error_pct_std": float(cv.test_std[m]), "train_error_pct": float(cv.train.mean(axis=0)[m]),
                     "cv_error_pct_seds_base": float(seds_cv.test_mean[m]), "r_roa": roa[m].r_roa,
                     "r_roa_classifier_only": roa_clf[m].r_roa, "n_spurious_ends": roa[m].n_spurious})
    for name, c in crossings.items():
        rows.append({"experiment": "4attr", "kind": "crossings", "method": name, "n_starts": int(c.crossed.size),
                     "crossing_rate": c.rate, "crossing_rate_first_pass": c.rate_coarse,
                     "converged_rate": float(c.converged.mean()), "dt": FLOW["dt"]})
    summary = {
        "gamma_4attr": gamma, "sigma_4attr": float(sigma_of(gamma)), "kernel_width_feasible_4attr": choice.feasible,
        "cv_error_pct_4attr": float(cv.test_mean.mean()), "cv_error_pct_4attr_worst_class": float(cv.test_mean.max()),
        "cv_error_pct_4attr_seds_base": float(seds_cv.test_mean.mean()),
        "train_error_pct_4attr": float(np.mean(velocity_error_pct(asvm, sets))),
        "n_sv_4attr": int(asvm.n_support_.sum()), "n_points_4attr": P,
        "n_sv_fraction_4attr": float(asvm.n_support_.sum() / P), "train_s_4attr": train_s,
        "train_s_4attr_libsvm": libsvm_s, "train_s_4attr_vs_libsvm": train_s / libsvm_s,
        "crossing_rate_naive": crossings["naive"].rate, "crossing_rate_classifier_only": crossings["classifier"].rate,
        "crossing_rate_asvm": crossings["asvm"].rate,
        "crossing_rate_asvm_no_guard": crossings["asvm_no_guard"].rate,
        "crossing_rate_naive_first_pass": crossings["naive"].rate_coarse,
        "crossing_rate_asvm_first_pass": crossings["asvm"].rate_coarse,
        "converged_rate_asvm_grid": float(crossings["asvm"].converged.mean()),
        "converged_rate_classifier_only_grid": float(crossings["classifier"].converged.mean()),
        "r_roa_mean": float(np.mean([r.r_roa for r in roa])),
        "r_roa_mean_classifier_only": float(np.mean([r.r_roa for r in roa_clf])),
    }
    if plots is not None:
        marks = X0[crossings["naive"].crossed]
        plot_fields(plots / "multi_4attr_fields.png",
                    [(f"(a) naive SVM switching: {100 * crossings['naive'].rate:.1f} % of grid starts cross",
                      naive, marks),
                     (f"(b) classifier-only modulation: {100 * crossings['classifier'].converged.mean():.0f} % "
                      "reach an attractor", clf, None),
                     (f"(c) ASVM: {asvm.n_support_.sum()} SVs / {P} points, "
                      f"{100 * crossings['asvm'].rate:.1f} % cross", asvm, X0[crossings["asvm"].crossed])],
                    sets, *BOX, f"Four attractors (thesis Figs. 3.2, 3.3, 3.6), sigma = {sigma_of(gamma):.3g}; "
                    "colour h~ = max_m h_m (white high), red: region boundaries")
        test_mean = np.array([c.test_mean for c in choice.cv])
        test_std = np.array([c.test_std for c in choice.cv])
        plot_cv(plots / "multi_4attr_cv.png", sigma_of(choice.gammas), test_mean, test_std,
                cv.train.mean(axis=0), cv.test_mean, choice.r_roa, float(sigma_of(gamma)))
    return rows, summary


DEMO_GAMMA = 1.0
"""Kernel width of the demo field: the width the bench chose on development seed 100."""


def render_demo(path: Path, seed: int = 0) -> dict[str, Any]:
    """The four-spiral field for ``graspds demo``: naive switching beside the ASVM,
    crossings from a 15 x 15 grid of starts (a few seconds)."""
    sets, mats = synthetic_four_attractors(turn=TURN, start_radius=START_RADIUS, random_state=seed)
    bases = [LinearDS(mats[m], s.attractor) for m, s in enumerate(sets)]
    asvm = MultiAttractorDS(gamma=DEMO_GAMMA, base_ds=bases).fit(sets)
    naive = SVMSwitchingDS(gamma=DEMO_GAMMA, base_ds=bases).fit(sets)
    g = np.linspace(BOX[0][0], BOX[1][0], 15)
    X0 = np.array(np.meshgrid(g, g)).reshape(2, -1).T
    cross = {name: boundary_crossings(model, X0, **FLOW) for name, model in (("naive", naive), ("asvm", asvm))}
    plot_fields(path, [(f"naive SVM switching: {100 * cross['naive'].rate:.1f} % of starts cross", naive,
                        X0[cross["naive"].crossed]),
                       (f"ASVM: {asvm.n_support_.sum()} SVs, {100 * cross['asvm'].rate:.1f} % cross", asvm,
                        X0[cross["asvm"].crossed])],
                sets, *BOX, "Multi-attractor DS (thesis Ch. 3): four spirals, colour h~ = max_m h_m")
    return {"n_sv": int(asvm.n_support_.sum()), "crossing_rate_naive": cross["naive"].rate,
            "crossing_rate_asvm": cross["asvm"].rate}
