"""Coupled Dynamical System (CDS) for reach-to-grasp (thesis Sec. 2.4.3, Algorithm 2.1).

Three mixtures per object / grasp: the hand transport ``P(xi_x, dxi_x)`` (SEDS),
the inference model ``P(Psi(xi_x), xi_f)`` (EM under ``E[xi_f | Psi = 0] = 0``,
Eq. (2.8), :class:`graspds.mixtures.AnchoredGaussianMixture`) and the finger
dynamics ``P(xi_f, dxi_f)`` (SEDS). The hand moves on its own; the fingers track the
posture inferred from the hand position::

    dxi_x = E[dxi_x | xi_x]                                   (hand, master)
    xi_f~ = E[xi_f | Psi(xi_x)]                                (inference)
    dxi_f = alpha E[dxi_f | beta (xi_f - xi_f~)]               (fingers, slave)

``alpha`` sets the speed and ``beta`` the amplitude of the fingers' reaction to a
perturbation. The hand orientation ``o`` (rotation vector relative to the grasp
orientation) is a second slave of the hand position with its own inference model
``P(Psi(xi_x), o)`` (``E[o | 0] = 0``) and SEDS dynamics, and the same ``alpha``,
``beta``, so approach direction and finger closure stay in step with the distance.

Stability (Appendix A.1): ``xi_x -> 0`` by SEDS; then ``Psi(xi_x) -> 0`` (Eq. (2.7)),
``xi_f~ -> 0`` (Eq. (2.8)) and the slave tends to ``alpha E[dxi_f | beta xi_f]``,
a SEDS field evaluated at ``beta xi_f`` and scaled by ``alpha > 0``, which is
globally asymptotically stable.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from ..ds import SEDS, DynamicalSystem, Trajectory
from ..ds.base import StatePerturbation
from ..ds.seds_choose_k import K_CANDIDATES, fit_seds_choosing_k
from ..errors import ConvergenceWarning, ParameterError
from ..fitted_state import Nested, Optional
from ..io import register_model
from ..mixtures import GMR, AnchoredGaussianMixture
from ..params import FLAG, POSITIVE_INT, POSITIVE_REAL, RANDOM_STATE, Callable, Mapping
from ._cds_kernels import cds_rates, cds_rates_many, hand_rates_many, pack_cds, replay_fingers, slave_rates_many
from .algorithm import step_rates, step_reference
from .coupling import Coupling, check_coupling, euclidean_norm
from .inference import conditional, fit_inference
from .layout import JOINT_STATE_SPEC, JointLayout, check_joint_state, training_set

SEDS_OPTIONS = ("objective", "reg_covar", "stability_margin", "max_iter", "tol", "n_init")
"""Keys of ``seds_options`` (passed to every :class:`graspds.ds.SEDS` of the model)."""
SEDS_OPTION_CONSTRAINTS = Mapping({k: SEDS._parameter_constraints[k] for k in SEDS_OPTIONS})
"""Constraint of ``seds_options``: the keys of :data:`SEDS_OPTIONS`, valued as for SEDS."""


def check_gains(owner: str, alpha: Any, beta: Any) -> tuple[float, float]:
    """``(alpha, beta)`` as floats; ParameterError unless both are finite and > 0."""
    for name, v in (("alpha", alpha), ("beta", beta)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
                or not (np.isfinite(v) and v > 0):
            raise ParameterError(f"{owner}: {name} must be a finite number > 0 (thesis Sec. 2.4.3), got {v!r}")
    return float(alpha), float(beta)


def euler_limit(ds: SEDS) -> float:
    """Largest explicit-Euler step (s) that is stable for every local linear system
    ``xdot = A_k x`` of a SEDS: ``min_k min_lambda 2 (-Re lambda) / |lambda|^2`` over the
    eigenvalues of ``A_k`` (``|1 + dt lambda| < 1``)."""
    lam = np.linalg.eigvals(ds.local_linear_systems()[0]).ravel()
    return float(np.min(2.0 * -lam.real / np.abs(lam) ** 2))


def _gmr_of(ds: SEDS) -> GMR:
    d = ds.attractor_.shape[0]
    return GMR(ds.priors_, ds.means_, ds.covariances_, np.arange(d), np.arange(d, 2 * d))


@register_model
class CDS(JointLayout, DynamicalSystem):
    """Coupled Dynamical System: SEDS hand transport driving SEDS finger (and
    orientation) slaves through an anchored inference mixture (thesis Algorithm 2.1).

    The joint state is ``s = [x, o, f]`` (``o`` only with ``orientation=True``):
    hand position in the object frame (m, grasp at 0), rotation vector of
    ``R_grasp^T R_hand`` (rad) and fingers relative to ``grasp_posture_`` (curl
    units); the attractor is ``s = 0``.

    Queries:

    - :meth:`velocity` — the continuous-time field ``sdot(s)`` (vectorised; slave
      parts already times ``alpha``), used by :meth:`rollout`;
    - :meth:`step` — one iteration of Algorithm 2.1 as a rate: hand velocity at
      ``x``, inference at the *updated* hand position ``x + dt xdot``, slave
      velocities; ``s + dt * step(s, dt)`` is the algorithm's next state and
      ``step(s, 0) = velocity(s)``. Compiled (numba), allocation-light; the
      iteration is defined once in :mod:`graspds.coupled.algorithm`;
    - :meth:`reproduce` — Algorithm 2.1 as a loop of those steps;
    - :meth:`inferred_fingers` / :meth:`inferred_orientation` — ``E[f | Psi(x)]``.

    ``alpha`` and ``beta`` are read at every query (and checked, ParameterError), so
    ``set_params(alpha=...)`` on a fitted model takes effect without refitting.

    Explicit Euler (:meth:`reproduce`, a robot loop adding ``dt * step(s, dt)``) is
    stable only below :meth:`euler_dt_limit`, which shrinks as ``1 / (alpha beta)``.

    Parameters
    ----------
    n_components_hand, n_components_fingers, n_components_orientation : int, None or sequence of int
        Gaussians of the hand, finger and orientation SEDS. None chooses by BIC over
        ``1..max_components``; a sequence fits one SEDS per candidate and keeps the
        one that best reproduces its demos
        (:func:`graspds.ds.seds_choose_k.fit_seds_choosing_k`). For the hand this
        matters most: the fingers follow its distance to the grasp, so a hand model
        that arrives beside the object leaves them half closed.
    n_components_inference : int or None
        Gaussians of the inference mixtures (fingers and orientation; None: BIC).
    alpha, beta : float
        Reaction speed and amplitude, ``> 0`` (thesis Sec. 2.4.3).
    coupling : callable or None
        ``Psi(X)``, hand positions (n, d) -> (n,), checked before fitting
        (:func:`graspds.coupled.coupling.check_coupling`); None is the Euclidean
        norm, whose :meth:`step` is fully compiled (any other coupling costs one
        Python call per step). Models with a custom coupling cannot be saved.
    orientation : bool
        Couple the hand orientation (the demos must carry it).
    include_perturbed : bool
        Also fit on perturbed demos (default: unperturbed only, as in the thesis).
    max_components : int
        Largest ``K`` tried by BIC.
    reg_covar : float
        Covariance regularisation of the inference mixtures (normalised units).
    seds_options : dict or None
        Keyword arguments for every SEDS (keys in :data:`SEDS_OPTIONS`).
    random_state : int, Generator or None
        Seed of all EM initialisations.

    Attributes
    ----------
    hand_ds_ : SEDS
        ``P(xi_x, dxi_x)`` over the hand demos.
    finger_ds_ : SEDS
        ``P(xi_f, dxi_f)`` over the finger demos (attractor 0).
    finger_inference_ : AnchoredGaussianMixture
        ``P(Psi(xi_x), xi_f)`` in data units, ``n_inputs = 1``.
    orientation_ds_, orientation_inference_ : SEDS, AnchoredGaussianMixture or None
        The orientation slave (None without orientation).
    grasp_posture_ : (d_f,) ndarray
        Absolute finger posture at the grasp (curl units).
    grasp_quat_ : (4,) ndarray
        Grasp orientation in the object frame (w, x, y, z).
    hand_dim_, orientation_dim_, n_fingers_ : int
        ``d_x``, ``d_o`` (0 without orientation), ``d_f``.
    attractor_ : (dim,) ndarray
        Zeros.
    """

    _fitted_attributes = ("hand_ds_", "finger_ds_", "finger_inference_", "orientation_ds_",
                          "orientation_inference_", "grasp_posture_", "grasp_quat_", "hand_dim_",
                          "orientation_dim_", "n_fingers_", "attractor_")

    def __init__(self, n_components_hand: Any = None, n_components_fingers: Any = None,
                 n_components_inference: int | None = None, *, n_components_orientation: Any = None,
                 alpha: float = 1.0, beta: float = 1.0, coupling: Coupling | None = None,
                 orientation: bool = True, include_perturbed: bool = False, max_components: int = 6,
                 reg_covar: float = 1e-4, seds_options: dict | None = None, random_state: Any = None) -> None:
        self.n_components_hand = n_components_hand
        self.n_components_fingers = n_components_fingers
        self.n_components_inference = n_components_inference
        self.n_components_orientation = n_components_orientation
        self.alpha = alpha
        self.beta = beta
        self.coupling = coupling
        self.orientation = orientation
        self.include_perturbed = include_perturbed
        self.max_components = max_components
        self.reg_covar = reg_covar
        self.seds_options = seds_options
        self.random_state = random_state

    _parameter_constraints = {
        "n_components_hand": K_CANDIDATES,
        "n_components_fingers": K_CANDIDATES,
        "n_components_inference": [None, *POSITIVE_INT],
        "n_components_orientation": K_CANDIDATES,
        "alpha": POSITIVE_REAL,
        "beta": POSITIVE_REAL,
        "coupling": [None, Callable()],
        "orientation": FLAG,
        "include_perturbed": FLAG,
        "max_components": POSITIVE_INT,
        "reg_covar": POSITIVE_REAL,
        "seds_options": [None, SEDS_OPTION_CONSTRAINTS],
        "random_state": RANDOM_STATE,
    }
    _state_spec = {
        "hand_ds_": Nested("SEDS"),
        "finger_ds_": Nested("SEDS"),
        "finger_inference_": Nested("AnchoredGaussianMixture"),
        "orientation_ds_": Optional(Nested("SEDS")),
        "orientation_inference_": Optional(Nested("AnchoredGaussianMixture")),
        **JOINT_STATE_SPEC,
    }

    @classmethod
    def _check_state_relations(cls, params: dict[str, Any], state: dict[str, Any], dims: dict[str, int]) -> None:
        check_joint_state(params, state)
        slaves = [("finger", state["finger_ds_"], state["finger_inference_"], state["n_fingers_"])]
        if state["orientation_dim_"]:
            slaves.append(("orientation", state["orientation_ds_"], state["orientation_inference_"], 3))
        elif state["orientation_ds_"] is not None or state["orientation_inference_"] is not None:
            raise ParameterError("orientation models are given but orientation_dim_ is 0")
        if state["hand_ds_"].dim != state["hand_dim_"]:
            raise ParameterError(f"hand_ds_ is {state['hand_ds_'].dim}-D, hand_dim_ is {state['hand_dim_']}")
        for what, ds, inference, d in slaves:
            if ds is None or inference is None:
                raise ParameterError(f"the {what} models are missing")
            if ds.dim != d or inference.n_inputs != 1 or inference.means_.shape[1] != 1 + d:
                raise ParameterError(f"the {what} models do not fit {d} {what} dimension(s)")

    # ----------------------------------------------------------------- fitting
    def fit(self, demos: Any) -> CDS:
        """Fit the three (five with orientation) mixtures; returns ``self``.

        Parameters
        ----------
        demos : graspds.data.ReachGraspDemoSet
            Reach-to-grasp demonstrations of one object / grasp; only the
            unperturbed ones are used unless ``include_perturbed``.

        Raises
        ------
        ParameterError
            A bad hyper-parameter: ``alpha`` or ``beta`` not finite and > 0, a
            coupling that violates ``Psi(0) = 0`` or monotonicity, ... — all checked
            before any fitting.
        DemoError
            Not a ReachGraspDemoSet, only perturbed demos, orientation requested but
            missing, or data the sub-models reject.
        """
        self._validate_params()
        options = dict(self.seds_options or {})
        demos = training_set("CDS", demos, bool(self.include_perturbed), bool(self.orientation))
        X = demos.demos.positions()
        scale = 2.0 * float(np.max(np.linalg.norm(X, axis=1)))
        psi = check_coupling(self.coupling, X.shape[1], scale if scale > 0 else 1.0)
        seeds = np.random.default_rng(self.random_state).integers(0, 2**31 - 1, size=5)
        u = np.asarray(psi(X), dtype=np.float64)

        def seds(K: Any, seed: int, data: Any) -> SEDS:
            return fit_seds_choosing_k(K, data, max_components=self.max_components,
                                       random_state=int(seed), **options)

        def inference(Y: np.ndarray, seed: int, what: str) -> AnchoredGaussianMixture:
            with threadpool_limits(limits=1, user_api="blas"):
                return fit_inference(u, Y, self.n_components_inference, self.max_components,
                                     float(self.reg_covar), int(seed), what)

        fingers = demos.finger_demos()
        self.hand_ds_ = seds(self.n_components_hand, seeds[0], demos.hand_demos())
        self.finger_inference_ = inference(fingers.positions(), seeds[1], "fingers")
        self.finger_ds_ = seds(self.n_components_fingers, seeds[2], fingers)
        self.orientation_ds_ = self.orientation_inference_ = None
        if self.orientation:
            orient = demos.orientation_demos()
            self.orientation_inference_ = inference(orient.positions(), seeds[3], "orientation")
            self.orientation_ds_ = seds(self.n_components_orientation, seeds[4], orient)
        self.grasp_posture_ = np.array(demos.grasp_posture, dtype=np.float64)
        self.grasp_quat_ = np.array(demos.grasp_quat, dtype=np.float64)
        self.hand_dim_ = int(X.shape[1])
        self.orientation_dim_ = 3 if self.orientation else 0
        self.n_fingers_ = int(demos.n_fingers)
        self.attractor_ = np.zeros(self.hand_dim_ + self.orientation_dim_ + self.n_fingers_)
        self._on_loaded()
        return self

    def _on_loaded(self) -> None:
        self.hand_dim_ = int(self.hand_dim_)
        self.orientation_dim_ = int(self.orientation_dim_)
        self.n_fingers_ = int(self.n_fingers_)
        self._psi = euclidean_norm if self.coupling is None else self.coupling
        self._hand = _gmr_of(self.hand_ds_)
        self._slaves = [(conditional(self.finger_inference_), _gmr_of(self.finger_ds_), self.finger_slice)]
        orientation = (None, None)
        if self.orientation_dim_:
            orientation = (conditional(self.orientation_inference_), _gmr_of(self.orientation_ds_))
            self._slaves.append((*orientation, self.orientation_slice))
        self._euler_limits = (euler_limit(self.hand_ds_),
                              min(euler_limit(self.finger_ds_),
                                  euler_limit(self.orientation_ds_) if self.orientation_dim_ else np.inf))
        self._field = pack_cds(self.hand_dim_, self.orientation_dim_, self.n_fingers_, self._hand,
                               self._slaves[0][0], self._slaves[0][1], *orientation)
        s = np.zeros(self.dim)
        cds_rates(s, 0.0, self._field, 1.0, 1.0)
        cds_rates_many(s[None, :], 0.0, self._field, 1.0, 1.0)
        slave_rates_many(s[None, :], np.zeros((1, 1)), self._field, 1.0, 1.0, np.empty((1, self.dim)))
        hand_rates_many(s[None, :self.hand_dim_], self._field)
        replay_fingers(np.zeros((1, 1)), np.zeros(1), s[self.finger_slice], self._field, np.ones(1), np.ones(1))

    # ----------------------------------------------------------------- rates
    def _gains(self) -> tuple[float, float]:
        return check_gains("CDS", self.alpha, self.beta)

    def _rates_reference(self, S: np.ndarray, dt: float) -> np.ndarray:
        """NumPy reference of one Algorithm 2.1 iteration for states ``S`` (n, dim)
        (:func:`graspds.coupled.algorithm.step_reference`)."""
        return step_reference(self, S, dt, *self._gains())

    def _rates_many(self, S: np.ndarray, dt: float) -> np.ndarray:
        return step_rates(self, S, dt, *self._gains())

    def _velocity_batch(self, X: np.ndarray) -> np.ndarray:
        return self._rates_reference(X, 0.0)

    def _velocity_one(self, x: np.ndarray) -> np.ndarray:
        return self.step(x, 0.0)

    def _velocity_many(self, X: np.ndarray) -> np.ndarray:
        return self._rates_many(X, 0.0)

    def step(self, state: np.ndarray, dt: float) -> np.ndarray:
        """Rates ``sdot`` (dim,) of one Algorithm 2.1 iteration from ``state``.

        The hand velocity is evaluated at ``x``, the inference at the updated hand
        position ``x + dt xdot``, the slave velocities (times ``alpha``) at the
        current slave states; ``state + dt * sdot`` is the algorithm's next state
        (:mod:`graspds.coupled.algorithm`; compiled ``cds_rates`` for the Euclidean
        coupling, :func:`~graspds.coupled.algorithm.step_rates` for another).
        The 1 kHz path: pass a contiguous float64 array of shape ``(dim,)``; only
        its length, ``alpha`` and ``beta`` are checked (the compiled kernel does no
        bounds checks).

        Parameters
        ----------
        state : (dim,) ndarray
            ``s = [x, o?, f]``.
        dt : float
            Control period (s); 0 gives the continuous-time :meth:`velocity`.
        """
        field = self._step_field(state)
        if self.coupling is None:
            alpha, beta = self._gains()
            return cds_rates(state, float(dt), field, alpha, beta)
        return self._rates_many(np.ascontiguousarray(state)[None, :], dt)[0]

    def euler_dt_limit(self) -> float:
        """Largest time step (s) at which :meth:`reproduce` (explicit Euler) is stable
        for every local linear system of the model: ``min(l_x, l_s / (alpha beta))``
        with ``l = min_k min_lambda 2 (-Re lambda) / |lambda|^2`` over the eigenvalues of
        the hand SEDS (``l_x``) and of the slave SEDS (``l_s``; the slave Jacobian is
        ``alpha beta A_k``). A larger step makes the discrete loop oscillate or
        diverge although the continuous CDS is stable (Appendix A.1); it is a
        linearised bound, so stay well below it."""
        self.check_fitted()
        alpha, beta = self._gains()
        hand, slaves = self._euler_limits
        return min(hand, slaves / (alpha * beta))

    # ----------------------------------------------------------------- queries
    def _checked_hand(self, x: Any) -> np.ndarray:
        self.check_fitted()
        X = np.asarray(x, dtype=np.float64)
        if X.ndim not in (1, 2) or X.shape[-1] != self.hand_dim_ or not np.all(np.isfinite(X)):
            raise ParameterError(f"CDS expects finite hand positions of shape ({self.hand_dim_},) or "
                                 f"(n, {self.hand_dim_}); got {X.shape}")
        return X

    def _inferred(self, x: Any, which: int) -> np.ndarray:
        X = self._checked_hand(x)
        u = np.asarray(self._psi(np.atleast_2d(X)), dtype=np.float64)[:, None]
        out = self._slaves[which][0].predict(u)
        return out[0] if X.ndim == 1 else out

    def inferred_fingers(self, x: Any) -> np.ndarray:
        """``f~ = E[f | Psi(x)]``: the finger state the inference model expects at hand
        position(s) ``x`` (d_x,) or (n, d_x); returns (d_f,) or (n, d_f), relative to
        ``grasp_posture_`` (0 at the target, Eq. (2.8))."""
        return self._inferred(x, 0)

    def inferred_orientation(self, x: Any) -> np.ndarray:
        """``o~ = E[o | Psi(x)]`` (3,) or (n, 3) rad; ParameterError without orientation."""
        self.check_fitted()
        if not self.orientation_dim_:
            raise ParameterError("CDS.inferred_orientation: this model has no orientation (orientation=False)")
        return self._inferred(x, 1)

    def coupling_value(self, x: Any) -> np.ndarray:
        """``Psi(x)`` at hand position(s) (d_x,) or (n, d_x): a float or (n,)."""
        X = self._checked_hand(x)
        u = np.asarray(self._psi(np.atleast_2d(X)), dtype=np.float64)
        return u[0] if X.ndim == 1 else u

    def reproduce(self, s0: Any, dt: float = 0.01, max_steps: int = 3000, tol: float = 1e-3,
                  perturb: StatePerturbation | None = None) -> Trajectory:
        """Run thesis Algorithm 2.1 from ``s0`` (explicit Euler, step ``dt``).

        Each iteration: hand velocity at ``x(t)``, ``x(t+1) = x(t) + dxi_x dt``; the
        inferred slave states from ``Psi(x(t+1))``; slave velocities
        ``E[dxi | beta (xi(t) - xi~)]`` and ``xi(t+1) = xi(t) + alpha dxi dt`` (all in
        :meth:`step`); then ``perturb`` may displace the state.

        Stopping rule: the loop ends when *every* sub-system is still — the speeds
        ``|dxi_x|``, ``alpha |dxi_f|`` (and ``alpha |dxi_o|``) are all ``<= tol`` — or
        after ``max_steps``. The printed condition of Algorithm 2.1
        (``while |dxi_f| > eps and |dxi_x| > eps``) would stop as soon as *one*
        sub-system is still, e.g. the fingers crossing their inferred posture while
        the hand is still moving, which contradicts the convergence definition of
        Eq. (2.9); the loop continues while either moves.

        Parameters
        ----------
        s0 : (dim,) array_like
            Initial joint state ``[x, o?, f]``.
        dt : float
            Time step (s).
        max_steps : int
            Step limit.
        tol : float
            Speed threshold ``eps`` (state units per second).
        perturb : callable, optional
            ``perturb(t, s) -> s_new | None`` after each step (a target switch or a
            push moves ``x``; see :data:`graspds.ds.base.StatePerturbation`).

        Warns
        -----
        ConvergenceWarning
            When ``dt`` exceeds :meth:`euler_dt_limit`.

        Returns
        -------
        Trajectory
            ``x`` the states (T, dim), ``xdot`` the rates of each iteration (the last
            row: at the final state), ``converged`` True when the stopping rule held
            before ``max_steps``.
        """
        s = self._checked_states(s0)
        if s.ndim != 1:
            raise ParameterError(f"CDS.reproduce takes one initial state of shape ({self.dim},)")
        self._check_rollout_args(dt, max_steps, tol, "euler")
        limit = self.euler_dt_limit()
        if dt > limit:
            warnings.warn(f"CDS.reproduce: dt = {dt:g} s exceeds the explicit-Euler stability limit {limit:.3g} s "
                          "of this model at alpha, beta (euler_dt_limit); the discrete loop may oscillate or "
                          "diverge — use a smaller dt", ConvergenceWarning, stacklevel=2)
        parts = [self.hand_slice, self.finger_slice] + ([self.orientation_slice] if self.orientation_dim_ else [])
        tol2 = tol * tol
        states, rates = [s.copy()], []
        converged = False
        for k in range(int(max_steps) + 1):
            sdot = self.step(s, dt)
            rates.append(sdot)
            if all(sdot[p] @ sdot[p] <= tol2 for p in parts):
                converged = True
                break
            if k == max_steps:
                break
            s = s + dt * sdot
            if perturb is not None:
                displaced = perturb((k + 1) * dt, s.copy())
                if displaced is not None:
                    s = self._checked_states(displaced)
                    if s.ndim != 1:
                        raise ParameterError("perturb must return a single state of shape (dim,)")
                    s = np.ascontiguousarray(s)
            states.append(s)
        X = np.asarray(states)
        return Trajectory(t=dt * np.arange(len(X)), x=X, xdot=np.asarray(rates), converged=converged)
