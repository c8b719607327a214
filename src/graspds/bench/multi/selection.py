"""Kernel width per problem (training data only) and the rows/figures it yields."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...multi import choose_kernel_width


def sigma_of(gamma: float | np.ndarray) -> float | np.ndarray:
    """Thesis RBF width sigma of ``gamma = 1 / (2 sigma^2)``."""
    return np.sqrt(0.5 / np.asarray(gamma, dtype=float))


def choose(problem: str, template: Any, sets: list, gammas: list[float], lo: np.ndarray, hi: np.ndarray,
           roa: dict, rng: np.random.Generator, reference: str, max_error_pct: float,
           n_folds: int = 5, train_folds: int = 2) -> tuple[Any, list[dict[str, Any]]]:
    """Run :func:`graspds.multi.choose_kernel_width`; return it and one row per candidate."""
    choice = choose_kernel_width(template, sets, gammas, lo, hi, max_error_pct=max_error_pct, n_folds=n_folds,
                                 train_folds=train_folds, roa_options=roa,
                                 random_state=int(rng.integers(2**31)), reference=reference)
    rows = []
    for g, cv, r in zip(choice.gammas, choice.cv, choice.r_roa):
        rows.append({"experiment": problem, "kind": "kernel_width", "gamma": float(g), "sigma": float(sigma_of(g)),
                     "cv_error_pct_mean": float(cv.test_mean.mean()), "cv_error_pct_worst": float(cv.test_mean.max()),
                     "cv_train_error_pct_mean": float(cv.train.mean()), "r_roa_mean": float(np.mean(r)),
                     "chosen": bool(g == choice.gamma), "error_reference": reference})
    return choice, rows
