"""Application 4 of the gsvm bench: training time against the number of constraints.

Problems: two-basin trajectories (:func:`~.problems.two_basin_trajectories`),
rbf ``sigma = 0.8``, ``C = 10`` on every set, learned bias, in two families:

* ``clean`` (the summary's headline figures; 500 ... 8,000 constraints): position
  noise 0.15, demonstrations as recorded, the regime of the ASVM/energy-map uses;
* ``noisy`` (a stress case; 500 ... 2,000 constraints): position noise 1.0, as large
  as the basins and the kernel width, so the classes overlap, the directions are
  nearly random at the kernel scale and many multipliers sit at ``C``. Its figures
  carry a ``_noisy`` suffix.

Solvers and tolerances (every run of one size sees the same data):

* value + gradient variant with ``M`` constraints: ``M / 2`` points, each with a value
  inequality and a gradient inequality; solved by SMO at ``tol`` in :data:`TOLS`
  (its bound on the largest KKT violation), by the Clarabel interior-point backend at
  ``qp_tol`` in :data:`TOLS` (its relative duality-gap / feasibility tolerance), and by
  OSQP at ``qp_tol = 1e-6`` (ADMM residual tolerance, with polish);
* value-only variant with ``M`` constraints: ``M`` value inequalities, solved by SMO and
  by libsvm (scikit-learn ``SVC``, same ``C`` and ``gamma``) at both tolerances of
  :data:`TOLS` (libsvm's ``tol`` bounds the same maximal-violating-pair gap as SMO's).

The tolerances of different solvers mean different things, so every run reports the
same accuracy figures of what it returned: ``kkt_gap`` (largest KKT violation,
:func:`graspds.svm.dual.kkt_violations`, SMO's stopping measure; not for libsvm),
``equality_residual`` (:func:`bias_equality_residual`) and ``objective_rel_gap``,
``(f - f_best) / max(1, |f_best|)`` with ``f`` the minimised dual objective. The QP
solvers meet the bias equality only to their tolerance, and a slightly infeasible
result can sit below the optimum, so ``f_best`` is the lowest objective among the runs
of that problem with ``equality_residual <= FEASIBLE_RESIDUAL``, and the gap is
signed. A speed-up is given at the same nominal tolerance (``..._tol1e-6``) with the
gaps beside it, and at matched accuracy (``..._matched``: each solver's fastest run
with ``|objective_rel_gap| <= MATCHED_GAP``; KKT gaps and residuals still differ: the
interior-point results carry KKT gaps of ~1e-4 where SMO's polish leaves ~1e-15).

In-run references: every fit time has ``fit_s_vs_libsvm``, its ratio to libsvm's
value-only fit of the same size at ``tol = 1e-3`` (libsvm's default) measured in the
same run, so the figures read as ratios on any machine. Cold costs (numba cache
load, first Clarabel/OSQP call) are measured once on a small problem before the
timings and reported as ``scaling_cold_s_<solver>``; the timed fits are warm.

Timings are medians of 3 fits when one fit is predicted under ``REPEAT_BELOW_S``,
else of 1. Time budget: before each size, every run's last time is extrapolated by
``(M / M_prev)^3`` (dense interior-point cost; SMO usually grows slower); a run whose
prediction exceeds ``BUDGET_S`` is skipped from that size on, recorded with
``fit_s = None`` and the prediction (a running fit cannot be interrupted from here,
so one fit may still overrun the budget by the prediction's error). Each timed row
records the warnings of its fit and ``converged`` (no ConvergenceWarning: SMO reached
``tol`` within ``max_iter``, a QP solver reported success).
"""

from __future__ import annotations

import time
import warnings
from typing import Any

import numpy as np
from sklearn.svm import SVC, SVR

from ...svm import (
    GradientEquality,
    GradientInequality,
    GradientSVM,
    ValueEquality,
    ValueInequality,
    make_kernel,
)
from ...svm import expansion
from ..timing import per_call_us
from .problems import two_basin_trajectories

SIGMA = 0.8
C = 10.0
TOLS = (1e-3, 1e-6)
OSQP_TOL = 1e-6
MATCHED_GAP = 1e-6
"""Objective accuracy (relative to the best feasible objective of the size) of the matched
comparison."""
FEASIBLE_RESIDUAL = 1e-6
"""Bias-equality residual under which a run's objective may serve as the best objective
(first 1e-9, which on the report seed left the noisy family without any reference: SMO's
exact polish goes through Clarabel and the QP solvers meet the equality to ~1e-8..1e-5)."""
BUDGET_S = 240.0
REPEAT_BELOW_S = 5.0
REFERENCE_N = 4000
FAMILIES = {"clean": (0.15, (500, 1000, 2000, 4000, 8000)), "noisy": (1.0, (500, 1000, 2000))}
QUICK_FAMILIES = {"clean": (0.15, (200, 400)), "noisy": (1.0, (200,))}
GRADIENT_RUNS = (("smo", 1e-3), ("smo", 1e-6), ("clarabel", 1e-3), ("clarabel", 1e-6),
                 ("osqp", OSQP_TOL))
