"""Graspable configurations (GC): where the robot holds the tool stably (Eq. (1)).

Constraint paper (seed 001, Sec. II-A). The robot pose seen from the tracked tool,

    r_rel_tool = R_tool^T (r_tool - r),     R_rel_tool = R_tool^T R,
    p_rel_tool = [r_rel_tool, log(R_rel_tool)]                      (6,) m and rad,

stays almost constant while the tool is held. Over a window of ``N`` samples, with
``K_j = {1, ..., min(N, T - 1 - j)}`` (0-based ``j``),

    D_j = max_k |p_{j+k} - p_j| - min_k |p_{j+k} - p_j|                 (1a, 1b)

and sample ``j`` is a graspable configuration when ``D_j <= epsilon`` (1c). Only
samples with a full window (``j + N <= T - 1``) are candidates: near the end the
window of Eq. (1a) is truncated, and with a single lag ``D = 0`` for any motion, so
read literally every demonstration would have a GC at its second-to-last sample. The norm mixes metres and radians as
the paper's does. The orientation part of ``p_{j+k} - p_j`` is taken as the relative
rotation vector ``log(R_j^T R_{j+k})`` (tool-relative rotations): it equals the
difference of rotation vectors to first order, and stays right where they wrap at pi
(a gripper pointing down at a tool lying flat is a half turn about a horizontal axis,
where ``log`` jumps between ``xi`` and ``-xi``).

Tracker noise: the tool pose comes from a vision tracker, and with millimetre noise at
100 Hz the sample-to-sample differences of Eq. (1a) are dominated by it (the spread of
a held tool is then as large as that of an approaching robot). The tool-relative poses
can therefore be smoothed first (:func:`smooth_poses`, a centred moving average over
``smoothing`` samples; 1 keeps the data as recorded); the GC set is then made of the
smoothed poses.

Reading of "the first element of {GC}_i" (Eq. (5)): footnote 3 assumes the grasp is
held until the task is completed, so a demonstration's grasp is its **longest run of
consecutive GC samples**, and its first element is where that run starts (a pause of
the free robot before the grasp also has a small spread, but a shorter run).
"""

from __future__ import annotations

import numpy as np

from ..data.tool_use_demos import ToolUseDemo
from ..errors import DemoError
from ..geometry import exp_so3, log_so3, relative_rotation


def tool_relative_poses(demo: ToolUseDemo) -> tuple[np.ndarray, np.ndarray]:
    """The robot pose in the tracked tool's frame (Sec. II-A): positions
    ``R_tool^T (r_tool - r)`` (T, 3) m and rotations ``R_tool^T R`` (T, 3, 3)."""
    Rt = demo.tool_rotation
    r_rel = np.einsum("nji,nj->ni", Rt, demo.tool_position - demo.robot_position)
    return r_rel, relative_rotation(Rt, demo.robot_rotation)


def smooth_poses(r: np.ndarray, R: np.ndarray, width: int) -> tuple[np.ndarray, np.ndarray]:
    """Centred moving averages over ``width`` samples (odd; 1: unchanged) of positions
    (T, 3) and rotations (T, 3, 3): the mean position, and for rotations one Karcher
    step ``R_j exp(mean_l log(R_j^T R_{j+l}))`` (windows shrink at the ends)."""
    if width <= 1:
        return r, R
    h = width // 2
    T = len(r)
    lags = np.arange(-h, h + 1)
    idx = np.arange(T)[:, None] + lags[None, :]
    valid = (idx >= 0) & (idx < T)
    idx = np.clip(idx, 0, T - 1)
    count = valid.sum(axis=1, keepdims=True)
    r_s = (r[idx] * valid[:, :, None]).sum(axis=1) / count
    xi = log_so3(relative_rotation(R[:, None], R[idx])) * valid[:, :, None]
    return r_s, R @ exp_so3(xi.sum(axis=1) / count)


