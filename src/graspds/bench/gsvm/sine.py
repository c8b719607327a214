"""Application 1 of the gsvm bench: 10 sin(x) with and without gradient constraints (Sec. 4.4.1).

Setup (what the thesis gives, and what we had to choose):

* Function and noise: Eq. (4.20), ``h = 10 sin(x) + w_v``, ``h' = 10 cos(x) + w_g``;
  the thesis calls ``eps_v, eps_g`` noise "variances" but quotes them as percentages
  of the amplitude, so we use them as standard deviations.
* Domain (not given): one period, ``x in [0, 2 pi]``; the test grid is 200 evenly
  spaced points over the same range and the errors are RMSEs against the noise-free
  function and slope.
* Few-data case: 5 points, noise 1.0 / 1.0, rbf kernel with ``sigma = 0.3``,
  ``C = 100``, tube ``epsilon = 1e-3`` on value and gradient (as in the thesis). The
  thesis does not give the input scale ``sigma`` refers to; on the raw domain a width
  of 0.3 cannot bridge 5 points spread over 2 pi (the fit collapses to the bias between
  points, value RMSE ~4 with or without gradients), so we read it on inputs scaled to
  the unit interval: ``sigma_x = 0.3 * 2 pi``, ``gamma = 1 / (2 sigma_x^2)``. Points are
  stratified (one per fifth of the domain, see :func:`~.problems.sine_sample`).
* Large-noise case: noise 10.0 / 5.0; "sufficient data" is not quantified, we use 100
  i.i.d. uniform points (40 in quick mode), the same kernel width, and, since the
  thesis gives no ``C`` or ``epsilon`` for it, the rules of Cherkassky & Ma (2004) per
  constraint set:
  ``epsilon = 3 s sqrt(ln n / n)`` with ``s`` the noise std, and
  ``C = max(|mean(t) + 3 std(t)|, |mean(t) - 3 std(t)|)`` with ``t`` the noisy targets.
* Both cases are averaged over repeated draws from one seeded generator (30 and 10
  draws; 4 and 2 in quick mode).
* Width sweep (Fig. 4.3c): the few-data errors for ``sigma_x`` from 0.3 (the thesis
  number read on the raw domain) to 3.0, same draws for every width.
* nu sweep (Table 4.1b): its lower bounds (2 and 18 for nu = 0.1, 0.9) imply
  ``M_z = M_x = 20`` points in 1-D; we draw 20 stratified points with the few-data noise
  and fit the nu-parameterised dual for ``nu_alpha, nu_beta in {0.1, 0.9}``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...svm import GradientEquality, GradientSVM, ValueEquality
from ...svm.parameter_rules import cherkassky_ma
from .problems import SINE_DOMAIN, SineSample, sine_sample, sine_truth

FEW_SIGMA = 0.3 * (SINE_DOMAIN[1] - SINE_DOMAIN[0])
FEW_C = 100.0
FEW_EPSILON = 1e-3
NU_GRID = ((0.1, 0.1), (0.1, 0.9), (0.9, 0.1), (0.9, 0.9))
SIGMA_SWEEP = (0.3, 0.6, 1.0, 1.5, FEW_SIGMA, 2.5, 3.0)


@dataclass(frozen=True)
class SineCase:
    """One experiment configuration of Sec. 4.4.1."""

    name: str
    n_points: int
    noise_value: float
    noise_slope: float
    stratified: bool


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


def fit_sine(sets: list, nu: Any = None, sigma: float = FEW_SIGMA) -> GradientSVM:
    """The rbf GradientSVM of Sec. 4.4.1 (width ``sigma`` in units of x) on ``sets``."""
    return GradientSVM(kernel="rbf", gamma=1.0 / (2.0 * sigma**2), fit_bias=True,
                       solver="smo", tol=1e-6, max_iter=200_000, nu=nu).fit(sets)


def sine_rmse(model: GradientSVM, grid: np.ndarray) -> tuple[float, float]:
    """Test RMSE of value and slope against the noise-free Eq. (4.20) on ``grid``."""
    X = grid[:, None]
    h, dh = sine_truth(grid)
    value = model.decision_function(X)
    slope = model.gradient(X)[:, 0]
    return float(np.sqrt(np.mean((value - h) ** 2))), float(np.sqrt(np.mean((slope - dh) ** 2)))


def run_case(case: SineCase, samples: list[SineSample], sigma: float = FEW_SIGMA):
    """Fit with and without gradients on each sample; rows, mean errors, first draw's fits."""
    grid = test_grid()
    rows, errors, example = [], {True: [], False: []}, None
    for draw, sample in enumerate(samples):
        params = case_params(case, sample)
        fits = {}
        for with_gradient in (True, False):
            model = fit_sine(sine_sets(sample, with_gradient, params), sigma=sigma)
            value_rmse, grad_rmse = sine_rmse(model, grid)
            errors[with_gradient].append((value_rmse, grad_rmse))
            fits[with_gradient] = model
            rows.append({"app": "sine", "case": case.name, "draw": draw, "sigma": sigma,
                         "gradients": with_gradient, "n_points": case.n_points,
                         "value_rmse": value_rmse, "grad_rmse": grad_rmse,
                         "n_iter": int(model.n_iter_), **params})
        if example is None:
            example = (sample, fits)
    means = {g: np.mean(errors[g], axis=0) for g in (True, False)}
    return rows, means, example


