"""Figures shared by the benches, the demo and ``graspds plot``: streamlines of a 2-D
dynamical system with demonstrations and reproductions on top."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..ds import DynamicalSystem  # noqa: E402
from ..ds.gmrds import MixtureDS  # noqa: E402


def padded_box(points: np.ndarray, pad: float = 0.15) -> tuple[np.ndarray, np.ndarray]:
    """Bounding box of ``points (n, 2)`` grown by ``pad`` times its size on each side."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    span = np.maximum(hi - lo, 1e-9)
    return lo - pad * span, hi + pad * span


def default_region(ds: DynamicalSystem, n_std: float = 2.0) -> np.ndarray:
    """Corners ``(2, d)`` of the region a field is worth drawing on, without data.

    For a mixture-based DS: the attractor and every component's position mean
    +- ``n_std`` standard deviations (the region the demonstrations covered); for any
    other DS: the attractor +- 1 state unit.
    """
    x_star = ds.attractor
    if isinstance(ds, MixtureDS):
        d = ds.dim
        mu = ds.means_[:, :d]
        sd = np.sqrt(np.diagonal(ds.covariances_[:, :d, :d], axis1=1, axis2=2))
        lo = np.minimum((mu - n_std * sd).min(axis=0), x_star)
        hi = np.maximum((mu + n_std * sd).max(axis=0), x_star)
        return np.vstack([lo, hi])
    return np.vstack([x_star - 1.0, x_star + 1.0])


def draw_streamlines(ax: plt.Axes, ds: DynamicalSystem, lo: np.ndarray, hi: np.ndarray,
                     resolution: int = 80) -> None:
    """Streamlines of the 2-D field ``ds.velocity`` on the box ``[lo, hi]``, coloured by speed."""
    if ds.dim != 2:
        raise ValueError(f"streamlines need a 2-D system, this one is {ds.dim}-D")
    xs = np.linspace(lo[0], hi[0], resolution)
    ys = np.linspace(lo[1], hi[1], resolution)
    gx, gy = np.meshgrid(xs, ys)
    V = ds.velocity(np.column_stack([gx.ravel(), gy.ravel()]))
    u, v = V[:, 0].reshape(gx.shape), V[:, 1].reshape(gx.shape)
    log_speed = np.log10(np.hypot(u, v) + 1e-12)
    # Colour by log speed on the darker 40-100 % of "Blues", so slow regions stay visible.
    cmap = matplotlib.colors.ListedColormap(plt.get_cmap("Blues")(np.linspace(0.4, 1.0, 256)))
    ax.streamplot(xs, ys, u, v, color=log_speed, cmap=cmap, density=1.3, linewidth=0.8, arrowsize=0.8)
    attractors = np.atleast_2d(ds.attractor)  # a multi-attractor DS has (M, 2)
    ax.plot(attractors[:, 0], attractors[:, 1], ls="none", marker="*", color="k", markersize=14, zorder=5,
            label="attractor")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal", adjustable="box")


def plot_field(path: str | os.PathLike, ds: DynamicalSystem, *, title: str,
               train: Sequence[np.ndarray] = (), test: Sequence[np.ndarray] = (),
               rollouts: Sequence[np.ndarray] = (), frame: Sequence[np.ndarray] = (),
               units: str = "mm") -> Path:
    """Write a PNG: streamlines of ``ds``, training/test demonstrations and rollouts.

    Each demonstration or rollout is a ``(T, 2)`` array of positions; ``frame`` are
    extra ``(n, 2)`` points the view must include (e.g. the training region corners).
    """
    curves = [np.asarray(c) for c in (*train, *test, *rollouts, *frame)]
    points = np.vstack(curves + [ds.attractor[None, :]])
    lo, hi = padded_box(points)
    fig, ax = plt.subplots(figsize=(6, 5.4), dpi=110)
    draw_streamlines(ax, ds, lo, hi)
    for i, c in enumerate(train):
        ax.plot(c[:, 0], c[:, 1], color="0.35", lw=2.2, alpha=0.8, label="training demos" if i == 0 else None)
    for i, c in enumerate(test):
        ax.plot(c[:, 0], c[:, 1], color="tab:green", lw=2.0, ls="--", label="test demos" if i == 0 else None)
    for i, c in enumerate(rollouts):
        ax.plot(c[:, 0], c[:, 1], color="tab:red", lw=1.8, label="reproductions" if i == 0 else None)
        ax.plot(c[0, 0], c[0, 1], "o", color="tab:red", ms=4)
    ax.set_title(title)
    ax.set_xlabel(f"x1 [{units}]")
    ax.set_ylabel(f"x2 [{units}]")
    ax.legend(loc="best", fontsize=8, framealpha=0.8)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path
