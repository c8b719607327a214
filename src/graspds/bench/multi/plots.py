"""Figures of the multi bench, after thesis Figs. 3.2-3.3, 3.6-3.7, 3.1, 3.9 and 3.11."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from ..plots import draw_streamlines  # noqa: E402

CLASS_COLORS = plt.get_cmap("tab10").colors


def field_panel(ax, model: Any, lo: np.ndarray, hi: np.ndarray, demosets: list, title: str,
                marks: np.ndarray | None = None, resolution: int = 160) -> None:
    """h~ colour map (white = high), region boundaries, streamlines, data, attractors."""
    xs = np.linspace(lo[0], hi[0], resolution)
    ys = np.linspace(lo[1], hi[1], resolution)
    gx, gy = np.meshgrid(xs, ys)
    P = np.column_stack([gx.ravel(), gy.ravel()])
    h = np.asarray(model.modulation_value(P)).reshape(gx.shape)
    lab = np.asarray(model.region(P)).reshape(gx.shape)
    ax.imshow(h, extent=(lo[0], hi[0], lo[1], hi[1]), origin="lower", cmap="gray", alpha=0.85,
              vmin=np.percentile(h, 2), vmax=h.max())
    ax.contour(gx, gy, lab, levels=np.arange(model.n_classes_) + 0.5, colors="tab:red", linewidths=1.0)
    draw_streamlines(ax, model, lo, hi, resolution=70)
    for m, s in enumerate(demosets):
        X = s.positions()
        ax.plot(X[:, 0], X[:, 1], ".", ms=2.5, color=CLASS_COLORS[m % 10], zorder=4)
    if marks is not None and len(marks):
        ax.plot(marks[:, 0], marks[:, 1], "x", color="tab:orange", ms=3, mew=0.8, zorder=6,
                label="starts that cross")
        ax.legend(loc="lower right", fontsize=7, framealpha=0.8)
    ax.set_title(title, fontsize=9)


def plot_fields(path: Path, panels: list[tuple[str, Any, np.ndarray | None]], demosets: list,
                lo: np.ndarray, hi: np.ndarray, suptitle: str) -> None:
    """One field panel per model (``(title, model, crossing starts or None)``)."""
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 5.2), dpi=110, squeeze=False)
    for ax, (title, model, marks) in zip(axes[0], panels):
        field_panel(ax, model, lo, hi, demosets, title, marks)
    fig.suptitle(suptitle, fontsize=11)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_cv(path: Path, sigmas: np.ndarray, test_mean: np.ndarray, test_std: np.ndarray,
            train_best: np.ndarray, test_best: np.ndarray, r_roa: np.ndarray, chosen: float) -> None:
    """Fig. 3.7: (a) CV test error per class against the kernel width, (b) train/test at
    the chosen width, (c) mean r_ROA against the width (Fig. 3.13)."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.3), dpi=110)
    M = test_mean.shape[1]
    for m in range(M):
        mean = np.maximum(test_mean[:, m], 1e-4)
        lower = np.minimum(test_std[:, m], 0.9 * mean)  # log axis: bars stop above zero
        axes[0].errorbar(sigmas, mean, yerr=[lower, test_std[:, m]], marker="o", capsize=3,
                         color=CLASS_COLORS[m % 10], label=f"class {m + 1}")
    axes[0].axvline(chosen, color="k", ls=":", label="chosen")
    axes[0].set_xscale("log")
    axes[0].set_yscale("log")
    axes[0].set_xlabel("kernel width sigma")
    axes[0].set_ylabel("test e_m [%] (mean +- sd over folds; 0 drawn at 1e-4)")
    axes[0].legend(fontsize=7)
    axes[0].set_title("(a) cross-validated velocity error")
    w = 0.38
    axes[1].bar(np.arange(M) - w / 2, train_best, w, label="train")
    axes[1].bar(np.arange(M) + w / 2, test_best, w, label="test")
    axes[1].set_xticks(np.arange(M), [f"class {m + 1}" for m in range(M)])
    axes[1].set_ylabel("e_m [%] (mean over folds)")
    axes[1].legend(fontsize=8)
    axes[1].set_title(f"(b) at the chosen width sigma = {chosen:.3g}")
    for m in range(M):
        axes[2].plot(sigmas, r_roa[:, m], marker="o", color=CLASS_COLORS[m % 10], label=f"class {m + 1}")
    axes[2].axvline(chosen, color="k", ls=":")
    axes[2].set_xscale("log")
    axes[2].set_ylim(-0.05, 1.05)
    axes[2].set_xlabel("kernel width sigma")
    axes[2].set_ylabel("r_ROA")
    axes[2].set_title("(c) region-of-attraction size (Fig. 3.13)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _mesh(ax, verts: np.ndarray, faces: np.ndarray, color, alpha: float = 0.35) -> None:
    ax.add_collection3d(Poly3DCollection(verts[faces], facecolors=color, edgecolor="none", alpha=alpha))


def plot_object_3d(path: Path, title: str, surfaces: list[tuple[np.ndarray, np.ndarray]], demosets: list,
                   flows: list[np.ndarray], flow_classes: np.ndarray, attractors: np.ndarray,
                   lo: np.ndarray, hi: np.ndarray, object_points: np.ndarray | None = None) -> None:
    """Fig. 3.9: (a) training trajectories, (b) iso-surfaces h_m = 0, (c) flows."""
    fig = plt.figure(figsize=(16, 5.6), dpi=110)
    panels = ("(a) training trajectories", "(b) iso-surfaces h_m(x) = 0", "(c) flow of the modulated DS")
    for k, name in enumerate(panels):
        ax = fig.add_subplot(1, 3, k + 1, projection="3d")
        if object_points is not None:
            ax.scatter(*object_points.T, s=1, c="0.5", alpha=0.3)
        for m, s in enumerate(demosets):
            c = CLASS_COLORS[m % 10]
            if k == 0:
                for d in s:
                    ax.plot(*d.x.T, color=c, lw=1.2)
            if k == 1 and len(surfaces[m][1]):
                _mesh(ax, *surfaces[m], c)
        if k == 2:
            for f, m in zip(flows, flow_classes):
                ax.plot(*f.T, color=CLASS_COLORS[int(m) % 10], lw=0.9)
                ax.plot(*f[0], "o", color=CLASS_COLORS[int(m) % 10], ms=2)
        ax.scatter(*attractors.T, marker="*", s=120, c="k", depthshade=False)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(hi - lo)
        ax.view_init(elev=20, azim=-60)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_title(name, fontsize=9)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
