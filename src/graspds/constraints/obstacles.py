"""Critical regions as obstacles, and Khansari-Billard modulation around them.

Constraint paper (seed 001, Sec. III-B, Fig. 6 (d)): the positional part of the
critical configuration region (CCR) is exported as obstacles, so that the robot
reaches the via point (where the constrained motion starts) without cutting through
the region from the side. The region around the CCT is a chain of **capsules**
(segments between consecutive CCT points with a radius: the largest positional
half-width ``z sigma`` of the GP band at either end, plus a margin). Capsules are
plain data (no MuJoCo): a simulation layer builds geoms from them.

Capsules are stored relative to the target, like every CCT state: a point ``a_rel``
is at ``r_tar - a_rel`` in the world frame (Eq. (2): the relative position is in
{s}, so a target's rotation does not turn the capsules; reversal, Eq. (7), mirrors
them: ``r_tar + a_rel``).

Modulation (Khansari-Zadeh and Billard 2012, ref. [11] of the paper): for capsule
``k`` with closest segment point ``c_k``, distance ``d_k`` and radius ``rho_k``,

    Gamma_k = (d_k / rho_k)^2,      n_k = (x - c_k) / d_k,
    omega_k = prod_{i != k} (Gamma_i - 1) / ((Gamma_k - 1) + (Gamma_i - 1)),
    M_k = E_k D_k E_k^-1,  D_k = diag(1 - omega_k / Gamma_k, 1 + omega_k / Gamma_k, 1 + omega_k / Gamma_k),

with ``E_k = [n_k, t_1, t_2]`` orthonormal (the gradient of ``Gamma_k`` is along
``n_k``), so ``M_k f = lam_2 f + (lam_1 - lam_2)(n_k . f) n_k``. The modulated velocity
is ``M_K ... M_1 f``. Two choices of this implementation: a capsule the velocity points
away from (``n_k . f >= 0``) does not modulate it (no tail effect behind the region),
and inside a region (``Gamma_k <= 1``) the field is left as it is (the robot is in
the constrained region, where the activation law takes over).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class Capsule:
    """A segment from ``start`` (3,) to ``end`` (3,) (m, world frame) swept by a ball
    of ``radius`` (m)."""

    start: np.ndarray
    end: np.ndarray
    radius: float

    def as_dict(self) -> dict:
        """Plain lists and floats (for JSON and scene builders)."""
        return {"start": self.start.tolist(), "end": self.end.tolist(), "radius": float(self.radius)}


def capsule_chain(points: np.ndarray, radii: np.ndarray, entrance: np.ndarray, clearance: float,
                  max_capsules: int = 32) -> np.ndarray:
    """Relative capsules (K, 7) ``[a (3), b (3), radius]`` along CCT points (m, 3) with
    radii (m,), leaving out the points within ``radius + clearance`` of the entrance
    (the via point, which must stay reachable) and merging consecutive points so that
    each capsule is at least one radius long (at most ``max_capsules`` capsules)."""
    points = np.asarray(points, dtype=np.float64)
    keep = np.linalg.norm(points - entrance, axis=1) > radii + clearance
    if not keep.any():
        return np.zeros((0, 7))
    first = int(np.argmax(keep))
    points, radii = points[first:], radii[first:]
    length = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    step = max(float(radii.max()), length[-1] / max_capsules)
    knots = [0]
    for j in range(1, len(points)):
        if length[j] - length[knots[-1]] >= step or j == len(points) - 1:
            knots.append(j)
    caps = []
    for a, b in zip(knots[:-1], knots[1:]):
        caps.append(np.concatenate([points[a], points[b], [radii[a:b + 1].max()]]))
    if not caps:  # a single point left: a ball
        caps.append(np.concatenate([points[0], points[0], [radii[0]]]))
    return np.array(caps)


def world_capsules(caps_rel: np.ndarray, r_tar: np.ndarray, sign: float = 1.0) -> list[Capsule]:
    """World-frame capsules of relative ones for the target position ``r_tar`` (3,);
    ``sign = -1`` for the reversed task (module docstring)."""
    r_tar = np.asarray(r_tar, dtype=np.float64)
    return [Capsule(r_tar - sign * c[:3], r_tar - sign * c[3:6], float(c[6])) for c in caps_rel]


def modulate(x: np.ndarray, f: np.ndarray, caps_rel: np.ndarray, r_tar: np.ndarray, sign: float = 1.0
             ) -> np.ndarray:
    """NumPy reference of the modulation (module docstring): ``M(x) f`` (3,) at the
    position ``x`` (3,) for the velocity ``f`` (3,)."""
    x, f = np.asarray(x, dtype=np.float64), np.asarray(f, dtype=np.float64)
    if len(caps_rel) == 0:
        return f.copy()
    a = r_tar - sign * caps_rel[:, :3]
    b = r_tar - sign * caps_rel[:, 3:6]
    ab = b - a
    den = (ab * ab).sum(axis=1)
    t = np.where(den > 0, np.clip(((x - a) * ab).sum(axis=1) / np.where(den > 0, den, 1.0), 0.0, 1.0), 0.0)
    gap = x - (a + t[:, None] * ab)
    d = np.linalg.norm(gap, axis=1)
    gamma = (d / caps_rel[:, 6]) ** 2
    if np.any(gamma <= 1.0):
        return f.copy()
    g1 = gamma - 1.0
    K = len(gamma)
    w = np.ones(K)
    for k in range(K):
        for i in range(K):
            if i != k:
                w[k] *= g1[i] / (g1[k] + g1[i])
    n = gap / d[:, None]
    out = f.copy()
    for k in range(K):
        nf = n[k] @ out
        if nf >= 0.0:
            continue
        lam1, lam2 = 1.0 - w[k] / gamma[k], 1.0 + w[k] / gamma[k]
        out = lam2 * out + (lam1 - lam2) * nf * n[k]
    return out


@njit(cache=True)
def modulate_into(x, f, caps_rel, r_tar, sign, out):
    """Compiled :func:`modulate`: write ``M(x) f`` (3,) into ``out``."""
    K = caps_rel.shape[0]
    out[0], out[1], out[2] = f[0], f[1], f[2]
    if K == 0:
        return
    gamma = np.empty(K)
    normal = np.empty((K, 3))
    for k in range(K):
        a = np.empty(3)
        ab = np.empty(3)
        den = 0.0
        num = 0.0
        for j in range(3):
            a[j] = r_tar[j] - sign * caps_rel[k, j]
            ab[j] = (r_tar[j] - sign * caps_rel[k, 3 + j]) - a[j]
            den += ab[j] * ab[j]
            num += (x[j] - a[j]) * ab[j]
        t = 0.0
        if den > 0.0:
            t = min(max(num / den, 0.0), 1.0)
        d2 = 0.0
        for j in range(3):
            normal[k, j] = x[j] - (a[j] + t * ab[j])
            d2 += normal[k, j] * normal[k, j]
        d = math.sqrt(d2)
        rho = caps_rel[k, 6]
        gamma[k] = d2 / (rho * rho)
        if gamma[k] <= 1.0:
            return
        for j in range(3):
            normal[k, j] /= d
    for k in range(K):
        w = 1.0
        gk = gamma[k] - 1.0
        for i in range(K):
            if i != k:
                gi = gamma[i] - 1.0
                w *= gi / (gk + gi)
        nf = normal[k, 0] * out[0] + normal[k, 1] * out[1] + normal[k, 2] * out[2]
        if nf >= 0.0:
            continue
        lam1 = 1.0 - w / gamma[k]
        lam2 = 1.0 + w / gamma[k]
        for j in range(3):
            out[j] = lam2 * out[j] + (lam1 - lam2) * nf * normal[k, j]


__all__ = ["Capsule", "capsule_chain", "modulate", "modulate_into", "world_capsules"]
