"""Application 1 of the gsvm bench: 10 sin(x) with and without gradient constraints (Sec. 4.4.1).

Table 4.1a is run under **both readings** of the thesis' kernel width ``sigma = 0.3``
(:data:`READINGS`), on the same draws, side by side:

* ``rbf_d``: 0.3 is the parameter ``d`` of App. A.3.1, ``k = exp(-d |x - z|^2)``, on the
  raw inputs: ``gamma = 0.3`` (a width ``sigma_x = 1 / sqrt(0.6) ~ 1.29`` in units of x);
* ``scaled``: 0.3 is a Gaussian width on inputs scaled to the unit interval:
  ``sigma_x = 0.3 * 2 pi ~ 1.88``, ``gamma = 1 / (2 sigma_x^2) ~ 0.141``. (Read as a
  Gaussian width on the raw domain, ``sigma_x = 0.3`` cannot bridge 5 points spread over
  2 pi: value RMSE ~4 with or without gradients; the width sweep below includes it.)

Setup (what the thesis gives, and what we had to choose):

* Function and noise: Eq. (4.20), ``h = 10 sin(x) + w_v``, ``h' = 10 cos(x) + w_g``;
  the thesis calls ``eps_v, eps_g`` noise "variances" but quotes them as percentages
  of the amplitude, so we use them as standard deviations.
* Domain (not given): one period, ``x in [0, 2 pi]``; the test grid is 200 evenly
  spaced points over the same range and the errors are RMSEs against the noise-free
  function and slope.
* Few-data case: 5 points drawn i.i.d. uniform on the domain (as the thesis did),
  noise 1.0 / 1.0, rbf kernel, ``C = 100``, tube ``epsilon = 1e-3`` on value and
  gradient (as in the thesis). Ablation: the same case with stratified points (one
  uniform point per fifth of the domain, :func:`~.problems.sine_sample`), the
  placement an earlier version of this bench reported, which removes the gaps where
  gradients help most.
* Large-noise case: noise 10.0 / 5.0; "sufficient data" is not quantified, we use 100
  i.i.d. uniform points (40 in quick mode) and, since the thesis gives no ``C`` or
  ``epsilon`` for it, the rules of Cherkassky & Ma (2004) per constraint set
  (:func:`graspds.svm.parameter_rules.cherkassky_ma`).
* Draws: 30 independent samples per case and placement (4 in quick mode), the same
  samples under both readings; each cell reports mean, standard deviation and median.
* Width sweep (Fig. 4.3c): the few-data (random placement) errors for ``sigma_x`` from
  0.3 (the thesis number read as a Gaussian width on the raw domain) to 3.0, same draws
  for every width; both readings are points of the sweep.
* nu sweep (Table 4.1b): its lower bounds (2 and 18 for nu = 0.1, 0.9) imply
  ``M_z = M_x = 20`` points in 1-D; we draw 20 i.i.d. uniform points with the few-data
  noise and fit the nu-parameterised dual for ``nu_alpha, nu_beta in {0.1, 0.9}``
  under both readings.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...svm import GradientEquality, GradientSVM, ValueEquality
from ...svm.parameter_rules import cherkassky_ma
from .problems import SINE_DOMAIN, SineSample, sine_sample, sine_truth

THESIS_SIGMA = 0.3
READINGS = {
    "rbf_d": THESIS_SIGMA,
    "scaled": 1.0 / (2.0 * (THESIS_SIGMA * (SINE_DOMAIN[1] - SINE_DOMAIN[0])) ** 2),
}
"""Kernel ``gamma`` of each reading of the thesis' sigma = 0.3 (module docstring)."""
FEW_C = 100.0
FEW_EPSILON = 1e-3
NU_GRID = ((0.1, 0.1), (0.1, 0.9), (0.9, 0.1), (0.9, 0.9))
SIGMA_SWEEP = (0.3, 0.6, 1.0, float(np.sqrt(0.5 / READINGS["rbf_d"])), 1.5,
               THESIS_SIGMA * (SINE_DOMAIN[1] - SINE_DOMAIN[0]), 2.5, 3.0)
"""Widths ``sigma_x`` (units of x) of the sweep; ``gamma = 1 / (2 sigma_x^2)``."""
THESIS_TABLE_41A = {("few", True): (0.72, 0.73), ("few", False): (4.31, 4.58),
                    ("large_noise", True): (0.54, 0.64), ("large_noise", False): (3.62, 6.14)}
"""Thesis Table 4.1a: (value, gradient) test errors, with / without gradients."""


@dataclass(frozen=True)
class SineCase:
    """One experiment configuration of Sec. 4.4.1 (``placement``: "random" or "stratified")."""

    name: str
    n_points: int
    noise_value: float
    noise_slope: float
    placement: str


def test_grid(n: int = 200) -> np.ndarray:
    """Evenly spaced test inputs over :data:`SINE_DOMAIN`, shape (n,)."""
    return np.linspace(*SINE_DOMAIN, n)


