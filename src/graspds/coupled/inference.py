"""The CDS inference model ``P(Psi(xi_x), xi_s)`` of a slave ``xi_s`` (fingers or
orientation), fitted under ``E[xi_s | Psi = 0] = 0`` (thesis Eq. (2.8)).

EM runs on normalised data: ``u / s_u`` and ``y / s_y`` with ``s_u``, ``s_y`` the
root-mean-square of each block (no centring, so ``u = 0`` and ``y = 0`` keep their
meaning and the constraint survives the change of units). The mixture is stored in
data units, so :class:`graspds.mixtures.GMR` on its ``weights_``, ``means_`` and
``covariances_`` gives ``E[y | u]`` directly; its ``lower_bound_`` stays the mean
log-likelihood of the normalised samples.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import DemoError
from ..mixtures import GMR, AnchoredGaussianMixture


def fit_inference(u: np.ndarray, Y: np.ndarray, n_components: int | None, max_components: int,
                  reg_covar: float, random_state: Any, what: str) -> AnchoredGaussianMixture:
    """Fit the anchored mixture over ``[u, y]``.

    Parameters
    ----------
    u : (N,) ndarray
        Coupling values ``Psi(xi_x)`` of the training samples.
    Y : (N, q) ndarray
        Slave states (0 at the grasp).
    n_components : int or None
        ``K``; None chooses it by BIC over ``1..max_components``.
    max_components : int
        Largest ``K`` tried by BIC.
    reg_covar : float
        Covariance regularisation (normalised units).
    random_state : int, Generator or None
        Seed of the EM initialisation.
    what : str
        Name of the slave in error messages (``"fingers"``, ``"orientation"``).

    Returns
    -------
    AnchoredGaussianMixture
        In data units, ``n_inputs = 1``.

    Raises
    ------
    DemoError
        The coupling values or the slave states are all zero (nothing to learn).
    """
    s_u = float(np.sqrt(np.mean(u ** 2)))
    s_y = float(np.sqrt(np.mean(Y ** 2)))
    if s_u == 0.0 or s_y == 0.0:
        which = "coupling values Psi(x) are all 0" if s_u == 0.0 else f"{what} never leave the grasp state"
        raise DemoError(f"CDS.fit: the {which}; the {what} inference model has nothing to learn")
    K = "bic" if n_components is None else n_components
    mixture = AnchoredGaussianMixture(K, n_inputs=1, max_components=max_components, reg_covar=reg_covar,
                                      tol=1e-4, max_iter=300, random_state=random_state)
    mixture.fit(np.column_stack([u / s_u, Y / s_y]))
    scale = np.concatenate([[s_u], np.full(Y.shape[1], s_y)])
    mixture.means_ = mixture.means_ * scale
    mixture.covariances_ = mixture.covariances_ * np.outer(scale, scale)
    mixture._on_loaded()
    return mixture


def conditional(mixture: AnchoredGaussianMixture) -> GMR:
    """``E[y | u]`` of a fitted inference mixture as a :class:`GMR`."""
    D = mixture.means_.shape[1]
    return GMR(mixture.weights_, mixture.means_, mixture.covariances_, [0], np.arange(1, D))
