"""LPV-DS: a linear parameter-varying dynamical system (Figueroa & Billard, CoRL 2018)."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from ..errors import ConvergenceWarning
from ..io import register_model
from ..mixtures._gmr_kernels import pack_components
from ..mixtures.gaussian import inverse_cholesky, log_gaussians, log_sum_exp
from ..fitted_state import Array, Int
from ..params import POSITIVE_INT, POSITIVE_REAL, RANDOM_STATE, Options
from .gmrds import DataScaling, check_mixture_state, check_n_components, training_data
from .lpvds_clustering import CLUSTERINGS, position_mixture
from .lpvds_optimisation import lyapunov_matrix_from_data, lyapunov_rates, stable_linear_systems
from .mixture_field import LinearMixtureField

LYAPUNOV_FUNCTIONS = ("qlf", "pqlf")


def mixing_weights(X: np.ndarray, log_priors: np.ndarray, means: np.ndarray, inv_chol: np.ndarray) -> np.ndarray:
    """``gamma_k(x_n)`` (Eq. (5)): Gaussian posteriors over the position, shape ``(n, K)``."""
    lj = log_priors[None, :] + log_gaussians(X, means, inv_chol)
    return np.exp(lj - log_sum_exp(lj)[:, None])


@register_model
class LPVDS(LinearMixtureField):
    """Globally asymptotically stable LPV-DS ``f(x) = sum_k gamma_k(x) (A_k x + b_k)``.

    Figueroa & Billard (CoRL 2018), Eqs. (5)-(13): ``gamma_k`` are the posteriors of a
    Gaussian mixture over the position (:mod:`graspds.ds.lpvds_clustering`); ``A_k``
    and ``b_k = -A_k x*`` minimise the velocity error on the demonstrations under the
    Lyapunov constraints of :mod:`graspds.ds.lpvds_optimisation`, solved as
    semidefinite programs with cvxpy and Clarabel:

    - ``lyapunov="qlf"``: ``A_k + A_k^T <= -2 eps I``, ``V(x) = |x - x*|^2``;
    - ``lyapunov="pqlf"``: ``P`` learned first from the demonstrations, then
      ``A_k^T P + P A_k <= -2 eps I``, ``V(x) = (x - x*)^T P (x - x*)``.

    Unlike SEDS, the mixing is fitted once (on positions, or positions and motion
    directions) and is not moved by the optimisation, so each fit is two small convex
    programs and no local optimum is involved.

    Data are normalised as for SEDS (:class:`graspds.ds.gmrds.DataScaling`: positions
    minus ``x*`` over their RMS, velocities over theirs); a scalar scale per block
    keeps the constraints (``A = (s_v / s_x) A~``, ``P`` unchanged), so the stored
    model in data units satisfies them too.

    Parameters
    ----------
    n_components : int or None
        Number of local systems ``K``; None chooses it by BIC of the clustering's
        mixture over ``1..max_components``.
    clustering : {"gmm", "directional"}
        Mixing from EM on positions, or the direction-aware clustering (see
        :mod:`graspds.ds.lpvds_clustering`).
    lyapunov : {"qlf", "pqlf"}
        Lyapunov function of the stability constraints.
    max_components : int
        Largest ``K`` tried by BIC.
    reg_covar : float
        Added to the covariance diagonals in EM (normalised units).
    stability_margin : float
        ``eps`` of the constraints (normalised units, 1/s per ``s_x / s_v`` s).
    direction_weight, speed_floor : float
        ``w`` and ``delta`` of the directional features (normalised units).
    random_state : int, Generator or None
        Seed of the EM initialisation.

    Attributes
    ----------
    priors_ : (K,) ndarray
    means_ : (K, d) ndarray
        Position means (data units).
    covariances_ : (K, d, d) ndarray
        Position covariances (data units).
    A_ : (K, d, d) ndarray
    b_ : (K, d) ndarray
        ``-A_k x*``.
    P_ : (d, d) ndarray
        Lyapunov matrix (identity for the QLF).
    attractor_ : (d,) ndarray
    n_components_ : int

    Notes
    -----
    The per-state query is the compiled kernel of :mod:`graspds.mixtures._gmr_kernels`
    (``O(K d^2)``); the NumPy reference is :meth:`_velocity_batch`.
    """

    _fitted_attributes = ("priors_", "means_", "covariances_", "A_", "b_", "P_", "attractor_", "n_components_")
    _parameter_constraints = {
        "n_components": [None, *POSITIVE_INT],
        "clustering": [Options(*CLUSTERINGS)],
        "lyapunov": [Options(*LYAPUNOV_FUNCTIONS)],
        "max_components": POSITIVE_INT,
        "reg_covar": POSITIVE_REAL,
        "stability_margin": POSITIVE_REAL,
        "direction_weight": POSITIVE_REAL,
        "speed_floor": POSITIVE_REAL,
        "random_state": RANDOM_STATE,
    }
    _state_spec = {
        "priors_": Array(("K",)),
        "means_": Array(("K", "d")),
        "covariances_": Array(("K", "d", "d")),
        "A_": Array(("K", "d", "d")),
        "b_": Array(("K", "d")),
        "P_": Array(("d", "d")),
        "attractor_": Array(("d",)),
        "n_components_": Int(dim="K", minimum=1),
    }

    def __init__(self, n_components: int | None = None, *, clustering: str = "directional", lyapunov: str = "pqlf",
                 max_components: int = 10, reg_covar: float = 1e-4, stability_margin: float = 1e-2,
                 direction_weight: float = 1.0, speed_floor: float = 0.1, random_state: Any = None) -> None:
        self.n_components = n_components
        self.clustering = clustering
        self.lyapunov = lyapunov
        self.max_components = max_components
        self.reg_covar = reg_covar
        self.stability_margin = stability_margin
        self.direction_weight = direction_weight
        self.speed_floor = speed_floor
        self.random_state = random_state

    @classmethod
    def _check_state_relations(cls, params: dict[str, Any], state: dict[str, Any], dims: dict[str, int]) -> None:
        check_mixture_state(params, state, dims)

    def fit(self, demos: Any, Xdot: Any = None) -> LPVDS:
        """Fit on a :class:`graspds.data.DemoSet`, or on ``X (N, d)``, ``Xdot (N, d)``
        with the attractor at the origin; returns ``self``.

        Raises
        ------
        DemoError
            Malformed data (shapes, NaN/inf, no motion, fewer samples than ``K``).
        ParameterError
            A bad hyper-parameter, or a convex program the solver could not solve.
        """
        self._validate_params()
        X, V, attractor = training_data("LPVDS", demos, Xdot)
        check_n_components("LPVDS", self.n_components, X.shape[0])
        scaling = DataScaling("LPVDS", X, V, attractor)
        d = X.shape[1]
        data = scaling.joint(X, V)
        Xn, Vn = data[:, :d], data[:, d:]
        with threadpool_limits(limits=1, user_api="blas"):
            weights, means, covs = position_mixture(
                Xn, Vn, self.clustering, "bic" if self.n_components is None else int(self.n_components),
                max_components=self.max_components, reg_covar=self.reg_covar,
                direction_weight=float(self.direction_weight), speed_floor=float(self.speed_floor),
                random_state=self.random_state)
            gamma = mixing_weights(Xn, np.log(weights), means, inverse_cholesky(covs))
            P = lyapunov_matrix_from_data(Xn, Vn) if self.lyapunov == "pqlf" else np.eye(d)
            A = stable_linear_systems(Xn, Vn, gamma, P, float(self.stability_margin))
        A = self._enforce_margin(A, P)
        s_x, s_v = scaling.s_x, scaling.s_v
        self.priors_ = weights
        self.means_ = means * s_x + attractor
        self.covariances_ = covs * s_x ** 2
        self.A_ = A * (s_v / s_x)
        self.b_ = -np.einsum("kij,j->ki", self.A_, attractor)
        self.P_ = P
        self.attractor_ = np.asarray(attractor, dtype=np.float64).copy()
        self.n_components_ = int(weights.shape[0])
        self._on_loaded()
        return self

    def _enforce_margin(self, A: np.ndarray, P: np.ndarray) -> np.ndarray:
        """``A`` unchanged when every ``A_k^T P + P A_k <= -eps I`` (half the requested
        margin: interior-point solutions sit on the boundary up to ~1e-8); otherwise
        the offending ``A_k`` are shifted by ``-(c / 2) P^{-1}``, which lowers
        ``A_k^T P + P A_k`` by exactly ``c I``, and a ConvergenceWarning says so."""
        eps = float(self.stability_margin)
        rates = lyapunov_rates(A, P)
        bad = rates > -eps
        if bad.any():
            warnings.warn(f"LPVDS: the solver's A_k for components {np.flatnonzero(bad).tolist()} missed the "
                          f"stability margin (largest eigenvalue {rates.max():.3g} > {-eps:.3g}); shifted them "
                          "to meet it", ConvergenceWarning, stacklevel=3)
            P_inv = np.linalg.inv(P)
            A = A.copy()
            A[bad] -= 0.5 * (rates[bad] + 2.0 * eps)[:, None, None] * P_inv[None]
        return A

    def _on_loaded(self) -> None:
        for name in ("priors_", "means_", "covariances_", "A_", "b_", "P_", "attractor_"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name), dtype=np.float64))
        K, d = self.means_.shape
        if self.A_.shape != (K, d, d) or self.b_.shape != (K, d) or self.attractor_.shape != (d,):
            raise ValueError(f"LPVDS arrays disagree: means {self.means_.shape}, A {self.A_.shape}, "
                             f"b {self.b_.shape}, attractor {self.attractor_.shape}")
        self._inv_chol = inverse_cholesky(self.covariances_)
        with np.errstate(divide="ignore"):
            self._log_priors = np.log(self.priors_)
        self._field = pack_components(self._log_priors, self.means_, self._inv_chol, self.A_, self.b_)
        self._warm_up()

    def local_linear_systems(self) -> tuple[np.ndarray, np.ndarray]:
        """``A_k`` ``(K, d, d)`` and ``b_k`` ``(K, d)``."""
        self.check_fitted()
        return self.A_.copy(), self.b_.copy()

    def responsibilities(self, x: Any) -> np.ndarray:
        """``gamma_k(x)`` at states ``(n, d)``, shape ``(n, K)``."""
        X = np.atleast_2d(self._checked_states(x))
        return mixing_weights(X, self._log_priors, self.means_, self._inv_chol)

    def _velocity_batch(self, X: np.ndarray) -> np.ndarray:
        gamma = mixing_weights(X, self._log_priors, self.means_, self._inv_chol)
        return np.einsum("nk,nki->ni", gamma, np.einsum("kij,nj->nki", self.A_, X) + self.b_[None])
