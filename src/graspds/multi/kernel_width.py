"""Automatic kernel-width choice: the largest mean r_ROA subject to the CV error.

Beyond the thesis (which grid-searches by hand, Figs. 3.7 and 3.13): for each
candidate ``gamma`` the cross-validated e_m (:func:`graspds.multi.cross_validate`,
training demos only) and the mean r_ROA over classes of the model fitted on all
training demos are measured; among the candidates whose worst class has a mean test
error ``<= max_error_pct``, the one of largest mean r_ROA is chosen (ties: lower
error). When none qualifies, the lowest-error candidate is returned with
``feasible=False``.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..data import DemoSet
from ..errors import ParameterError
from .roa import region_of_attraction
from .velocity_error import cross_validate


@dataclass(frozen=True)
class KernelWidthChoice:
    """The chosen gamma and the table it was chosen from (one entry per candidate).

    ``cv`` holds each candidate's :class:`CrossValidation` and ``r_roa`` its (M,)
    r_ROA per class.
    """

    gamma: float
    feasible: bool
    gammas: np.ndarray
    cv: list
    r_roa: np.ndarray

    @property
    def cv_error_worst_class(self) -> np.ndarray:
        """Largest class mean test error per candidate (percent)."""
        return np.array([c.test_mean.max() for c in self.cv])

    @property
    def cv_error_mean(self) -> np.ndarray:
        return np.array([c.test_mean.mean() for c in self.cv])

    @property
    def r_roa_mean(self) -> np.ndarray:
        return self.r_roa.mean(axis=1)


def choose_kernel_width(model: Any, demosets: Sequence[DemoSet], gammas: Sequence[float], lo: Any, hi: Any,
                        max_error_pct: float = 1.0, n_folds: int = 5, train_folds: int = 2,
                        roa_options: dict | None = None, random_state: Any = None,
                        reference: str = "data") -> KernelWidthChoice:
    """Choose ``gamma`` for ``model`` (an unfitted multi-attractor DS) from candidates.

    ``lo``/``hi`` bound the box of the r_ROA meshes; ``roa_options`` go to
    :func:`graspds.multi.region_of_attraction`; ``reference`` is that of
    :func:`graspds.multi.cross_validate`. Cost: per candidate ``n_folds + 1`` fits
    plus M r_ROA scans.
    """
    gammas = np.asarray(list(gammas), dtype=float)
    if gammas.size == 0 or not np.all(gammas > 0):
        raise ParameterError("choose_kernel_width: give at least one positive gamma")
    cvs, roa = [], []
    for g in gammas:
        candidate = copy.deepcopy(model).set_params(gamma=float(g))
        cvs.append(cross_validate(candidate, demosets, n_folds, train_folds, random_state, reference))
        fitted = copy.deepcopy(candidate).fit(demosets)
        roa.append([region_of_attraction(fitted, m, lo, hi, **(roa_options or {})).r_roa
                    for m in range(fitted.n_classes_)])
    worst = np.array([c.test_mean.max() for c in cvs])
    roa = np.array(roa)
    mean_roa = roa.mean(axis=1)
    ok = worst <= max_error_pct
    if ok.any():
        idx = np.flatnonzero(ok)
        best = idx[np.lexsort((worst[idx], -mean_roa[idx]))[0]]
    else:
        best = int(np.argmin(worst))
    return KernelWidthChoice(float(gammas[best]), bool(ok.any()), gammas, cvs, roa)
