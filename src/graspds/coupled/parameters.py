"""``alpha`` and ``beta`` from perturbed demonstrations (thesis Sec. 2.5.2, Figs. 2.11-2.12).

Two estimates, as in the thesis:

1. :func:`fit_coupling_grid` — per perturbed demonstration, the ``(alpha, beta)``
   whose finger response best fits the recorded one: the recorded hand path is
   replayed, the finger slave of the CDS runs from the recorded fingers at the
   perturbation time ``T_p``, and the fit is the absolute finger error summed over
   joints and samples from ``T_p`` to the end (Fig. 2.12). The thesis reads the
   optimum off the grid; here the best grid cells also seed a continuous search
   (Nelder-Mead on log alpha, log beta, up to ``REFINE_REACH`` times beyond the
   grid's edges), so the optimum is not tied to the grid's resolution or range.
2. :class:`CouplingFromHandSpeed` — the linear relations of Fig. 2.11: the grid
   optima regressed on the mean hand speed before the perturbation, which then
   predict ``alpha`` and ``beta`` of a new trial from its pre-perturbation speed.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..base import Model
from ..data import Demo, ReachGraspDemoSet
from ..data.reach_grasp_demos import pre_perturbation_speed
from ..errors import ConvergenceWarning, DemoError, ParameterError
from ..fitted_state import Array, Real
from ..io import register_model
from ..params import POSITIVE_REAL, Options
from .algorithm import replay_fingers, substep_count
from .cds import CDS, check_gains


REFINE_STARTS = 3
"""Best grid cells that seed the continuous search of each demo's optimum."""
REFINE_REACH = 10.0
"""The continuous search may leave the grid by this factor in alpha and in beta."""
REFINE_MAX_EVALUATIONS = 60
"""Replays per Nelder-Mead start."""


@dataclass(frozen=True)
class CouplingGrid:
    """Result of :func:`fit_coupling_grid`; one entry per perturbed demo, in set order.

    Attributes
    ----------
    alphas : (A,) ndarray
        Grid of ``alpha``.
    betas : (B,) ndarray
        Grid of ``beta``.
    errors : (n, A, B) ndarray
        Absolute finger error summed over joints and samples from ``T_p`` to the end
        of each demo (curl units x samples).
    best_alpha, best_beta : (n,) ndarray
        Optimum of each demo: the continuous search's when ``refine`` was on (never
        worse than the grid's), else the grid's.
    best_error : (n,) ndarray
        Finger error at ``(best_alpha, best_beta)``.
    demo_index : (n,) int ndarray
        0-based index of each perturbed demo in the given set.
    hand_speed : (n,) ndarray
        Mean hand speed before ``T_p`` (:func:`pre_perturbation_speed`), m/s.
    """

    alphas: np.ndarray
    betas: np.ndarray
    errors: np.ndarray
    best_alpha: np.ndarray
    best_beta: np.ndarray
    best_error: np.ndarray
    demo_index: np.ndarray
    hand_speed: np.ndarray


def _grid(values: Any, name: str) -> np.ndarray:
    a = np.asarray(values, dtype=np.float64).reshape(-1)
    if a.size == 0 or not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ParameterError(f"fit_coupling_grid: {name} must be a non-empty sequence of finite numbers > 0, "
                             f"got {values!r}")
    return a