def tool_relative_states(demo: ToolUseDemo) -> np.ndarray:
    """``p_rel_tool = [r_rel_tool, log(R_rel_tool)]`` (T, 6) of a demonstration (m, rad)."""
    r_rel, R_rel = tool_relative_poses(demo)
    return np.concatenate([r_rel, log_so3(R_rel)], axis=1)


def windowed_spread(r: np.ndarray, R: np.ndarray, window: int) -> np.ndarray:
    """``D_j`` of Eq. (1b) (T,) for tool-relative positions ``r`` (T, 3) and rotations
    ``R`` (T, 3, 3) (module docstring); ``inf`` for the last ``window`` samples (their
    window is truncated).

    Memory and time grow as ``T * window``.
    """
    T = len(r)
    spread = np.full(T, np.inf)
    m = T - window  # samples with a full window
    if m <= 0:
        return spread
    idx = np.arange(m)[:, None] + np.arange(1, window + 1)[None, :]
    dr = r[idx] - r[:m, None, :]
    dxi = log_so3(relative_rotation(R[:m, None], R[idx]))
    steps = np.sqrt((dr ** 2).sum(axis=2) + (dxi ** 2).sum(axis=2))
    spread[:m] = steps.max(axis=1) - steps.min(axis=1)
    return spread


def graspable_mask(demo: ToolUseDemo, window: int, epsilon: float, smoothing: int = 1) -> np.ndarray:
    """Eq. (1c): ``D_j <= epsilon`` (T,) bool for a demonstration (module docstring)."""
    return windowed_spread(*smooth_poses(*tool_relative_poses(demo), smoothing), window) <= epsilon


def longest_run(mask: np.ndarray) -> tuple[int, int] | None:
    """``(start, stop)`` of the longest run of True in ``mask`` (the first of equal
    runs), or None when ``mask`` has no True."""
    padded = np.concatenate([[False], mask, [False]]).astype(np.int8)
    edges = np.flatnonzero(np.diff(padded))
    if len(edges) == 0:
        return None
    starts, stops = edges[::2], edges[1::2]
    k = int(np.argmax(stops - starts))
    return int(starts[k]), int(stops[k])


def grasp_interval(demo: ToolUseDemo, window: int, epsilon: float, smoothing: int = 1) -> tuple[int, int] | None:
    """Samples ``[start, stop)`` of a demonstration's sustained grasp (module docstring),
    or None when it has no GC sample."""
    return longest_run(graspable_mask(demo, window, epsilon, smoothing))


def graspable_configurations(demo: ToolUseDemo, window: int, epsilon: float, smoothing: int = 1
                             ) -> tuple[np.ndarray, int]:
    """The GC set of a success demonstration and the sample its grasp starts at.

    Returns
    -------
    gc : (m, 6) ndarray
        Tool-relative states ``p_rel_tool`` (smoothed) of the sustained grasp's samples.
    start : int
        Index of its first sample in the demonstration.

    Raises
    ------
    DemoError
        No sample satisfies Eq. (1c): no stable grasp found.
    """
    r_rel, R_rel = smooth_poses(*tool_relative_poses(demo), smoothing)
    spread = windowed_spread(r_rel, R_rel, window)
    run = longest_run(spread <= epsilon)
    if run is None:
        finite = spread[np.isfinite(spread)]
        lowest = f"{finite.min():.3g}" if len(finite) else "undefined"
        raise DemoError(
            f"demo {demo.name!r}: no stable grasp found (no graspable configuration: the "
            f"windowed spread D of Eq. (1) never falls to epsilon={epsilon:g}, its lowest "
            f"value is {lowest}); raise epsilon, shorten the window, smooth the track more, or "
            "check the tool track")
    p = np.concatenate([r_rel[run[0]:run[1]], log_so3(R_rel[run[0]:run[1]])], axis=1)
    return p, run[0]


__all__ = ["grasp_interval", "graspable_configurations", "graspable_mask", "longest_run",
           "smooth_poses", "tool_relative_poses", "tool_relative_states", "windowed_spread"]
