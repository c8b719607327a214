"""In-run timing references of the multi bench (issue 17, "Timings everywhere").

A training time of the ASVM is read against libsvm (scikit-learn ``SVC``) fitting the
value-only part of the same problem: M one-vs-all RBF classifiers with the same
``gamma`` on the same points. The ASVM's classification constraints are hard
(``C = None``, thesis Eq. 3.6); libsvm has no hard margin, so it gets
:data:`HARD_MARGIN_C`, large enough that no training point is misclassified on
separable classes.
"""

from __future__ import annotations

import numpy as np

from ..timing import median_seconds

HARD_MARGIN_C = 1e6


def libsvm_one_vs_all_seconds(demosets: list, gamma: float, repeats: int = 5) -> float:
    """Median wall time (s) of fitting the M one-vs-all libsvm classifiers of ``demosets``
    (their positions, class m against the rest) at RBF ``gamma``."""
    from sklearn.svm import SVC

    X = np.concatenate([s.positions() for s in demosets])
    labels = np.concatenate([np.full(s.n_samples, m) for m, s in enumerate(demosets)])

    def fit_all() -> None:
        for m in range(len(demosets)):
            SVC(kernel="rbf", gamma=gamma, C=HARD_MARGIN_C).fit(X, np.where(labels == m, 1, -1))

    return median_seconds(fit_all, repeats=repeats)