def finger_replay(cds: CDS, demo: Demo, t_p: float, alphas: np.ndarray, betas: np.ndarray) -> np.ndarray:
    """Finger slave of ``cds`` along the recorded hand path of ``demo`` from ``T_p``.

    For every ``(alpha, beta)`` pair: ``f(k0)`` is the recorded finger state at the
    first sample ``k0`` with ``t >= T_p``, and Algorithm 2.1's finger update
    ``f <- f + h alpha E[df | beta (f - E[f | Psi(x')])]`` runs on the recorded hand
    positions ``x'`` (the updated ones, ``x(k+1)``;
    :func:`graspds.coupled.algorithm.replay_fingers`). Each recorded interval ``dt_k``
    is split into ``n`` Euler sub-steps ``h = dt_k / n`` on the linearly interpolated
    hand path, ``n`` from the sub-step rule
    (:func:`graspds.coupled.algorithm.substep_count`) for the longest interval at that
    ``(alpha, beta)``: ``n = 1`` (the literal algorithm on the recorded samples)
    whenever the recording is fine enough, otherwise a large ``alpha beta`` would make
    the replay diverge numerically rather than fit badly.

    Returns
    -------
    (A, B, T - k0, d_f) ndarray
        Model fingers relative to ``cds.grasp_posture_`` at the recorded samples.
    """
    t = demo.t
    k0 = int(np.searchsorted(t, t_p, side="left"))
    hand_limit, slave_limit = cds._euler_limits
    A, B = np.meshgrid(alphas, betas, indexing="ij")
    a_all, b_all = A.ravel(), B.ravel()
    steps = np.diff(t[k0:])
    n_sub = substep_count(steps.max(initial=0.0), np.minimum(hand_limit, slave_limit / (a_all * b_all)))
    f0 = demo.channels["fingers"][k0] - cds.grasp_posture_
    out = np.empty((a_all.size, len(t) - k0, f0.size))
    for n in np.unique(n_sub):
        rows = np.flatnonzero(n_sub == n)
        frac = np.arange(1, n + 1) / n
        path = demo.x[k0:-1, None, :] + frac[None, :, None] * (demo.x[k0 + 1:, None, :] - demo.x[k0:-1, None, :])
        out[rows] = replay_fingers(cds, path, steps / n, f0, a_all[rows], b_all[rows])
    return out.reshape(len(alphas), len(betas), len(t) - k0, -1)


def replay_error(cds: CDS, demo: Demo, t_p: float, alphas: Any, betas: Any) -> np.ndarray:
    """Finger error of Fig. 2.12 for every ``(alpha, beta)`` pair of the grid, (A, B):
    absolute difference of :func:`finger_replay` and the recorded fingers, summed over
    joints and samples from ``T_p`` on."""
    k0 = int(np.searchsorted(demo.t, t_p, side="left"))
    model = finger_replay(cds, demo, t_p, np.atleast_1d(alphas), np.atleast_1d(betas))
    recorded = demo.channels["fingers"][k0:] - cds.grasp_posture_
    return np.abs(model - recorded[None, None]).sum(axis=(2, 3))


def _refine(cds: CDS, demo: Demo, t_p: float, errors: np.ndarray, alphas: np.ndarray,
            betas: np.ndarray) -> tuple[float, float, float]:
    """Continuous search of one demo's optimum from its best grid cells (log space)."""
    from scipy.optimize import minimize

    lo = np.log([alphas.min() / REFINE_REACH, betas.min() / REFINE_REACH])
    hi = np.log([alphas.max() * REFINE_REACH, betas.max() * REFINE_REACH])

    def error(z: np.ndarray) -> float:
        a, b = np.exp(np.clip(z, lo, hi))
        return float(replay_error(cds, demo, t_p, a, b)[0, 0])

    flat = np.argsort(errors, axis=None)[:REFINE_STARTS]
    best_err = float(errors.min())
    ia, ib = np.unravel_index(int(flat[0]), errors.shape)
    best = (float(alphas[ia]), float(betas[ib]))
    for cell in flat:
        ia, ib = np.unravel_index(int(cell), errors.shape)
        z0 = np.log([alphas[ia], betas[ib]])
        res = minimize(error, z0, method="Nelder-Mead",
                       options={"maxfev": REFINE_MAX_EVALUATIONS, "xatol": 1e-3, "fatol": 1e-6,
                                "initial_simplex": [z0, z0 + [0.3, 0.0], z0 + [0.0, 0.3]]})
        if res.fun < best_err:
            best_err = float(res.fun)
            best = tuple(float(v) for v in np.exp(np.clip(res.x, lo, hi)))
    return best[0], best[1], best_err


