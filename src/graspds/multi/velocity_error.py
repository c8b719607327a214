"""Percentage velocity error e_m and its cross-validation (thesis Sec. 3.5.2, Fig. 3.7).

``e_m = < |xdot_i - f~(x_i)| / |xdot_i| * 100 >_{i: l_i = m}``: the demonstrated
velocities against the modulated field at the same points, per class. Points with
``|xdot_i| < graspds.svm.MIN_DIRECTION_NORM`` (at rest) have no relative error and
are left out of the mean. With ``reference="base"`` the modulated field is compared
with the class's own base DS at the same points instead (the error *introduced by the
modulation*, the thesis' reading of Sec. 3.5.2 when the base DS reproduce the data).
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..data import DemoSet
from ..errors import ParameterError
from ..svm import MIN_DIRECTION_NORM
from .classes import motion_classes


REFERENCES = ("data", "base")


def velocity_error_pct(model: Any, demosets: Sequence[DemoSet], reference: str = "data") -> np.ndarray:
    """e_m of a fitted multi-attractor DS on the classes' demos, shape (M,) (percent).

    ``reference``: ``"data"`` (demonstrated velocities) or ``"base"`` (class m's base DS).
    """
    if reference not in REFERENCES:
        raise ParameterError(f"velocity_error_pct: reference must be one of {REFERENCES}, got {reference!r}")
    out = []
    for m, s in enumerate(demosets):
        X = s.positions()
        V = s.velocities() if reference == "data" else model.base_ds_[m].velocity(X)
        n = np.linalg.norm(V, axis=1)
        keep = n >= MIN_DIRECTION_NORM
        err = np.linalg.norm(model.velocity(X[keep]) - V[keep], axis=1) / n[keep]
        out.append(100.0 * float(err.mean()))
    return np.array(out)


def fold_splits(n_demos: int, n_folds: int, train_folds: int, rng: np.random.Generator) -> list:
    """(train, test) demo indices of each fold: the demos are shuffled into ``n_folds``
    groups; fold j trains on groups j .. j + train_folds - 1 (cyclic) and tests on the rest."""
    groups = np.array_split(rng.permutation(n_demos), n_folds)
    splits = []
    for j in range(n_folds):
        train = [groups[(j + k) % n_folds] for k in range(train_folds)]
        test = [groups[(j + k) % n_folds] for k in range(train_folds, n_folds)]
        splits.append((np.sort(np.concatenate(train)), np.sort(np.concatenate(test))))
    return splits


@dataclass(frozen=True)
class CrossValidation:
    """e_m per fold and class: ``test`` and ``train`` are (n_folds, M) arrays (percent)."""

    test: np.ndarray
    train: np.ndarray

    @property
    def test_mean(self) -> np.ndarray:
        """Mean over folds, (M,)."""
        return self.test.mean(axis=0)

    @property
    def test_std(self) -> np.ndarray:
        return self.test.std(axis=0)


def cross_validate(model: Any, demosets: Sequence[DemoSet], n_folds: int = 5, train_folds: int = 2,
                   random_state: Any = None, reference: str = "data") -> CrossValidation:
    """k-fold cross-validation of e_m over demos (thesis: 5 folds, 2:3 train:test).

    Each class's demos are split by :func:`fold_splits`; a copy of ``model`` (an
    unfitted estimator with its hyper-parameters) is fitted per fold on the training
    demos of every class and e_m is measured on the held-out demos.

    Raises
    ------
    ParameterError
        ``train_folds`` not in ``1 .. n_folds - 1`` or a class with fewer demos than folds.
    """
    motion_classes(demosets)
    if not (isinstance(n_folds, int) and n_folds >= 2 and isinstance(train_folds, int)
            and 1 <= train_folds < n_folds):
        raise ParameterError(f"cross_validate: need n_folds >= 2 and 1 <= train_folds < n_folds, "
                             f"got {n_folds} and {train_folds}")
    for m, s in enumerate(demosets):
        if len(s) < n_folds:
            raise ParameterError(f"cross_validate: class {m} has {len(s)} demos, fewer than n_folds = {n_folds}")
    rng = np.random.default_rng(random_state)
    splits = [fold_splits(len(s), n_folds, train_folds, rng) for s in demosets]
    test, train = [], []
    for j in range(n_folds):
        tr = [s[splits[m][j][0]] for m, s in enumerate(demosets)]
        te = [s[splits[m][j][1]] for m, s in enumerate(demosets)]
        fitted = copy.deepcopy(model).fit(tr)
        test.append(velocity_error_pct(fitted, te, reference))
        train.append(velocity_error_pct(fitted, tr, reference))
    return CrossValidation(np.array(test), np.array(train))