def sine_sets(sample: SineSample, with_gradient: bool, params: dict[str, float]) -> list:
    """Constraint sets for one sample: the value tube, plus the slope tube if asked."""
    X = sample.x[:, None]
    sets = [ValueEquality(X, sample.y, epsilon=params["eps_v"], C=params["C_v"])]
    if with_gradient:
        sets.append(GradientEquality(X, sample.d[:, None], epsilon=params["eps_g"],
                                     C=params["C_g"]))
    return sets


def case_params(case: SineCase, sample: SineSample) -> dict[str, float]:
    """Hyper-parameters of a case (thesis values for few-data, Cherkassky-Ma otherwise)."""
    if case.name == "few":
        return {"C_v": FEW_C, "eps_v": FEW_EPSILON, "C_g": FEW_C, "eps_g": FEW_EPSILON}
    C_v, eps_v = cherkassky_ma(sample.y, case.noise_value)
    C_g, eps_g = cherkassky_ma(sample.d, case.noise_slope)
    return {"C_v": C_v, "eps_v": eps_v, "C_g": C_g, "eps_g": eps_g}


def fit_sine(sets: list, gamma: float, nu: Any = None) -> GradientSVM:
    """The rbf GradientSVM of Sec. 4.4.1, ``k = exp(-gamma |x - z|^2)``, on ``sets``."""
    return GradientSVM(kernel="rbf", gamma=gamma, fit_bias=True, solver="smo", tol=1e-6,
                       max_iter=200_000, nu=nu).fit(sets)


def sine_rmse(model: GradientSVM, grid: np.ndarray) -> tuple[float, float]:
    """Test RMSE of value and slope against the noise-free Eq. (4.20) on ``grid``."""
    X = grid[:, None]
    h, dh = sine_truth(grid)
    value = model.decision_function(X)
    slope = model.gradient(X)[:, 0]
    return float(np.sqrt(np.mean((value - h) ** 2))), float(np.sqrt(np.mean((slope - dh) ** 2)))


def run_case(case: SineCase, samples: list[SineSample], gamma: float, reading: str):
    """Fit with and without gradients on each sample.

    Returns
    -------
    rows : list of dict
        One per draw and fit.
    errors : dict
        ``errors[with_gradient]``: array (n_draws, 2) of (value, slope) RMSEs.
    example : (SineSample, {True: model, False: model})
        The first draw's fits (for the figure).
    """
    grid = test_grid()
    rows, errors, example = [], {True: [], False: []}, None
    for draw, sample in enumerate(samples):
        params = case_params(case, sample)
        fits = {}
        for with_gradient in (True, False):
            model = fit_sine(sine_sets(sample, with_gradient, params), gamma)
            value_rmse, grad_rmse = sine_rmse(model, grid)
            errors[with_gradient].append((value_rmse, grad_rmse))
            fits[with_gradient] = model
            rows.append({"app": "sine", "case": case.name, "placement": case.placement,
                         "reading": reading, "gamma": gamma, "draw": draw,
                         "gradients": with_gradient, "n_points": case.n_points,
                         "value_rmse": value_rmse, "grad_rmse": grad_rmse,
                         "n_iter": int(model.n_iter_), **params})
        if example is None:
            example = (sample, fits)
    return rows, {g: np.array(e) for g, e in errors.items()}, example


def draw_samples(case: SineCase, n_draws: int, rng: np.random.Generator) -> list[SineSample]:
    """``n_draws`` independent samples of a case."""
    return [sine_sample(case.n_points, case.noise_value, case.noise_slope, rng,
                        stratified=case.placement == "stratified")
            for _ in range(n_draws)]


def run_nu_sweep(rng: np.random.Generator, n_points: int = 20) -> list[dict[str, Any]]:
    """Table 4.1b under both readings: support-vector counts against Proposition 2's bounds."""
    sample = sine_sample(n_points, 1.0, 1.0, rng, stratified=False)
    params = {"C_v": FEW_C, "eps_v": 0.0, "C_g": FEW_C, "eps_g": 0.0}
    rows = []
    for reading, gamma in READINGS.items():
        for nu_a, nu_b in NU_GRID:
            model = fit_sine(sine_sets(sample, True, params), gamma, nu=(nu_a, nu_b))
            m_alpha, m_beta = model.n_support_value_, model.n_support_gradient_
            bound_a, bound_b = nu_a * n_points, nu_b * 1 * n_points
            rows.append({"app": "sine_nu", "reading": reading, "nu_alpha": nu_a, "nu_beta": nu_b,
                         "bound_alpha": bound_a, "bound_beta": bound_b,
                         "n_sv_alpha": m_alpha, "n_sv_beta": m_beta,
                         "bounds_hold": bool(m_alpha >= bound_a - 1e-9
                                             and m_beta >= bound_b - 1e-9)})
    return rows


