"""Application 3 of the gsvm bench: a two-basin energy function / classifier (Sec. 4.4.3).

Thesis Fig. 4.5.

Constraints, as in the thesis' mapping to Eq. (4.6): for every trajectory point
``x_t`` with label ``y_t`` and velocity ``xdot_t``

* value inequality ``y_t h(x_t) >= 1`` (the basin classifier),
* gradient inequality ``(y_t xdot_t)^T grad h(x_t) >= 0``: ``|h|`` grows along the
  motion in each basin (``h`` rises toward the +1 attractor and falls toward the -1
  one; the text writes the constraint for one class, the combined function of
  Fig. 4.5 needs the sign flip in the other basin),
* gradient equality ``grad h(x*) = 0`` at both attractors (hard, ``epsilon = 0``).

Our choices: 3 synthetic spiral trajectories per basin
(:func:`~.problems.two_basin_trajectories`), 25 points each, rbf width
``sigma = 0.8``, ``C = 100`` on the inequality sets, learned bias. Two variants:

* ``plain``: the constraints as written (``>= 0``). Its optimum is nearly flat,
  ``h ~ +-1`` over the data, with the slope constraint met only weakly;
* ``nu`` (the one plotted): the gradient-inequality set in its nu form (Eq. 4.19,
  ``nu = 0.2``), which maximises the margin ``eps`` in ``d^T grad h >= eps``, so
  ``|h|`` strictly grows along the motion and peaks at the attractors as in Fig. 4.5.

Held-out trajectories from the same generator measure how well the function
generalises: basin accuracy of ``sign h`` and the fraction of points where ``|h|``
increases along the true velocity.
"""

from __future__ import annotations

import numpy as np

from ...svm import GradientEquality, GradientInequality, GradientSVM, ValueInequality
from .problems import TwoBasinData, two_basin_trajectories

SIGMA = 0.8
C = 100.0
NU_GRADIENT = 0.2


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


def fit_energy(train: TwoBasinData, nu_gradient: float | None) -> GradientSVM:
    """Fit the two-basin function; ``nu_gradient`` selects the nu form of the slope set."""
    return GradientSVM(kernel="rbf", gamma=1.0 / (2.0 * SIGMA**2), fit_bias=True,
                       solver="smo", tol=1e-5, max_iter=1_000_000,
                       nu=None if nu_gradient is None else [None, nu_gradient, None]
                       ).fit(energy_sets(train))


def run_energy(quick: bool, rng: np.random.Generator):
    """Fit Fig. 4.5's function (both variants); rows, summary and the plot inputs."""
    train = two_basin_trajectories(3, 25, rng)
    test = two_basin_trajectories(10, 25, rng)
    rows: list[dict] = []
    summary: dict = {}
    for variant, nu_gradient in (("plain", None), ("nu", NU_GRADIENT)):
        model = fit_energy(train, nu_gradient)
        train_acc, train_rise = energy_scores(model, train)
        test_acc, test_rise = energy_scores(model, test)
        grad_at = float(np.max(np.linalg.norm(model.gradient(train.attractors), axis=1)))
        n_alpha, n_beta = model.n_support_value_, model.n_support_gradient_
        part = {
            f"energy_{variant}_train_accuracy": train_acc,
            f"energy_{variant}_train_rising_fraction": train_rise,
            f"energy_{variant}_test_accuracy": test_acc,
            f"energy_{variant}_test_rising_fraction": test_rise,
            f"energy_{variant}_grad_norm_at_attractors": grad_at,
            f"energy_{variant}_n_sv": f"{n_alpha},{n_beta}",
        }
        summary.update(part)
        rows.append({"app": "energy", "variant": variant, "n_points": len(train.X),
                     "nu_gradient": nu_gradient, "n_iter": int(model.n_iter_),
                     **{k.replace(f"energy_{variant}_", ""): v for k, v in part.items()}})
    n = 60 if quick else 160
    xx, yy = np.meshgrid(np.linspace(-4.0, 4.0, n), np.linspace(-2.8, 2.8, int(n * 0.7)))
    flat = np.column_stack([xx.ravel(), yy.ravel()])
    h = model.decision_function(flat).reshape(xx.shape)
    g = model.gradient(flat)
    gx, gy = g[:, 0].reshape(xx.shape), g[:, 1].reshape(xx.shape)
    beta_points, beta_dirs = model.gradient_inequality_support_
    return rows, summary, (xx, yy, h, gx, gy, train, beta_points, beta_dirs)
