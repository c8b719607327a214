"""Application 4 of the gsvm bench: training time against the number of constraints.

Problems: noisy two-basin trajectories (:func:`~.gsvm_problems.two_basin_trajectories`,
position noise 0.15, so the classes overlap and some multipliers sit at ``C``), rbf
``sigma = 0.8``, ``C = 10`` on every set, learned bias.

* value + gradient variant with ``M`` constraints: ``M / 2`` points, each with a
  value inequality and a gradient inequality; solved by SMO and by the QP backend on
  the same data, their dual objectives compared (relative difference);
* value-only variant with ``M`` constraints: ``M`` value inequalities, solved by SMO
  and by libsvm (scikit-learn ``SVC``, same ``C``, ``gamma``, ``tol``) as the speed
  anchor.

Timings are medians of ``repeats`` fits (3 up to 2,000 constraints, 1 above: a single
fit there already takes seconds). The QP backend's cost grows about cubically (dense
KKT factorisation); before each size we extrapolate its last time by ``(M / M_prev)^3``
and skip the size, recording ``fit_s = None`` and the prediction, when that exceeds
the time budget (``QP_BUDGET_S``; a running QP cannot be interrupted from here).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from sklearn.svm import SVC

from ..svm import GradientEquality, GradientInequality, GradientSVM, ValueEquality, ValueInequality
from .gsvm_problems import two_basin_trajectories
from .timing import per_call_us

SIGMA = 0.8
C = 10.0
TOL = 1e-3
NOISE = 1.0
QP_BUDGET_S = 120.0
SIZES = (500, 1000, 2000, 4000, 8000)
QUICK_SIZES = (200, 400)


def scaling_points(n_points: int, rng: np.random.Generator):
    """``n_points`` noisy trajectory samples ``(X, Xdot, label)`` from both basins."""
    per_traj = 50
    n_traj = max(1, int(np.ceil(n_points / (2 * per_traj))))
    data = two_basin_trajectories(n_traj, per_traj, rng, noise=NOISE)
    pick = rng.permutation(len(data.X))[:n_points]
    return data.X[pick], data.Xdot[pick], data.label[pick]


def _model(solver: str) -> GradientSVM:
    return GradientSVM(kernel="rbf", gamma=1.0 / (2.0 * SIGMA**2), fit_bias=True,
                       solver=solver, tol=TOL, max_iter=10_000_000)


def _timed(fit, repeats: int):
    times, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fit()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), result


def svc_dual_objective(svc: SVC, X: np.ndarray, y: np.ndarray) -> float:
    """libsvm's dual objective ``1/2 a^T Q a - sum a`` (``Q_ij = y_i y_j k_ij``)."""
    coef = svc.dual_coef_[0]
    sv = X[svc.support_]
    K = np.exp(-svc.gamma * np.sum((sv[:, None] - sv[None]) ** 2, axis=-1))
    return float(0.5 * coef @ K @ coef - np.sum(np.abs(coef)))