VALUE_RUNS = (("smo_value_only", 1e-3), ("smo_value_only", 1e-6),
              ("libsvm_value_only", 1e-3), ("libsvm_value_only", 1e-6))
LIBSVM_REFERENCE = ("libsvm_value_only", 1e-3)
"""The in-run timing reference of each size."""


def tol_tag(tol: float) -> str:
    """``1e-06 -> "tol1e-6"`` (key suffix)."""
    return f"tol1e{int(round(np.log10(tol)))}"


def scaling_points(n_points: int, noise: float, rng: np.random.Generator):
    """``n_points`` trajectory samples ``(X, Xdot, label)`` from both basins."""
    per_traj = 50
    n_traj = max(1, int(np.ceil(n_points / (2 * per_traj))))
    data = two_basin_trajectories(n_traj, per_traj, rng, noise=noise)
    pick = rng.permutation(len(data.X))[:n_points]
    return data.X[pick], data.Xdot[pick], data.label[pick]


def _gamma() -> float:
    return 1.0 / (2.0 * SIGMA**2)


def _fit_gradient_svm(solver: str, tol: float, sets) -> GradientSVM:
    """One GradientSVM fit; ``solver`` in {"smo", "clarabel", "osqp"} (value-only SMO: "smo")."""
    kw = {"tol": tol} if solver == "smo" else {"qp_tol": tol}
    name = {"smo": "smo", "clarabel": "qp", "osqp": "osqp"}[solver]
    max_iter = 10_000_000 if solver == "smo" else (200_000 if solver == "osqp" else None)
    return GradientSVM(kernel="rbf", gamma=_gamma(), fit_bias=True, solver=name,
                       max_iter=max_iter, **kw).fit(sets)


def _fit_libsvm(tol: float, X: np.ndarray, y: np.ndarray) -> SVC:
    return SVC(C=C, kernel="rbf", gamma=_gamma(), tol=tol, cache_size=1000).fit(X, y)


def _timed(fit, repeats: int):
    """Median time of ``repeats`` calls, the last result, and the warnings of the last call."""
    times, result, caught = [], None, []
    for _ in range(repeats):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            t0 = time.perf_counter()
            result = fit()
            times.append(time.perf_counter() - t0)
    messages = list(dict.fromkeys(f"{w.category.__name__}: {w.message}" for w in caught))
    return float(np.median(times)), result, messages


def svc_dual_objective(svc: SVC, X: np.ndarray, y: np.ndarray) -> float:
    """libsvm's dual objective ``1/2 a^T Q a - sum a`` (``Q_ij = y_i y_j k_ij``)."""
    coef = svc.dual_coef_[0]
    sv = X[svc.support_]
    K = np.exp(-svc.gamma * np.sum((sv[:, None] - sv[None]) ** 2, axis=-1))
    return float(0.5 * coef @ K @ coef - np.sum(np.abs(coef)))


class _Budget:
    """Per-run extrapolated time budget (see the module docstring)."""

    def __init__(self, budget_s: float) -> None:
        self.budget_s = budget_s
        self.last: dict[tuple[str, float], tuple[int, float]] = {}

    def run(self, method: str, tol: float, m: int, fit, rows: list, **extra):
        """Time ``fit`` for ``(method, tol)`` at size ``m`` unless over budget; (row, result)."""
        key = (method, tol)
        base = {"app": "scaling", "method": method, "tol": tol, "n_constraints": m, **extra}
        prev = self.last.get(key)
        predicted = None if prev is None else prev[1] * (m / prev[0]) ** 3
        if prev is not None and (prev[0] < 0 or predicted > self.budget_s):
            row = {**base, "fit_s": None, "predicted_s": predicted, "skipped": "over time budget"}
            self.last[key] = (-1, np.inf)
            rows.append(row)
            return row, None
        repeats = 3 if (0.0 if predicted is None else predicted) < REPEAT_BELOW_S else 1
        fit_s, result, messages = _timed(fit, repeats)
        self.last[key] = (m, fit_s)
        row = {**base, "fit_s": fit_s, "repeats": repeats,
               "converged": not any(w.startswith("ConvergenceWarning") for w in messages),
               "warnings": " | ".join(messages)}
        rows.append(row)
        return row, result


