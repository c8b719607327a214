"""The implicit-coupling baseline: one mixture DS over the joint state (thesis Sec. 2.4.2).

Gribovskaya & Billard (2009) learn reach and grasp as a single DS over
``s = [x, o?, f]``, ``sdot = E[sdot | s]``, so hand and fingers are coupled only
through the correlations of the joint mixture. It converges (with SEDS) but after a
perturbation of the hand the fingers keep closing instead of reopening, which the
thesis shows makes grasps fail (Figs. 2.7, 2.8, 2.13).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np

from ..data import Demo, DemoSet
from ..ds import GMRDS, SEDS, DynamicalSystem, MixtureDS
from ..ds.seds_choose_k import K_CANDIDATES, fit_seds_choosing_k
from ..errors import ParameterError
from ..fitted_state import Nested
from ..io import register_model
from ..mixtures.gmr import GMR
from ..params import FLAG, POSITIVE_INT, RANDOM_STATE, Options
from .cds import SEDS_OPTION_CONSTRAINTS
from .layout import JOINT_STATE_SPEC, JointLayout, check_joint_state, training_set

ESTIMATORS = ("seds", "gmr")


@register_model
class ImplicitCouplingDS(JointLayout, DynamicalSystem):
    """Single mixture DS over the joint reach-to-grasp state (the thesis' "single GMM").

    Same state layout and attributes as :class:`graspds.coupled.CDS` (``hand_slice``,
    ``orientation_slice``, ``finger_slice``, ``grasp_posture_``, ``grasp_quat_``,
    ``step``), so robot adapters run either. Fitted on ``demos.joint_demos()``
    (without the orientation columns when ``orientation=False``).

    Parameters
    ----------
    n_components : int, None or sequence of int
        Gaussians ``K``; None chooses ``K`` by BIC over ``1..max_components``; a
        sequence (SEDS only) fits one model per candidate and keeps the best
        reproduction (:func:`graspds.ds.seds_choose_k.fit_seds_choosing_k`).
    estimator : {"seds", "gmr"}
        :class:`graspds.ds.SEDS` (stable; default) or the unconstrained
        :class:`graspds.ds.GMRDS`.
    orientation : bool
        Include the orientation in the state (the demos must carry it).
    include_perturbed : bool
        Also fit on perturbed demos (default: unperturbed only).
    max_components : int
        Largest ``K`` tried by BIC.
    seds_options : dict or None
        Keyword arguments of SEDS (keys in :data:`graspds.coupled.cds.SEDS_OPTIONS`);
        with ``estimator="gmr"`` only ``reg_covar`` and ``max_iter`` apply.
    random_state : int, Generator or None
        Seed of the EM initialisation.

    Attributes
    ----------
    ds_ : SEDS or GMRDS
        The joint mixture DS.
    grasp_posture_, grasp_quat_, hand_dim_, orientation_dim_, n_fingers_, attractor_
        As for :class:`graspds.coupled.CDS`.
    """

    _fitted_attributes = ("ds_", "grasp_posture_", "grasp_quat_", "hand_dim_", "orientation_dim_",
                          "n_fingers_", "attractor_")

    def __init__(self, n_components: Any = None, *, estimator: str = "seds", orientation: bool = True,
                 include_perturbed: bool = False, max_components: int = 6, seds_options: dict | None = None,
                 random_state: Any = None) -> None:
        self.n_components = n_components
        self.estimator = estimator
        self.orientation = orientation
        self.include_perturbed = include_perturbed
        self.max_components = max_components
        self.seds_options = seds_options
        self.random_state = random_state

    _parameter_constraints = {
        "n_components": K_CANDIDATES,
        "estimator": [Options(*ESTIMATORS)],
        "orientation": FLAG,
        "include_perturbed": FLAG,
        "max_components": POSITIVE_INT,
        "seds_options": [None, SEDS_OPTION_CONSTRAINTS],
        "random_state": RANDOM_STATE,
    }
    _state_spec = {"ds_": Nested("SEDS", "GMRDS"), **JOINT_STATE_SPEC}

    @classmethod
    def _check_parameter_relations(cls, params: dict[str, Any]) -> None:
        if params["estimator"] == "gmr":
            extra = set(params["seds_options"] or {}) - {"reg_covar", "max_iter"}
            if extra:
                raise ParameterError(f"ImplicitCouplingDS: seds_options must be a dict with keys among "
                                     f"['reg_covar', 'max_iter'] for estimator='gmr', got {params['seds_options']!r}")
            if isinstance(params["n_components"], (list, tuple)):
                raise ParameterError("ImplicitCouplingDS: candidate n_components (a sequence) need "
                                     "estimator='seds', got estimator='gmr'")

    @classmethod
    def _check_state_relations(cls, params: dict[str, Any], state: dict[str, Any], dims: dict[str, int]) -> None:
        check_joint_state(params, state)
        if type(state["ds_"]).__name__ != {"seds": "SEDS", "gmr": "GMRDS"}[params["estimator"]]:
            raise ParameterError(f"ds_ is a {type(state['ds_']).__name__}, estimator is {params['estimator']!r}")
        if state["ds_"].dim != dims["n"]:
            raise ParameterError(f"ds_ is {state['ds_'].dim}-D, the joint state has {dims['n']} dimensions")

    def _estimator(self) -> Callable[[DemoSet], MixtureDS]:
        """The fitting function of the joint mixture DS: ``fit(joint_demos) -> model``."""
        self._validate_params()
        options = {} if self.seds_options is None else self.seds_options
        if isinstance(self.n_components, (list, tuple)):
            return partial(fit_seds_choosing_k, self.n_components, max_components=self.max_components,
                           random_state=self.random_state, **options)
        cls = SEDS if self.estimator == "seds" else GMRDS
        return cls(self.n_components, max_components=self.max_components, random_state=self.random_state,
                   **options).fit

    def fit(self, demos: Any) -> ImplicitCouplingDS:
        """Fit the joint mixture DS on a :class:`graspds.data.ReachGraspDemoSet`;
        returns ``self``.

        Raises
        ------
        ParameterError
            A bad hyper-parameter.
        DemoError
            As :meth:`graspds.coupled.CDS.fit`.
        """
        fit_joint = self._estimator()
        demos = training_set("ImplicitCouplingDS", demos, bool(self.include_perturbed), bool(self.orientation))
        joint = demos.joint_demos()
        d_x = demos.hand_dim
        if demos.has_orientation and not self.orientation:
            keep = np.r_[0:d_x, d_x + 3:joint.dim]
            joint = DemoSet(tuple(Demo(d.t, d.x[:, keep], d.xdot[:, keep]) for d in joint),
                            np.zeros(keep.size), joint.frame, joint.name, end_atol=joint.end_atol)
        self.ds_ = fit_joint(joint)
        self.grasp_posture_ = np.array(demos.grasp_posture, dtype=np.float64)
        self.grasp_quat_ = np.array(demos.grasp_quat, dtype=np.float64)
        self.hand_dim_ = int(d_x)
        self.orientation_dim_ = 3 if self.orientation else 0
        self.n_fingers_ = int(demos.n_fingers)
        self.attractor_ = np.zeros(joint.dim)
        return self

    def _on_loaded(self) -> None:
        self.hand_dim_ = int(self.hand_dim_)
        self.orientation_dim_ = int(self.orientation_dim_)
        self.n_fingers_ = int(self.n_fingers_)

    def _velocity_batch(self, X: np.ndarray) -> np.ndarray:
        return self.ds_._velocity_batch(X)

    def _velocity_one(self, x: np.ndarray) -> np.ndarray:
        return self.ds_.step(x, 0.0)

    def _velocity_many(self, X: np.ndarray) -> np.ndarray:
        return self.ds_.velocity(X)

    def inferred_fingers(self, x: Any) -> np.ndarray:
        """The finger state the joint mixture associates with hand position(s) ``x``
        (d_x,) or (n, d_x): ``E[f | x]`` under the mixture's marginal over ``[x, f]``
        (GMR, thesis Eqs. (2.5)-(2.6), with the orientation and velocity dimensions
        marginalised out); returns (d_f,) or (n, d_f), relative to ``grasp_posture_``.

        The baseline's counterpart of :meth:`graspds.coupled.CDS.inferred_fingers`:
        the posture its own model holds for where the hand is, which its fingers
        rejoin after a perturbation if they rejoin at all.

        Raises
        ------
        NotFittedError
            Before ``fit``.
        ParameterError
            ``x`` is not finite or not of shape (d_x,) or (n, d_x).
        """
        self.check_fitted()
        X = np.asarray(x, dtype=np.float64)
        if X.ndim not in (1, 2) or X.shape[-1] != self.hand_dim_ or not np.all(np.isfinite(X)):
            raise ParameterError(f"ImplicitCouplingDS expects finite hand positions of shape "
                                 f"({self.hand_dim_},) or (n, {self.hand_dim_}); got {X.shape}")
        ds = self.ds_
        gmr = GMR(ds.priors_, ds.means_, ds.covariances_, np.arange(self.hand_dim_),
                  np.arange(self.finger_slice.start, self.finger_slice.stop))
        out = gmr.predict(np.atleast_2d(X))
        return out[0] if X.ndim == 1 else out

    def step(self, state: np.ndarray, dt: float) -> np.ndarray:
        """Closed-loop step: ``E[sdot | s]`` (dim,) from the compiled GMR kernel;
        ``dt`` is unused (kept for the policy contract)."""
        try:
            ds = self.ds_
        except AttributeError:
            self.check_fitted()
            raise
        return ds.step(state, dt)