def fit_coupling_grid(cds: CDS, demos: ReachGraspDemoSet, alphas: Any, betas: Any,
                      refine: bool = True) -> CouplingGrid:
    """Grid search of ``alpha``, ``beta`` per perturbed demo (thesis Sec. 2.5.2, Fig. 2.12).

    Parameters
    ----------
    cds : CDS
        A fitted model (its own ``alpha`` and ``beta`` are not used).
    demos : ReachGraspDemoSet
        Demonstrations; those with a perturbation time are scored, the others
        skipped. Hand positions in the frame of the final target; fingers absolute,
        taken relative to the model's ``grasp_posture_``. Only the fingers are
        scored (the orientation slave is not replayed). See :func:`finger_replay`.
    alphas, betas : sequence of float
        Grid values, each ``> 0``.
    refine : bool, default True
        Search each demo's optimum continuously from its best grid cells (see the
        module docstring); False keeps the thesis' grid optimum.

    Returns
    -------
    CouplingGrid

    Raises
    ------
    ParameterError
        A bad grid, an unfitted model.
    DemoError
        Not a ReachGraspDemoSet, no perturbed demo, a finger or hand dimension that
        differs from the model's.
    """
    cds.check_fitted()
    alphas, betas = _grid(alphas, "alphas"), _grid(betas, "betas")
    if not isinstance(demos, ReachGraspDemoSet):
        raise DemoError(f"fit_coupling_grid takes a ReachGraspDemoSet, got {type(demos).__name__}")
    if demos.n_fingers != cds.n_fingers_ or demos.hand_dim != cds.hand_dim_:
        raise DemoError(f"fit_coupling_grid: the demos have hand dimension {demos.hand_dim} and {demos.n_fingers} "
                        f"finger joints, the model {cds.hand_dim_} and {cds.n_fingers_}")
    index = [i for i, tp in enumerate(demos.perturbation_times) if tp is not None]
    if not index:
        raise DemoError("fit_coupling_grid: no demo has a perturbation time; pass perturbed demos")
    errors, speeds, optima = [], [], []
    for i in index:
        demo, t_p = demos[i], demos.perturbation_times[i]
        E_i = replay_error(cds, demo, t_p, alphas, betas)
        errors.append(E_i)
        speeds.append(pre_perturbation_speed(demo, t_p))
        if refine:
            optima.append(_refine(cds, demo, t_p, E_i, alphas, betas))
        else:
            ia, ib = np.unravel_index(int(E_i.argmin()), E_i.shape)
            optima.append((float(alphas[ia]), float(betas[ib]), float(E_i.min())))
    best_alpha, best_beta, best_error = (np.asarray(v) for v in zip(*optima))
    return CouplingGrid(alphas, betas, np.asarray(errors), best_alpha, best_beta, best_error,
                        np.asarray(index, dtype=np.int64), np.asarray(speeds))