def bias_equality_residual(alpha: np.ndarray, y: np.ndarray) -> float:
    """``|sum_i y_i alpha_i| / max(1, sum_i alpha_i)``: how far value multipliers are from
    the bias equality of Eq. (3.9) (0 for SMO and libsvm, whose pair steps keep it)."""
    return float(abs(alpha @ y) / max(1.0, float(np.sum(alpha))))


def _accuracy(rows: list[dict[str, Any]]) -> None:
    """Signed ``objective_rel_gap`` of each solved row against the best feasible objective.

    Feasible: ``equality_residual <= FEASIBLE_RESIDUAL``; a QP result that meets the
    bias equality only to its tolerance can sit below the optimum (negative gap).
    """
    solved = [r for r in rows if r.get("objective") is not None]
    feasible = [r["objective"] for r in solved if r["equality_residual"] <= FEASIBLE_RESIDUAL]
    if not feasible:
        return
    best = min(feasible)
    for r in solved:
        r["objective_rel_gap"] = (r["objective"] - best) / max(1.0, abs(best))


def run_family(family: str, noise: float, sizes, rng: np.random.Generator) -> list:
    """Time every run of :data:`GRADIENT_RUNS` and :data:`VALUE_RUNS` on one family; rows."""
    rows: list[dict[str, Any]] = []
    budget = _Budget(BUDGET_S)
    tag = {"family": family}
    for m in sizes:
        X, Xdot, y = scaling_points(m // 2, noise, rng)
        sets = [ValueInequality(X, y, C=C), GradientInequality(X, y[:, None] * Xdot, C=C)]
        Xv, _, yv = scaling_points(m, noise, rng)
        value_sets = [ValueInequality(Xv, yv, C=C)]

        size_value_rows = []
        for method, tol in VALUE_RUNS:
            if method == "libsvm_value_only":
                row, svc = budget.run(method, tol, m, lambda tol=tol: _fit_libsvm(tol, Xv, yv),
                                      rows, problem="value_only", **tag)
                if svc is not None:
                    row.update(objective=svc_dual_objective(svc, Xv, yv),
                               n_support=int(len(svc.support_)),
                               equality_residual=float(abs(svc.dual_coef_[0].sum())
                                                       / max(1.0, np.abs(svc.dual_coef_[0]).sum())))
            else:
                row, model = budget.run(method, tol, m,
                                        lambda tol=tol: _fit_gradient_svm("smo", tol, value_sets),
                                        rows, problem="value_only", **tag)
                if model is not None:
                    row.update(objective=float(model.dual_objective_),
                               kkt_gap=float(model.kkt_gap_), n_iter=int(model.n_iter_),
                               equality_residual=bias_equality_residual(model.dual_coef_[0], yv))
            size_value_rows.append(row)
        _accuracy(size_value_rows)

        size_rows = []
        for solver, tol in GRADIENT_RUNS:
            row, model = budget.run(solver, tol, m,
                                    lambda solver=solver, tol=tol: _fit_gradient_svm(solver, tol, sets),
                                    rows, problem="value_gradient", **tag)
            if model is not None:
                row.update(objective=float(model.dual_objective_), kkt_gap=float(model.kkt_gap_),
                           n_iter=int(model.n_iter_),
                           equality_residual=bias_equality_residual(model.dual_coef_[0], y))
            size_rows.append(row)
        _accuracy(size_rows)

        reference = next(r for r in size_value_rows
                         if (r["method"], r["tol"]) == LIBSVM_REFERENCE)["fit_s"]
        for r in size_value_rows + size_rows:
            r["reference"] = "libsvm_value_only_tol1e-3"
            r["reference_s"] = reference
            r["fit_s_vs_libsvm"] = (None if r["fit_s"] is None or reference is None
                                    else r["fit_s"] / reference)
    return rows


def cold_costs() -> dict[str, float]:
    """First-call cost of each solver on a 100-constraint problem (numba cache load, imports)."""
    X, Xdot, y = scaling_points(50, 0.15, np.random.default_rng(0))
    sets = [ValueInequality(X, y, C=C), GradientInequality(X, y[:, None] * Xdot, C=C)]
    out = {}
    for solver in ("smo", "clarabel", "osqp"):
        t0 = time.perf_counter()
        _fit_gradient_svm(solver, 1e-6, sets)
        out[f"scaling_cold_s_{solver}"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    _fit_libsvm(1e-3, X, y)
    out["scaling_cold_s_libsvm"] = time.perf_counter() - t0
    return out


def run_scaling(quick: bool, rng: np.random.Generator) -> tuple[list, dict[str, Any]]:
    """Both problem families; rows and summary (headline keys from ``clean``)."""
    rows: list[dict[str, Any]] = []
    summary: dict[str, Any] = {"scaling_budget_s": BUDGET_S, "scaling_matched_gap": MATCHED_GAP}
    summary.update(cold_costs())
    for family, (noise, sizes) in (QUICK_FAMILIES if quick else FAMILIES).items():
        family_rows = run_family(family, noise, sizes, rng)
        rows.extend(family_rows)
        part = scaling_summary(family_rows, sizes)
        if family != "clean":
            part = {f"{k}_{family}": v for k, v in part.items()}
        summary.update(part)
    return rows, summary


def _ratio(num: float | None, den: float | None) -> float | None:
    return None if num is None or den is None else num / den


def scaling_summary(rows: list[dict[str, Any]], sizes) -> dict[str, Any]:
    """Speed-ups at ``REFERENCE_N`` constraints (else the largest size, ``scaling_reference_n``).

    Keys (``T`` a tolerance tag such as ``tol1e-6``):

    * ``<run>_<T>_fit_s_at_ref``, ``..._fit_s_vs_libsvm_at_ref``, ``..._kkt_gap_at_ref``,
      ``..._objective_rel_gap_at_ref``, ``..._equality_residual_at_ref`` for every run;
    * ``smo_vs_clarabel_speedup_at_ref_<T>``: Clarabel's time over SMO's at the same
      nominal tolerance; ``smo_vs_osqp_speedup_at_<n>_tol1e-6`` at the largest size
      OSQP solved (``osqp_largest_n``);
    * ``smo_vs_clarabel_speedup_at_ref_matched``: fastest run of each whose
      ``|objective_rel_gap| <= MATCHED_GAP``;
    * ``smo_value_only_vs_libsvm_slowdown_at_ref_<T>``: SMO's value-only time over libsvm's;
    * ``<a>_<b>_objective_rel_diff_max``: the largest objective difference of two runs
      at 1e-6 over the sizes both solved.
    """
    ref = REFERENCE_N if REFERENCE_N in sizes else max(sizes)
    get = {(r["method"], r["tol"], r["n_constraints"]): r for r in rows}
    out: dict[str, Any] = {"scaling_reference_n": ref}
    for method, tol in GRADIENT_RUNS + VALUE_RUNS:
        r = get[(method, tol, ref)]
        key = f"{method}_{tol_tag(tol)}"
        out[f"{key}_fit_s_at_ref"] = r["fit_s"]
        out[f"{key}_fit_s_vs_libsvm_at_ref"] = r.get("fit_s_vs_libsvm")
        out[f"{key}_kkt_gap_at_ref"] = r.get("kkt_gap")
        out[f"{key}_objective_rel_gap_at_ref"] = r.get("objective_rel_gap")
        out[f"{key}_equality_residual_at_ref"] = r.get("equality_residual")
        out[f"{key}_skipped_sizes"] = ",".join(
            str(rr["n_constraints"]) for rr in rows
            if (rr["method"], rr["tol"]) == (method, tol) and rr["fit_s"] is None)
    for tol in TOLS:
        t = tol_tag(tol)
        out[f"smo_vs_clarabel_speedup_at_ref_{t}"] = _ratio(
            get[("clarabel", tol, ref)]["fit_s"], get[("smo", tol, ref)]["fit_s"])
        out[f"smo_value_only_vs_libsvm_slowdown_at_ref_{t}"] = _ratio(
            get[("smo_value_only", tol, ref)]["fit_s"], get[("libsvm_value_only", tol, ref)]["fit_s"])
    osqp_sizes = [n for n in sizes if get[("osqp", OSQP_TOL, n)]["fit_s"] is not None]
    out["osqp_largest_n"] = max(osqp_sizes) if osqp_sizes else None
    if osqp_sizes:
        n = max(osqp_sizes)
        osqp_row, smo_row = get[("osqp", OSQP_TOL, n)], get[("smo", OSQP_TOL, n)]
        out["smo_vs_osqp_speedup_at_osqp_largest_n_tol1e-6"] = _ratio(osqp_row["fit_s"], smo_row["fit_s"])
        out["osqp_objective_rel_gap_at_osqp_largest_n"] = osqp_row.get("objective_rel_gap")
        out["smo_tol1e-6_objective_rel_gap_at_osqp_largest_n"] = smo_row.get("objective_rel_gap")
        out["osqp_kkt_gap_at_osqp_largest_n"] = osqp_row.get("kkt_gap")

    def fastest_matched(method: str, n: int) -> float | None:
        times = [r["fit_s"] for r in rows if r["method"] == method and r["n_constraints"] == n
                 and r["fit_s"] is not None
                 and abs(r.get("objective_rel_gap", np.inf)) <= MATCHED_GAP]
        return min(times) if times else None

    out["smo_vs_clarabel_speedup_at_ref_matched"] = _ratio(fastest_matched("clarabel", ref),
                                                           fastest_matched("smo", ref))
    out["smo_value_only_vs_libsvm_slowdown_at_ref_matched"] = _ratio(
        fastest_matched("smo_value_only", ref), fastest_matched("libsvm_value_only", ref))
    for a, b in (("smo", "clarabel"), ("smo", "osqp"), ("smo_value_only", "libsvm_value_only")):
        diffs = []
        for n in sizes:
            ra, rb = get[(a, 1e-6, n)], get[(b, 1e-6, n)]
            if ra.get("objective") is not None and rb.get("objective") is not None:
                diffs.append(abs(ra["objective"] - rb["objective"]) / max(1.0, abs(rb["objective"])))
        out[f"{a}_{b}_objective_rel_diff_max_tol1e-6"] = max(diffs) if diffs else None
    return out


def run_query_timing() -> dict[str, Any]:
    """Single-point ``decision_function`` + ``gradient`` cost (compiled path, x of shape (3,)).

    Two models in 3-D, rbf: ``20sv``, 20 value-equality points, hard with
    ``epsilon = 0`` so each is a support vector (20 expansion terms); ``mixed``, 10
    value-equality and 10 gradient-equality points (unit gradients), also hard (40
    expansion terms: 10 values + 10 x 3 gradient components). Median over 7 rounds of
    the mean over 2,000 calls (:func:`graspds.bench.timing.per_call_us`); ``_fused``
    keys time the one-pass ``value_and_gradient`` instead of the two calls.

    In-run references (``_vs_<reference>`` ratio keys): ``numpy``, the same expansion's
    value and gradient by the NumPy reference :mod:`graspds.svm.expansion`; and
    ``libsvm_predict``, one-point ``SVR.predict`` (value only) of scikit-learn's SVR
    fitted on the same 20 points (``C = 1e3``, ``epsilon = 0``), the cost a value-only
    libsvm model pays per state.
    """
    rng = np.random.default_rng(12345)
    D = rng.normal(size=(10, 3))
    D /= np.linalg.norm(D, axis=1, keepdims=True)
    Z20, y20 = rng.uniform(-1, 1, (20, 3)), rng.normal(size=20)
    problems = {
        "20sv": [ValueEquality(Z20, y20, epsilon=0.0, C=None)],
        "mixed": [ValueEquality(rng.uniform(-1, 1, (10, 3)), rng.normal(size=10), epsilon=0.0,
                                C=None),
                  GradientEquality(rng.uniform(-1, 1, (10, 3)), D, epsilon=0.0, C=None)],
    }
    x = np.array([0.1, -0.2, 0.3])
    kernel = make_kernel("rbf", 0.5, 3, 1.0)
    svr = SVR(kernel="rbf", gamma=0.5, C=1e3, epsilon=0.0).fit(Z20, y20)
    svr_us = per_call_us(lambda: svr.predict(x[None]), calls=500, rounds=7)
    out: dict[str, Any] = {"query_us_p50_libsvm_predict_20sv": svr_us,
                           "query_libsvm_n_support_20sv": int(len(svr.support_))}
    for name, sets in problems.items():
        model = GradientSVM(kernel="rbf", gamma=0.5, fit_bias=True, solver="smo", tol=1e-8,
                            max_iter=1_000_000).fit(sets)

        def query(model=model):
            model.decision_function(x)
            model.gradient(x)

        X1 = x[None]
        args = (model.sv_points_, model.sv_directions_, model.sv_is_value_, model.sv_coef_)

        def numpy_query():
            expansion.value(kernel, X1, *args, model.bias_)
            expansion.gradient(kernel, X1, *args)

        key = f"query_us_p50_{name}"
        out[key] = per_call_us(query, calls=2000, rounds=7)
        out[f"{key}_fused"] = per_call_us(lambda model=model: model.value_and_gradient(x),
                                          calls=2000, rounds=7)
        out[f"query_us_p50_numpy_{name}"] = per_call_us(numpy_query, calls=500, rounds=7)
        for k in (key, f"{key}_fused"):
            out[f"{k}_vs_numpy"] = out[k] / out[f"query_us_p50_numpy_{name}"]
            out[f"{k}_vs_libsvm_predict"] = out[k] / svr_us
        out[f"query_terms_{name}"] = int(len(model.sv_coef_))
    return out
