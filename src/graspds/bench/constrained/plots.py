"""Top view of the bolt-channel task (constraint paper, Fig. 5/6 style): the bolts, the
channel centreline, the tool's board and the recorded grasp-frame and tool paths of
successful and fail demonstrations (or of trials)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ...data.tool_use_demos import ToolUseDemo  # noqa: E402
from ...sim.tool_path_scene import ToolPathConfig, ToolPathScene  # noqa: E402


def draw_tool_path_scene(ax, tps: ToolPathScene) -> None:
    """Bolts (circles to scale), centreline, entry/exit and the board on ``ax`` (world
    x, y in m)."""
    slot, tool = tps.slot, tps.tool
    bolts = slot.to_world(slot.bolt_positions())
    for x, y in bolts:
        ax.add_patch(plt.Circle((x, y), slot.bolt_radius, color="0.45", zorder=2))
    line = slot.to_world(tps.path.point(np.linspace(0, tps.path.length, 200)))
    ax.plot(line[:, 0], line[:, 1], ":", color="0.3", lw=1, label="channel centreline")
    ends = slot.to_world(tps.path.point(np.array([0.0, tps.path.length])))
    ax.plot(*ends[0], "v", color="k", ms=6)
    ax.plot(*ends[1], "*", color="k", ms=10, label="exit (target)")
    bx, by, _ = tool.board_half_size
    px, py, _ = tool.position
    ax.add_patch(plt.Rectangle((px - bx, py - by), 2 * bx, 2 * by, color="#c8a878",
                               alpha=0.5, zorder=0, label="tool board"))
    target = tps.target_pose()[0]
    ax.plot(target[0], target[1], "P", color="tab:green", ms=9, label="target EE pose")


def tool_path_figure(config: ToolPathConfig, demos: Sequence[ToolUseDemo],
                     title: str = "") -> plt.Figure:
    """Top view with each demo's grasp-frame path (solid) and tracked tool path (thin,
    with the tracker's bias): successes blue, fails red."""
    tps = ToolPathScene(config)
    fig, ax = plt.subplots(figsize=(9.0, 7.5))
    draw_tool_path_scene(ax, tps)
    labelled = set()
    for demo in demos:
        colour = "tab:blue" if demo.success else "tab:red"
        kind = "success" if demo.success else "fail"
        ax.plot(demo.robot_position[:, 0], demo.robot_position[:, 1], "-", color=colour,
                lw=1.4, alpha=0.85, label=None if kind in labelled else f"EE ({kind})")
        ax.plot(demo.tool_position[:, 0], demo.tool_position[:, 1], "-", color=colour,
                lw=0.5, alpha=0.5,
                label=None if kind in labelled else f"tracked tool ({kind})")
        ax.plot(*demo.robot_position[-1, :2], "o", color=colour, ms=4)
        labelled.add(kind)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or "bolt channel, top view")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def save_tool_path_figure(config: ToolPathConfig, demos: Sequence[ToolUseDemo],
                          path: str | Path, title: str = "") -> Path:
    """:func:`tool_path_figure` written as a PNG to ``path``; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig = tool_path_figure(config, demos, title)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_table3(tps: ToolPathScene, results: dict, model, path: str | Path,
                title: str = "Table III trials: fin-tip paths from the same initial configurations") -> Path:
    """Fig. 6 analog: one top-view panel per method with every trial's fin-tip path
    (green: success, red: jam or timeout), its start (dot) and, on the proposed
    method's panel, the critical region (the CCT's positional band) for the target."""
    path = Path(path)
    names = list(results)
    cols = min(4, len(names))
    rows = int(np.ceil(len(names) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 5.0 * rows), squeeze=False)
    r_tar, R_tar = tps.target_pose()
    region = model.critical_region(r_tar, R_tar)
    lo = tps.slot.to_world(tps.path.point(np.array([0.0, tps.path.length])))
    for ax, name in zip(axes.flat, names):
        draw_tool_path_scene(ax, tps)
        if name.startswith("proposed"):
            ax.plot(region.positions[:, 0], region.positions[:, 1], "-", color="tab:purple", lw=0.8,
                    alpha=0.7, label="CCT (grasp frame)")
        ok = 0
        for res in results[name]:
            if len(res.time) == 0:
                continue
            colour = "tab:green" if res.success else "tab:red"
            ok += res.success
            ax.plot(res.tip_position[:, 0], res.tip_position[:, 1], "-", color=colour, lw=0.8, alpha=0.8)
            ax.plot(*res.tip_position[0, :2], ".", color=colour, ms=4)
        ax.set_title(f"{name}: {ok}/{len(results[name])} succeed")
        ax.set_aspect("equal")
        ax.set_xlim(lo[:, 0].min() - 0.12, lo[:, 0].max() + 0.12)
        ax.set_ylim(lo[:, 1].min() - 0.25, lo[:, 1].max() + 0.08)
        ax.grid(alpha=0.3)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


__all__ = ["draw_tool_path_scene", "plot_table3", "save_tool_path_figure", "tool_path_figure"]
