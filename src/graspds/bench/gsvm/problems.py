"""Problem generators of the gsvm bench: noisy 10 sin(x), two-basin trajectories, scaling sets.

Only data here (plain arrays); the bench modules turn them into constraint sets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SINE_DOMAIN = (0.0, 2.0 * np.pi)
"""Input range of the synthetic example (thesis Sec. 4.4.1 does not give it; one period)."""


def sine_truth(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Noise-free function and slope of thesis Eq. (4.20): ``10 sin(x)``, ``10 cos(x)``."""
    x = np.asarray(x, dtype=float)
    return 10.0 * np.sin(x), 10.0 * np.cos(x)


@dataclass(frozen=True)
class SineSample:
    """Noisy observations of Eq. (4.20) at points ``x`` (all arrays shape (n,)).

    ``y = 10 sin(x) + w_v`` and ``d = 10 cos(x) + w_g`` with ``w_v ~ N(0, noise_value^2)``,
    ``w_g ~ N(0, noise_slope^2)``.
    """

    x: np.ndarray
    y: np.ndarray
    d: np.ndarray


def sine_sample(
    n_points: int,
    noise_value: float,
    noise_slope: float,
    rng: np.random.Generator,
    stratified: bool,
    domain: tuple[float, float] = SINE_DOMAIN,
) -> SineSample:
    """Draw a noisy sample of Eq. (4.20).

    Parameters
    ----------
    n_points : int
        Number of observations.
    noise_value, noise_slope : float
        Standard deviations of the value and slope noise.
    rng : numpy.random.Generator
    stratified : bool
        ``True``: one point uniform in each of ``n_points`` equal cells of the domain (the
        few-data case: a purely uniform draw of 5 points often leaves half the period
        empty, and then both fits fail in the gap whatever the method; the thesis notes
        that placement is critical there). ``False``: i.i.d. uniform on the domain.
    domain : (float, float)
        Input range.
    """
    lo, hi = domain
    u = rng.random(n_points)
    x = lo + (np.arange(n_points) + u) * (hi - lo) / n_points if stratified else lo + u * (hi - lo)
    x = np.sort(x)
    h, dh = sine_truth(x)
    return SineSample(x, h + rng.normal(0.0, noise_value, n_points),
                      dh + rng.normal(0.0, noise_slope, n_points))


@dataclass(frozen=True)
class TwoBasinData:
    """Trajectories of two point-attractor systems, one per basin (thesis Fig. 4.5).

    Attributes
    ----------
    X : ndarray, shape (m, 2)
        Positions along all trajectories.
    Xdot : ndarray, shape (m, 2)
        Velocities at those positions.
    label : ndarray, shape (m,)
        +1 for the basin of ``attractors[0]``, -1 for ``attractors[1]``.
    trajectory : ndarray of int, shape (m,)
        Trajectory index of each row.
    attractors : ndarray, shape (2, 2)
        The two attractors.
    """

    X: np.ndarray
    Xdot: np.ndarray
    label: np.ndarray
    trajectory: np.ndarray
    attractors: np.ndarray


def two_basin_trajectories(
    n_per_class: int,
    points_per_trajectory: int,
    rng: np.random.Generator,
    noise: float = 0.0,
) -> TwoBasinData:
    """Synthetic demonstrations for a two-attractor energy/classifier function.

    Each basin holds a linear spiral sink ``xdot = A (x* - x)`` with
    ``A = [[1, -s], [s, 1]]`` (``s = +0.6`` left, ``-0.6`` right), attractors at
    ``(-1.5, 0)`` and ``(1.5, 0)``. Trajectories start on an arc of radius 1.6 around
    their attractor on the outer side (away from the other basin), are integrated with
    explicit Euler (dt = 0.02) for 4 s, and ``points_per_trajectory`` points are kept at
    equal time steps (the attractor itself excluded). ``noise`` adds Gaussian noise
    (std, same unit as positions) to the kept positions, for larger problems that are
    not trivially separable.
    """
    attractors = np.array([[-1.5, 0.0], [1.5, 0.0]])
    X, Xdot, label, traj = [], [], [], []
    dt, steps = 0.02, 200
    keep = np.linspace(0, steps - 1, points_per_trajectory).astype(int)
    for c, (target, spin, side) in enumerate(((attractors[0], 0.6, -1.0),
                                              (attractors[1], -0.6, 1.0))):
        A = np.array([[1.0, -spin], [spin, 1.0]])
        angles = rng.uniform(-0.45 * np.pi, 0.45 * np.pi, n_per_class)
        for k, angle in enumerate(angles):
            x = target + 1.6 * np.array([side * np.cos(angle), np.sin(angle)])
            path = np.empty((steps, 2))
            vel = np.empty((steps, 2))
            for s in range(steps):
                path[s] = x
                vel[s] = A @ (target - x)
                x = x + dt * vel[s]
            X.append(path[keep] + noise * rng.standard_normal((len(keep), 2)))
            Xdot.append(vel[keep])
            label.append(np.full(len(keep), 1.0 if c == 0 else -1.0))
            traj.append(np.full(len(keep), c * n_per_class + k))
    return TwoBasinData(np.concatenate(X), np.concatenate(Xdot), np.concatenate(label),
                        np.concatenate(traj), attractors)

