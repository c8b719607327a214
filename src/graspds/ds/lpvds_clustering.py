"""The mixing functions ``gamma_k(x)`` of the LPV-DS: Gaussian mixtures over the position.

Two clusterings give the position mixture ``p(x) = sum_k pi_k N(x; mu_k, Sigma_k)``
whose posteriors ``gamma_k(x) = pi_k N(x; mu_k, Sigma_k) / p(x)`` mix the local linear
systems of :class:`graspds.ds.LPVDS` (Figueroa & Billard, CoRL 2018, Eq. (5)):

``"gmm"``
    EM on the positions alone (:class:`graspds.mixtures.GaussianMixture`).
``"directional"``
    EM on positions augmented with the motion direction, ``[x, w u(xdot)]`` with
    ``u(v) = v / sqrt(|v|^2 + delta^2)`` (a unit vector where the speed is well above
    ``delta``, shrinking to 0 where the demonstrator stops), then the position
    marginals of the components. This follows the idea of the physically-consistent
    GMM (PC-GMM, Figueroa & Billard 2018) and of the directionality-aware mixture
    (DAMM, Sun et al. 2024) without their Bayesian non-parametric samplers: two
    stretches of demonstration that pass close to each other while moving in
    different directions (the strokes of an ``N``, the turn of a ``J``) are about ``w
    sqrt(2)`` apart in the augmented space and end in different components, so each
    local system ``A_k`` fits one consistent flow instead of averaging opposite ones.
    The posteriors still depend on the position only (the field is a function of
    ``x``), so where such components overlap the field blends their systems.

Both run on normalised positions (attractor at the origin, unit RMS) and velocities
(unit RMS), so ``w`` and ``delta`` are relative to the data's spread and speed.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ParameterError
from ..mixtures import GaussianMixture

CLUSTERINGS = ("gmm", "directional")


def direction_features(V: np.ndarray, speed_floor: float) -> np.ndarray:
    """``u(v) = v / sqrt(|v|^2 + delta^2)`` per sample, shape ``(N, d)``; ``delta = speed_floor``."""
    return V / np.sqrt(np.einsum("ni,ni->n", V, V) + speed_floor ** 2)[:, None]


def position_mixture(X: np.ndarray, V: np.ndarray, clustering: str, n_components: int | str, *,
                     max_components: int, reg_covar: float, direction_weight: float, speed_floor: float,
                     random_state: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Weights ``(K,)``, position means ``(K, d)`` and covariances ``(K, d, d)``.

    Parameters
    ----------
    X, V : (N, d) ndarray
        Normalised positions and velocities.
    clustering : {"gmm", "directional"}
        See the module docstring.
    n_components : int or "bic"
        ``K``, or BIC over ``1..max_components`` (of the mixture that is fitted: over
        ``[x, w u]`` for ``"directional"``).
    max_components, reg_covar, random_state
        As for :class:`graspds.mixtures.GaussianMixture`.
    direction_weight, speed_floor : float
        ``w`` and ``delta`` of the directional features.
    """
    if clustering not in CLUSTERINGS:
        raise ParameterError(f"LPVDS: clustering must be one of {CLUSTERINGS}, got {clustering!r}")
    d = X.shape[1]
    data = X if clustering == "gmm" else np.hstack([X, direction_weight * direction_features(V, speed_floor)])
    gmm = GaussianMixture(n_components, max_components=max_components, reg_covar=reg_covar,
                          random_state=random_state).fit(data)
    covs = gmm.covariances_[:, :d, :d]
    return gmm.weights_, gmm.means_[:, :d].copy(), 0.5 * (covs + covs.transpose(0, 2, 1))
