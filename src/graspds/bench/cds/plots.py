"""Figures of ``graspds bench cds`` experiments 1 (minimal example) and the alpha/beta
fit on perturbed demonstrations (thesis Figs. 2.5, 2.6, 2.8, 2.11, 2.12)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ...data import ReachGraspDemoSet  # noqa: E402
from ..plots import draw_streamlines, padded_box  # noqa: E402

HAND_LABEL = r"hand position $\xi_x$ [m]"
FINGER_LABEL = r"finger $\xi_f$ [curl, 0 = grasp]"


def _save(fig: plt.Figure, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def _demo_curves(demos: ReachGraspDemoSet) -> list[np.ndarray]:
    return [d.x for d in demos.joint_demos()]


def plot_minimal(out: Path, demos: ReachGraspDemoSet, models: dict[str, Any],
                 results: dict[str, tuple], X0: np.ndarray,
                 envelope: tuple[np.ndarray, np.ndarray]) -> list[Path]:
    """Write the three minimal-example figures into ``out``:

    * ``cds_minimal_streamlines.png``: CDS fields for the two ``alpha`` values and the
      single mixture, with the demonstrations (Figs. 2.3, 2.6);
    * ``cds_minimal_grid.png``: rollouts from the grid of initial states, premature
      closures in red (Fig. 2.8);
    * ``cds_minimal_push.png``: finger against time after a push of the hand away from
      the target (Figs. 2.4, 2.5, 2.7).
    """
    curves = _demo_curves(demos)
    lo, hi = padded_box(np.vstack(curves + [X0]), pad=0.08)
    names = [n for n in models if n.startswith("cds_alpha") and "_beta" not in n] + ["gmm"]
    paths = []

    fig, axes = plt.subplots(1, len(names), figsize=(5.2 * len(names), 4.6), dpi=100)
    for ax, name in zip(axes, names, strict=True):
        draw_streamlines(ax, models[name], lo, hi)
        ax.set_aspect("auto")
        for i, c in enumerate(curves):
            ax.plot(c[:, 0], c[:, 1], color="0.3", lw=1.6, label="demonstrations" if i == 0 else None)
        model = models[name]
        title = (f"CDS, alpha = {model.alpha:g}, beta = {model.beta:g}" if name != "gmm"
                 else "single GMM over (hand, finger)")
        ax.set_title(title)
        ax.set_xlabel(HAND_LABEL)
        ax.set_ylabel(FINGER_LABEL)
        ax.legend(loc="lower right", fontsize=8)
    paths.append(_save(fig, out / "cds_minimal_streamlines.png"))

    grid_names = [names[0], "gmm"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), dpi=100)
    for ax, name in zip(axes, grid_names, strict=True):
        flags, rollouts = results[name][:2]
        for i, c in enumerate(curves):
            ax.plot(c[:, 0], c[:, 1], color="0.65", lw=3, label="demonstrations" if i == 0 else None)
        ax.plot(envelope[0], -envelope[1], color="k", lw=1.2, ls="--",
                label="least open demonstration")
        for i in range(X0.shape[0]):
            bad = bool(flags[i])
            ax.plot(rollouts[:, i, 0], rollouts[:, i, 1], lw=1.0,
                    color="tab:red" if bad else "tab:blue", alpha=0.8)
            ax.plot(*X0[i], "o", ms=3, color="tab:red" if bad else "tab:blue")
        ax.plot([], [], color="tab:blue", label="fingers close with the hand")
        ax.plot([], [], color="tab:red", label="premature closure")
        ax.plot(0, 0, "k*", ms=12, label="grasp")
        ax.set_title(("CDS" if name != "gmm" else "single GMM") +
                     f": {flags.mean():.0%} premature closures")
        ax.set_xlabel(HAND_LABEL)
        ax.set_ylabel(FINGER_LABEL)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.legend(loc="lower right", fontsize=8)
    paths.append(_save(fig, out / "cds_minimal_grid.png"))

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), dpi=100)
    groups = ([n for n in names if n != "gmm"] + ["gmm"],
              [names[0]] + [n for n in models if "_beta" in n] + ["gmm"])
    for ax, group, what in zip(axes, groups, ("alpha: speed of the reaction",
                                               "beta: amplitude of the reaction"), strict=True):
        for name in group:
            traj, push_time = results[name][2:]
            model = models[name]
            label = ("single GMM" if name == "gmm"
                     else f"CDS alpha = {model.alpha:g}, beta = {model.beta:g}")
            line, = ax.plot(traj.t, traj.x[:, 1], lw=1.8, label=label,
                            ls="--" if name == "gmm" else "-")
            ax.axvline(push_time, color=line.get_color(), lw=0.8, ls=":")
        ax.plot([], [], color="0.3", lw=0.8, ls=":", label="hand pushed away (per run)")
        ax.set_xlabel("time [s]")
        ax.set_ylabel(FINGER_LABEL)
        ax.set_title(what)
        ax.legend(fontsize=8)
    paths.append(_save(fig, out / "cds_minimal_push.png"))
    return paths


def plot_fitting(out: Path, cds: Any, demos: ReachGraspDemoSet, grid: Any, relation: Any,
                 stats: Any, rows: list[dict[str, Any]]) -> list[Path]:
    """Write the alpha/beta figures into ``out``:

    * ``cds_fit_grid.png``: fit error over the (alpha, beta) grid, mean over the
      perturbed demos of each demo's error normalised by its minimum (Fig. 2.12);
    * ``cds_fit_relations.png``: reopening amplitude against the pre-switch hand speed,
      reopening speed against amplitude (Fig. 2.11 a, b) and the grid optima against
      the hand speed with the fitted lines;
    * ``cds_fit_traces.png``: recorded index-proximal finger of three perturbed demos
      with the model at the optimum and at the alpha, beta inferred from the hand
      speed (Fig. 2.11 c).
    """
    from ...coupled.parameters import finger_replay

    paths = []
    E = grid.errors / grid.errors.reshape(len(grid.errors), -1).min(axis=1)[:, None, None]
    fig, ax = plt.subplots(figsize=(6, 5), dpi=100)
    la, lb = np.log10(grid.alphas), np.log10(grid.betas)
    cs = ax.contourf(la, lb, E.mean(axis=0).T, levels=20, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="fit error / best error of the demo (mean over demos)")
    ax.plot(np.log10(grid.best_alpha), np.log10(grid.best_beta), "w+", ms=10, label="per-demo optimum")
    ax.set_xlabel(r"$\log_{10} \alpha$")
    ax.set_ylabel(r"$\log_{10} \beta$")
    ax.set_title(f"finger fit after a target switch ({len(grid.errors)} demos)")
    ax.legend(fontsize=8, loc="upper right")
    paths.append(_save(fig, out / "cds_fit_grid.png"))

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4), dpi=100)
    axes[0].plot(stats.mean_hand_speed, stats.amplitude, "o")
    axes[0].set_xlabel("mean hand speed before the switch [m/s]")
    axes[0].set_ylabel("reopening amplitude [curl]")
    axes[0].set_title("(a) faster hand, smaller reopening")
    axes[1].plot(stats.amplitude, stats.peak_speed, "o")
    axes[1].set_xlabel("reopening amplitude [curl]")
    axes[1].set_ylabel("peak reopening speed [curl/s]")
    axes[1].set_title("(b) faster reopening, larger amplitude")
    v = np.linspace(grid.hand_speed.min(), grid.hand_speed.max(), 20)
    a_line, b_line = relation.predict(v)
    axes[2].plot(grid.hand_speed, grid.best_alpha, "o", color="tab:blue", label="optimum alpha")
    axes[2].plot(grid.hand_speed, grid.best_beta, "s", color="tab:orange", label="optimum beta")
    axes[2].plot(v, a_line, color="tab:blue", label=f"alpha, {relation.form} fit (r = {relation.alpha_r_:.2f})")
    axes[2].plot(v, b_line, color="tab:orange", label=f"beta, {relation.form} fit (r = {relation.beta_r_:.2f})")
    axes[2].set_yscale("log")
    axes[2].set_xlabel("mean hand speed before the switch [m/s]")
    axes[2].set_ylabel("coupling parameter")
    axes[2].set_title("(c) grid optima and relations fitted on half the demos")
    axes[2].legend(fontsize=8)
    paths.append(_save(fig, out / "cds_fit_relations.png"))

    shown = [r for r in rows if "error_inferred" in r][:3]
    fig, axes = plt.subplots(1, max(1, len(shown)), figsize=(5 * max(1, len(shown)), 4), dpi=100,
                             squeeze=False)
    for ax, row in zip(axes[0], shown, strict=False):
        i = row["demo"]
        demo, t_p = demos[i], demos.perturbation_times[i]
        k0 = int(np.searchsorted(demo.t, t_p, side="left"))
        recorded = demo.channels["fingers"][:, 1]
        ax.plot(demo.t, recorded, color="k", lw=2, label="recorded (synthetic subject)")
        for (a, b), style, name in (((row["best_alpha"], row["best_beta"]), "--", "optimum"),
                                    ((row["alpha_inferred"], row["beta_inferred"]), "-", "from hand speed")):
            f = finger_replay(cds, demo, t_p, np.array([a]), np.array([b]))[0, 0][:, 1] + cds.grasp_posture_[1]
            ax.plot(demo.t[k0:], f, ls=style, lw=1.6, label=f"CDS {name} (alpha {a:.2g}, beta {b:.2g})")
        ax.axvline(t_p, color="tab:red", lw=1.2, label="target switch")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("index proximal [curl, 1 = closed]")
        ax.set_title(f"perturbed demo {i}")
        ax.legend(fontsize=7)
    paths.append(_save(fig, out / "cds_fit_traces.png"))
    return paths
