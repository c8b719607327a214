"""``MultiAttractorDS``: several attractors in one DS via the Augmented-SVM (thesis Ch. 3).

Each motion class m (a :class:`~graspds.data.DemoSet` with its own attractor) has a
base DS f_m (SEDS by default) and a modulation function h_m learned one-vs-all with
the classification (3.3), Lyapunov (3.4) and stationarity (3.5) constraints
(:mod:`graspds.multi.one_vs_all`). At a state x the active class is the one of
largest h_m (h~ = max_m h_m), and the velocity is its base DS modulated by grad h_m
(Eqs. 3.1-3.2, :mod:`graspds.multi.modulation`), so the flow climbs h~, never leaves
its region and ends at that region's attractor.

The comparison alternatives of thesis Figs. 3.2-3.3 are the subclasses
:class:`SVMSwitchingDS` (plain SVM partition, switching between the base DS) and
:class:`ClassifierModulatedDS` (the same modulation with the plain SVM classifier).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..ds import SEDS, DynamicalSystem, LinearDS, MixtureDS
from ..errors import ParameterError
from ..fitted_state import Array, Int, ListOf, Nested
from ..io import register_model
from ..mixtures import GMR
from ..mixtures._gmr_kernels import pack_conditional
from ..params import NON_NEGATIVE_REAL, POSITIVE_REAL, RANDOM_STATE, InstanceOf, Items, Mapping
from ..svm import GradientSVM, make_kernel
from ..svm.expansion import gradient as expansion_gradient
from ..svm.expansion import value as expansion_value
from ..svm.jit_kernels import KERNEL_IDS, pack_expansion
from . import _kernels
from .classes import MotionClasses, motion_classes
from .modulation import modulate
from .one_vs_all import alpha_bias, one_vs_all_sets


def _linear_field(ds: LinearDS) -> np.ndarray:
    """A linear DS ``A (x - x*)`` as a one-component mixture over ``[x, xdot]`` (mean
    ``[x*, 0]``, covariance ``[[I, A^T], [A, A A^T + I]]``), whose conditional mean is
    exactly ``A x - A x*``, packed for the compiled conditioning kernel."""
    A, xs = ds.A_, ds.attractor_
    d = xs.shape[0]
    cov = np.block([[np.eye(d), A.T], [A, A @ A.T + np.eye(d)]])
    gmr = GMR(np.ones(1), np.concatenate([xs, np.zeros(d)])[None], cov[None], np.arange(d), np.arange(d, 2 * d))
    return pack_conditional(gmr)


def _base_field(ds: DynamicalSystem) -> np.ndarray | None:
    if isinstance(ds, MixtureDS):
        return ds.packed_field
    if isinstance(ds, LinearDS):
        return _linear_field(ds)
    return None


BASE_DS_CLASSES = ("SEDS", "GMRDS", "LinearDS", "LPVDS", "MeanTrajectoryDS")
"""Registered dynamical systems a saved model may hold as base DS."""


@register_model
class MultiAttractorDS(DynamicalSystem):
    """Multi-attractor DS: base DS per class, modulated by one-vs-all ASVM functions.

    Parameters
    ----------
    gamma : float
        RBF kernel parameter of every h_m, ``exp(-gamma |x - z|^2)`` (thesis width
        sigma: ``gamma = 1 / (2 sigma^2)``), in 1 / (state unit)^2.
    C : float
        Penalty of the Lyapunov-constraint slacks (Eq. 3.6; bounds beta, Eq. 3.11).
    epsilon : float
        Floor of the ascent rate in Eq. (3.1): ``dh~/dt >= epsilon |grad h~|^2``
        (state unit^2 / (h unit * s)); ``0`` keeps only the no-descent part.
    boundary_margin : float
        Width (in h units) of the band ``h_m - h_k < boundary_margin`` along a region
        boundary in which the flow climbs ``h_m - h_k`` instead of h_m (the boundary
        guard of :mod:`graspds.multi.modulation`); ``0`` is the thesis' modulation.
    base_ds : None or sequence of M fitted DynamicalSystem
        None: a :class:`~graspds.ds.SEDS` (options ``seds_options``) is fitted to
        each class. Otherwise the class-m DS, used as given (its attractor must be
        the class's).
    seds_options : dict or None
        Keyword arguments of the default SEDS base DS.
    tol : float
        SMO stopping tolerance of the ASVM duals.
    random_state : int, Generator or None
        Seed of the SEDS fits.

    Attributes
    ----------
    attractors_ : (M, d) ndarray
    svms_ : list of M GradientSVM
        The fitted duals of h_m (their own ``bias_`` is the solver's).
    biases_ : (M,) ndarray
        b_m from the alpha support vectors (used by every query).
    base_ds_ : list of M DynamicalSystem
    n_features_in_ : int

    Notes
    -----
    A query costs O(S d) for S support vectors in total plus the active base DS;
    memory is the support expansions (S (2 d + 2) floats) and the base DS. Fitting
    solves M duals over all P points (each an SMO problem of P + |I_m| + d rows).
    """

    _gradient_constraints = True
    _modulated = True
    _fitted_attributes = ("attractors_", "svms_", "biases_", "base_ds_", "n_features_in_")
    _parameter_constraints = {
        "gamma": POSITIVE_REAL,
        "C": POSITIVE_REAL,
        "epsilon": NON_NEGATIVE_REAL,
        "boundary_margin": NON_NEGATIVE_REAL,
        "base_ds": [None, Items([InstanceOf(DynamicalSystem)], max_length=1000)],
        "seds_options": [None, Mapping(SEDS._parameter_constraints)],
        "tol": POSITIVE_REAL,
        "random_state": RANDOM_STATE,
    }
    _state_spec = {
        "attractors_": Array(("M", "d")),
        "svms_": ListOf(Nested("GradientSVM"), length="M"),
        "biases_": Array(("M",)),
        "base_ds_": ListOf(Nested(*BASE_DS_CLASSES), length="M"),
        "n_features_in_": Int(dim="d", minimum=1),
    }

    def __init__(self, gamma: float = 1.0, C: float = 10.0, epsilon: float = 1e-3,
                 boundary_margin: float = 0.5, base_ds: Sequence[DynamicalSystem] | None = None, seds_options: dict | None = None,
                 tol: float = 1e-6, random_state: Any = None) -> None:
        self.gamma = gamma
        self.C = C
        self.epsilon = epsilon
        self.boundary_margin = boundary_margin
        self.base_ds = base_ds
        self.seds_options = seds_options
        self.tol = tol
        self.random_state = random_state

    # ------------------------------------------------------------------ fit
    def _check_params(self) -> None:
        self._validate_params()

    def _base_systems(self, demosets: list, data: MotionClasses) -> list[DynamicalSystem]:
        name = type(self).__name__
        if self.base_ds is None:
            rng = np.random.default_rng(self.random_state)
            opts = dict(self.seds_options or {})
            return [SEDS(**opts, random_state=rng).fit(s) for s in demosets]
        given = list(self.base_ds)
        if len(given) != data.n_classes:
            raise ParameterError(f"{name}: base_ds has {len(given)} systems for {data.n_classes} motion classes")
        scale = float(np.linalg.norm(data.X.max(axis=0) - data.X.min(axis=0)))
        for m, ds in enumerate(given):
            if not isinstance(ds, DynamicalSystem):
                raise ParameterError(f"{name}: base_ds[{m}] is a {type(ds).__name__}, not a DynamicalSystem")
            ds.check_fitted()
            if ds.dim != data.dim:
                raise ParameterError(f"{name}: base_ds[{m}] has dimension {ds.dim}, the classes {data.dim}")
            gap = float(np.linalg.norm(ds.attractor - data.attractors[m]))
            if gap > 1e-6 * scale:
                raise ParameterError(f"{name}: base_ds[{m}] has its attractor {gap:.3g} away from class {m}'s "
                                     f"{np.array2string(data.attractors[m], precision=4)}")
        return given

    def fit(self, demosets: Sequence) -> MultiAttractorDS:
        """Learn the M modulation functions (and the default base DS) from M DemoSets.

        Raises
        ------
        DemoError
            Bad classes (see :func:`graspds.multi.classes.motion_classes`).
        ParameterError
            Bad hyper-parameters or base DS; hard classification constraints that
            cannot be met (overlapping classes), named by the SVM.
        """
        self._check_params()
        data = motion_classes(demosets)
        bases = self._base_systems(list(demosets), data)
        svms, biases = [], []
        for m in range(data.n_classes):
            svm = GradientSVM(kernel="rbf", gamma=float(self.gamma), tol=float(self.tol))
            try:
                svm.fit(one_vs_all_sets(data, m, float(self.C), self._gradient_constraints))
            except ParameterError as exc:
                raise ParameterError(f"{type(self).__name__}: h_{m} (class {m} vs all): {exc}") from exc
            svms.append(svm)
            biases.append(alpha_bias(svm, data, m))
        self.attractors_ = data.attractors
        self.svms_ = svms
        self.biases_ = np.array(biases)
        self.base_ds_ = bases
        self.n_features_in_ = data.dim
        self._on_loaded()
        return self

    def _on_loaded(self) -> None:
        packs = [pack_expansion(s.sv_points_, s.sv_directions_, s.sv_is_value_, s.sv_coef_, float(b),
                                KERNEL_IDS["rbf"], float(s.gamma), float(s.coef0), 1)
                 for s, b in zip(self.svms_, self.biases_)]
        self._S = np.ascontiguousarray(np.concatenate([p[0] for p in packs]))
        self._P = np.ascontiguousarray(np.array([p[1] for p in packs]))
        self._starts = np.cumsum([0] + [p[0].shape[0] for p in packs]).astype(np.int64)
        fields = [_base_field(ds) for ds in self.base_ds_]
        if all(f is not None for f in fields):
            self._fields = np.ascontiguousarray(np.concatenate(fields))
            self._fstarts = np.cumsum([0] + [f.shape[0] for f in fields]).astype(np.int64)
        else:
            self._fields = None
        x = np.ascontiguousarray(self.attractors_[0], dtype=float)
        self._velocity_one(x)
        self._velocity_many(x[None, :])

    # ------------------------------------------------------------------ contract
    @property
    def dim(self) -> int:
        self.check_fitted()
        return int(self.attractors_.shape[1])

    @property
    def attractor(self) -> np.ndarray:
        """All attractors, shape ``(M, d)`` (a multi-attractor DS has one per class)."""
        self.check_fitted()
        return self.attractors_

    @property
    def n_classes_(self) -> int:
        self.check_fitted()
        return int(self.attractors_.shape[0])

    @property
    def n_support_(self) -> np.ndarray:
        """Support vectors of each h_m: non-zero alpha plus non-zero beta (the gamma
        terms of Eq. 3.18 are a fixed non-linear bias, not support vectors), (M,)."""
        self.check_fitted()
        return np.array([s.n_support_value_ + (s.n_support_[1] if len(s.n_support_) > 1 else 0)
                         for s in self.svms_])

    def _attractor_distance(self, X: np.ndarray) -> np.ndarray | float:
        d = np.linalg.norm(X[..., None, :] - self.attractors_, axis=-1)
        return d.min(axis=-1)

    # ------------------------------------------------------------------ queries
    def decision_values(self, X: Any) -> np.ndarray:
        """h_m at each state: (M,) for one state (d,), (n, M) for states (n, d)."""
        X = self._checked_states(X)
        H = [np.atleast_1d(s.decision_function(np.atleast_2d(X))) - s.bias_ + b
             for s, b in zip(self.svms_, self.biases_)]
        H = np.stack(H, axis=-1)
        return H[0] if X.ndim == 1 else H

    def region(self, X: Any) -> np.ndarray | int:
        """Index of the active class argmax_m h_m (the region a state is in)."""
        X = self._checked_states(X)
        lab, _ = _kernels.classify_many(np.ascontiguousarray(np.atleast_2d(X)), self._S, self._starts, self._P)
        return int(lab[0]) if X.ndim == 1 else lab

    def modulation_value(self, X: Any) -> np.ndarray | float:
        """h~(x) = max_m h_m(x): a float for one state, (n,) for states."""
        X = self._checked_states(X)
        _, val = _kernels.classify_many(np.ascontiguousarray(np.atleast_2d(X)), self._S, self._starts, self._P)
        return float(val[0]) if X.ndim == 1 else val

    def _velocity_batch(self, X: np.ndarray) -> np.ndarray:
        """NumPy reference of the modulated field (Eqs. 3.1-3.2 over h~)."""
        kern = make_kernel("rbf", float(self.gamma), 1, 0.0)
        expansions = [(s.sv_points_, s.sv_directions_, s.sv_is_value_, s.sv_coef_) for s in self.svms_]
        H = np.stack([expansion_value(kern, X, *e, b) for e, b in zip(expansions, self.biases_)], axis=1)
        order = np.argsort(-H, axis=1, kind="stable")
        active, runner_up = order[:, 0], order[:, 1]
        rows = np.arange(X.shape[0])
        guard = H[rows, active] - H[rows, runner_up] < float(self.boundary_margin)
        grads = np.stack([expansion_gradient(kern, X, *e) for e in expansions], axis=1)
        direction = grads[rows, active] - np.where(guard[:, None], grads[rows, runner_up], 0.0)
        out = np.empty_like(X)
        for m in np.unique(active):
            sel = active == m
            v = self.base_ds_[m].velocity(X[sel])
            if self._modulated:
                v = modulate(v, direction[sel], float(self.epsilon))
            out[sel] = v
        return out

    def _velocity_one(self, x: np.ndarray) -> np.ndarray:
        try:
            fields = self._fields
        except AttributeError:
            self.check_fitted()
            raise
        if fields is not None:
            return _kernels.velocity_one(x, self._S, self._starts, self._P, fields, self._fstarts,
                                         float(self.epsilon), float(self.boundary_margin), self._modulated)
        m = _kernels.active_class(x, self._S, self._starts, self._P)[0]
        v = np.ascontiguousarray(self.base_ds_[m].step(x, 0.0), dtype=float)
        if not self._modulated:
            return v
        return _kernels.modulate_state(x, v, self._S, self._starts, self._P, float(self.epsilon),
                                       float(self.boundary_margin))

    def _velocity_many(self, X: np.ndarray) -> np.ndarray:
        if self._fields is not None:
            return _kernels.velocity_many(X, self._S, self._starts, self._P, self._fields, self._fstarts,
                                          float(self.epsilon), float(self.boundary_margin), self._modulated)
        return np.array([self._velocity_one(x) for x in X]).reshape(X.shape)

    def step(self, state: np.ndarray, dt: float) -> np.ndarray:
        """Closed-loop step: the velocity at one contiguous float64 state ``(d,)``."""
        if state.ndim != 1 or state.shape[0] != self.n_features_in_:
            raise ParameterError(f"{type(self).__name__}.step takes one state of shape ({self.n_features_in_},), "
                                 f"got {state.shape}")
        return self._velocity_one(state)


@register_model
class SVMSwitchingDS(MultiAttractorDS):
    """Naive combination (thesis Fig. 3.2): plain hard-margin one-vs-all SVM partition,
    velocity of the base DS of the region the state is in, no modulation.

    Same parameters as :class:`MultiAttractorDS` (``C`` and ``epsilon`` unused).
    """

    _gradient_constraints = False
    _modulated = False


@register_model
class ClassifierModulatedDS(MultiAttractorDS):
    """Classifier-only modulation (thesis Fig. 3.3): Eqs. (3.1)-(3.2) with the plain
    SVM classifiers as h_m (no Lyapunov or stationarity constraints), so the flow
    stays in its region but ends at the classifiers' maxima, not the attractors.

    Same parameters as :class:`MultiAttractorDS` (``C`` unused).
    """

    _gradient_constraints = False
    _modulated = True
