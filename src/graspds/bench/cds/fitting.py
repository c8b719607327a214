"""Experiment "fitting" of ``graspds bench cds``: alpha and beta from perturbed
demonstrations (thesis Sec. 2.5.2, Figs. 2.11-2.12), and the cost of one CDS step.

Synthetic human-like demonstrations (:func:`graspds.data.synthetic_reach_to_grasp`,
3-D hand, orientation, 6 fingers; half of them with a target switch) stand in for the
thesis' recordings of five subjects. As in the thesis, the CDS is fitted on the
unperturbed demos only, then:

1. search: per perturbed demo, the ``(alpha, beta)`` whose finger response, replayed
   along the recorded hand path from the switch on, fits the recorded fingers best:
   the grid of Fig. 2.12 then a continuous search from its best cells
   (:func:`graspds.coupled.fit_coupling_grid`);
2. linear relations (Fig. 2.11): the optima of one half of the perturbed demos
   regressed on their mean hand speed before the switch
   (:class:`graspds.coupled.CouplingFromHandSpeed`), which then predicts ``alpha``
   and ``beta`` for the other half from the hand speed alone. Their fit error is
   compared with the optimum and with the default ``alpha = beta = 1``.

``fit_alpha_human``, the median of the per-demo optima of ``alpha``, is the reaction
speed inferred from the human demonstrations at which the robot's pinch -> power switch
(Table 2.1) runs.

``step_us_p50`` times :meth:`graspds.coupled.CDS.step` on one state of the full
3 + 3 + 6 model (median of rounds of 2,000 calls, compiled path warmed up). Every timing
comes with in-run references as ``<name>_vs_<reference>`` ratio keys (:func:`timings`):
the same model's NumPy reference step, scikit-learn's
``GaussianMixture.predict_proba`` of one state (what the public Python GMM ports pay
per query), and for the fit, scikit-learn's ``GaussianMixture.fit`` on the same joint
training data.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from ...coupled import CDS, CouplingFromHandSpeed, ImplicitCouplingDS, fit_coupling_grid
from ...coupled.parameters import replay_error
from ...data import ReachGraspDemoSet, reopening_stats, synthetic_reach_to_grasp
from ..timing import per_call_us

N_DEMOS = 40
N_DEMOS_QUICK = 16
GRID = np.geomspace(0.1, 10.0, 9)
GRID_QUICK = np.geomspace(0.1, 10.0, 4)


def fitting_demos(random_state: np.random.Generator, quick: bool) -> ReachGraspDemoSet:
    """Synthetic subjects' demonstrations, half with a target switch."""
    return synthetic_reach_to_grasp(N_DEMOS_QUICK if quick else N_DEMOS, switch_probability=0.5,
                                    orientation=True, random_state=random_state)


def _error(cds: CDS, demos: ReachGraspDemoSet, index: int, alpha: float, beta: float) -> float:
    """Fit error of one ``(alpha, beta)`` on perturbed demo ``index`` (the measure of
    :func:`graspds.coupled.fit_coupling_grid`)."""
    return float(replay_error(cds, demos[index], demos.perturbation_times[index], alpha, beta)[0, 0])


def timings(cds: CDS, implicit: ImplicitCouplingDS, demos: ReachGraspDemoSet,
            seed: int) -> dict[str, float]:
    """Per-step costs (us) of the fitted ``cds`` and ``implicit`` on one state of
    ``demos`` (their training data) with their in-run references and ratio keys:
    ``step_us_p50`` (compiled :meth:`~graspds.coupled.CDS.step`) against
    ``step_reference_us`` (the same model's NumPy reference of the iteration,
    :func:`graspds.coupled.algorithm.step_reference`) and ``sklearn_predict_proba_us``
    (``GaussianMixture.predict_proba`` of the state under a mixture fitted on the joint
    training data with the CDS hand's ``K``); ``implicit_step_us_p50`` against its own
    NumPy reference (the GMR of :mod:`graspds.mixtures.gmr`) and the same sklearn call;
    and ``sklearn_gmm_fit_s``, the median time of that sklearn fit (the fit's
    reference)."""
    from sklearn.mixture import GaussianMixture

    from ..timing import median_seconds

    joint = demos.joint_demos()
    X = np.vstack([d.x for d in joint])
    s = joint[0].x[10].copy()
    S = s[None, :]
    k = int(cds.hand_ds_.n_components_)
    reference = GaussianMixture(k, covariance_type="full", random_state=seed)
    fit_s = median_seconds(lambda: reference.fit(X), repeats=3)
    out = {"step_us_p50": per_call_us(lambda: cds.step(s, 0.001)),
           "step_reference_us": per_call_us(lambda: cds._rates_reference(S, 0.001)),
           "implicit_step_us_p50": per_call_us(lambda: implicit.step(s, 0.001)),
           "implicit_step_reference_us": per_call_us(lambda: implicit._velocity_batch(S)),
           "sklearn_predict_proba_us": per_call_us(lambda: reference.predict_proba(S),
                                                   calls=500),
           "sklearn_gmm_fit_s": fit_s}
    for name in ("step_us_p50", "implicit_step_us_p50"):
        ref = "step_reference_us" if name == "step_us_p50" else "implicit_step_reference_us"
        out[f"{name}_vs_numpy_reference"] = out[name] / out[ref]
        out[f"{name}_vs_sklearn_predict_proba"] = out[name] / out["sklearn_predict_proba_us"]
    return out


