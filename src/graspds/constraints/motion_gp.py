"""Motion constraints: one Gaussian process per degree of freedom of the relative next
state (Eq. (6)), and the critical configuration region as mean +- z sigma.

Constraint paper (seed 001, Sec. II-C). For a CC sample ``p_rel = [r_rel, xi_rel]`` the
GP input is its distance to the target, ``x = (|r_rel|, |xi_rel|)`` = ``(|r - r_tar|,
|log(R^T R_tar)|)`` (m, rad), and the outputs are the six coordinates of the *next*
sample's relative state (m and rad), so ``GPR(x)`` is the critical configuration
trajectory (CCT) one step ahead of ``x``. Reversal (Eq. (7)) negates the outputs; it
is applied by the callers (:mod:`.activation`), the GP itself is not changed.

Each DoF ``d`` is an exact GP (scikit-learn's ``GaussianProcessRegressor``, zero prior
mean, no output normalisation) with the kernel

    k_d(x, x') = s_d exp(-|x - x'|^2 / (2 l_d^2)) + n_d [x = x'],

fixed at the paper's ``l = 1``, ``s = 1`` (Sec. IV) plus a noise level ``n``, or
learned by maximising the marginal likelihood. After fitting only arrays are kept:
the training inputs ``X`` (n, 2), the weights ``alpha = (K + (n_d + JITTER) I)^-1 y``
(n, 6) and the kernel parameters; the Cholesky factors for the variance are
recomputed from them (:func:`gp_cholesky`). Predictions match scikit-learn's
``predict`` (the variance is that of a new observation, noise included, as
``predict(return_std=True)`` reports it).

Memory grows as ``6 n`` for the mean and ``n^2`` per distinct kernel for the
variance; the factorisations run on one BLAS thread (at these sizes, up to a few
thousand points, threads cost more than they save, and on a loaded machine OpenBLAS'
spinning threads slow a small Cholesky down by orders of magnitude); a prediction of
the mean costs ``O(n)`` (one exponential per training point when the six kernels share
their parameters), the variance ``O(n^2)``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from numba import njit
from threadpoolctl import threadpool_limits

JITTER = 1e-10
"""Added to the kernel diagonal at fit (scikit-learn's ``alpha`` default)."""
N_DOF = 6


@dataclass(frozen=True)
class MotionGP:
    """The fitted GPs of Eq. (6) as arrays.

    Attributes
    ----------
    X : (n, 2) ndarray
        Training inputs ``(|r_rel|, |xi_rel|)`` (m, rad).
    Y : (n, 6) ndarray
        Training outputs: the next sample's relative state.
    alpha : (n, 6) ndarray
        ``(K_d + (n_d + JITTER) I)^-1 Y[:, d]`` per DoF.
    length_scale, signal_variance, noise : (6,) ndarray
        Kernel parameters per DoF.
    input_weight : float
        Scale ``w`` of the orientation input (:func:`gp_inputs`); ``X`` holds the
        scaled inputs.
    """

    X: np.ndarray
    Y: np.ndarray
    alpha: np.ndarray
    length_scale: np.ndarray
    signal_variance: np.ndarray
    noise: np.ndarray
    input_weight: float = 1.0

    @property
    def shared(self) -> bool:
        """True when the six DoFs share their kernel (one exponential per point)."""
        return bool(np.all(self.length_scale == self.length_scale[0])
                    and np.all(self.signal_variance == self.signal_variance[0]))


def gp_inputs(p_rel: np.ndarray, input_weight: float = 1.0) -> np.ndarray:
    """GP inputs ``(|r_rel|, w |xi_rel|)`` (..., 2) of relative states (..., 6).

    ``w = 1`` is Eq. (6) as written (m and rad on one length scale). ``w = 0`` makes the
    constraints a function of the distance to the target position alone: where the
    demonstrations translate without turning, the orientation output of Eq. (6) equals
    its own input, so the step of Eq. (13c) fed back through Eq. (12) turns the tool
    towards the target orientation by ``dxi_max`` per update regardless of the path
    (measured on the simulated bolt channel: 15 deg off the demonstrations); with
    ``w = 0`` the orientation follows the position along the route."""
    p_rel = np.asarray(p_rel, dtype=np.float64)
    return np.stack([np.linalg.norm(p_rel[..., :3], axis=-1),
                     input_weight * np.linalg.norm(p_rel[..., 3:], axis=-1)], -1)


def _sklearn_gp(length_scale: float, signal_variance: float, noise: float, learn: bool, random_state):
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

    if learn:
        kernel = (ConstantKernel(signal_variance, (1e-4, 1e2)) * RBF(length_scale, (1e-3, 1e2))
                  + WhiteKernel(noise, (1e-10, 1e-1)))
        return GaussianProcessRegressor(kernel, alpha=JITTER, random_state=random_state)
    kernel = (ConstantKernel(signal_variance, "fixed") * RBF(length_scale, "fixed")
              + WhiteKernel(noise, "fixed"))
    return GaussianProcessRegressor(kernel, alpha=JITTER, optimizer=None)


def fit_motion_gp(X: np.ndarray, Y: np.ndarray, length_scale: float = 1.0, signal_variance: float = 1.0,
                  noise: float = 1e-4, learn: bool = False, random_state=None) -> MotionGP:
    """Fit the six GPs of Eq. (6) on inputs ``X`` (n, 2) and next states ``Y`` (n, 6).

    With ``learn=True`` each DoF's kernel parameters start at the given values and are
    optimised (L-BFGS-B on the log marginal likelihood, scikit-learn's default, one
    start); scikit-learn's own ``ConvergenceWarning`` is passed on.
    """
    with threadpool_limits(limits=1, user_api="blas"):
        return _fit(np.ascontiguousarray(X, dtype=np.float64), np.ascontiguousarray(Y, dtype=np.float64),
                    length_scale, signal_variance, noise, learn, random_state)


def _fit(X, Y, length_scale, signal_variance, noise, learn, random_state) -> MotionGP:
    ls, sv, nz = np.empty(N_DOF), np.empty(N_DOF), np.empty(N_DOF)
    alpha = np.empty((len(X), N_DOF))
    if not learn:  # the same fixed kernel for every DoF: one factorisation
        gp = _sklearn_gp(length_scale, signal_variance, noise, False, None).fit(X, Y)
        alpha[:] = gp.alpha_
        ls[:], sv[:], nz[:] = length_scale, signal_variance, noise
    else:
        for d in range(N_DOF):
            gp = _sklearn_gp(length_scale, signal_variance, noise, True, random_state).fit(X, Y[:, d])
            alpha[:, d] = gp.alpha_
            sv[d] = gp.kernel_.k1.k1.constant_value
            ls[d] = gp.kernel_.k1.k2.length_scale
            nz[d] = gp.kernel_.k2.noise_level
    return MotionGP(X, Y, alpha, ls, sv, nz)


def gp_cholesky(gp: MotionGP) -> np.ndarray:
    """Lower Cholesky factors (6, n, n) of ``K_d + (n_d + JITTER) I`` (repeated, not
    recomputed, for DoFs that share their kernel)."""
    d2 = ((gp.X[:, None, :] - gp.X[None, :, :]) ** 2).sum(axis=2)
    out = np.empty((N_DOF, len(gp.X), len(gp.X)))
    done: dict[tuple[float, float, float], int] = {}
    for d in range(N_DOF):
        key = (gp.length_scale[d], gp.signal_variance[d], gp.noise[d])
        if key in done:
            out[d] = out[done[key]]
            continue
        K = gp.signal_variance[d] * np.exp(-0.5 * d2 / gp.length_scale[d] ** 2)
        K[np.diag_indices_from(K)] += gp.noise[d] + JITTER
        with threadpool_limits(limits=1, user_api="blas"):
            out[d] = np.linalg.cholesky(K)
        done[key] = d
    return out


def gp_predict(gp: MotionGP, x: np.ndarray, cholesky: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray | None]:
    """NumPy reference: mean (m, 6) and, given the factors of :func:`gp_cholesky`, the
    predictive standard deviation (m, 6) at inputs ``x`` (m, 2) (else None)."""
    x = np.atleast_2d(np.asarray(x, dtype=np.float64))
    d2 = ((x[:, None, :] - gp.X[None, :, :]) ** 2).sum(axis=2)
    K = gp.signal_variance[None, None, :] * np.exp(-0.5 * d2[:, :, None] / gp.length_scale[None, None, :] ** 2)
    mean = np.einsum("mnd,nd->md", K, gp.alpha)
    if cholesky is None:
        return mean, None
    from scipy.linalg import solve_triangular

    var = np.empty_like(mean)
    for d in range(N_DOF):
        v = solve_triangular(cholesky[d], K[:, :, d].T, lower=True)
        var[:, d] = gp.signal_variance[d] + gp.noise[d] - (v * v).sum(axis=0)
    if np.any(var < 0):
        warnings.warn("negative GP predictive variances were set to 0 (round-off)", RuntimeWarning,
                      stacklevel=2)
    return mean, np.sqrt(np.maximum(var, 0.0))


def pack_gp(gp: MotionGP) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """Contiguous arrays for :func:`gp_mean_into`: ``X``, ``alpha``, per-DoF
    ``(s_d, 1 / (2 l_d^2))`` (6, 2), and the shared-kernel flag."""
    kern = np.ascontiguousarray(np.stack([gp.signal_variance, 0.5 / gp.length_scale ** 2], axis=1))
    return np.ascontiguousarray(gp.X), np.ascontiguousarray(gp.alpha), kern, gp.shared


@njit(cache=True)
def gp_mean_into(x0, x1, X, alpha, kern, shared, out):
    """Write the GP mean (6,) at the input ``(x0, x1)`` into ``out`` (compiled
    :func:`gp_predict`; ``X``, ``alpha``, ``kern``, ``shared`` from :func:`pack_gp`)."""
    for d in range(6):
        out[d] = 0.0
    n = X.shape[0]
    if shared:
        s, c = kern[0, 0], kern[0, 1]
        for i in range(n):
            a = x0 - X[i, 0]
            b = x1 - X[i, 1]
            k = s * math.exp(-(a * a + b * b) * c)
            for d in range(6):
                out[d] += k * alpha[i, d]
    else:
        for i in range(n):
            a = x0 - X[i, 0]
            b = x1 - X[i, 1]
            r2 = a * a + b * b
            for d in range(6):
                out[d] += kern[d, 0] * math.exp(-r2 * kern[d, 1]) * alpha[i, d]


__all__ = ["JITTER", "MotionGP", "fit_motion_gp", "gp_cholesky", "gp_inputs", "gp_mean_into",
           "gp_predict", "pack_gp"]
