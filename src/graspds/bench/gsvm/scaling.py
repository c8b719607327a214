"""Application 4 of the gsvm bench: training time against the number of constraints.

Problems: two-basin trajectories (:func:`~.problems.two_basin_trajectories`),
rbf ``sigma = 0.8``, ``C = 10`` on every set, learned bias, in two families:

* ``clean`` (the summary's headline figures; 500 ... 8,000 constraints): position
  noise 0.15, demonstrations as recorded, the regime of the ASVM/energy-map uses;
* ``noisy`` (a stress case; 500 ... 2,000 constraints): position noise 1.0, as large
  as the basins and the kernel width, so the classes overlap (~7 % training error),
  the directions are nearly random at the kernel scale and many multipliers sit at
  ``C``. Its figures carry a ``_noisy`` suffix.

* value + gradient variant with ``M`` constraints: ``M / 2`` points, each with a
  value inequality and a gradient inequality; solved by SMO (``tol = 1e-6``: at
  libsvm's 1e-3 its objective stays up to ~1e-2 relative above the optimum on these
  problems) and by the QP backend (Clarabel at 1e-9) on the same data, their dual
  objectives compared (relative difference);
* value-only variant with ``M`` constraints: ``M`` value inequalities, solved by SMO
  and by libsvm (scikit-learn ``SVC``, same ``C``, ``gamma`` and ``tol = 1e-3``,
  libsvm's default) as the speed anchor, objectives compared too.

Timings are medians of 3 fits when one fit is predicted under ``REPEAT_BELOW_S``,
else of 1. Time budget: before each size, every method's last time is extrapolated
by ``(M / M_prev)^3`` (dense interior-point cost; SMO usually grows slower); a method
whose prediction exceeds ``BUDGET_S`` is skipped from that size on, recorded with
``fit_s = None`` and the prediction (a running fit cannot be interrupted from here,
so one fit may still overrun the budget by the prediction's error).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from sklearn.svm import SVC

from ...svm import (
    GradientEquality,
    GradientInequality,
    GradientSVM,
    ValueEquality,
    ValueInequality,
)
from .problems import two_basin_trajectories
from ..timing import per_call_us

SIGMA = 0.8
C = 10.0
TOL = 1e-3
TOL_GRADIENT = 1e-6
BUDGET_S = 120.0
REPEAT_BELOW_S = 5.0
FAMILIES = {"clean": (0.15, (500, 1000, 2000, 4000, 8000)), "noisy": (1.0, (500, 1000, 2000))}
QUICK_FAMILIES = {"clean": (0.15, (200, 400)), "noisy": (1.0, (200,))}


def scaling_points(n_points: int, noise: float, rng: np.random.Generator):
    """``n_points`` trajectory samples ``(X, Xdot, label)`` from both basins."""
    per_traj = 50
    n_traj = max(1, int(np.ceil(n_points / (2 * per_traj))))
    data = two_basin_trajectories(n_traj, per_traj, rng, noise=noise)
    pick = rng.permutation(len(data.X))[:n_points]
    return data.X[pick], data.Xdot[pick], data.label[pick]


def _model(solver: str, tol: float = TOL) -> GradientSVM:
    return GradientSVM(kernel="rbf", gamma=1.0 / (2.0 * SIGMA**2), fit_bias=True,
                       solver=solver, tol=tol, max_iter=10_000_000)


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


class _Budget:
    """Per-method extrapolated time budget (see the module docstring)."""

    def __init__(self, budget_s: float) -> None:
        self.budget_s = budget_s
        self.last: dict[str, tuple[int, float]] = {}

    def run(self, method: str, m: int, fit, rows: list, **extra):
        """Time ``fit`` for ``method`` at size ``m`` unless over budget; (row, result)."""
        prev = self.last.get(method)
        predicted = None if prev is None else prev[1] * (m / prev[0]) ** 3
        if prev is not None and (prev[0] < 0 or predicted > self.budget_s):
            row = {"app": "scaling", "method": method, "n_constraints": m, "fit_s": None,
                   "predicted_s": predicted, "skipped": "over time budget", **extra}
            self.last[method] = (-1, np.inf)
            rows.append(row)
            return row, None
        repeats = 3 if (0.0 if predicted is None else predicted) < REPEAT_BELOW_S else 1
        fit_s, result = _timed(fit, repeats)
        self.last[method] = (m, fit_s)
        row = {"app": "scaling", "method": method, "n_constraints": m, "fit_s": fit_s,
               "repeats": repeats, **extra}
        rows.append(row)
        return row, result


def run_family(family: str, noise: float, sizes, rng: np.random.Generator) -> list:
    """Time SMO, QP and libsvm on one problem family; rows."""
    rows: list[dict[str, Any]] = []
    budget = _Budget(BUDGET_S)
    gamma = 1.0 / (2.0 * SIGMA**2)
    tag = {"family": family}
    for m in sizes:
        X, Xdot, y = scaling_points(m // 2, noise, rng)
        sets = [ValueInequality(X, y, C=C), GradientInequality(X, y[:, None] * Xdot, C=C)]
        smo_row, smo = budget.run("smo", m, lambda: _model("smo", TOL_GRADIENT).fit(sets), rows,
                                  **tag)
        qp_row, qp = budget.run("qp", m, lambda: _model("qp").fit(sets), rows, **tag)
        for row, model in ((smo_row, smo), (qp_row, qp)):
            if model is not None:
                row.update(n_iter=int(model.n_iter_), objective=float(model.dual_objective_))
        if smo is not None and qp is not None:
            gap = abs(smo.dual_objective_ - qp.dual_objective_)
            qp_row["objective_rel_diff_smo"] = gap / max(1.0, abs(qp.dual_objective_))
            qp_row["speedup_smo"] = qp_row["fit_s"] / smo_row["fit_s"]
        Xv, _, yv = scaling_points(m, noise, rng)
        value_sets = [ValueInequality(Xv, yv, C=C)]
        smo_v_row, smo_v = budget.run("smo_value_only", m,
                                      lambda: _model("smo").fit(value_sets), rows, **tag)
        svc_row, svc = budget.run("libsvm_value_only", m,
                                  lambda: SVC(C=C, kernel="rbf", gamma=gamma, tol=TOL,
                                              cache_size=1000).fit(Xv, yv), rows, **tag)
        if smo_v is not None:
            smo_v_row.update(n_iter=int(smo_v.n_iter_), objective=float(smo_v.dual_objective_))
        if svc is not None:
            svc_row["objective"] = svc_dual_objective(svc, Xv, yv)
            svc_row["n_support"] = int(len(svc.support_))
            if smo_v is not None:
                gap = abs(svc_row["objective"] - smo_v.dual_objective_)
                svc_row["objective_rel_diff_smo"] = gap / max(1.0, abs(svc_row["objective"]))
                svc_row["slowdown_smo"] = smo_v_row["fit_s"] / svc_row["fit_s"]
    return rows


def run_scaling(quick: bool, rng: np.random.Generator) -> tuple[list, dict[str, Any]]:
    """Both problem families; rows and summary (headline keys from ``clean``)."""
    rows: list[dict[str, Any]] = []
    summary: dict[str, Any] = {"scaling_budget_s": BUDGET_S}
    for family, (noise, sizes) in (QUICK_FAMILIES if quick else FAMILIES).items():
        family_rows = run_family(family, noise, sizes, rng)
        rows.extend(family_rows)
        part = _scaling_summary(family_rows, sizes)
        if family != "clean":  # figures at its reference size, not at 4,000
            part = {f"{k.replace('at_4000', 'at_ref')}_{family}": v for k, v in part.items()}
        summary.update(part)
    return rows, summary


def _scaling_summary(rows: list[dict[str, Any]], sizes) -> dict[str, Any]:
    """Speed-up and slow-down at 4,000 constraints (else the largest size: ``reference_n``)."""
    ref = 4000 if 4000 in sizes else max(sizes)
    get = {(r["method"], r["n_constraints"]): r for r in rows}
    rel = {method: [r["objective_rel_diff_smo"] for r in rows
                    if r["method"] == method and "objective_rel_diff_smo" in r]
           for method in ("qp", "libsvm_value_only")}
    out: dict[str, Any] = {
        "scaling_reference_n": ref,
        "smo_vs_qp_speedup_at_4000": get[("qp", ref)].get("speedup_smo"),
        "smo_vs_libsvm_slowdown_value_only": get[("libsvm_value_only", ref)].get("slowdown_smo"),
        "smo_qp_objective_rel_diff_max": max(rel["qp"]) if rel["qp"] else None,
        "smo_libsvm_objective_rel_diff_max": (max(rel["libsvm_value_only"])
                                              if rel["libsvm_value_only"] else None),
    }
    for method in ("smo", "qp", "smo_value_only", "libsvm_value_only"):
        out[f"{method}_fit_s_at_4000"] = get[(method, ref)]["fit_s"]
        out[f"{method}_skipped_sizes"] = ",".join(
            str(r["n_constraints"]) for r in rows if r["method"] == method and r["fit_s"] is None)
    return out


def run_query_timing() -> dict[str, Any]:
    """Single-point ``decision_function`` + ``gradient`` cost (compiled path, x of shape (3,)).

    Two models in 3-D, rbf: ``20sv``, 20 value-equality points, hard with
    ``epsilon = 0`` so each is a support vector (20 expansion terms); ``mixed``, 10
    value-equality and 10 gradient-equality points (unit gradients), also hard (40
    expansion terms: 10 values + 10 x 3 gradient components). Median over 7 rounds of
    the mean over 2,000 calls (:func:`graspds.bench.timing.per_call_us`); ``_fused``
    keys time the one-pass ``value_and_gradient`` instead of the two calls.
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
        if hasattr(model, "value_and_gradient"):
            out[f"query_us_p50_{name}_fused"] = per_call_us(
                lambda model=model: model.value_and_gradient(x), calls=2000, rounds=7)
        out[f"query_terms_{name}"] = int(len(model.sv_coef_))
    return out
