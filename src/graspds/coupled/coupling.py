"""The coupling function ``Psi`` of the CDS and its validation (thesis Eq. (2.7)).

``Psi`` maps the hand position ``xi_x`` (d,) to the scalar that drives the
inference of the fingers, ``E[xi_f | Psi(xi_x)]``. The thesis requires
``Psi(0) = 0`` and that ``Psi`` be monotonic, and uses the Euclidean norm (the
distance of the hand to the grasp point, Sec. 2.5.1). Here a coupling is accepted
when, on a fixed set of test points, it returns finite values, ``|Psi(0)| <= 1e-9``,
is non-decreasing along every tested ray ``t -> Psi(t v)``, ``t >= 0``
(distance-like), and is not identically zero.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..errors import ParameterError

Coupling = Callable[[np.ndarray], np.ndarray]
"""``Psi(X)``: hand positions (n, d) -> coupling values (n,)."""

ZERO_TOL = 1e-9
"""Largest accepted ``|Psi(0)|``."""

N_RAYS = 64
"""Random directions on which monotonicity is checked (plus the +- unit axes)."""


def euclidean_norm(X: np.ndarray) -> np.ndarray:
    """The default coupling ``Psi(x) = |x|_2``, (n, d) -> (n,) (thesis Sec. 2.5.1)."""
    return np.sqrt(np.einsum("ni,ni->n", X, X))


def _evaluate(psi: Coupling, X: np.ndarray, owner: str) -> np.ndarray:
    try:
        values = np.asarray(psi(X), dtype=np.float64)
    except Exception as exc:
        raise ParameterError(f"{owner}: the coupling failed on hand positions of shape {X.shape} ({exc}); "
                             "it must map an (n, d) array of positions to n values") from exc
    if values.shape != (X.shape[0],):
        raise ParameterError(f"{owner}: the coupling returned shape {values.shape} for positions of shape "
                             f"{X.shape}; it must return one value per row, shape ({X.shape[0]},)")
    if not np.all(np.isfinite(values)):
        raise ParameterError(f"{owner}: the coupling returned NaN or inf; it must be finite everywhere")
    return values


def check_coupling(psi: Coupling | None, dim: int, scale: float, owner: str = "CDS") -> Coupling:
    """Validate a coupling function before any fitting (thesis Eq. (2.7)).

    Parameters
    ----------
    psi : callable or None
        ``Psi(X)`` for hand positions ``X`` (n, d), returning (n,); None selects
        :func:`euclidean_norm`.
    dim : int
        Hand dimension ``d``.
    scale : float
        Largest radius tested (e.g. twice the demonstrations' largest distance to
        the target, m); rays are sampled at 40 geometric radii from
        ``1e-4 scale`` to ``scale``.
    owner : str
        Name used in error messages.

    Returns
    -------
    callable
        ``psi`` (or :func:`euclidean_norm`).

    Raises
    ------
    ParameterError
        The coupling is not callable, fails, returns the wrong shape or non-finite
        values, has ``|Psi(0)| > 1e-9``, decreases along a ray, or is zero at every
        test point. The message names the first violation and a point that shows it.
    """
    if psi is None:
        return euclidean_norm
    if not callable(psi):
        raise ParameterError(f"{owner}: coupling must be a callable Psi(X) (n, d) -> (n,) or None "
                             f"(Euclidean norm), got {type(psi).__name__}")
    zero = _evaluate(psi, np.zeros((1, dim)), owner)[0]
    if abs(zero) > ZERO_TOL:
        raise ParameterError(f"{owner}: the coupling gives Psi(0) = {zero:.6g}; thesis Eq. (2.7) needs Psi(0) = 0 "
                             f"(within {ZERO_TOL:g}) so that the fingers close when the hand arrives")
    rng = np.random.default_rng(0)
    directions = rng.normal(size=(N_RAYS, dim))
    directions = np.vstack([directions / np.linalg.norm(directions, axis=1, keepdims=True),
                            np.eye(dim), -np.eye(dim)])
    radii = np.concatenate([[0.0], np.geomspace(1e-4 * scale, scale, 40)])
    points = radii[None, :, None] * directions[:, None, :]
    values = _evaluate(psi, points.reshape(-1, dim), owner).reshape(len(directions), len(radii))
    drops = values[:, :-1] - values[:, 1:]
    bad = drops > ZERO_TOL * (1.0 + np.abs(values[:, :-1]))
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise ParameterError(
            f"{owner}: the coupling is not monotonic along rays from the target (thesis Eq. (2.7)): "
            f"Psi({np.array2string(points[r, c], precision=4)}) = {values[r, c]:.6g} > "
            f"Psi({np.array2string(points[r, c + 1], precision=4)}) = {values[r, c + 1]:.6g}; "
            "use a distance-like coupling that grows with the distance to the target")
    if not np.any(values):
        raise ParameterError(f"{owner}: the coupling is zero at every test point; it would not couple the "
                             "fingers to the hand")
    return psi
