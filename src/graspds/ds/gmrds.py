"""GMR-based dynamical systems: the shared mixture field and the unconstrained ``GMRDS``.

A joint Gaussian mixture over ``[x, xdot]`` (thesis Eq. (2.4)) defines the velocity
field as the GMR posterior mean ``f(x) = sum_k h_k(x) (A_k x + b_k)`` (Eqs. (2.5)-(2.6)).
:class:`MixtureDS` holds such a mixture and provides the NumPy reference and the
compiled per-state/batch paths; :class:`GMRDS` fits the mixture by EM with no
stability constraint (it is the baseline that SEDS improves on).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..data import DemoSet
from ..errors import DemoError, ParameterError
from ..fitted_state import Array, Int
from ..io import register_model
from ..mixtures import GMR, GaussianMixture
from ..mixtures._gmr_kernels import pack_conditional
from ..mixtures.gmm import check_mixture
from ..params import NON_NEGATIVE_REAL, POSITIVE_INT, RANDOM_STATE
from .mixture_field import LinearMixtureField


def training_data(owner: str, demos: Any, Xdot: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions ``(N, d)``, velocities ``(N, d)`` and attractor ``(d,)`` for ``fit``.

    ``demos`` is a :class:`graspds.data.DemoSet` (``Xdot`` must be None), or an
    ``(N, d)`` array of positions with ``Xdot`` the ``(N, d)`` velocities; the
    attractor is then the origin.
    """
    if isinstance(demos, DemoSet):
        if Xdot is not None:
            raise ParameterError(f"{owner}.fit: pass either a DemoSet or arrays (X, Xdot), not both")
        return demos.positions(), demos.velocities(), np.asarray(demos.attractor, dtype=np.float64)
    if Xdot is None:
        raise ParameterError(f"{owner}.fit takes a DemoSet, or positions X (N, d) and velocities Xdot (N, d)")
    arrays = []
    for name, v in (("X", demos), ("Xdot", Xdot)):
        a = np.asarray(v, dtype=np.float64)
        if a.ndim != 2 or a.shape[0] == 0 or a.shape[1] == 0:
            raise DemoError(f"{owner}.fit: {name} must have shape (N, d); got {a.shape}")
        bad = ~np.isfinite(a).all(axis=1)
        if bad.any():
            raise DemoError(f"{owner}.fit: {name} sample {int(np.argmax(bad))} contains NaN or inf")
        arrays.append(a)
    X, V = arrays
    if X.shape != V.shape:
        raise DemoError(f"{owner}.fit: X {X.shape} and Xdot {V.shape} must have the same shape (N, d)")
    return X, V, np.zeros(X.shape[1])