def draw_samples(case: SineCase, n_draws: int, rng: np.random.Generator) -> list[SineSample]:
    """``n_draws`` independent samples of a case."""
    return [sine_sample(case.n_points, case.noise_value, case.noise_slope, rng, case.stratified)
            for _ in range(n_draws)]


def run_nu_sweep(rng: np.random.Generator, n_points: int = 20) -> list[dict[str, Any]]:
    """Table 4.1b: support-vector counts against Proposition 2's lower bounds."""
    sample = sine_sample(n_points, 1.0, 1.0, rng, stratified=True)
    params = {"C_v": FEW_C, "eps_v": 0.0, "C_g": FEW_C, "eps_g": 0.0}
    rows = []
    for nu_a, nu_b in NU_GRID:
        model = fit_sine(sine_sets(sample, True, params), nu=(nu_a, nu_b))
        m_alpha, m_beta = model.n_support_value_, model.n_support_gradient_
        bound_a, bound_b = nu_a * n_points, nu_b * 1 * n_points
        rows.append({"app": "sine_nu", "nu_alpha": nu_a, "nu_beta": nu_b,
                     "bound_alpha": bound_a, "bound_beta": bound_b,
                     "n_sv_alpha": m_alpha, "n_sv_beta": m_beta,
                     "bounds_hold": bool(m_alpha >= bound_a - 1e-9 and m_beta >= bound_b - 1e-9)})
    return rows


def run_sine(quick: bool, rng: np.random.Generator):
    """Both cases and the nu sweep; returns ``(rows, summary, examples)`` for the plots."""
    few = SineCase("few", 5, 1.0, 1.0, stratified=True)
    large = SineCase("large_noise", 40 if quick else 100, 10.0, 5.0, stratified=False)
    few_samples = draw_samples(few, 4 if quick else 30, rng)
    rows_few, mean_few, ex_few = run_case(few, few_samples)
    rows_large, mean_large, ex_large = run_case(large, draw_samples(large, 2 if quick else 10, rng))
    nu_rows = run_nu_sweep(rng)
    sweep_rows = []
    for sigma in SIGMA_SWEEP:
        _, mean, _ = run_case(few, few_samples, sigma)
        sweep_rows.append({"app": "sine_sigma", "case": "few", "sigma": sigma,
                           "value_rmse_grad": mean[True][0], "grad_rmse_grad": mean[True][1],
                           "value_rmse_nograd": mean[False][0],
                           "grad_rmse_nograd": mean[False][1]})
    summary = {
        "sine_few_value_rmse_grad": mean_few[True][0],
        "sine_few_grad_rmse_grad": mean_few[True][1],
        "sine_few_value_rmse_nograd": mean_few[False][0],
        "sine_few_grad_rmse_nograd": mean_few[False][1],
        "sine_large_value_rmse_grad": mean_large[True][0],
        "sine_large_grad_rmse_grad": mean_large[True][1],
        "sine_large_value_rmse_nograd": mean_large[False][0],
        "sine_large_grad_rmse_nograd": mean_large[False][1],
        "sine_few_value_ratio_nograd_over_grad": mean_few[False][0] / mean_few[True][0],
        "sine_few_grad_ratio_nograd_over_grad": mean_few[False][1] / mean_few[True][1],
        "sine_few_sigma": FEW_SIGMA,
        "sine_few_draws": len(rows_few) // 2,
        "sine_large_draws": len(rows_large) // 2,
        "sine_large_n_points": large.n_points,
        "sine_nu_bounds_hold": all(r["bounds_hold"] for r in nu_rows),
    }
    for r in nu_rows:
        key = f"sine_nu_{r['nu_alpha']}_{r['nu_beta']}"
        summary[f"{key}_sv"] = f"{r['n_sv_alpha']},{r['n_sv_beta']}"
        summary[f"{key}_bound"] = f"{r['bound_alpha']:g},{r['bound_beta']:g}"
    return (rows_few + rows_large + nu_rows + sweep_rows, summary,
            {"few": ex_few, "large_noise": ex_large})
