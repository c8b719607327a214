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


def plot_catch_success(path: Path, attempts: list[dict[str, Any]], gravity: float) -> None:
    """Catch success against the time the arm had (the predicted flight time to the catch
    point): (a) per throw, ASVM and naive side by side, unreachable throws hollow;
    (b) success rate per flight-time bin for both methods (reachable throws only)."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4), dpi=110)
    styles = {"asvm": ("tab:blue", 0.06), "naive": ("tab:orange", -0.06)}
    for name, (color, dy) in styles.items():
        rows = [r for r in attempts if r["method"] == name and r["in_zone"]]
        t = np.array([r["flight_time"] for r in rows])
        ok = np.array([r["success"] for r in rows], dtype=float)
        reach = np.array([r["reachable"] for r in rows])
        y = ok + dy
        axes[0].scatter(t[reach], y[reach], color=color, s=22, label=f"{name}: reachable")
        axes[0].scatter(t[~reach], y[~reach], facecolors="none", edgecolors=color, s=22,
                        label=f"{name}: unreachable in time")
    axes[0].set_yticks([0, 1], ["dropped", "held"])
    axes[0].set_xlabel("time the arm had: predicted flight time to the catch point [s]")
    axes[0].set_title(f"(a) every throw at g = {gravity} m/s^2 (throws never in the zone left out)", fontsize=9)
    axes[0].legend(fontsize=7, loc="center right")
    times = np.array([r["flight_time"] for r in attempts if r["in_zone"]])
    if times.size:
        edges = np.arange(np.floor(times.min() * 10) / 10, times.max() + 0.1, 0.1)
        centres = 0.5 * (edges[:-1] + edges[1:])
        width = 0.04
        for name, (color, _) in styles.items():
            rate, counts = [], []
            for lo, hi in zip(edges[:-1], edges[1:]):
                sel = [r["success"] for r in attempts if r["method"] == name and r["reachable"]
                       and lo <= r["flight_time"] < hi]
                rate.append(np.mean(sel) if sel else np.nan)
                counts.append(len(sel))
            shift = -width / 2 if name == "asvm" else width / 2
            axes[1].bar(centres + shift, np.nan_to_num(rate), width, color=color, label=name)
            for c, v, n in zip(centres + shift, rate, counts):
                axes[1].text(c, (0 if np.isnan(v) else v) + 0.02, f"n={n}", ha="center", fontsize=6)
    axes[1].set_ylim(0, 1.1)
    axes[1].set_xlabel("flight time to the catch point [s] (0.1 s bins)")
    axes[1].set_ylabel("success rate (reachable throws)")
    axes[1].set_title("(b) success against the time the arm had", fontsize=9)
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_catch_trial(path: Path, episode: Any, hold_point: np.ndarray, grasp_points: np.ndarray,
                     interception: Any, row: dict[str, Any]) -> None:
    """One throw: (a) heights over time of the hand's hold point and the two grasp points
    (balls), the planned catch time marked; (b) the same paths seen from the side (x-z),
    the predicted catch point starred."""
    from ...geometry import quat_to_matrix

    R_ee = quat_to_matrix(episode.ee_quat)
    hold = episode.ee_position + np.einsum("nij,j->ni", R_ee, hold_point)
    pose = episode.objects["bell"]
    R_o = quat_to_matrix(pose[:, 3:])
    balls = pose[:, None, :3] + np.einsum("nij,kj->nki", R_o, grasp_points)
    t = episode.time
    policy = (episode.phase == "policy") & (np.min(balls[:, :, 2], axis=1) > -0.05)  # side view: above the table
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6), dpi=110)
    axes[0].plot(t, hold[:, 2], color="k", lw=1.6, label="hand hold point")
    for k in range(len(grasp_points)):
        axes[0].plot(t, balls[:, k, 2], color=CLASS_COLORS[k], lw=1.2, label=f"grasp point {k + 1}")
    axes[0].axvline(interception.time, color="tab:red", ls=":", label="planned catch time")
    if np.any(~policy):
        axes[0].axvspan(t[~policy][0], t[-1], color="0.9", label="lift test")
    axes[0].set_xlabel("time since release [s]")
    axes[0].set_ylabel("height above the table [m]")
    axes[0].legend(fontsize=7)
    verdict = "held" if row["success"] else "dropped"
    axes[0].set_title(f"(a) throw {row['throw']} ({row['method']}): {verdict}, flight "
                      f"{row['flight_time']:.2f} s, arrives at {row['catch_speed']:.1f} m/s", fontsize=9)
    axes[1].plot(hold[policy, 0], hold[policy, 2], color="k", lw=1.6, label="hand hold point")
    for k in range(len(grasp_points)):
        axes[1].plot(balls[policy, k, 0], balls[policy, k, 2], color=CLASS_COLORS[k], lw=1.2,
                     label=f"grasp point {k + 1}")
    if interception.state is not None:
        c = interception.state
        pts = c.position[:, None] + quat_to_matrix(c.quat) @ grasp_points.T
        axes[1].plot(pts[0], pts[2], "*", color="tab:red", ms=12, label="predicted grasp points at the catch")
    axes[1].set_xlabel("x [m]")
    axes[1].set_ylabel("z [m]")
    axes[1].set_aspect("equal", adjustable="datalim")
    axes[1].legend(fontsize=7)
    axes[1].set_title("(b) side view of the policy phase (until the object falls below the table)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
