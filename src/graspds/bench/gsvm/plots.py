"""PNG figures of the gsvm bench (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib
import matplotlib.lines
import matplotlib.patches
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from .problems import sine_truth  # noqa: E402


def plot_sine(examples: dict[tuple[str, str], Any], gammas: dict[str, float], grid: np.ndarray,
              path: Path) -> None:
    """Value and slope panels per reading and case (thesis Fig. 4.2), first random draw.

    ``examples[(reading, case)] = (sample, {True: model_with_gradients, False: model_without})``;
    ``gammas[reading]`` is the kernel parameter of that reading.
    """
    titles = {"few": "few data (5 random points, noise 1.0 / 1.0)",
              "large_noise": "large noise (noise 10.0 / 5.0)"}
    order = sorted(examples, key=lambda k: (k[1] != "few", k[0]))
    fig, axes = plt.subplots(2, len(order), figsize=(5.2 * len(order), 7.5),
                             sharex=True, squeeze=False)
    h, dh = sine_truth(grid)
    for col, key in enumerate(order):
        reading, case = key
        sample, fits = examples[key]
        ax_v, ax_g = axes[0, col], axes[1, col]
        ax_v.plot(grid, h, "k--", lw=1.5, label="true 10 sin(x)")
        ax_g.plot(grid, dh, "k--", lw=1.5, label="true 10 cos(x)")
        for with_gradient, color, label in ((True, "tab:blue", "with gradients"),
                                            (False, "tab:orange", "values only")):
            model = fits[with_gradient]
            ax_v.plot(grid, model.decision_function(grid[:, None]), color=color, lw=2,
                      label=label)
            ax_g.plot(grid, model.gradient(grid[:, None])[:, 0], color=color, lw=2,
                      label=label)
        ax_v.plot(sample.x, sample.y, "k+", ms=10, mew=2, label="noisy values")
        half = 0.08 * (grid[-1] - grid[0]) / max(4, np.sqrt(len(sample.x)))
        for x, y, d in zip(sample.x, sample.y, sample.d):
            ax_v.plot([x - half, x + half], [y - d * half, y + d * half], "r-", lw=1.5)
        ax_v.plot([], [], "r-", label="noisy slopes")
        ax_g.plot(sample.x, sample.d, "r.", ms=8, label="noisy slopes")
        ax_v.set_title(f"{titles.get(case, case)}\nreading {reading}: gamma = {gammas[reading]:.3g}",
                       fontsize=10)
        ax_v.set_ylabel("h(x)")
        ax_g.set_ylabel("dh/dx")
        ax_g.set_xlabel("x")
        lim = max(2.2 * np.max(np.abs(h)), 1.05 * np.max(np.abs(sample.y)),
                  1.05 * np.max(np.abs(sample.d)))
        ax_v.set_ylim(-lim, lim)
        ax_g.set_ylim(-lim, lim)
        for ax in (ax_v, ax_g):
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="best", framealpha=0.85)
    fig.suptitle("Gradient-constrained SVM on 10 sin(x) (thesis Sec. 4.4.1, Fig. 4.2; "
                 "first draw, both readings of sigma = 0.3)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_table41(errors: dict[tuple[str, str, str], dict[bool, np.ndarray]],
                 thesis: dict[tuple[str, bool], tuple[float, float]], path: Path) -> None:
    """Table 4.1a under both readings: per-draw test RMSEs as box plots, thesis values as stars.

    ``errors[(reading, case, placement)][with_gradient]``: array (n_draws, 2) of
    (value, slope) RMSEs; ``thesis[(case, with_gradient)]``: the thesis' (value, slope).
    """
    readings = list(dict.fromkeys(k[0] for k in errors))
    cells = list(dict.fromkeys(k[1:] for k in errors))
    fig, axes = plt.subplots(2, len(readings), figsize=(6.5 * len(readings), 8.0),
                             sharey="row", squeeze=False)
    colors = {True: "tab:blue", False: "tab:orange"}
    for col, reading in enumerate(readings):
        for row, quantity in enumerate(("value", "slope")):
            ax = axes[row, col]
            for c, (case, placement) in enumerate(cells):
                for with_gradient, offset in ((True, -0.18), (False, 0.18)):
                    e = errors[(reading, case, placement)][with_gradient][:, row]
                    box = ax.boxplot([e], positions=[c + offset], widths=0.3, patch_artist=True,
                                     showmeans=True, meanprops={"marker": "D", "markersize": 5,
                                                                "markerfacecolor": "white",
                                                                "markeredgecolor": "k"})
                    for patch in box["boxes"]:
                        patch.set_facecolor(colors[with_gradient])
                        patch.set_alpha(0.6)
                    ax.plot(c + offset, thesis[(case, with_gradient)][row], "*", color="red",
                            ms=13, mec="k", zorder=5)
            ax.set_xticks(range(len(cells)))
            ax.set_xticklabels([f"{case}\n({placement})" for case, placement in cells])
            ax.set_yscale("log")
            ax.yaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
            ax.yaxis.set_minor_formatter(matplotlib.ticker.FuncFormatter(
                lambda v, _: f"{v:g}" if f"{v:.0e}"[0] in "25" else ""))
            ax.grid(True, which="both", axis="y", alpha=0.3)
            n = len(next(iter(errors.values()))[True])
            ax.set_title(f"reading {reading}: {quantity} test RMSE ({n} draws)", fontsize=10)
            ax.set_ylabel(f"{quantity} RMSE")
    handles = [matplotlib.patches.Patch(color=colors[True], alpha=0.6, label="with gradients"),
               matplotlib.patches.Patch(color=colors[False], alpha=0.6, label="values only"),
               matplotlib.lines.Line2D([], [], marker="*", color="red", mec="k", ls="", ms=13,
                                       label="thesis Table 4.1a"),
               matplotlib.lines.Line2D([], [], marker="D", color="white", mec="k", ls="",
                                       label="mean over draws")]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=9)
    fig.suptitle("Table 4.1a under both readings of sigma = 0.3 "
                 "(rbf_d: exp(-0.3 |x - z|^2); scaled: Gaussian width 0.3 on [0, 1])")
    fig.tight_layout(rect=(0.0, 0.05, 1.0, 0.95))
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _shaded_mesh(ax, verts: np.ndarray, faces: np.ndarray, color) -> None:
    tri = verts[faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    light = np.array([-0.4, -0.6, 0.7])
    light /= np.linalg.norm(light)
    shade = 0.35 + 0.65 * np.abs(n @ light)
    colors = np.clip(np.asarray(matplotlib.colors.to_rgb(color))[None] * shade[:, None], 0, 1)
    ax.add_collection3d(Poly3DCollection(tri, facecolors=colors, edgecolor="none"))


def _box(ax, bounds: np.ndarray, title: str) -> None:
    ax.set_xlim(bounds[0, 0], bounds[1, 0])
    ax.set_ylim(bounds[0, 1], bounds[1, 1])
    ax.set_zlim(bounds[0, 2], bounds[1, 2])
    ax.set_box_aspect(bounds[1] - bounds[0])
    ax.view_init(elev=22, azim=-62)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.set_title(title, fontsize=10)


def plot_surface(panels: list[tuple[str, np.ndarray, np.ndarray]], points: np.ndarray,
                 normals: np.ndarray, bounds: np.ndarray, path: Path) -> None:
    """Training data and marching-cubes surfaces side by side (thesis Fig. 4.4).

    ``panels``: ``(title, vertices (V, 3), faces (F, 3))``; ``bounds`` (2, 3) box shown.
    """
    n = len(panels) + 1
    fig = plt.figure(figsize=(5.5 * n, 5.8))
    ax = fig.add_subplot(1, n, 1, projection="3d")
    ax.scatter(*points.T, s=5, c="k", depthshade=True, label="surface points")
    ax.quiver(*points.T, *normals.T, length=0.2, color="r", lw=0.5, label="unit normals")
    ax.legend(loc="upper left", fontsize=8)
    _box(ax, bounds, f"training data: {len(points)} points with normals")
    for k, (title, verts, faces) in enumerate(panels):
        ax = fig.add_subplot(1, n, k + 2, projection="3d")
        if len(faces):
            _shaded_mesh(ax, verts, faces, ("tab:blue", "tab:orange")[k % 2])
        _box(ax, bounds, title)
    fig.suptitle(f"Implicit surface h(x) = 1 of a synthetic cup from {len(points)} points "
                 "(thesis Sec. 4.4.2, Fig. 4.4)")
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.92))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_two_basin(xx: np.ndarray, yy: np.ndarray, h: np.ndarray, gx: np.ndarray,
                   gy: np.ndarray, data, beta_points: np.ndarray, beta_dirs: np.ndarray,
                   path: Path) -> None:
    """Energy/classifier function of two basins with streamlines (thesis Fig. 4.5)."""
    fig, ax = plt.subplots(figsize=(9, 6.8))
    lim = np.max(np.abs(h))
    cs = ax.contourf(xx, yy, h, levels=30, cmap="RdBu_r", vmin=-lim, vmax=lim)
    fig.colorbar(cs, ax=ax, label="h(x)")
    ax.contour(xx, yy, h, levels=[0.0], colors="k", linewidths=2.0)
    ax.contour(xx, yy, h, levels=[-1.0, 1.0], colors="k", linewidths=0.8, linestyles="--")
    # sign(h) grad h ascends |h|: the flow the energy function certifies in each basin.
    flow_x, flow_y = np.sign(h) * gx, np.sign(h) * gy
    ax.streamplot(xx, yy, flow_x, flow_y, color=(0.2, 0.2, 0.2, 0.5), density=1.1,
                  linewidth=0.6, arrowsize=0.8)
    for c, color in ((1.0, "darkred"), (-1.0, "navy")):
        for t in np.unique(data.trajectory[data.label == c]):
            m = data.trajectory == t
            ax.plot(*data.X[m].T, "-", color=color, lw=1.5)
    ax.plot([], [], "-", color="darkred", label="trajectories, class +1")
    ax.plot([], [], "-", color="navy", label="trajectories, class -1")
    if len(beta_points):
        ax.quiver(*beta_points.T, *beta_dirs.T, color="gold", edgecolor="k", linewidth=0.3,
                  scale=30, width=0.004, label="beta-SV directions")
    ax.plot(*data.attractors.T, "k*", ms=16, mfc="yellow", label="attractors")
    ax.plot([], [], "k-", lw=2, label="h = 0 (basin boundary)")
    ax.plot([], [], "k--", lw=0.8, label="h = +-1 (margins)")
    ax.set_xlim(xx.min(), xx.max())
    ax.set_ylim(yy.min(), yy.max())
    ax.set_aspect("equal")
    ax.set_xlabel("x1")
    ax.set_ylabel("x2")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), fontsize=8, ncol=3)
    ax.set_title("Combined energy function and classifier for two sets of trajectories "
                 "(Fig. 4.5);\nstreamlines follow sign(h) grad h")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_scaling(rows: list[dict[str, Any]], budget_s: float, path: Path) -> None:
    """Log-log training time against the number of constraints, one panel per family.

    One line per solver and tolerance; the label gives the largest objective gap
    (relative to the best feasible objective of each size) over the sizes it solved.
    """
    families = list(dict.fromkeys(r["family"] for r in rows))
    fig, axes = plt.subplots(1, len(families), figsize=(7.5 * len(families), 7.6),
                             squeeze=False, sharey=True)
    styles = {("smo", 1e-3): ("tab:blue", "o:", "SMO tol 1e-3, value + gradient"),
              ("smo", 1e-6): ("tab:blue", "o-", "SMO tol 1e-6, value + gradient"),
              ("clarabel", 1e-3): ("tab:red", "s:", "Clarabel qp_tol 1e-3, value + gradient"),
              ("clarabel", 1e-6): ("tab:red", "s-", "Clarabel qp_tol 1e-6, value + gradient"),
              ("osqp", 1e-6): ("tab:purple", "D-", "OSQP qp_tol 1e-6, value + gradient"),
              ("smo_value_only", 1e-3): ("tab:cyan", "o:", "SMO tol 1e-3, value only"),
              ("smo_value_only", 1e-6): ("tab:cyan", "o--", "SMO tol 1e-6, value only"),
              ("libsvm_value_only", 1e-3): ("k", "^:", "libsvm tol 1e-3, value only"),
              ("libsvm_value_only", 1e-6): ("k", "^--", "libsvm tol 1e-6, value only")}
    notes = {"clean": "position noise 0.15 (demonstrations as recorded)",
             "noisy": "position noise 1.0 (stress case: overlapping classes)"}
    for ax, family in zip(axes[0], families):
        fam = [r for r in rows if r["family"] == family]
        for k, (run, (color, style, label)) in enumerate(styles.items()):
            mine = [r for r in fam if (r["method"], r["tol"]) == run]
            pts = [(r["n_constraints"], r["fit_s"]) for r in mine if r["fit_s"] is not None]
            if pts:
                n, t = np.array(pts).T
                gaps = [abs(r["objective_rel_gap"]) for r in mine if "objective_rel_gap" in r]
                gap = f" (|obj. gap| <= {max(gaps):.0e})" if gaps else ""
                ax.loglog(n, t, style, color=color, label=label + gap)
            skipped = [r["n_constraints"] for r in mine if r["fit_s"] is None]
            if skipped:
                # staggered below the budget line so markers of several runs stay visible
                ax.plot(skipped, [budget_s * 0.85**k] * len(skipped), "x", color=color, ms=9,
                        mew=2)
        ax.plot([], [], "x", color="gray", ms=9, mew=2, label="skipped: over the time budget")
        ax.axhline(budget_s, color="gray", lw=0.8, ls=":", label=f"time budget {budget_s:g} s")
        sizes = sorted({r["n_constraints"] for r in fam})
        ax.set_xticks(sizes)
        ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
        ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        ax.set_xlabel("number of constraints")
        ax.set_title(f"{family}: {notes.get(family, '')}", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=2)
    axes[0, 0].set_ylabel("training time [s] (median, warm)")
    fig.suptitle("Training time vs problem size (two-basin trajectories, 2-D, rbf, C = 10); "
                 "obj. gap: relative to the best feasible objective of the size")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
