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

Modulation (Khansari-Zadeh and Billard 2012, ref. [11] of the paper): the chain is one
obstacle, the union of its capsules. For capsule ``k`` with closest segment point
``c_k``, distance ``d_k`` and radius ``rho_k``, ``Gamma_k = (d_k / rho_k)^2``; the union's
``Gamma`` is the smallest ``Gamma_k`` and its normal ``n = (x - c_k) / d_k`` that
capsule's (the union of overlapping capsules is one tube; the multi-obstacle weights of
[11], which share the modulation between obstacles, would weaken it wherever two
capsules overlap). With ``E = [n, t_1, t_2]`` orthonormal,

    M = E diag(1 - 1/Gamma, 1 + 1/Gamma, 1 + 1/Gamma) E^-1,
    M f = lam_2 f + (lam_1 - lam_2)(n . f) n,

so the velocity's normal component vanishes on the surface and its tangential part is
amplified. Two choices of this implementation: a velocity pointing away from the
region (``n . f >= 0``) is not modulated (no tail effect behind it), and inside the
region (``Gamma <= 1``) the field is left as it is (the robot is in the constrained
region, where the activation law takes over). The field is continuous; a discrete
integration should take steps well below the capsule radius near the surface.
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


def _nearest(x: np.ndarray, caps_rel: np.ndarray, r_tar: np.ndarray, sign: float) -> tuple[float, np.ndarray]:
    """``(Gamma, n)`` of the union of the capsules at ``x`` (module docstring)."""
    a = r_tar - sign * caps_rel[:, :3]
    ab = (r_tar - sign * caps_rel[:, 3:6]) - a
    den = (ab * ab).sum(axis=1)
    t = np.where(den > 0, np.clip(((x - a) * ab).sum(axis=1) / np.where(den > 0, den, 1.0), 0.0, 1.0), 0.0)
    gap = x - (a + t[:, None] * ab)
    d = np.linalg.norm(gap, axis=1)
    gamma = (d / caps_rel[:, 6]) ** 2
    k = int(np.argmin(gamma))
    return float(gamma[k]), gap[k] / d[k] if d[k] > 0 else np.zeros(3)


def modulate(x: np.ndarray, f: np.ndarray, caps_rel: np.ndarray, r_tar: np.ndarray, sign: float = 1.0
             ) -> np.ndarray:
    """NumPy reference of the modulation (module docstring): ``M(x) f`` (3,) at the
    position ``x`` (3,) for the velocity ``f`` (3,)."""
    x, f = np.asarray(x, dtype=np.float64), np.asarray(f, dtype=np.float64)
    if len(caps_rel) == 0:
        return f.copy()
    gamma, n = _nearest(x, caps_rel, np.asarray(r_tar, dtype=np.float64), sign)
    nf = n @ f
    if gamma <= 1.0 or nf >= 0.0:
        return f.copy()
    lam1, lam2 = 1.0 - 1.0 / gamma, 1.0 + 1.0 / gamma
    return lam2 * f + (lam1 - lam2) * nf * n


@njit(cache=True)
def modulate_into(x, f, caps_rel, r_tar, sign, out):
    """Compiled :func:`modulate`: write ``M(x) f`` (3,) into ``out``."""
    K = caps_rel.shape[0]
    out[0], out[1], out[2] = f[0], f[1], f[2]
    best = np.inf
    n0 = n1 = n2 = 0.0
    for k in range(K):
        a0 = r_tar[0] - sign * caps_rel[k, 0]
        a1 = r_tar[1] - sign * caps_rel[k, 1]
        a2 = r_tar[2] - sign * caps_rel[k, 2]
        b0 = r_tar[0] - sign * caps_rel[k, 3] - a0
        b1 = r_tar[1] - sign * caps_rel[k, 4] - a1
        b2 = r_tar[2] - sign * caps_rel[k, 5] - a2
        den = b0 * b0 + b1 * b1 + b2 * b2
        t = 0.0
        if den > 0.0:
            t = min(max(((x[0] - a0) * b0 + (x[1] - a1) * b1 + (x[2] - a2) * b2) / den, 0.0), 1.0)
        g0 = x[0] - (a0 + t * b0)
        g1 = x[1] - (a1 + t * b1)
        g2 = x[2] - (a2 + t * b2)
        d2 = g0 * g0 + g1 * g1 + g2 * g2
        gamma = d2 / (caps_rel[k, 6] * caps_rel[k, 6])
        if gamma < best:
            best = gamma
            d = math.sqrt(d2)
            if d > 0.0:
                n0, n1, n2 = g0 / d, g1 / d, g2 / d
            else:
                n0 = n1 = n2 = 0.0
    if K == 0 or best <= 1.0:
        return
    nf = n0 * f[0] + n1 * f[1] + n2 * f[2]
    if nf >= 0.0:
        return
    lam1 = 1.0 - 1.0 / best
    lam2 = 1.0 + 1.0 / best
    out[0] = lam2 * f[0] + (lam1 - lam2) * nf * n0
    out[1] = lam2 * f[1] + (lam1 - lam2) * nf * n1
    out[2] = lam2 * f[2] + (lam1 - lam2) * nf * n2


__all__ = ["Capsule", "capsule_chain", "modulate", "modulate_into", "world_capsules"]