def cell_summary(key: str, errors: dict[bool, np.ndarray]) -> dict[str, float]:
    """Mean, std and median of one Table 4.1a cell pair (with / without gradients).

    Keys ``{key}_{with|without}_{value|slope}_rmse_{mean|std|median}``, the ratios
    ``{key}_{value|slope}_ratio_without_over_with`` of the means, and
    ``{key}_{value|slope}_with_better_frac``: fraction of draws where the fit with
    gradients has the lower error (paired on the same draw).
    """
    out: dict[str, float] = {}
    for with_gradient, tag in ((True, "with"), (False, "without")):
        e = errors[with_gradient]
        for j, q in enumerate(("value", "slope")):
            out[f"{key}_{tag}_{q}_rmse_mean"] = float(np.mean(e[:, j]))
            out[f"{key}_{tag}_{q}_rmse_std"] = float(np.std(e[:, j], ddof=1)) if len(e) > 1 else 0.0
            out[f"{key}_{tag}_{q}_rmse_median"] = float(np.median(e[:, j]))
    for j, q in enumerate(("value", "slope")):
        out[f"{key}_{q}_ratio_without_over_with"] = (
            out[f"{key}_without_{q}_rmse_mean"] / out[f"{key}_with_{q}_rmse_mean"])
        out[f"{key}_{q}_with_better_frac"] = float(np.mean(errors[True][:, j] < errors[False][:, j]))
    return out


def table_text(summary: dict[str, Any], cells: list[tuple[str, str]]) -> str:
    """Table 4.1a under both readings as one text block (mean +- std over the draws)."""
    lines = [f"{'cell':<34}" + "".join(f"{r:>30}" for r in READINGS) + f"{'thesis':>14}"]
    for case, placement in cells:
        for with_gradient, tag in ((True, "with"), (False, "without")):
            label = f"{case}/{placement} {tag} grad."
            vals = []
            for reading in READINGS:
                k = f"t41_{reading}_{case}_{placement}_{tag}"
                vals.append(f"{summary[k + '_value_rmse_mean']:.2f}+-{summary[k + '_value_rmse_std']:.2f}, "
                            f"{summary[k + '_slope_rmse_mean']:.2f}+-{summary[k + '_slope_rmse_std']:.2f}")
            thesis = THESIS_TABLE_41A[(case, with_gradient)]
            lines.append(f"{label:<34}" + "".join(f"{v:>30}" for v in vals)
                         + f"{thesis[0]:>8.2f},{thesis[1]:.2f}")
    return "\n".join(lines)


def run_sine(quick: bool, rng: np.random.Generator):
    """Table 4.1a (both readings, random and stratified), the width and nu sweeps.

    Returns ``(rows, summary, plot_data)``: ``plot_data["examples"][(reading, case)]``
    is the first draw and its two fits, ``plot_data["errors"][(reading, case,
    placement)]`` the per-draw errors.
    """
    n_draws = 4 if quick else 30
    cases = [SineCase("few", 5, 1.0, 1.0, "random"), SineCase("few", 5, 1.0, 1.0, "stratified"),
             SineCase("large_noise", 40 if quick else 100, 10.0, 5.0, "random")]
    samples = {(c.name, c.placement): draw_samples(c, n_draws, rng) for c in cases}
    rows: list[dict[str, Any]] = []
    summary: dict[str, Any] = {"sine_draws": n_draws, "sine_large_n_points": cases[2].n_points}
    examples, errors_all = {}, {}
    for reading, gamma in READINGS.items():
        summary[f"sine_gamma_{reading}"] = gamma
        for case in cases:
            case_rows, errors, example = run_case(case, samples[(case.name, case.placement)],
                                                  gamma, reading)
            rows.extend(case_rows)
            summary.update(cell_summary(f"t41_{reading}_{case.name}_{case.placement}", errors))
            errors_all[(reading, case.name, case.placement)] = errors
            if case.placement == "random":
                examples[(reading, case.name)] = example
    summary["t41_table"] = table_text(summary, [(c.name, c.placement) for c in cases])

    nu_rows = run_nu_sweep(rng)
    summary["sine_nu_bounds_hold"] = all(r["bounds_hold"] for r in nu_rows)
    for r in nu_rows:
        key = f"sine_nu_{r['reading']}_{r['nu_alpha']}_{r['nu_beta']}"
        summary[f"{key}_sv"] = f"{r['n_sv_alpha']},{r['n_sv_beta']}"
        summary[f"{key}_bound"] = f"{r['bound_alpha']:g},{r['bound_beta']:g}"

    sweep_rows = []
    for sigma in SIGMA_SWEEP:
        _, errors, _ = run_case(cases[0], samples[("few", "random")], 0.5 / sigma**2, "sweep")
        sweep_rows.append({"app": "sine_sigma", "case": "few", "placement": "random",
                           "sigma": sigma, "gamma": 0.5 / sigma**2,
                           "value_rmse_grad": float(errors[True][:, 0].mean()),
                           "grad_rmse_grad": float(errors[True][:, 1].mean()),
                           "value_rmse_nograd": float(errors[False][:, 0].mean()),
                           "grad_rmse_nograd": float(errors[False][:, 1].mean())})
    return (rows + nu_rows + sweep_rows, summary,
            {"examples": examples, "errors": errors_all})
