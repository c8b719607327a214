"""Application 3 of the gsvm bench: a two-basin energy function and classifier (Sec. 4.4.3, Fig. 4.5).

Constraints, as in the thesis' mapping to Eq. (4.6): for every trajectory point
``x_t`` with label ``y_t`` and velocity ``xdot_t``

* value inequality ``y_t h(x_t) >= 1`` (the basin classifier),
* gradient inequality ``(y_t xdot_t)^T grad h(x_t) >= 0``: ``|h|`` grows along the
  motion in each basin (``h`` rises toward the +1 attractor and falls toward the -1
  one; the text writes the constraint for one class, the combined function of
  Fig. 4.5 needs the sign flip in the other basin),
* gradient equality ``grad h(x*) = 0`` at both attractors (hard, ``epsilon = 0``).

Our choices: 3 synthetic spiral trajectories per basin
(:func:`~.gsvm_problems.two_basin_trajectories`), 25 points each, rbf width
``sigma = 0.8``, ``C = 100`` on the inequality sets, learned bias. Held-out
trajectories from the same generator measure how well the function generalises:
basin accuracy of ``sign h`` and the fraction of points where ``|h|`` increases along
the true velocity.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..svm import GradientEquality, GradientInequality, GradientSVM, ValueInequality
from .gsvm_problems import TwoBasinData, two_basin_trajectories

SIGMA = 0.8
C = 100.0


def energy_sets(data: TwoBasinData) -> list:
    """The three constraint sets listed in the module docstring."""
    return [
        ValueInequality(data.X, data.label, C=C),
        GradientInequality(data.X, data.label[:, None] * data.Xdot, C=C),
        GradientEquality(data.attractors, np.zeros_like(data.attractors), epsilon=0.0, C=None),
    ]


def energy_scores(model: GradientSVM, data: TwoBasinData) -> tuple[float, float]:
    """Basin accuracy of ``sign h`` and fraction with ``y xdot^T grad h > 0``."""
    h = model.decision_function(data.X)
    g = model.gradient(data.X)
    accuracy = float(np.mean(np.sign(h) == data.label))
    rising = float(np.mean(data.label * np.sum(g * data.Xdot, axis=1) > 0.0))
    return accuracy, rising


def run_energy(quick: bool, rng: np.random.Generator):
    """Fit Fig. 4.5's function; rows, summary and the plot inputs."""
    train = two_basin_trajectories(3, 25, rng)
    test = two_basin_trajectories(10, 25, rng)
    model = GradientSVM(kernel="rbf", gamma=1.0 / (2.0 * SIGMA**2), fit_bias=True,
                        solver="smo", tol=1e-5, max_iter=200_000).fit(energy_sets(train))
    train_acc, train_rise = energy_scores(model, train)
    test_acc, test_rise = energy_scores(model, test)
    grad_at_attractors = float(np.max(np.linalg.norm(model.gradient(train.attractors), axis=1)))
    n = 60 if quick else 160
    xs = np.linspace(-4.0, 4.0, n)
    ys = np.linspace(-2.8, 2.8, int(n * 0.7))
    xx, yy = np.meshgrid(xs, ys)
    flat = np.column_stack([xx.ravel(), yy.ravel()])
    h = model.decision_function(flat).reshape(xx.shape)
    g = model.gradient(flat)
    gx, gy = g[:, 0].reshape(xx.shape), g[:, 1].reshape(xx.shape)
    beta_points, beta_dirs = model.gradient_inequality_support_
    summary: dict[str, Any] = {
        "energy_train_accuracy": train_acc,
        "energy_train_rising_fraction": train_rise,
        "energy_test_accuracy": test_acc,
        "energy_test_rising_fraction": test_rise,
        "energy_grad_norm_at_attractors": grad_at_attractors,
        "energy_n_sv": f"{int(model.n_support_value_)},{int(model.n_support_gradient_)}",
    }
    rows = [{"app": "energy", "n_points": len(train.X), **summary,
             "n_iter": int(model.n_iter_)}]
    return rows, summary, (xx, yy, h, gx, gy, train, beta_points, beta_dirs)
