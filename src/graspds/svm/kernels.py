"""Kernels with analytic derivatives (thesis Appendix A.2-A.3), vectorised over point pairs.

For a Mercer kernel k(x, z) = phi(x)^T phi(z) with feature Jacobian J(x) the thesis
uses (Eqs. A.2, A.3 and 4.4)::

    phi(x)^T phi(z)      = k(x, z)
    J(x)^T phi(z)        = d k(x, z) / d x                     -> grad_x
    phi(x)^T J(z)        = d k(x, z) / d z                     -> grad_z
    J(x)^T J(z)          = d^2 k(x, z) / (d x d z)  (N x N)    -> cross, [a, b] = d/dx_a d/dz_b

Every method takes ``X`` (n, d) and ``Z`` (m, d) and returns one entry per pair
(i, j): shape (n, m) for scalars, (n, m, d) for vectors, (n, m, d, d) for matrices.
Memory grows as n*m (times d or d^2 for the block methods); the directional
variants (``grad_z_dir``, ``cross_dir``) stay at n*m and are what the dual assembly
uses. ``hess_x`` and ``grad_z_hess_x`` give the Hessian of h (needed for the ROA
analysis of the multi-attractor DS).

Conventions follow scikit-learn (``SVC(kernel=...)``) so that peer checks compare
the same functions:

* RBF: k = exp(-gamma |x - z|^2); the thesis writes e^{-d|x - z|^2} with
  d = 1 / (2 sigma^2) (Appendix A.3.1).
* Polynomial: k = (gamma x^T z + coef0)^degree; the thesis' non-homogeneous kernel
  (x^T z + 1)^d is gamma = coef0 = 1 (Appendix A.3.2).

Note on Appendix A.3.2: the printed mixed block for the polynomial kernel,
d (x_i^T x_j + 1)^{d-2} [(x_i^T x_j + 1) u^T v + (d-1)(u^T x_i)(x_j^T v)], has the
outer product transposed. Differentiating d k/d x_j = d t^{d-1} x_i with respect to
x_i (t = x_i^T x_j + 1) gives d t^{d-1} I + d (d-1) t^{d-2} x_j x_i^T, hence
u^T (d^2 k / d x_i d x_j) v = d t^{d-2} [t u^T v + (d-1)(u^T x_j)(x_i^T v)];
this is what is implemented (and checked against finite differences in the tests).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

KERNELS = ("rbf", "poly")


def _power(coef: float, t: np.ndarray, k: int) -> np.ndarray:
    """``coef * t**k`` with the convention that a zero coefficient gives zero (k may be < 0)."""
    if coef == 0.0:
        return np.zeros_like(t)
    return coef * t**k


def _rowdot(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", A, B)


@dataclass(frozen=True)
class RBFKernel:
    """Gaussian kernel k(x, z) = exp(-gamma |x - z|^2) (Appendix A.3.1).

    Parameters
    ----------
    gamma : float
        Inverse squared width (> 0), ``gamma = 1 / (2 sigma^2)``.
    """

    gamma: float = 1.0

    def __call__(self, X: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """k(x_i, z_j), shape (n, m)."""
        sq = _rowdot(X, X)[:, None] + _rowdot(Z, Z)[None, :] - 2.0 * X @ Z.T
        return np.exp(-self.gamma * np.maximum(sq, 0.0))

    def grad_x(self, X: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """d k(x_i, z_j) / d x_i = -2 gamma (x_i - z_j) k, shape (n, m, d)."""
        r = X[:, None, :] - Z[None, :, :]
        return -2.0 * self.gamma * r * self(X, Z)[..., None]

    def grad_z(self, X: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """d k(x_i, z_j) / d z_j = 2 gamma (x_i - z_j) k, shape (n, m, d)."""
        return -self.grad_x(X, Z)

    def cross(self, X: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """d^2 k / (d x_a d z_b) = 2 gamma k [delta_ab - 2 gamma r_a r_b], r = x - z; (n, m, d, d)."""
        g = self.gamma
        r = X[:, None, :] - Z[None, :, :]
        eye = np.eye(X.shape[1])
        return 2.0 * g * self(X, Z)[..., None, None] * (eye - 2.0 * g * r[..., :, None] * r[..., None, :])

    def hess_x(self, X: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """d^2 k / (d x d x) = k [4 gamma^2 r r^T - 2 gamma I]; (n, m, d, d)."""
        g = self.gamma
        r = X[:, None, :] - Z[None, :, :]
        eye = np.eye(X.shape[1])
        return self(X, Z)[..., None, None] * (4.0 * g * g * r[..., :, None] * r[..., None, :] - 2.0 * g * eye)

    def grad_z_dir(self, X: np.ndarray, Z: np.ndarray, V: np.ndarray) -> np.ndarray:
        """v_j^T d k(x_i, z_j) / d z_j = phi(x_i)^T J(z_j) v_j, shape (n, m)."""
        rv = X @ V.T - _rowdot(Z, V)[None, :]
        return 2.0 * self.gamma * self(X, Z) * rv

    def cross_dir(self, X: np.ndarray, U: np.ndarray, Z: np.ndarray, V: np.ndarray) -> np.ndarray:
        """u_i^T [d^2 k(x_i, z_j) / d x_i d z_j] v_j = (J(x_i) u_i)^T J(z_j) v_j, shape (n, m)."""
        g = self.gamma
        ru = _rowdot(X, U)[:, None] - U @ Z.T
        rv = X @ V.T - _rowdot(Z, V)[None, :]
        return 2.0 * g * self(X, Z) * (U @ V.T - 2.0 * g * ru * rv)

    def cross_dot(self, X: np.ndarray, Z: np.ndarray, V: np.ndarray) -> np.ndarray:
        """[d^2 k(x_i, z_j) / d x_i d z_j] v_j = grad_x of grad_z_dir, shape (n, m, d)."""
        g = self.gamma
        r = X[:, None, :] - Z[None, :, :]
        rv = np.einsum("nmd,md->nm", r, V)
        return 2.0 * g * self(X, Z)[..., None] * (V[None, :, :] - 2.0 * g * rv[..., None] * r)

    def grad_z_hess_x(self, X: np.ndarray, Z: np.ndarray, V: np.ndarray) -> np.ndarray:
        """Hessian in x_i of v_j^T d k(x_i, z_j) / d z_j, shape (n, m, d, d).

        4 gamma^2 k [2 gamma (v^T r) r r^T - (v r^T + r v^T) - (v^T r) I], r = x - z.
        """
        g = self.gamma
        r = X[:, None, :] - Z[None, :, :]
        rv = np.einsum("nmd,md->nm", r, V)
        Vb = np.broadcast_to(V[None, :, :], r.shape)
        outer_rr = r[..., :, None] * r[..., None, :]
        sym = Vb[..., :, None] * r[..., None, :] + r[..., :, None] * Vb[..., None, :]
        eye = np.eye(X.shape[1])
        inner = 2.0 * g * rv[..., None, None] * outer_rr - sym - rv[..., None, None] * eye
        return 4.0 * g * g * self(X, Z)[..., None, None] * inner


@dataclass(frozen=True)
class PolynomialKernel:
    """Non-homogeneous polynomial kernel k = (gamma x^T z + coef0)^degree (Appendix A.3.2).

    Parameters
    ----------
    degree : int
        Degree p >= 1.
    gamma : float
        Scale of the inner product (> 0).
    coef0 : float
        Offset (thesis: 1).
    """

    degree: int = 3
    gamma: float = 1.0
    coef0: float = 1.0

    def _t(self, X: np.ndarray, Z: np.ndarray) -> np.ndarray:
        return self.gamma * X @ Z.T + self.coef0

    def __call__(self, X: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """k(x_i, z_j), shape (n, m)."""
        return self._t(X, Z) ** self.degree

    def _d1(self, t: np.ndarray) -> np.ndarray:
        p = self.degree
        return _power(p * self.gamma, t, p - 1)

    def _d2(self, t: np.ndarray) -> np.ndarray:
        p = self.degree
        return _power(p * (p - 1) * self.gamma**2, t, p - 2)

    def _d3(self, t: np.ndarray) -> np.ndarray:
        p = self.degree
        return _power(p * (p - 1) * (p - 2) * self.gamma**3, t, p - 3)

    def grad_x(self, X: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """d k / d x_i = p gamma t^{p-1} z_j, shape (n, m, d)."""
        return self._d1(self._t(X, Z))[..., None] * Z[None, :, :]

    def grad_z(self, X: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """d k / d z_j = p gamma t^{p-1} x_i, shape (n, m, d)."""
        return self._d1(self._t(X, Z))[..., None] * X[:, None, :]

    def cross(self, X: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """d^2 k / (d x_a d z_b) = p gamma t^{p-1} delta_ab + p(p-1) gamma^2 t^{p-2} z_a x_b."""
        t = self._t(X, Z)
        eye = np.eye(X.shape[1])
        zx = Z[None, :, :, None] * X[:, None, None, :]
        return self._d1(t)[..., None, None] * eye + self._d2(t)[..., None, None] * zx

    def hess_x(self, X: np.ndarray, Z: np.ndarray) -> np.ndarray:
        """d^2 k / (d x d x) = p(p-1) gamma^2 t^{p-2} z z^T, shape (n, m, d, d)."""
        t = self._t(X, Z)
        zz = Z[:, :, None] * Z[:, None, :]
        return self._d2(t)[..., None, None] * zz[None, :, :, :]

    def grad_z_dir(self, X: np.ndarray, Z: np.ndarray, V: np.ndarray) -> np.ndarray:
        """v_j^T d k / d z_j = p gamma t^{p-1} (x_i^T v_j), shape (n, m)."""
        return self._d1(self._t(X, Z)) * (X @ V.T)

    def cross_dir(self, X: np.ndarray, U: np.ndarray, Z: np.ndarray, V: np.ndarray) -> np.ndarray:
        """u_i^T [d^2 k / d x_i d z_j] v_j = p gamma t^{p-1} u^T v + p(p-1) gamma^2 t^{p-2} (u^T z)(x^T v)."""
        t = self._t(X, Z)
        return self._d1(t) * (U @ V.T) + self._d2(t) * (U @ Z.T) * (X @ V.T)

    def cross_dot(self, X: np.ndarray, Z: np.ndarray, V: np.ndarray) -> np.ndarray:
        """[d^2 k / d x_i d z_j] v_j = p gamma t^{p-1} v_j + p(p-1) gamma^2 t^{p-2} (x_i^T v_j) z_j."""
        t = self._t(X, Z)
        xv = X @ V.T
        return self._d1(t)[..., None] * V[None, :, :] + (self._d2(t) * xv)[..., None] * Z[None, :, :]

    def grad_z_hess_x(self, X: np.ndarray, Z: np.ndarray, V: np.ndarray) -> np.ndarray:
        """Hessian in x_i of p gamma t^{p-1} (x_i^T v_j), shape (n, m, d, d).

        p(p-1)(p-2) gamma^3 t^{p-3} (x^T v) z z^T + p(p-1) gamma^2 t^{p-2} (z v^T + v z^T).
        """
        t = self._t(X, Z)
        xv = X @ V.T
        zz = Z[:, :, None] * Z[:, None, :]
        sym = Z[:, :, None] * V[:, None, :] + V[:, :, None] * Z[:, None, :]
        return (self._d3(t) * xv)[..., None, None] * zz[None] + self._d2(t)[..., None, None] * sym[None]


Kernel = RBFKernel | PolynomialKernel


def make_kernel(kernel: str, gamma: float, degree: int, coef0: float) -> Kernel:
    """Build a kernel from the estimator's hyper-parameters, validating them.

    Raises
    ------
    ParameterError
        Unknown kernel name, non-positive ``gamma`` or a degree that is not an int >= 1.
    """
    if kernel not in KERNELS:
        raise ParameterError(f"kernel must be one of {KERNELS}, got {kernel!r}")
    gamma = float(gamma)
    if not np.isfinite(gamma) or gamma <= 0.0:
        raise ParameterError(f"gamma must be a positive finite number, got {gamma}")
    if kernel == "rbf":
        return RBFKernel(gamma=gamma)
    if isinstance(degree, bool) or int(degree) != degree or degree < 1:
        raise ParameterError(f"degree must be an integer >= 1, got {degree!r}")
    coef0 = float(coef0)
    if not np.isfinite(coef0):
        raise ParameterError(f"coef0 must be finite, got {coef0}")
    return PolynomialKernel(degree=int(degree), gamma=gamma, coef0=coef0)
