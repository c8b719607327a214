"""Tool-use demonstrations: the robot's and the tracked tool's pose trajectories on one clock.

The constraint-aware DS (constraint paper, seed 001, Sec. II and III-B) learns from
demonstrations that record, at every sample, the end-effector pose ``(r, R)`` of the
robot and the pose of the tool it grasps and uses, as a vision tracker reports it (with
its bias and noise). Each demonstration is labelled a success (the task was completed)
or a fail demonstration (the demonstrator deliberately broke the task's constraint near
the constraint region, footnote 4).

A :class:`ToolUseDemo` is immutable; its arrays are read-only float64 copies checked at
construction: one strictly increasing clock ``t`` shared by robot and tool (a tracker
sampled on its own clock must be resampled to the robot's first), finite positions, and
orientations that are rotations (orthonormal, determinant +1, within
:data:`ROTATION_TOL`). Errors name the demo.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DemoError
from ..geometry import log_so3, relative_state
from .demo import MIN_SAMPLES, Demo, _as_float_array, _check_finite
from .demoset import DemoSet

ROTATION_TOL = 1e-6
"""Largest ``|R^T R - I|`` entry (and ``|det R - 1|``) accepted as a rotation."""


def check_rotations(R: np.ndarray, what: str, label: str) -> None:
    """Raise :class:`DemoError` unless every ``R[i]`` (n, 3, 3) is a rotation matrix."""
    if R.ndim != 3 or R.shape[1:] != (3, 3):
        raise DemoError(f"{label}: {what} must have shape (T, 3, 3), got {R.shape}")
    _check_finite(R.reshape(len(R), 9), what, label)
    gram = np.einsum("nji,njk->nik", R, R) - np.eye(3)
    bad = (np.abs(gram).max(axis=(1, 2)) > ROTATION_TOL) | (
        np.abs(np.linalg.det(R) - 1.0) > ROTATION_TOL)
    if bad.any():
        i = int(np.argmax(bad))
        raise DemoError(
            f"{label}: {what} at sample {i} is not a rotation (R^T R - I up to "
            f"{np.abs(gram[i]).max():.2e}, det {np.linalg.det(R[i]):.6f}); orthonormalise "
            "the tracker output or pass unit quaternions"
        )


def _positions(value: ArrayLike, what: str, n: int, label: str) -> np.ndarray:
    arr = _as_float_array(value, what, label)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise DemoError(f"{label}: {what} must have shape (T, 3), got {arr.shape}")
    if arr.shape[0] != n:
        raise DemoError(
            f"{label}: {what} has {arr.shape[0]} samples but t has {n}; robot and tool "
            "trajectories must be sampled on one clock (resample the tracker to the robot's)"
        )
    _check_finite(arr, what, label)
    return arr


@dataclass(frozen=True, eq=False)
class ToolUseDemo:
    """One demonstration of a tool-held task.

    Parameters
    ----------
    t : array_like, shape (T,)
        Sample times (s), strictly increasing, ``T >= 3``.
    robot_position, robot_rotation : array_like, shapes (T, 3) and (T, 3, 3)
        End-effector position (m, world frame {s}) and orientation.
    tool_position, tool_rotation : array_like, shapes (T, 3) and (T, 3, 3)
        Tracked tool pose in {s}, on the same clock.
    success : bool
        True for a successful execution, False for a fail demonstration.
    name : str
        How errors and plots name the demo.
    tool_t : array_like, shape (T,), optional
        The tracker's own time stamps; given, they must equal ``t`` (else
        :class:`DemoError`: the clocks differ).
    """

    t: np.ndarray
    robot_position: np.ndarray
    robot_rotation: np.ndarray
    tool_position: np.ndarray
    tool_rotation: np.ndarray
    success: bool = True
    name: str = "demo"

    def __init__(self, t: ArrayLike, robot_position: ArrayLike, robot_rotation: ArrayLike,
                 tool_position: ArrayLike, tool_rotation: ArrayLike, success: bool = True,
                 name: str = "demo", tool_t: ArrayLike | None = None) -> None:
        label = f"demo {name!r}"
        t_arr = _as_float_array(t, "t", label)
        if t_arr.ndim != 1 or len(t_arr) < MIN_SAMPLES:
            raise DemoError(f"{label}: t must be 1-D with >= {MIN_SAMPLES} samples, "
                            f"got shape {t_arr.shape}")
        _check_finite(t_arr, "t", label)
        if np.any(np.diff(t_arr) <= 0):
            k = int(np.argmax(np.diff(t_arr) <= 0)) + 1
            raise DemoError(f"{label}: t is not strictly increasing at sample {k}")
        n = len(t_arr)
        if tool_t is not None:
            tt = _as_float_array(tool_t, "tool_t", label)
            if tt.shape != t_arr.shape:
                raise DemoError(
                    f"{label}: the tool trajectory has {tt.shape[0] if tt.ndim else 0} "
                    f"samples and the robot's {n}; resample the tracker to the robot clock")
            if not np.allclose(tt, t_arr, rtol=0.0, atol=1e-9):
                k = int(np.argmax(~np.isclose(tt, t_arr, rtol=0.0, atol=1e-9)))
                raise DemoError(
                    f"{label}: tool and robot clocks differ from sample {k} (tool "
                    f"{tt[k]!r} s, robot {t_arr[k]!r} s); resample the tracker to the robot clock")
        arrays = {"t": t_arr,
                  "robot_position": _positions(robot_position, "robot_position", n, label),
                  "tool_position": _positions(tool_position, "tool_position", n, label)}
        for key, value in (("robot_rotation", robot_rotation), ("tool_rotation", tool_rotation)):
            R = _as_float_array(value, key, label)
            if R.ndim == 3 and R.shape[0] != n:
                raise DemoError(
                    f"{label}: {key} has {R.shape[0]} samples but t has {n}; robot and tool "
                    "trajectories must be sampled on one clock")
            check_rotations(R, key, label)
            arrays[key] = R
        for key, arr in arrays.items():
            arr.flags.writeable = False
            object.__setattr__(self, key, arr)
        object.__setattr__(self, "success", bool(success))
        object.__setattr__(self, "name", str(name))

    @property
    def n_samples(self) -> int:
        return len(self.t)

    def robot_state(self) -> np.ndarray:
        """``[r, xi]`` (T, 6): position (m) and rotation vector ``log(R)`` (rad)."""
        return np.concatenate([self.robot_position, log_so3(self.robot_rotation)], axis=1)

    def tool_state(self) -> np.ndarray:
        """``[r, xi]`` (T, 6) of the tracked tool."""
        return np.concatenate([self.tool_position, log_so3(self.tool_rotation)], axis=1)

    def relative_states(self) -> np.ndarray:
        """``[r_tar - r, log(R^T R_tar)]`` (T, 6) relative to the demo's last sample, the
        target of Sec. II-B of the constraint paper (every demo converges to 0)."""
        return relative_state(self.robot_position, self.robot_rotation,
                              self.robot_position[-1], self.robot_rotation[-1])


class ToolUseDemoSet(Sequence[ToolUseDemo]):
    """Successful and fail demonstrations of one task, in recording order."""

    def __init__(self, demos: Sequence[ToolUseDemo], name: str = "") -> None:
        demos = list(demos)
        if not demos:
            raise DemoError(f"tool-use demo set {name!r} is empty")
        for i, demo in enumerate(demos):
            if not isinstance(demo, ToolUseDemo):
                raise DemoError(f"tool-use demo set {name!r}: item {i} is a "
                                f"{type(demo).__name__}, not a ToolUseDemo")
        names = [d.name for d in demos]
        if len(set(names)) != len(names):
            dup = next(n for n in names if names.count(n) > 1)
            raise DemoError(f"tool-use demo set {name!r}: two demos are named {dup!r}")
        self._demos = demos
        self.name = name

    def __len__(self) -> int:
        return len(self._demos)

    def __getitem__(self, i):  # type: ignore[override]
        if isinstance(i, slice):
            return ToolUseDemoSet(self._demos[i], self.name)
        return self._demos[i]

    def __iter__(self) -> Iterator[ToolUseDemo]:
        return iter(self._demos)

    @property
    def successes(self) -> list[ToolUseDemo]:
        return [d for d in self._demos if d.success]

    @property
    def failures(self) -> list[ToolUseDemo]:
        return [d for d in self._demos if not d.success]


RELATIVE_LAYOUTS = {"pose": slice(0, 6), "position": slice(0, 3), "planar": slice(0, 2)}
"""Columns of the relative state each layout keeps (``[r_rel, xi_rel]``, ``r_rel``, its x-y)."""


def relative_demo_set(demos: Sequence[ToolUseDemo], layout: str = "pose",
                      masks: Sequence[np.ndarray] | None = None, name: str = "") -> DemoSet:
    """The demos' relative states as a :class:`DemoSet` converging to 0, for a DS
    learned on the relative state (e.g. SEDS, LPV-DS, MT, as the constraint paper's
    baselines; :class:`graspds.ds.RelativePoseField` drives a robot with it).

    Parameters
    ----------
    demos : sequence of ToolUseDemo
    layout : {"pose", "position", "planar"}
        Columns kept (:data:`RELATIVE_LAYOUTS`).
    masks : sequence of (T_i,) bool arrays, optional
        Samples kept per demo (e.g. a critical configuration route); the kept samples
        must end at the demo's last one, so that each demo still converges to 0.
    name : str
        Name of the set.

    Raises
    ------
    DemoError
        An unknown layout, a mask of the wrong length, or one keeping fewer than
        :data:`MIN_SAMPLES` samples or not ending at the last sample (naming the demo).
    """
    if layout not in RELATIVE_LAYOUTS:
        raise DemoError(f"layout={layout!r} must be one of {sorted(RELATIVE_LAYOUTS)}")
    cols = RELATIVE_LAYOUTS[layout]
    out = []
    for i, demo in enumerate(demos):
        keep = np.ones(demo.n_samples, bool) if masks is None else np.asarray(masks[i], bool)
        if keep.shape != (demo.n_samples,):
            raise DemoError(f"demo {demo.name!r}: mask has shape {keep.shape}, expected "
                            f"({demo.n_samples},)")
        if keep.sum() < MIN_SAMPLES or not keep[-1]:
            raise DemoError(f"demo {demo.name!r}: the mask keeps {int(keep.sum())} samples"
                            f"{'' if keep[-1] else ' and drops the last one'}; a relative demo "
                            f"needs >= {MIN_SAMPLES} samples ending at the target")
        out.append(Demo.from_positions(demo.t[keep], demo.relative_states()[keep][:, cols]))
    return DemoSet(tuple(out), attractor=np.zeros(cols.stop), frame="target", name=name)


__all__ = ["RELATIVE_LAYOUTS", "ROTATION_TOL", "ToolUseDemo", "ToolUseDemoSet", "check_rotations",
           "relative_demo_set"]
