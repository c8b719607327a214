"""``ConstraintAwareDS``: the constraint-aware dynamical system on SE(3) (seed 001, Sec. II).

Fitting runs the paper's pipeline on a :class:`graspds.data.ToolUseDemoSet`:

1. graspable configurations and the grasp point (Eqs. (1), (5); :mod:`.graspable`);
2. relative states from the grasp on, ``d_bound`` (Eq. (3)) and the critical routes
   (Eq. (4); :mod:`.routes`);
3. the motion constraints, one GP per DoF (Eq. (6); :mod:`.motion_gp`), the via point
   (Eq. (5)) and the activation thresholds (Eqs. (8)-(10); :mod:`.learning`);
4. ``d_thrd`` and ``c_act``, when not given, by leave-one-success-out cross-validation
   (:mod:`.selection`);
5. the critical-region capsules (:mod:`.obstacles`).

The fitted model answers for any target pose ``(r_tar, R_tar)``; every relative state
goes through the map T of Eq. (2) with that target (:mod:`.activation`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from numbers import Integral, Real
from typing import Any

import numpy as np

from ..base import Model
from ..data.tool_use_demos import ToolUseDemoSet, check_rotations
from ..errors import DemoError, ParameterError
from ..fitted_state import Array, Optional
from ..fitted_state import Real as RealSpec
from ..geometry import exp_so3, log_so3, relative_state
from ..io import register_model
from ..params import FLAG, NONE, POSITIVE_INT, POSITIVE_REAL, RANDOM_STATE, Interval, Items
from .activation import ActivationLaw, activation_rollout_into, activation_step_into, desired_velocity_reference
from .centroid import mean_pose, weighted_state_centroid
from .graspable import grasp_interval, graspable_configurations
from .learning import learn_constraints, trace_cct
from .motion_gp import MotionGP, gp_cholesky, gp_predict
from .obstacles import Capsule, capsule_chain, world_capsules
from .retrace import retrace_step_into, retrace_velocity_reference
from .routes import route_distances, threshold_bound
from .selection import select_thresholds


@dataclass(frozen=True)
class PoseRollout:
    """A kinematic rollout of the constraint-aware DS.

    Attributes
    ----------
    t : (S,) ndarray
        Times (s) from 0.
    positions : (S, 3) ndarray
        End-effector positions (m, world).
    rotations : (S, 3, 3) ndarray
        End-effector orientations.
    active : (S,) bool ndarray
        Whether the CCT branch of Algorithm 1 was active at each sample.
    converged : bool
        The target was reached within the tolerances before ``max_steps``.
    """

    t: np.ndarray
    positions: np.ndarray
    rotations: np.ndarray
    active: np.ndarray
    converged: bool


@dataclass(frozen=True)
class CriticalRegion:
    """The CCT and its band (mean +- z sigma of the GPs) in the world frame, for plots.

    Attributes
    ----------
    positions : (m, 3) ndarray
        CCT positions (m).
    half_widths : (m, 3) ndarray
        ``z sigma`` of each positional DoF (m; world axes, as the relative position).
    rotations : (m, 3, 3) ndarray
        CCT orientations.
    angle_half_widths : (m, 3) ndarray
        ``z sigma`` of each rotation-vector DoF (rad, target frame).
    """

    positions: np.ndarray
    half_widths: np.ndarray
    rotations: np.ndarray
    angle_half_widths: np.ndarray


def _pose(r, R, what: str) -> tuple[np.ndarray, np.ndarray]:
    r = np.asarray(r, dtype=np.float64)
    R = np.asarray(R, dtype=np.float64)
    if r.shape != (3,) or R.shape != (3, 3) or not (np.all(np.isfinite(r)) and np.all(np.isfinite(R))):
        raise ParameterError(f"{what} must be a finite position (3,) and rotation (3, 3), got shapes "
                             f"{r.shape} and {R.shape}")
    try:
        check_rotations(R[None], f"{what} rotation", what)
    except DemoError as exc:
        raise ParameterError(str(exc)) from None
    return np.ascontiguousarray(r), np.ascontiguousarray(R)


@register_model
class ConstraintAwareDS(Model):
    """Constraint-aware dynamical system for tool-held, highly constrained tasks.

    Parameters
    ----------
    window : int
        ``N`` of Eq. (1), samples (choose it from the sampling rate so that it spans a
        sustained grasp, footnote 3; the defaults suit 50-100 Hz).
    epsilon : float
        GC threshold of Eq. (1c) (m + rad, the norm of ``Delta p_rel_tool``); above the
        noise floor of the (smoothed) tracked tool pose.
    d_thrd : float or None
        CC threshold of Eq. (4) (m + rad); None: chosen by cross-validation among
        ``d_thrd_fractions`` of ``d_bound``. Given, it is used as it is: above
        ``d_bound`` (Eq. (4b) asks for ``d_thrd <= d_bound``) or without fail
        demonstrations (``d_bound_`` is None) a ``UserWarning`` says so.
    c_act : float or None
        Activation constant of Algorithm 1; None: chosen by cross-validation among
        ``c_act_grid``. The paper keeps it in (0, 1]; larger values are allowed here
        because at the via point itself ``e_cct = r_act + xi_act`` exactly, so with
        ``c_act <= 1`` a robot converging onto the via point never activates.
    smoothing : int
        Samples of the moving average applied to the tool-relative poses before Eq. (1)
        (:mod:`.graspable`; 1: none).
    z_score : float
        Width of the critical configuration region, mean +- z sigma.
    dr_max, dxi_max : float
        Step bounds of Eqs. (13)-(14) (m, rad).
    gain : float
        ``k`` of Algorithm 1 (1/s).
    length_scale, signal_variance, noise : float
        GP kernel (Sec. IV: length scale and variance 1.0), noise variance.
    learn_hyperparameters : bool
        Optimise the kernel parameters per DoF (starting from the given ones).
    orientation_input_weight : float
        Scale ``w`` >= 0 of the orientation distance among the GP inputs,
        ``(|r - r_tar|, w |log(R^T R_tar)|)``: 1 is Eq. (6) as written, 0 makes the motion
        constraints a function of the distance to the target position alone
        (:func:`.motion_gp.gp_inputs` says when that matters).
    max_gp_points : int
        Most GP training points (evenly thinned CC pairs, :func:`.learning.gp_training_set`).
    avoid_regions : bool
        Modulate the via-point branch around the critical-region capsules.
    region_margin : float
        Added to the capsules' radii (m).
    c_act_grid : sequence of float
        Candidates of ``c_act`` for the cross-validation.
    d_thrd_fractions : sequence of float
        Candidates of ``d_thrd`` as fractions (0, 1] of ``d_bound``.
    cv_dt, cv_max_steps :
        Time step (s) and step limit of the cross-validation rollouts.
    random_state : None, int or Generator
        Seeds the hyper-parameter optimiser (``learn_hyperparameters=True``).

    Attributes
    ----------
    grasp_rel_ : (6,) ndarray
        Grasp point ``[r, xi]`` of the robot in the tool frame (Eq. (5) over GCs).
    via_rel_ : (6,) ndarray
        Relative via point (Eq. (5) over CCs).
    target_position_, target_rotation_ : (3,), (3, 3) ndarray
        Mean demonstrated target (``target_from_demos_``).
    gp_X_, gp_Y_, gp_alpha_ : (n, 2), (n, 6), (n, 6) ndarray
    gp_length_scale_, gp_signal_variance_, gp_noise_ : (6,) ndarray
        The motion constraints (:class:`.motion_gp.MotionGP`).
    r_act_, xi_act_, r_thrd_ : float
        Eq. (10).
    d_bound_ : float or None
        Eq. (3); None without fail demonstrations.
    d_thrd_, c_act_ : float
        The thresholds used (given or chosen).
    capsules_ : (K, 7) ndarray
        Relative critical-region capsules ``[a, b, radius]`` (:mod:`.obstacles`).
    cv_table_ : (m, 4) ndarray
        Rows ``(d_thrd, c_act, mean score, full-data check)`` of the cross-validation
        (:func:`.selection.select_thresholds`; m = 0 when both thresholds were given).
    """

    _fitted_attributes = ("grasp_rel_", "via_rel_", "target_position_", "target_rotation_", "gp_X_", "gp_Y_",
                          "gp_alpha_", "gp_length_scale_", "gp_signal_variance_", "gp_noise_", "r_act_", "xi_act_",
                          "r_thrd_", "d_bound_", "d_thrd_", "c_act_", "capsules_", "cv_table_")
    _parameter_constraints = {
        "window": POSITIVE_INT,
        "epsilon": POSITIVE_REAL,
        "d_thrd": [NONE, *POSITIVE_REAL],
        "c_act": [NONE, *POSITIVE_REAL],
        "smoothing": [Interval(Integral, 1, 1000)],
        "z_score": POSITIVE_REAL,
        "dr_max": POSITIVE_REAL,
        "dxi_max": POSITIVE_REAL,
        "gain": POSITIVE_REAL,
        "length_scale": POSITIVE_REAL,
        "signal_variance": POSITIVE_REAL,
        "noise": POSITIVE_REAL,
        "learn_hyperparameters": FLAG,
        "orientation_input_weight": [Interval(Real, 0, None, closed="left")],
        "max_gp_points": [Interval(Integral, 2, 20_000)],
        "avoid_regions": FLAG,
        "region_margin": [Interval(Real, 0, None)],
        "c_act_grid": [Items([Interval(Real, 0, None, closed="neither")], max_length=50)],
        "d_thrd_fractions": [Items([Interval(Real, 0, 1, closed="right")], max_length=20)],
        "cv_dt": POSITIVE_REAL,
        "cv_max_steps": [Interval(Integral, 1, 100_000)],
        "random_state": RANDOM_STATE,
    }
    _state_spec = {
        "grasp_rel_": Array((6,)),
        "via_rel_": Array((6,)),
        "target_position_": Array((3,)),
        "target_rotation_": Array((3, 3)),
        "gp_X_": Array(("n", 2)),
        "gp_Y_": Array(("n", 6)),
        "gp_alpha_": Array(("n", 6)),
        "gp_length_scale_": Array((6,)),
        "gp_signal_variance_": Array((6,)),
        "gp_noise_": Array((6,)),
        "r_act_": RealSpec(),
        "xi_act_": RealSpec(),
        "r_thrd_": RealSpec(),
        "d_bound_": Optional(RealSpec()),
        "d_thrd_": RealSpec(),
        "c_act_": RealSpec(),
        "capsules_": Array(("K", 7)),
        "cv_table_": Array(("m", 4), finite=False),  # NaN: full-data check not tried
    }

    @classmethod
    def _check_state_relations(cls, params: dict[str, Any], state: dict[str, Any], dims: dict[str, int]) -> None:
        if dims["n"] < 1:
            raise ParameterError("the motion-constraint GP has no training points")
        for name in ("gp_length_scale_", "gp_signal_variance_", "gp_noise_"):
            if not np.all(state[name] > 0):
                raise ParameterError(f"{name} must be positive")
        if np.any(state["capsules_"][:, 6] <= 0):
            raise ParameterError("capsule radii must be positive")
        try:
            check_rotations(state["target_rotation_"][None], "target_rotation_", "state")
        except DemoError as exc:
            raise ParameterError(str(exc)) from None

    def __init__(self, window: int = 20, epsilon: float = 0.015, d_thrd: float | None = None,
                 c_act: float | None = None, *, smoothing: int = 21, z_score: float = 2.0, dr_max: float = 0.01,
                 dxi_max: float = 0.05, gain: float = 10.0, length_scale: float = 1.0,
                 signal_variance: float = 1.0, noise: float = 1e-5, learn_hyperparameters: bool = False,
                 orientation_input_weight: float = 1.0,
                 max_gp_points: int = 300,
                 avoid_regions: bool = False, region_margin: float = 0.0,
                 c_act_grid: tuple[float, ...] = (0.8, 1.0, 1.25, 1.5, 2.0, 3.0),
                 d_thrd_fractions: tuple[float, ...] = (0.25, 0.5, 0.75, 1.0), cv_dt: float = 0.01,
                 cv_max_steps: int = 3000, random_state=None) -> None:
        self.window = window
        self.epsilon = epsilon
        self.d_thrd = d_thrd
        self.c_act = c_act
        self.smoothing = smoothing
        self.z_score = z_score
        self.dr_max = dr_max
        self.dxi_max = dxi_max
        self.gain = gain
        self.length_scale = length_scale
        self.signal_variance = signal_variance
        self.noise = noise
        self.learn_hyperparameters = learn_hyperparameters
        self.orientation_input_weight = orientation_input_weight
        self.max_gp_points = max_gp_points
        self.avoid_regions = avoid_regions
        self.region_margin = region_margin
        self.c_act_grid = c_act_grid
        self.d_thrd_fractions = d_thrd_fractions
        self.cv_dt = cv_dt
        self.cv_max_steps = cv_max_steps
        self.random_state = random_state

    # ------------------------------------------------------------------ fitting
    def _gp_options(self) -> dict[str, Any]:
        seed = self.random_state
        if isinstance(seed, np.random.Generator):  # scikit-learn takes integer seeds
            seed = int(seed.integers(2**31 - 1))
        return dict(length_scale=float(self.length_scale), signal_variance=float(self.signal_variance),
                    noise=float(self.noise), learn=bool(self.learn_hyperparameters),
                    max_points=int(self.max_gp_points), random_state=seed,
                    input_weight=float(self.orientation_input_weight))

    def fit(self, demos: ToolUseDemoSet, y: Any = None) -> ConstraintAwareDS:
        """Learn the constraints from success and fail demonstrations; returns ``self``.

        Raises
        ------
        DemoError
            Not a ToolUseDemoSet; fewer than two success demonstrations; a success
            demonstration without a stable grasp (no GC sample, Eq. (1)); no fail
            demonstration while ``d_thrd`` is None (Eq. (3) needs one).
        ParameterError
            A bad hyper-parameter.
        """
        self._validate_params()
        if not isinstance(demos, ToolUseDemoSet):
            raise DemoError(f"ConstraintAwareDS.fit takes a ToolUseDemoSet (robot and tool poses of success "
                            f"and fail demonstrations), got {type(demos).__name__}")
        if y is not None:
            raise ParameterError("ConstraintAwareDS.fit takes the demonstrations only (no y)")
        successes, failures = demos.successes, demos.failures
        if len(successes) < 2:
            raise DemoError(f"demo set {demos.name!r} has {len(successes)} success demonstration(s); the "
                            "critical routes (Eq. (4)) need at least 2")
        window, eps, smoothing = int(self.window), float(self.epsilon), int(self.smoothing)
        gcs = [graspable_configurations(d, window, eps, smoothing) for d in successes]
        grasp_rel = weighted_state_centroid(np.stack([gc[0] for gc, _ in gcs]))
        success_rel = [d.relative_states()[s:] for d, (_, s) in zip(successes, gcs)]
        r_tar, R_tar = mean_pose(np.stack([d.robot_position[-1] for d in successes]),
                                 np.stack([d.robot_rotation[-1] for d in successes]))
        fail_rel = []
        for d in failures:
            run = grasp_interval(d, window, eps, smoothing)
            s = 0 if run is None else run[0]
            fail_rel.append(relative_state(d.robot_position[s:], d.robot_rotation[s:], r_tar, R_tar))
        if failures:
            d_bound = threshold_bound(success_rel, fail_rel)
        elif self.d_thrd is None:
            raise DemoError(f"demo set {demos.name!r} has no fail demonstration, so d_bound (Eq. (3)) and the "
                            "automatic d_thrd are undefined; record fail demonstrations or pass d_thrd")
        else:
            d_bound = None
            warnings.warn(f"no fail demonstrations: d_thrd={self.d_thrd:g} is used without the bound d_bound "
                          "of Eq. (3) (d_bound_ is None)", UserWarning, stacklevel=2)
        if self.d_thrd is not None and d_bound is not None and self.d_thrd > d_bound:
            warnings.warn(f"d_thrd={self.d_thrd:g} exceeds d_bound={d_bound:.4g} (Eq. (4b) asks for d_thrd <= "
                          "d_bound); it is used as given. Fail demonstrations that share their non-critical "
                          "part with the successes make d_bound small (Eq. (3) takes their closest approach)",
                          UserWarning, stacklevel=2)
        gp_options = self._gp_options()
        d_candidates = ([float(self.d_thrd)] if self.d_thrd is not None
                        else [f * d_bound for f in self.d_thrd_fractions])
        c_candidates = [float(self.c_act)] if self.c_act is not None else [float(c) for c in self.c_act_grid]
        if len(d_candidates) == 1 and len(c_candidates) == 1:
            d_thrd, c_act, table = d_candidates[0], c_candidates[0], np.zeros((0, 4))
        else:
            held_out = [(d.robot_position[s:], d.robot_rotation[s:]) for d, (_, s) in zip(successes, gcs)]
            d_thrd, c_act, table = select_thresholds(
                success_rel, held_out, (r_tar, R_tar), d_candidates, c_candidates, gp_options,
                self._law_options(), float(self.cv_dt), int(self.cv_max_steps))
        learned = learn_constraints(success_rel, route_distances(success_rel), d_thrd, **gp_options)
        self.grasp_rel_ = grasp_rel
        self.via_rel_ = learned.via_rel
        self.target_position_, self.target_rotation_ = r_tar, R_tar
        gp = learned.gp
        self.gp_X_, self.gp_Y_, self.gp_alpha_ = gp.X, gp.Y, gp.alpha
        self.gp_length_scale_, self.gp_signal_variance_, self.gp_noise_ = (
            gp.length_scale, gp.signal_variance, gp.noise)
        self.r_act_, self.xi_act_, self.r_thrd_ = learned.r_act, learned.xi_act, learned.r_thrd
        self.d_bound_, self.d_thrd_, self.c_act_ = d_bound, float(d_thrd), float(c_act)
        self.cv_table_ = table
        self.capsules_ = self._capsules(gp, learned.via_rel)
        self._on_loaded()
        return self

    def _law_options(self) -> dict[str, float]:
        return dict(dr_max=float(self.dr_max), dxi_max=float(self.dxi_max), gain=float(self.gain))

    def _capsules(self, gp: MotionGP, via_rel: np.ndarray) -> np.ndarray:
        inputs, states = trace_cct(gp, via_rel)
        _, std = gp_predict(gp, inputs, gp_cholesky(gp))
        radii = float(self.z_score) * std[:, :3].max(axis=1) + float(self.region_margin)
        return capsule_chain(states[:, :3], radii, via_rel[:3], clearance=float(radii.max()))

    def _on_loaded(self) -> None:
        self._gp = MotionGP(*(np.ascontiguousarray(getattr(self, f"gp_{k}_"), dtype=np.float64)
                              for k in ("X", "Y", "alpha", "length_scale", "signal_variance", "noise")),
                           input_weight=float(self.orientation_input_weight))
        if self._gp.Y.shape != self._gp.X.shape[:1] + (6,) or self._gp.alpha.shape != self._gp.Y.shape:
            raise ValueError(f"GP arrays disagree: X {self._gp.X.shape}, Y {self._gp.Y.shape}, "
                             f"alpha {self._gp.alpha.shape}")
        self._cholesky = None
        self._law = ActivationLaw(self._gp, np.asarray(self.via_rel_, dtype=np.float64), float(self.r_act_),
                                  float(self.xi_act_), float(self.r_thrd_), float(self.c_act_),
                                  float(self.dr_max), float(self.dxi_max), float(self.gain),
                                  np.asarray(self.capsules_, dtype=np.float64) if self.avoid_regions
                                  else np.zeros((0, 7)))
        self._packed = self._law.packed()
        r, R = np.ascontiguousarray(self.target_position_), np.ascontiguousarray(self.target_rotation_)
        self.step_pose(r, R, r, R)  # warm up the compiled path
        self.rollout_pose(r, R, r, R, 0.01, 1)

    # ------------------------------------------------------------------ queries
    @property
    def law_(self) -> ActivationLaw:
        """The fitted Algorithm 1 (:class:`.activation.ActivationLaw`)."""
        self.check_fitted()
        return self._law

    @property
    def target_from_demos_(self) -> tuple[np.ndarray, np.ndarray]:
        """Mean demonstrated target pose ``(r (3,), R (3, 3))``."""
        self.check_fitted()
        return self.target_position_.copy(), self.target_rotation_.copy()

    def grasp_pose(self, tool_position, tool_rotation) -> tuple[np.ndarray, np.ndarray]:
        """World end-effector pose ``(r (3,), R (3, 3))`` that grasps a tool seen at
        ``(tool_position, tool_rotation)``: the inverse of Sec. II-A's relative pose,
        ``r = r_tool - R_tool r_grasp``, ``R = R_tool exp(xi_grasp)``."""
        self.check_fitted()
        r_tool, R_tool = _pose(tool_position, tool_rotation, "tool pose")
        return r_tool - R_tool @ self.grasp_rel_[:3], R_tool @ exp_so3(self.grasp_rel_[3:])

    def via_pose(self, r_tar, R_tar, reverse: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """World via point ``T(p_via_rel)`` (Eq. (2)) for the target; ``reverse``: of the
        reversed task (``T(-p_via_rel)``, Eq. (7))."""
        self.check_fitted()
        r_tar, R_tar = _pose(r_tar, R_tar, "target pose")
        p = -self.via_rel_ if reverse else self.via_rel_
        return r_tar - p[:3], R_tar @ exp_so3(p[3:]).T

    def step_pose(self, r_cur, R_cur, r_tar, R_tar, reverse: bool = False) -> tuple[np.ndarray, np.ndarray, bool]:
        """One step of Algorithm 1 (compiled): ``(v (3,) m/s world, omega (3,) rad/s
        world frame, active)``. Integrate as ``r += dt v``, ``R = exp(dt omega) R``
        (``= R exp(dt R^T omega)``, Algorithm 1's body-frame update).

        Inputs are used as given (float64 contiguous arrays are not copied; they are
        not checked, for speed: use :meth:`desired_velocity` for checked queries).
        """
        v, w = np.empty(3), np.empty(3)
        try:
            packed = self._packed
        except AttributeError:
            self.check_fitted()
            raise
        active = activation_step_into(np.asarray(r_cur, dtype=np.float64), np.asarray(R_cur, dtype=np.float64),
                                      np.asarray(r_tar, dtype=np.float64), np.asarray(R_tar, dtype=np.float64),
                                      -1.0 if reverse else 1.0, *packed, v, w)
        return v, w, bool(active)

    def retrace_step_pose(self, r_cur, R_cur, r_tar, R_tar) -> tuple[np.ndarray, np.ndarray]:
        """The reversed task along the route (:mod:`.retrace`): ``(v (3,) m/s, omega (3,)
        rad/s)``, world frame, leaving the *forward* target ``(r_tar, R_tar)`` along the
        CCT towards the via point. Unlike ``reverse=True`` (Eq. (7), a mirror image of the
        route), it retraces curved routes. Compiled; inputs are not checked."""
        try:
            X, alpha, kern, shared, via_rel, law, _ = self._packed
        except AttributeError:
            self.check_fitted()
            raise
        v, w = np.empty(3), np.empty(3)
        retrace_step_into(np.asarray(r_cur, dtype=np.float64), np.asarray(R_cur, dtype=np.float64),
                          np.asarray(r_tar, dtype=np.float64), np.asarray(R_tar, dtype=np.float64),
                          X, alpha, kern, shared, via_rel, law, v, w)
        return v, w

    def retrace_velocity(self, r_cur, R_cur, r_tar, R_tar) -> tuple[np.ndarray, np.ndarray]:
        """NumPy reference of :meth:`retrace_step_pose`, vectorised over ``r_cur`` (n, 3),
        ``R_cur`` (n, 3, 3)."""
        self.check_fitted()
        r_tar, R_tar = _pose(r_tar, R_tar, "target pose")
        return retrace_velocity_reference(self._law, r_cur, R_cur, r_tar, R_tar)

    def desired_velocity(self, r_cur, R_cur, r_tar, R_tar, reverse: bool = False
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """NumPy reference of :meth:`step_pose`, vectorised over poses ``r_cur`` (n, 3),
        ``R_cur`` (n, 3, 3): ``v`` (n, 3), ``omega`` (n, 3), ``active`` (n,)."""
        self.check_fitted()
        r_tar, R_tar = _pose(r_tar, R_tar, "target pose")
        return desired_velocity_reference(self._law, r_cur, R_cur, r_tar, R_tar, reverse)

    def rollout_pose(self, r0, R0, r_tar, R_tar, dt: float, max_steps: int, reverse: bool = False,
                     tol: float = 1e-3, angle_tol: float = 1e-2) -> PoseRollout:
        """Kinematic integration of :meth:`step_pose` from ``(r0, R0)`` (compiled), for
        at most ``max_steps`` steps of ``dt`` s, until the target is within ``tol`` m
        and ``angle_tol`` rad."""
        self.check_fitted()
        r0, R0 = _pose(r0, R0, "initial pose")
        r_tar, R_tar = _pose(r_tar, R_tar, "target pose")
        if not (dt > 0 and np.isfinite(dt)) or int(max_steps) < 0:
            raise ParameterError(f"rollout_pose needs dt > 0 and max_steps >= 0, got {dt}, {max_steps}")
        S = int(max_steps) + 1
        pos, rot, act = np.empty((S, 3)), np.empty((S, 3, 3)), np.zeros(S, dtype=np.bool_)
        n = activation_rollout_into(r0, R0, r_tar, R_tar, -1.0 if reverse else 1.0, *self._packed, float(dt),
                                    float(tol), float(angle_tol), pos, rot, act)
        last_r, last_R = pos[n - 1], rot[n - 1]
        converged = (np.linalg.norm(last_r - r_tar) < tol
                     and np.linalg.norm(log_so3(last_R.T @ R_tar)) < angle_tol)
        return PoseRollout(np.arange(n) * float(dt), pos[:n], rot[:n], act[:n], bool(converged))

    def critical_region(self, r_tar, R_tar, z: float | None = None, reverse: bool = False) -> CriticalRegion:
        """The CCT traced from the via point through the GPs (:func:`.learning.trace_cct`)
        and its band ``z sigma`` (``z_score`` if None), in the world frame of the target."""
        self.check_fitted()
        r_tar, R_tar = _pose(r_tar, R_tar, "target pose")
        z = float(self.z_score if z is None else z)
        if self._cholesky is None:
            self._cholesky = gp_cholesky(self._gp)
        inputs, states = trace_cct(self._gp, self.via_rel_)
        _, std = gp_predict(self._gp, inputs, self._cholesky)
        p = -states if reverse else states
        return CriticalRegion(r_tar - p[:, :3], z * std[:, :3], R_tar @ np.swapaxes(exp_so3(p[:, 3:]), 1, 2),
                              z * std[:, 3:])

    def region_obstacles(self, r_tar, reverse: bool = False) -> list[Capsule]:
        """The critical-region capsules in the world frame for the target position
        ``r_tar`` (3,) (the relative positions are in {s}, Eq. (2): the target's
        orientation does not move them)."""
        self.check_fitted()
        r_tar = np.asarray(r_tar, dtype=np.float64)
        if r_tar.shape != (3,) or not np.all(np.isfinite(r_tar)):
            raise ParameterError(f"r_tar must be a finite (3,) position, got shape {r_tar.shape}")
        return world_capsules(self.capsules_, r_tar, -1.0 if reverse else 1.0)


__all__ = ["ConstraintAwareDS", "CriticalRegion", "PoseRollout"]
