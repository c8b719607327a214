"""One modulation function h_m per class, one-vs-all (thesis Sec. 3.4, Eqs. 3.3-3.18).

The dual of Eq. (3.17) is the general Augmented-SVM of :mod:`graspds.svm` with three
constraint sets: hard classification ``y_i h_m(x_i) >= 1`` over all P points
(3.3; alpha unbounded), Lyapunov ``xhat_i^T grad h_m(x_i) >= 0`` on the normalised
velocities of the positive class (3.4; beta in [0, C]) and ``grad h_m(x*) = 0``
(3.5; gamma free). The bias b is then taken from the alpha support vectors, as the
thesis does after Eq. (3.18): the mean of ``y_i - (h_m(x_i) - b)`` over them.
"""

from __future__ import annotations

import numpy as np

from ..svm import GradientEquality, GradientInequality, GradientSVM, ValueInequality
from .classes import MotionClasses


def one_vs_all_sets(data: MotionClasses, m: int, C: float, gradient_constraints: bool = True) -> list:
    """Constraint sets of class m: (3.3) [+ (3.4) and (3.5) when ``gradient_constraints``].

    Without the gradient constraints this is the plain hard-margin SVM classifier of
    thesis Figs. 3.2-3.3.
    """
    sets = [ValueInequality(data.X, data.one_vs_all_labels(m), C=None)]
    if gradient_constraints:
        pos = data.labels == m
        sets.append(GradientInequality(data.X[pos], data.Xdot[pos], C=C))
        sets.append(GradientEquality(data.attractors[m][None, :], np.zeros((1, data.dim)), epsilon=0.0, C=None))
    return sets


def alpha_bias(svm: GradientSVM, data: MotionClasses, m: int) -> float:
    """b of h_m from its alpha support vectors: mean of ``y_i - (h_m(x_i) - b_svm)``.

    Falls back to the solver's bias when no alpha multiplier is non-zero (cannot
    happen with both labels present and hard margins, kept for the degenerate case).
    """
    idx = svm.support_[0]
    if idx.size == 0:
        return float(svm.bias_)
    y = data.one_vs_all_labels(m)[idx]
    f = np.atleast_1d(svm.decision_function(data.X[idx])) - svm.bias_
    return float(np.mean(y - f))