def run_fitting(random_state: np.random.Generator, plots_dir: Path | None = None,
                quick: bool = False) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Fit the CDS, search alpha/beta per perturbed demo, test the hand-speed relation.

    Returns one row per perturbed demo and the summary entries ``fit_*``,
    ``step_us_p50`` and ``implicit_step_us_p50``.
    """
    demos = fitting_demos(random_state, quick)
    seed = int(random_state.integers(2**31))
    t0 = time.perf_counter()
    cds = CDS(random_state=seed).fit(demos.unperturbed())
    fit_s = time.perf_counter() - t0
    implicit = ImplicitCouplingDS(random_state=seed).fit(demos.unperturbed())

    timing = timings(cds, implicit, demos.unperturbed(), seed)

    grid_values = GRID_QUICK if quick else GRID
    grid = fit_coupling_grid(cds, demos, grid_values, grid_values)
    n = len(grid.demo_index)
    train, test = np.arange(0, n, 2), np.arange(1, n, 2)
    relation = CouplingFromHandSpeed().fit(grid.hand_speed[train], grid.best_alpha[train],
                                           grid.best_beta[train])
    alpha_hat, beta_hat = relation.predict(grid.hand_speed[test])
    stats = reopening_stats(demos.perturbed())

    rows = []
    for j, i in enumerate(grid.demo_index):
        row = {"experiment": "fitting", "demo": int(i), "hand_speed": float(grid.hand_speed[j]),
               "best_alpha": float(grid.best_alpha[j]), "best_beta": float(grid.best_beta[j]),
               "error_optimal": float(grid.best_error[j]),
               "error_default": _error(cds, demos, int(i), 1.0, 1.0),
               "reopening_amplitude": float(stats.amplitude[j])}
        if j in test:
            k = int(np.flatnonzero(test == j)[0])
            row.update(alpha_inferred=float(alpha_hat[k]), beta_inferred=float(beta_hat[k]),
                       error_inferred=_error(cds, demos, int(i), float(alpha_hat[k]),
                                                   float(beta_hat[k])))
        rows.append(row)

    interior = ((grid.best_alpha > grid_values[0]) & (grid.best_alpha < grid_values[-1])
                & (grid.best_beta > grid_values[0]) & (grid.best_beta < grid_values[-1]))
    tested = [r for r in rows if "error_inferred" in r]
    summary = {
        "fit_n_perturbed": n,
        "fit_grid_interior_fraction": float(interior.mean()),
        "fit_error_optimal_median": float(np.median([r["error_optimal"] for r in tested])),
        "fit_error_inferred_median": float(np.median([r["error_inferred"] for r in tested])),
        "fit_error_default_median": float(np.median([r["error_default"] for r in tested])),
        "fit_alpha_speed_r": relation.alpha_r_,
        "fit_beta_speed_r": relation.beta_r_,
        "fit_amplitude_speed_r": float(np.corrcoef(stats.mean_hand_speed, stats.amplitude)[0, 1]),
        "fit_alpha_human": float(np.median(grid.best_alpha)),
        "cds_fit_s": fit_s,
        "cds_fit_s_vs_sklearn_gmm_fit": fit_s / timing["sklearn_gmm_fit_s"],
        **timing,
        "step_state_dim": int(cds.dim),
    }
    if plots_dir is not None:
        from .plots import plot_fitting

        plot_fitting(Path(plots_dir), cds, demos, grid, relation, stats, rows)
    return rows, summary