def run_scaling(quick: bool, rng: np.random.Generator) -> tuple[list, dict[str, Any]]:
    """Time SMO, QP and libsvm on growing problems; rows and summary."""
    sizes = QUICK_SIZES if quick else SIZES
    rows: list[dict[str, Any]] = []
    qp_last: tuple[int, float] | None = None
    gamma = 1.0 / (2.0 * SIGMA**2)
    for m in sizes:
        repeats = 3 if m <= 2000 else 1
        X, Xdot, y = scaling_points(m // 2, rng)
        sets = [ValueInequality(X, y, C=C), GradientInequality(X, y[:, None] * Xdot, C=C)]
        t_smo, smo = _timed(lambda: _model("smo").fit(sets), repeats)
        rows.append({"app": "scaling", "method": "smo", "n_constraints": m, "fit_s": t_smo,
                     "repeats": repeats, "n_iter": int(smo.n_iter_),
                     "objective": float(smo.dual_objective_)})
        predicted = None if qp_last is None else qp_last[1] * (m / qp_last[0]) ** 3
        if predicted is not None and predicted > QP_BUDGET_S:
            rows.append({"app": "scaling", "method": "qp", "n_constraints": m, "fit_s": None,
                         "predicted_s": predicted, "skipped": "over time budget"})
        else:
            t_qp, qp = _timed(lambda: _model("qp").fit(sets), 1)
            qp_last = (m, t_qp)
            rel = abs(smo.dual_objective_ - qp.dual_objective_) / max(
                1.0, abs(qp.dual_objective_))
            rows.append({"app": "scaling", "method": "qp", "n_constraints": m, "fit_s": t_qp,
                         "repeats": 1, "objective": float(qp.dual_objective_),
                         "objective_rel_diff_smo": float(rel), "speedup_smo": t_qp / t_smo})
        Xv, _, yv = scaling_points(m, rng)
        value_sets = [ValueInequality(Xv, yv, C=C)]
        t_smo_v, smo_v = _timed(lambda: _model("smo").fit(value_sets), repeats)
        t_svc, svc = _timed(lambda: SVC(C=C, kernel="rbf", gamma=gamma, tol=TOL,
                                        cache_size=1000).fit(Xv, yv), repeats)
        svc_obj = svc_dual_objective(svc, Xv, yv)
        rows.append({"app": "scaling", "method": "smo_value_only", "n_constraints": m,
                     "fit_s": t_smo_v, "repeats": repeats, "n_iter": int(smo_v.n_iter_),
                     "objective": float(smo_v.dual_objective_)})
        rows.append({"app": "scaling", "method": "libsvm_value_only", "n_constraints": m,
                     "fit_s": t_svc, "repeats": repeats, "objective": svc_obj,
                     "objective_rel_diff_smo": abs(svc_obj - smo_v.dual_objective_)
                     / max(1.0, abs(svc_obj)),
                     "slowdown_smo": t_smo_v / t_svc})
    summary = _scaling_summary(rows, sizes)
    return rows, summary


def _scaling_summary(rows: list[dict[str, Any]], sizes) -> dict[str, Any]:
    """Speed-up and slow-down figures at 4,000 constraints (largest size in quick mode)."""
    ref = 4000 if 4000 in sizes else max(sizes)
    get = {(r["method"], r["n_constraints"]): r for r in rows}
    qp = get[("qp", ref)]
    svc = get[("libsvm_value_only", ref)]
    qp_rel = [r["objective_rel_diff_smo"] for r in rows if "objective_rel_diff_smo" in r
              and r["method"] == "qp"]
    return {
        "scaling_reference_n": ref,
        "smo_vs_qp_speedup_at_4000": qp.get("speedup_smo"),
        "smo_vs_libsvm_slowdown_value_only": svc["slowdown_smo"],
        "smo_fit_s_at_4000": get[("smo", ref)]["fit_s"],
        "qp_fit_s_at_4000": qp["fit_s"],
        "smo_qp_objective_rel_diff_max": max(qp_rel) if qp_rel else None,
        "smo_fit_s_at_max": get[("smo", max(sizes))]["fit_s"],
        "qp_skipped_sizes": ",".join(str(r["n_constraints"]) for r in rows
                                     if r["method"] == "qp" and r["fit_s"] is None),
        "qp_budget_s": QP_BUDGET_S,
    }


def run_query_timing() -> dict[str, Any]:
    """Single-point ``decision_function`` + ``gradient`` cost (compiled path, x of shape (3,)).

    Two models in 3-D, rbf: ``20sv``, 20 value-equality points, hard with
    ``epsilon = 0`` so each is a support vector (20 expansion terms); ``mixed``, 10
    value-equality and 10 gradient-equality points (unit gradients), also hard (40
    expansion terms: 10 values + 10 x 3 gradient components). Median over 7 rounds of
    the mean over 2,000 calls (:func:`graspds.bench.timing.per_call_us`).
    """
    rng = np.random.default_rng(12345)
    D = rng.normal(size=(10, 3))
    D /= np.linalg.norm(D, axis=1, keepdims=True)
    problems = {
        "20sv": [ValueEquality(rng.uniform(-1, 1, (20, 3)), rng.normal(size=20), epsilon=0.0,
                               C=None)],
        "mixed": [ValueEquality(rng.uniform(-1, 1, (10, 3)), rng.normal(size=10), epsilon=0.0,
                                C=None),
                  GradientEquality(rng.uniform(-1, 1, (10, 3)), D, epsilon=0.0, C=None)],
    }
    x = np.array([0.1, -0.2, 0.3])
    out: dict[str, Any] = {}
    for name, sets in problems.items():
        model = GradientSVM(kernel="rbf", gamma=0.5, fit_bias=True, solver="smo", tol=1e-8,
                            max_iter=1_000_000).fit(sets)

        def query(model=model):
            model.decision_function(x)
            model.gradient(x)

        out[f"query_us_p50_{name}"] = per_call_us(query, calls=2000, rounds=7)
        out[f"query_terms_{name}"] = int(len(model.sv_coef_))
    return out
