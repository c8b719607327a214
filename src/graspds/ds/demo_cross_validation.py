"""Model selection on training demonstrations only: leave-one-demonstration-out.

Every benchmark rule of graspds (DESIGN.md, "Honest benchmarks") says hyper-parameters
are chosen on the training demonstrations, never on test demonstrations. With a handful
of demonstrations the natural split is by demonstration: fit on all but one, score on
the one left out, average over the folds. :func:`leave_one_demo_out_score` is that
score; :class:`LeaveOneDemoOutSearch` chooses among a grid of hyper-parameters with it
and refits the winner on all demonstrations (scikit-learn's ``GridSearchCV`` with a
``LeaveOneGroupOut`` split, for dynamical systems).

The held-out score of a fold is dimensionless and weighs the two things a DS must get
right equally:

``vRMSE(held-out velocities) / s_v + DTW(rollout, held-out demo) / (T s_x)``

with ``s_v`` the RMS speed and ``s_x`` the RMS distance to the attractor of the
fold's training demonstrations, ``T`` the held-out demonstration's sample count and
the DTW distance that of :func:`graspds.ds.reproduction.reproduction_error` (a
rollout from the held-out demonstration's start).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from sklearn.base import clone

from .. import metrics
from ..data import DemoSet
from ..errors import DemoError, ParameterError
from .base import DynamicalSystem
from .reproduction import reproduction_error


def held_out_score(model: DynamicalSystem, train: DemoSet, held_out: DemoSet) -> float:
    """Dimensionless score of a model fitted on ``train`` on the demonstrations ``held_out``
    (module docstring; lower is better)."""
    X, V = train.positions(), train.velocities()
    s_x = float(np.sqrt(np.mean((X - train.attractor) ** 2)))
    s_v = float(np.sqrt(np.mean(V ** 2)))
    vrmse = metrics.velocity_rmse(held_out.velocities(), model.velocity(held_out.positions()))
    per_sample = reproduction_error(model, held_out) / np.mean([d.n_samples for d in held_out])
    return vrmse / s_v + per_sample / s_x


def leave_one_demo_out_fold_scores(estimator: DynamicalSystem, demos: DemoSet) -> np.ndarray:
    """:func:`held_out_score` of each fold that leaves out one demonstration, shape
    ``(len(demos),)`` (fold ``i`` holds out demonstration ``i``).

    Parameters
    ----------
    estimator : DynamicalSystem
        Unfitted template; each fold fits a clone of it.
    demos : DemoSet
        At least two demonstrations.
    """
    if not isinstance(demos, DemoSet) or len(demos) < 2:
        raise DemoError("leave-one-demo-out needs a DemoSet of at least 2 demonstrations")
    scores = []
    for i in range(len(demos)):
        rest = [j for j in range(len(demos)) if j != i]
        train = demos[rest]
        model = clone(estimator).fit(train)
        scores.append(held_out_score(model, train, demos[[i]]))
    return np.array(scores)


def leave_one_demo_out_score(estimator: DynamicalSystem, demos: DemoSet) -> float:
    """Mean over the folds of :func:`leave_one_demo_out_fold_scores`."""
    return float(np.mean(leave_one_demo_out_fold_scores(estimator, demos)))


def parameter_grid(grid: Mapping[str, Sequence[Any]]) -> list[dict[str, Any]]:
    """Every combination of a ``{name: [values]}`` grid, in order (last name fastest)."""
    if not grid or any(len(list(v)) == 0 for v in grid.values()):
        raise ParameterError(f"parameter grid must name at least one parameter, each with values; got {grid!r}")
    names = list(grid)
    return [dict(zip(names, values)) for values in itertools.product(*(list(grid[n]) for n in names))]


class LeaveOneDemoOutSearch(DynamicalSystem):
    """Hyper-parameters chosen by leave-one-demo-out, then the winner fitted on all demos.

    Parameters
    ----------
    estimator : DynamicalSystem
        Unfitted template (its other hyper-parameters are kept).
    param_grid : dict of str -> sequence
        Candidate values; every combination is scored (:func:`parameter_grid`); ties go
        to the first candidate.

    Attributes
    ----------
    best_params_ : dict
    best_estimator_ : DynamicalSystem
        The template with ``best_params_``, fitted on all demonstrations; save this one
        with :func:`graspds.save`.
    cv_scores_ : (n_candidates,) ndarray
        Mean held-out score of each candidate, in grid order.
    fold_scores_ : (n_candidates, n_demos) ndarray
        Held-out score of each candidate on each fold (fold ``i`` holds out demo ``i``).
    candidates_ : list of dict
    attractor_ : (d,) ndarray
    """

    _fitted_attributes = ("best_params_", "best_estimator_", "cv_scores_", "fold_scores_", "candidates_",
                          "attractor_")

    def __init__(self, estimator: DynamicalSystem, param_grid: Mapping[str, Sequence[Any]]) -> None:
        self.estimator = estimator
        self.param_grid = param_grid

    def fit(self, demos: DemoSet, y: Any = None) -> LeaveOneDemoOutSearch:
        """Score every candidate on ``demos`` (a DemoSet), refit the best; returns ``self``."""
        if not isinstance(self.estimator, DynamicalSystem):
            raise ParameterError(f"LeaveOneDemoOutSearch: estimator must be a DynamicalSystem, "
                                 f"got {type(self.estimator).__name__}")
        candidates = parameter_grid(self.param_grid)
        unknown = set(candidates[0]) - set(self.estimator.get_params(deep=False))
        if unknown:
            raise ParameterError(f"LeaveOneDemoOutSearch: {type(self.estimator).__name__} has no parameters "
                                 f"{sorted(unknown)}")
        folds = np.array([leave_one_demo_out_fold_scores(clone(self.estimator).set_params(**c), demos)
                          for c in candidates])
        scores = folds.mean(axis=1)
        best = int(np.argmin(scores))
        self.candidates_ = candidates
        self.fold_scores_ = folds
        self.cv_scores_ = scores
        self.best_params_ = dict(candidates[best])
        self.best_estimator_ = clone(self.estimator).set_params(**self.best_params_).fit(demos)
        self.attractor_ = self.best_estimator_.attractor
        return self

    @property
    def n_components_(self) -> int | None:
        """``n_components_`` of the best estimator, when it has one."""
        return getattr(self.best_estimator_, "n_components_", None)

    def _velocity_batch(self, X: np.ndarray) -> np.ndarray:
        return self.best_estimator_._velocity_batch(X)

    def _velocity_one(self, x: np.ndarray) -> np.ndarray:
        return self.best_estimator_._velocity_one(x)

    def _velocity_many(self, X: np.ndarray) -> np.ndarray:
        return self.best_estimator_._velocity_many(X)

    def step(self, state: np.ndarray, dt: float) -> np.ndarray:
        """The best estimator's closed-loop step (no extra checks)."""
        return self.best_estimator_.step(state, dt)