class DataScaling:
    """Scalar normalisation ``x~ = (x - x*) / s_x``, ``xdot~ = xdot / s_v``.

    ``s_x`` and ``s_v`` are the root-mean-square of ``x - x*`` and of ``xdot`` over all
    samples and dimensions. One scale per block (not per dimension) keeps
    ``A + A^T`` negative definite under the change of units (``A = (s_v / s_x) A~``).
    """

    def __init__(self, owner: str, X: np.ndarray, V: np.ndarray, attractor: np.ndarray) -> None:
        self.attractor = attractor
        self.s_x = float(np.sqrt(np.mean((X - attractor) ** 2)))
        self.s_v = float(np.sqrt(np.mean(V ** 2)))
        if self.s_x == 0.0 or self.s_v == 0.0:
            which = "positions all equal the attractor" if self.s_x == 0.0 else "velocities are all zero"
            raise DemoError(f"{owner}.fit: the {which}; there is no motion to learn")

    def joint(self, X: np.ndarray, V: np.ndarray) -> np.ndarray:
        """Normalised ``[x~, xdot~]``, shape ``(N, 2 d)``."""
        return np.hstack([(X - self.attractor) / self.s_x, V / self.s_v])

    def unscale_mixture(self, means: np.ndarray, covariances: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Means ``(K, 2d)`` and covariances ``(K, 2d, 2d)`` back in data units."""
        d = self.attractor.shape[0]
        s = np.concatenate([np.full(d, self.s_x), np.full(d, self.s_v)])
        shift = np.concatenate([self.attractor, np.zeros(d)])
        return means * s + shift, covariances * np.outer(s, s)


def check_mixture_state(params: dict[str, Any], state: dict[str, Any], dims: dict[str, int]) -> None:
    """ParameterError unless a loaded mixture (``priors_``, ``covariances_``) is valid and
    has the ``K`` its ``n_components`` / ``max_components`` allow (file loading)."""
    check_mixture(state["priors_"], state["covariances_"])
    K, n = dims["K"], params["n_components"]
    if (K > params["max_components"]) if n is None else K != n:
        raise ParameterError(f"the mixture has {K} components, but n_components={n!r} "
                             f"(max_components={params['max_components']})")


class MixtureDS(LinearMixtureField):
    """A DS whose velocity is the GMR of ``xdot`` on ``x`` under a joint mixture.

    Fitted state (all in data units): ``priors_ (K,)``, ``means_ (K, 2d)`` and
    ``covariances_ (K, 2d, 2d)`` over ``[x, xdot]``, ``attractor_ (d,)`` and
    ``n_components_``. After ``fit`` or ``load`` the per-component arrays of the
    compiled GMR conditioning (:mod:`graspds.mixtures._gmr_kernels`) are packed and
    the kernels are warmed up, so the first :meth:`step` costs microseconds.
    """

    _fitted_attributes = ("priors_", "means_", "covariances_", "attractor_", "n_components_")
    _state_spec = {
        "priors_": Array(("K",)),
        "means_": Array(("K", "2*d")),
        "covariances_": Array(("K", "2*d", "2*d")),
        "attractor_": Array(("d",)),
        "n_components_": Int(dim="K", minimum=1),
    }

    @classmethod
    def _check_state_relations(cls, params: dict[str, Any], state: dict[str, Any], dims: dict[str, int]) -> None:
        check_mixture_state(params, state, dims)

    def _set_mixture(self, priors: np.ndarray, means: np.ndarray, covariances: np.ndarray,
                     attractor: np.ndarray) -> None:
        self.priors_ = np.ascontiguousarray(priors, dtype=np.float64)
        self.means_ = np.ascontiguousarray(means, dtype=np.float64)
        self.covariances_ = np.ascontiguousarray(covariances, dtype=np.float64)
        self.attractor_ = np.ascontiguousarray(attractor, dtype=np.float64)
        self.n_components_ = int(self.priors_.shape[0])
        self._on_loaded()

    def _on_loaded(self) -> None:
        d = self.attractor_.shape[0]
        if self.means_.shape[1] != 2 * d:
            raise ValueError(f"mixture has {self.means_.shape[1]} dimensions, expected 2 x {d}")
        gmr = GMR(self.priors_, self.means_, self.covariances_, np.arange(d), np.arange(d, 2 * d))
        self._gmr = gmr
        self._field = pack_conditional(gmr)
        self._warm_up()

    @property
    def packed_field(self) -> np.ndarray:
        """The mixture packed for the compiled conditioning kernels of
        :mod:`graspds.mixtures._gmr_kernels` (:func:`pack_conditional` layout); read-only
        use, for callers that compile the velocity into their own per-step loops."""
        self.check_fitted()
        return self._field

    def local_linear_systems(self) -> tuple[np.ndarray, np.ndarray]:
        """``A_k`` ``(K, d, d)`` and ``b_k`` ``(K, d)`` of thesis Eq. (2.6)."""
        self.check_fitted()
        return self._gmr.slopes.copy(), self._gmr.offsets.copy()

    def responsibilities(self, x: Any) -> np.ndarray:
        """``h_k(x)`` of Eq. (2.6) at states ``(n, d)``, shape ``(n, K)``."""
        X = self._checked_states(x)
        return self._gmr.responsibilities(np.atleast_2d(X))

    def _velocity_batch(self, X: np.ndarray) -> np.ndarray:
        return self._gmr.predict(X)


def check_n_components(owner: str, n_components: int | None, n_samples: int) -> None:
    """DemoError when ``n_samples`` are fewer than a given ``n_components`` (validated)."""
    if n_components is not None and n_samples < n_components:
        raise DemoError(f"{owner}.fit: {n_samples} samples are too few for n_components={n_components} "
                        f"(need at least {n_components}); lower n_components or add demonstrations")


@register_model
class GMRDS(MixtureDS):
    """Unconstrained GMR dynamical system (thesis Eqs. (2.4)-(2.6)).

    A Gaussian mixture is fitted by EM to ``[x, xdot]`` and the velocity is its GMR
    posterior mean. Nothing guarantees stability: trajectories may stop at spurious
    equilibria or leave the demonstrated region (see :class:`graspds.ds.SEDS`).

    EM runs on normalised data (:class:`DataScaling`: positions relative to the
    attractor divided by their RMS, velocities divided by theirs), so ``reg_covar``
    is relative to the data spread; the mixture is stored in data units.

    Parameters
    ----------
    n_components : int or None
        Number of Gaussians ``K``; None chooses it by BIC over ``1..max_components``.
    max_components : int
        Largest ``K`` tried by BIC.
    reg_covar : float
        Added to the covariance diagonals during EM (normalised units).
    max_iter : int
        EM iteration limit.
    n_init : int
        EM restarts (the best likelihood wins).
    random_state : int, Generator or None
        Seed of the k-means++ initialisation.

    Attributes
    ----------
    priors_, means_, covariances_ : mixture over ``[x, xdot]`` in data units.
    attractor_ : (d,) ndarray
    n_components_ : int
    """

    _parameter_constraints = {
        "n_components": [None, *POSITIVE_INT],
        "max_components": POSITIVE_INT,
        "reg_covar": NON_NEGATIVE_REAL,
        "max_iter": POSITIVE_INT,
        "n_init": POSITIVE_INT,
        "random_state": RANDOM_STATE,
    }

    def __init__(self, n_components: int | None = None, *, max_components: int = 10,
                 reg_covar: float = 1e-4, max_iter: int = 200, n_init: int = 1,
                 random_state: Any = None) -> None:
        self.n_components = n_components
        self.max_components = max_components
        self.reg_covar = reg_covar
        self.max_iter = max_iter
        self.n_init = n_init
        self.random_state = random_state

    def fit(self, demos: Any, Xdot: Any = None) -> GMRDS:
        """Fit on a :class:`graspds.data.DemoSet`, or on ``X (N, d)``, ``Xdot (N, d)``
        with the attractor at the origin; returns ``self``.

        Raises
        ------
        DemoError
            Malformed data (shapes, NaN/inf, no motion, fewer samples than ``K``).
        ParameterError
            A bad hyper-parameter.
        """
        self._validate_params()
        X, V, attractor = training_data("GMRDS", demos, Xdot)
        check_n_components("GMRDS", self.n_components, X.shape[0])
        scaling = DataScaling("GMRDS", X, V, attractor)
        gmm = GaussianMixture("bic" if self.n_components is None else self.n_components,
                              max_components=self.max_components, reg_covar=self.reg_covar,
                              max_iter=self.max_iter, n_init=self.n_init,
                              random_state=self.random_state).fit(scaling.joint(X, V))
        means, covs = scaling.unscale_mixture(gmm.means_, gmm.covariances_)
        self._set_mixture(gmm.weights_, means, covs, attractor)
        return self