@register_model
class CouplingFromHandSpeed(Model):
    """Relations of thesis Fig. 2.11: ``alpha`` and ``beta`` from the mean hand speed
    before a perturbation.

    Fitted by least squares to the grid optima of perturbed demos
    (:func:`fit_coupling_grid`); the thesis found such relations per subject (the
    faster the hand, the smaller the reopening). Two forms:

    * ``"log-linear"`` (default): ``log alpha = a_0 + a_1 v``, ``log beta = b_0 + b_1 v``.
      The predictions are positive at every speed, as ``alpha``, ``beta`` must be
      (Appendix A.1), so no floor is ever needed.
    * ``"linear"``: ``alpha = a_0 + a_1 v``, ``beta = b_0 + b_1 v``, the straight lines
      the thesis drew. Outside the fitted speed range a line can fall below zero; a
      prediction below ``floor`` is raised to it with a
      :class:`graspds.errors.ConvergenceWarning`.

    Parameters
    ----------
    form : {"log-linear", "linear"}
        Which relation (above).
    floor : float
        Smallest value the ``"linear"`` form's :meth:`predict` returns.

    Attributes
    ----------
    alpha_coef_, beta_coef_ : (2,) ndarray
        ``(intercept, slope)`` of each relation (slope in 1 / (m/s); of the logarithm
        for ``"log-linear"``).
    alpha_r_, beta_r_ : float
        Pearson correlation of the speed with the fitted quantity (``alpha`` or
        ``log alpha``; NaN when a variable is constant).
    """

    _fitted_attributes = ("alpha_coef_", "beta_coef_", "alpha_r_", "beta_r_")
    _parameter_constraints = {"form": [Options("log-linear", "linear")], "floor": POSITIVE_REAL}
    _state_spec = {"alpha_coef_": Array((2,)), "beta_coef_": Array((2,)),
                   "alpha_r_": Real(finite=False), "beta_r_": Real(finite=False)}

    def __init__(self, form: str = "log-linear", floor: float = 1e-3) -> None:
        self.form = form
        self.floor = floor

    def fit(self, hand_speed: Any, alpha: Any, beta: Any) -> CouplingFromHandSpeed:
        """Fit both lines to ``n >= 2`` trials: speeds (m/s), grid optima; returns ``self``.

        Raises
        ------
        ParameterError
            Arrays of different lengths, fewer than 2 trials, non-finite values, all
            speeds equal, ``alpha``/``beta`` <= 0, or a bad ``floor``.
        """
        self._validate_params()
        v, a, b = (np.asarray(z, dtype=np.float64).reshape(-1) for z in (hand_speed, alpha, beta))
        if not (v.size == a.size == b.size) or v.size < 2:
            raise ParameterError(f"CouplingFromHandSpeed.fit: need n >= 2 trials with one speed, alpha and beta "
                                 f"each; got {v.size}, {a.size}, {b.size}")
        if not (np.all(np.isfinite(v)) and np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
            raise ParameterError("CouplingFromHandSpeed.fit: values must be finite")
        for i in range(v.size):
            check_gains(f"CouplingFromHandSpeed.fit (trial {i})", a[i], b[i])
        if np.ptp(v) == 0:
            raise ParameterError("CouplingFromHandSpeed.fit: all hand speeds are equal; no relation to fit")
        design = np.column_stack([np.ones_like(v), v])
        if self.form == "log-linear":
            a, b = np.log(a), np.log(b)
        self.alpha_coef_ = np.linalg.lstsq(design, a, rcond=None)[0]
        self.beta_coef_ = np.linalg.lstsq(design, b, rcond=None)[0]
        with np.errstate(invalid="ignore", divide="ignore"):
            self.alpha_r_ = float(np.corrcoef(v, a)[0, 1]) if np.ptp(a) > 0 else float("nan")
            self.beta_r_ = float(np.corrcoef(v, b)[0, 1]) if np.ptp(b) > 0 else float("nan")
        return self

    def predict(self, hand_speed: Any) -> tuple[np.ndarray, np.ndarray]:
        """``(alpha, beta)`` for pre-perturbation hand speed(s) (m/s); arrays shaped as
        ``hand_speed`` (0-d arrays for a scalar)."""
        self.check_fitted()
        v = np.asarray(hand_speed, dtype=np.float64)
        if not np.all(np.isfinite(v)):
            raise ParameterError("CouplingFromHandSpeed.predict: hand speeds must be finite")
        out = []
        for name, (c0, c1) in (("alpha", self.alpha_coef_), ("beta", self.beta_coef_)):
            if self.form == "log-linear":
                out.append(np.exp(c0 + c1 * v))
                continue
            value = c0 + c1 * v
            if np.any(value < self.floor):
                warnings.warn(f"CouplingFromHandSpeed: predicted {name} below floor={self.floor:g} for hand speed(s) "
                              f"{v[value < self.floor]!r}; raised to the floor (outside the fitted speed range?)",
                              ConvergenceWarning, stacklevel=2)
                value = np.maximum(value, self.floor)
            out.append(value)
        return out[0], out[1]
