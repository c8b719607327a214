"""Pictures of the errt bench: search trees on the maps (Figs. 5.1, 5.4), time and cost
per planner (Fig. 5.5), and the start-variance sweep (Fig. 5.7)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .problems import LOWER, UPPER  # noqa: E402


def _tree(ax, res, colour) -> None:
    nodes, parents = res.nodes, res.parents
    if len(parents) != len(nodes) or not np.any(parents >= 0):
        ax.plot(nodes[:, 0], nodes[:, 1], ".", ms=1, color=colour)
    else:
        segs = [(nodes[p], nodes[i]) for i, p in enumerate(parents) if p >= 0]
        from matplotlib.collections import LineCollection

        ax.add_collection(LineCollection(segs, colors=colour, linewidths=0.5))
    if res.success:
        ax.plot(res.path[:, 0], res.path[:, 1], "-", color="white", lw=1.6)


def plot_trees(maps, results: dict, path: Path) -> None:
    """One panel per planner: its tree and path over the map it plans on."""
    names = list(results)
    cols = min(5, len(names))
    rows = int(np.ceil(len(names) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.2 * rows), squeeze=False)
    g = np.linspace(0.0, 1.0, 120)
    XX, YY = np.meshgrid(g, g)
    grid = np.column_stack([XX.ravel(), YY.ravel()])
    H = maps.energy.energy(grid).reshape(XX.shape)
    H0 = maps.energy_thesis.energy(grid).reshape(XX.shape)
    Cm = maps.cost.cost(grid).reshape(XX.shape)
    for ax, name in zip(axes.ravel(), names):
        res = results[name]
        field = H if name == "eRRT" else H0 if name == "eRRT-thesis" else Cm
        ax.contourf(XX, YY, field, 24, cmap="viridis")
        for d in maps.demos:
            ax.plot(d.x[:, 0], d.x[:, 1], "-", color="tab:cyan", lw=0.7)
        _tree(ax, res, "tab:red")
        ax.plot(*res.path[:1].T, "o", color="white", ms=4) if res.success else None
        ax.set_title(f"{name}: {res.n_nodes} nodes, {res.time_s:.2f} s" + ("" if res.success else " (failed)"),
                     fontsize=8)
        ax.set_xlim(LOWER[0], UPPER[0])
        ax.set_ylim(LOWER[1], UPPER[1])
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
    for ax in axes.ravel()[len(names):]:
        ax.axis("off")
    fig.suptitle(f"{maps.kind}: eRRT on the energy map, cost-map planners on the cost map (darker = lower)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_summary(rows: list[dict], names: tuple[str, ...], kinds: tuple[str, ...], path: Path) -> None:
    """Median planning time (log scale, IQR bars) and median path cost per planner and problem."""
    fig, (ax_t, ax_c) = plt.subplots(1, 2, figsize=(12, 4))
    width = 0.8 / len(names)
    for j, name in enumerate(names):
        t_med, t_lo, t_hi, c_med = [], [], [], []
        for kind in kinds:
            sel = [r for r in rows if r["experiment"] == "problems" and r["problem"] == kind and r["planner"] == name]
            t = np.array([r["time_s"] for r in sel])
            q = np.percentile(t, [25, 50, 75])
            t_med.append(q[1]); t_lo.append(q[1] - q[0]); t_hi.append(q[2] - q[1])
            c = [r["path_cost"] for r in sel if r["success"]]
            c_med.append(np.median(c) if c else np.nan)
        x = np.arange(len(kinds)) + (j - len(names) / 2 + 0.5) * width
        ax_t.bar(x, t_med, width, yerr=[t_lo, t_hi], label=name, capsize=2)
        ax_c.bar(x, c_med, width, label=name)
    for ax, title in ((ax_t, "planning time (s), median and IQR"), (ax_c, "path cost (integral of the cost map)")):
        ax.set_xticks(range(len(kinds)))
        ax.set_xticklabels(kinds)
        ax.set_title(title, fontsize=9)
    ax_t.set_yscale("log")
    ax_c.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_variance(rows: list[dict], path: Path) -> None:
    """Median time and cost against the start spread on ``localmin`` (Fig. 5.7)."""
    sel = [r for r in rows if r["experiment"] == "variance"]
    fracs = sorted({r["start_sd_fraction"] for r in sel})
    fig, (ax_t, ax_c) = plt.subplots(1, 2, figsize=(10, 3.6))
    for name in sorted({r["planner"] for r in sel}):
        t = [np.median([r["time_s"] for r in sel if r["planner"] == name and r["start_sd_fraction"] == f])
             for f in fracs]
        c = [np.median([r["path_cost"] for r in sel if r["planner"] == name and r["start_sd_fraction"] == f
                        and r["success"]] or [np.nan]) for f in fracs]
        ax_t.plot(np.array(fracs) * 100, t, "o-", label=name)
        ax_c.plot(np.array(fracs) * 100, c, "o-", label=name)
    ax_t.set_yscale("log")
    ax_t.set_ylabel("median planning time (s)")
    ax_c.set_ylabel("median path cost")
    for ax in (ax_t, ax_c):
        ax.set_xlabel("start spread (% of the space)")
    ax_c.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_corridors(body, demos, results: dict, path: Path) -> None:
    """The bar robot's tree (centres) and path (bars every few nodes) per hybrid planner."""
    fig, axes = plt.subplots(1, len(results), figsize=(4 * len(results), 4), squeeze=False)
    for ax, (name, res) in zip(axes[0], results.items()):
        for lo, hi in body.boxes:
            ax.add_patch(plt.Rectangle(lo, hi[0] - lo[0], hi[1] - lo[1], color="0.2"))
        for d in demos:
            ax.plot(d.x[:, 0], d.x[:, 1], "-", color="tab:cyan", lw=0.8)
        ax.plot(res.nodes[:, 0], res.nodes[:, 1], ".", color="tab:red", ms=1)
        if res.success:
            half = 0.5 * body.length
            for q in res.path[:: max(1, len(res.path) // 25)]:
                a = half * np.array([np.cos(q[2]), np.sin(q[2])])
                ax.plot([q[0] - a[0], q[0] + a[0]], [q[1] - a[1], q[1] + a[1]], "-", color="tab:blue", lw=1)
        ax.set_title(f"{name}: {res.n_nodes} nodes, {res.time_s:.1f} s" + ("" if res.success else " (failed)"),
                     fontsize=9)
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_aspect("equal")
    fig.suptitle("planar bar robot (x, y, heading): tree centres (red), path bars (blue), demos (cyan)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_patches(maps, examples: dict, path: Path) -> None:
    """Goal regions (problem 4): one row per capped face, one panel per planner: the map
    it plans on, the object (grey), the cap (red), both patches (green: reachable,
    dashed: capped), its tree and path."""
    from ...data.synthetic_planning import PATCH_OBJECT, PATCHES
    from .goal_regions import CAPS

    configs = list(examples)
    names = list(examples[configs[0]])
    fig, axes = plt.subplots(len(configs), len(names), figsize=(2.6 * len(names), 2.7 * len(configs)),
                             squeeze=False)
    g = np.linspace(0.0, 1.0, 120)
    XX, YY = np.meshgrid(g, g)
    grid = np.column_stack([XX.ravel(), YY.ravel()])
    fields = {"eRRT": maps.energy.energy(grid).reshape(XX.shape),
              "eRRT-thesis": maps.energy_thesis.energy(grid).reshape(XX.shape)}
    cost = maps.cost.cost(grid).reshape(XX.shape)
    for row, capped in zip(axes, configs):
        for ax, name in zip(row, names):
            res = examples[capped][name]
            ax.contourf(XX, YY, fields.get(name, cost), 24, cmap="viridis")
            for d in maps.demos:
                ax.plot(d.x[:, 0], d.x[:, 1], "-", color="tab:cyan", lw=0.6)
            (lo, hi), (clo, chi) = PATCH_OBJECT, CAPS[capped]
            ax.add_patch(plt.Rectangle(lo, hi[0] - lo[0], hi[1] - lo[1], color="0.6"))
            ax.add_patch(plt.Rectangle(clo, chi[0] - clo[0], chi[1] - clo[1], color="tab:red", alpha=0.8))
            for patch, (a, b) in PATCHES.items():
                ax.plot([a[0], b[0]], [a[1], b[1]], "--" if patch == capped else "-",
                        color="black" if patch == capped else "lime", lw=2.5)
            _tree(ax, res, "tab:orange")
            ax.set_title(f"{name}: {res.n_nodes} nodes, {res.time_s:.2f} s" + ("" if res.success else " (failed)"),
                         fontsize=7)
            ax.set_xlim(LOWER[0], UPPER[0])
            ax.set_ylim(LOWER[1], UPPER[1])
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
        row[0].set_ylabel(f"{capped} patch capped", fontsize=8)
    fig.suptitle("goal regions: two patches (green reachable, dashed capped), cap in red; eRRT on the energy map, "
                 "the others on the cost map; tree orange, path white", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


_WINDOW_COLOURS = {"hybrid eRRT": "tab:red", "J+RRT0.4": "tab:blue", "J+RRT0.8": "tab:cyan",
                   "OMPL-RRTConnect": "tab:green", "OMPL-RRT": "tab:olive"}


def plot_window_paths(demos, examples: dict, path: Path) -> None:
    """Problem 3 (Figs. 5.10, 5.12): per window, the hand paths of one solution of each
    planner (and the IK certificate, dashed) seen from the side (x-z, the wall a vertical
    band with the window gap) and from the front (y-z, the window outline)."""
    from .window import TARGET, WALL_SIZE, WALL_X, WINDOW_Z

    labels = list(examples)
    fig, axes = plt.subplots(2, len(labels), figsize=(max(6.0, 3.3 * len(labels)), 6.4), squeeze=False)
    width, height, thickness = WALL_SIZE
    for col, label in enumerate(labels):
        side = int(label[6:]) / 100
        lo, hi = WINDOW_Z - side / 2, WINDOW_Z + side / 2
        ax_side, ax_front = axes[0, col], axes[1, col]
        for z0, z1 in ((0.0, lo), (hi, height)):
            ax_side.add_patch(plt.Rectangle((WALL_X - thickness / 2, z0), thickness, z1 - z0, color="0.6"))
        ax_front.add_patch(plt.Rectangle((-side / 2, lo), side, side, fill=False, ec="0.3", lw=1.5))
        for d in demos:
            ax_side.plot(d.x[:, 0], d.x[:, 2], "-", color="0.75", lw=0.8)
            ax_front.plot(d.x[:, 1], d.x[:, 2], "-", color="0.75", lw=0.8)
        cert = examples[label]["certificate"]
        ax_side.plot(cert[:, 0], cert[:, 2], "k--", lw=0.8)
        for name, (res, hand) in examples[label]["results"].items():
            if hand is None:
                continue
            colour = _WINDOW_COLOURS.get(name, "k")
            ax_side.plot(hand[:, 0], hand[:, 2], "-", color=colour, lw=1.2, label=f"{name} {res.time_s:.2f} s")
            ax_front.plot(hand[:, 1], hand[:, 2], "-", color=colour, lw=1.2)
        for ax in (ax_side, ax_front):
            ax.plot(TARGET[0] if ax is ax_side else TARGET[1], TARGET[2], "*", color="k", ms=10)
            ax.set_aspect("equal")
            ax.tick_params(labelsize=7)
        ax_side.set_xlim(0.0, 0.8)
        ax_side.set_ylim(0.0, 1.0)
        ax_front.set_xlim(-0.5, 0.5)
        ax_front.set_ylim(0.0, 1.0)
        ax_side.set_title(f"{side:.2f} m window: side view (x-z)", fontsize=8)
        ax_front.set_title("front view (y-z), window outline", fontsize=8)
        ax_side.legend(fontsize=6, loc="lower left")
    fig.suptitle("Hand paths of one solution per planner (grey: demonstrations, dashed: IK certificate, "
                 "star: target)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_window_summary(rows: list[dict], time_limit: float, path: Path) -> None:
    """Problem 3 (Fig. 5.11): success rate and planning time (median, IQR) per window and
    planner; runs at the limit are drawn at the limit, runs not made are left out."""
    from .window import WINDOW_PLANNERS

    sides = sorted({r["window_m"] for r in rows}, reverse=True)
    fig, (ax_s, ax_t) = plt.subplots(1, 2, figsize=(10, 3.8))
    width = 0.8 / len(WINDOW_PLANNERS)
    for j, name in enumerate(WINDOW_PLANNERS):
        colour = _WINDOW_COLOURS.get(name, "k")
        xs, succ, med, lo, hi = [], [], [], [], []
        for i, side in enumerate(sides):
            run = [r for r in rows if r["window_m"] == side and r["planner"] == name and r["time_s"] is not None]
            if not run:
                continue
            t = np.array([r["time_s"] for r in run])
            q25, q50, q75 = np.percentile(t, [25, 50, 75])
            xs.append(i + (j - (len(WINDOW_PLANNERS) - 1) / 2) * width)
            succ.append(np.mean([r["success"] for r in run]))
            med.append(q50)
            lo.append(q50 - q25)
            hi.append(q75 - q50)
        ax_s.bar(xs, succ, width, color=colour, label=name)
        ax_t.errorbar(xs, med, yerr=[lo, hi], fmt="o", color=colour, capsize=2, label=name)
    for ax in (ax_s, ax_t):
        ax.set_xticks(range(len(sides)))
        ax.set_xticklabels([f"{s:.2f}" for s in sides])
        ax.set_xlabel("window side (m)")
    ax_s.set_ylabel("success rate (runs made)")
    ax_s.set_ylim(0, 1.05)
    ax_t.axhline(time_limit, color="0.5", ls=":", lw=1)
    ax_t.text(len(sides) - 0.5, time_limit, "time limit", fontsize=7, ha="right", va="bottom", color="0.4")
    ax_t.set_yscale("log")
    ax_t.set_ylabel("planning time (s), median and IQR")
    fig.legend(*ax_s.get_legend_handles_labels(), fontsize=7, loc="upper center", ncol=len(WINDOW_PLANNERS),
               bbox_to_anchor=(0.5, 0.93))
    fig.suptitle("7-DoF arm through a window (runs not made after the limit-bound rule are left out)", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.86))
    fig.savefig(path, dpi=90)
    plt.close(fig)
