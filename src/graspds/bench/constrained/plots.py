"""Top view of the bolt-channel task (constraint paper, Fig. 5/6 style): the bolts, the
channel centreline, the tool's board and the recorded grasp-frame and tool paths of
successful and fail demonstrations (or of trials); side and top views of the plate-rack
trials (the second task)."""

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


def _save(fig: plt.Figure, path: Path) -> Path:
    """Lay out ``fig``, write it as a PNG to ``path`` (folders created) and close it."""
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _outcomes(results) -> tuple[list, int]:
    """``(colour, result)`` of every trial that recorded samples (green: success, red:
    not) and the number of successes."""
    drawn = [("tab:green" if res.success else "tab:red", res) for res in results if len(res.time)]
    return drawn, sum(res.success for _, res in drawn)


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
        drawn, ok = _outcomes(results[name])
        for colour, res in drawn:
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
    return _save(fig, path)


def plot_plate_rack_trials(tps, results: dict, model, path: str | Path,
                           title: str = "second task (plate rack): plate-tip paths from the same starts") -> Path:
    """Per method (one row): the side view in the rack's cross-section plane (rack y
    across the rows, z up; the pins of each row project onto one slanted segment) and
    the top view (world x, y; pin bases as circles, tops as dots), with every trial's
    plate-tip path (green: success, red: jam or timeout), its start (dot), the tip's
    path of the task (dotted) and, on the proposed method's side view, the CCT of the
    grasp frame shifted onto the tip (the positional band ``model.critical_region``)."""
    path = Path(path)
    names = list(results)
    fig, axes = plt.subplots(len(names), 2, figsize=(10.0, 4.6 * len(names)), squeeze=False)
    R, o = tps.rack_rotation, tps.rack_origin
    slot = tps.slot
    base = np.column_stack([slot.bolt_positions(), np.zeros(len(slot.bolt_positions()))])
    tops = base + slot.bolt_height * slot.bolt_axes()
    line = tps.path.point(np.linspace(-tps.config.via_back, tps.path.length, 50))
    r_tar, R_tar = tps.target_pose()
    cct = model.critical_region(r_tar, R_tar).positions + (tps.tip_at(tps.path.length) - r_tar)
    cct_local = (cct - o) @ R
    world_base, world_tops = base @ R.T + o, tops @ R.T + o
    for row, name in zip(axes, names):
        side, top = row
        for b, t in zip(base, tops):
            side.plot([b[1], t[1]], [b[2], t[2]], "-", color="0.45", lw=2.5, alpha=0.25)
        side.plot(line[:, 0], line[:, 1], ":", color="0.2", lw=1, label="tip path (task)")
        side.plot(*line[-1], "*", color="k", ms=9, label="target")
        if name.startswith("proposed"):
            side.plot(cct_local[:, 1], cct_local[:, 2], "-", color="tab:purple", lw=0.8, label="CCT (at the tip)")
        for b, t in zip(world_base, world_tops):
            top.add_patch(plt.Circle(b[:2], slot.bolt_radius, color="0.45", zorder=2))
            top.plot(*t[:2], ".", color="0.3", ms=3)
        tip_world = tps.tip_at(tps.path.length)
        top.plot(*tip_world[:2], "*", color="k", ms=9)
        drawn, ok = _outcomes(results[name])
        for colour, res in drawn:
            local = (res.tip_position - o) @ R
            side.plot(local[:, 1], local[:, 2], "-", color=colour, lw=0.8, alpha=0.8)
            side.plot(local[0, 1], local[0, 2], ".", color=colour, ms=4)
            top.plot(res.tip_position[:, 0], res.tip_position[:, 1], "-", color=colour, lw=0.8, alpha=0.8)
            top.plot(*res.tip_position[0, :2], ".", color=colour, ms=4)
        side.set_title(f"{name}: {ok}/{len(results[name])} succeed (side view)")
        side.set_xlabel("across the rows: rack y (m)")
        side.set_ylabel("z (m)")
        top.set_title(f"{name}: top view")
        top.set_xlabel("x (m)")
        top.set_ylabel("y (m)")
        for ax in row:
            ax.set_aspect("equal")
            ax.grid(alpha=0.3)
        side.legend(fontsize=7, loc="lower left")
    fig.suptitle(title)
    return _save(fig, path)


__all__ = ["draw_tool_path_scene", "plot_plate_rack_trials", "plot_table3", "save_tool_path_figure",
           "tool_path_figure"]
