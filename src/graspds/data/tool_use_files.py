"""Tool-use demonstrations in ``.npz`` files (see :mod:`graspds.data.tool_use_demos`).

One file holds a whole :class:`ToolUseDemoSet`, one row per sample:

======================  ==========  ============================================
field                   shape       meaning
======================  ==========  ============================================
``demo_id``             (N,) int    demo of the row, 0..D-1, rows of a demo contiguous
``t``                   (N,)        time (s), strictly increasing within a demo
``robot_position``      (N, 3)      end-effector position (m, world frame)
``robot_quat``          (N, 4)      end-effector orientation, unit quaternion (w, x, y, z)
``tool_position``       (N, 3)      tracked tool position (m, world frame)
``tool_quat``           (N, 4)      tracked tool orientation (w, x, y, z)
``success``             (D,) int    1 for a successful demo, 0 for a fail demo
``demo_names``          (D,) str    names of the demos
``name``                () str      name of the set (optional)
======================  ==========  ============================================

Files are read within the bounds of :class:`graspds.archive.NpzArchive` (no
unpickling) and written atomically. Errors name the file, the field and the row.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from ..archive import NpzArchive
from ..errors import DemoError
from ..geometry import matrix_to_quat, quat_to_matrix
from .schema import write_atomically
from .tool_use_demos import ToolUseDemo, ToolUseDemoSet

QUAT_NORM_TOL = 1e-6
"""Largest ``| |q| - 1 |`` accepted for a stored unit quaternion."""

_ROW_FIELDS = {"demo_id": 1, "t": 1, "robot_position": 2, "robot_quat": 2,
               "tool_position": 2, "tool_quat": 2}
_WIDTH = {"robot_position": 3, "robot_quat": 4, "tool_position": 3, "tool_quat": 4}
_DEMO_FIELDS = ("success", "demo_names")


def _read(path: Path) -> dict[str, np.ndarray]:
    with NpzArchive(path, DemoError) as archive:
        arrays = {key: archive.read(key) for key in archive.members}
    for key in arrays:
        if key not in _ROW_FIELDS and key not in _DEMO_FIELDS and key != "name":
            raise DemoError(f"{path}: unknown field {key!r}; expected "
                            f"{', '.join([*_ROW_FIELDS, *_DEMO_FIELDS, 'name'])}")
    for key in (*_ROW_FIELDS, *_DEMO_FIELDS):
        if key not in arrays:
            raise DemoError(f"{path}: required field {key!r} is missing")
    n = len(arrays["t"]) if arrays["t"].ndim == 1 else -1
    for key, ndim in _ROW_FIELDS.items():
        arr = arrays[key]
        if arr.dtype.kind not in "iuf":
            raise DemoError(f"{path}: field {key!r} must be numeric, got dtype {arr.dtype}")
        if arr.ndim != ndim or (ndim == 2 and arr.shape[1] != _WIDTH[key]):
            want = "(N,)" if ndim == 1 else f"(N, {_WIDTH[key]})"
            raise DemoError(f"{path}: field {key!r} must have shape {want}, got {arr.shape}")
        if arr.shape[0] != n:
            raise DemoError(f"{path}: field {key!r} has {arr.shape[0]} rows but 't' has {n}")
        bad = ~np.isfinite(arr)
        if bad.any():
            raise DemoError(f"{path}: field {key!r} is NaN or inf at row {np.argwhere(bad)[0][0]}")
    if arrays["demo_id"].dtype.kind not in "iu":
        raise DemoError(f"{path}: field 'demo_id' must hold integers")
    for key in ("robot_quat", "tool_quat"):
        err = np.abs(np.linalg.norm(arrays[key], axis=1) - 1.0)
        if (err > QUAT_NORM_TOL).any():
            row = int(np.argmax(err > QUAT_NORM_TOL))
            raise DemoError(f"{path}: field {key!r} at row {row} is not a unit quaternion "
                            f"(norm {np.linalg.norm(arrays[key][row]):.6f}), so not a rotation")
    return arrays


def load_tool_use_demos(path: str | Path) -> ToolUseDemoSet:
    """Read a :class:`ToolUseDemoSet` from ``path`` (schema in the module docstring).

    Raises
    ------
    DemoError
        Unreadable, pickled or malformed files (naming the field and row) and every
        problem :class:`ToolUseDemo` rejects.
    """
    path = Path(path)
    arrays = _read(path)
    ids = arrays["demo_id"]
    success, names = arrays["success"], arrays["demo_names"]
    if names.dtype.kind != "U" or names.ndim != 1:
        raise DemoError(f"{path}: field 'demo_names' must be a 1-d string array")
    if success.dtype.kind not in "iub" or success.shape != names.shape:
        raise DemoError(f"{path}: field 'success' must hold one integer per demo "
                        f"({names.shape[0]} names), got {success.dtype} {success.shape}")
    n_demos = len(names)
    starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
    runs = ids[starts]
    if sorted(runs.tolist()) != list(range(n_demos)) or len(runs) != n_demos:
        raise DemoError(f"{path}: 'demo_id' must number {n_demos} contiguous demos 0..{n_demos - 1}"
                        f" (found runs {runs.tolist()})")
    bounds = np.r_[starts, len(ids)]
    demos: dict[int, ToolUseDemo] = {}
    for k, (a, b) in enumerate(zip(bounds[:-1], bounds[1:])):
        i = int(runs[k])
        demos[i] = ToolUseDemo(
            arrays["t"][a:b], arrays["robot_position"][a:b],
            quat_to_matrix(arrays["robot_quat"][a:b]), arrays["tool_position"][a:b],
            quat_to_matrix(arrays["tool_quat"][a:b]), success=bool(success[i]),
            name=str(names[i]))
    name = str(arrays["name"]) if "name" in arrays else path.stem
    return ToolUseDemoSet([demos[i] for i in range(n_demos)], name)


def save_tool_use_demos(demos: ToolUseDemoSet, path: str | Path) -> Path:
    """Write ``demos`` to ``path`` atomically; :func:`load_tool_use_demos` reads it back."""
    if not isinstance(demos, ToolUseDemoSet):
        demos = ToolUseDemoSet(demos)
    cat = np.concatenate
    arrays = {
        "demo_id": cat([np.full(d.n_samples, i, dtype=np.int64) for i, d in enumerate(demos)]),
        "t": cat([d.t for d in demos]),
        "robot_position": cat([d.robot_position for d in demos]),
        "robot_quat": cat([matrix_to_quat(d.robot_rotation) for d in demos]),
        "tool_position": cat([d.tool_position for d in demos]),
        "tool_quat": cat([matrix_to_quat(d.tool_rotation) for d in demos]),
        "success": np.array([int(d.success) for d in demos], dtype=np.int64),
        "demo_names": np.array([d.name for d in demos], dtype=str),
        "name": np.array(demos.name, dtype=str),
    }

    def write(fh) -> None:
        buffer = io.BytesIO()
        np.savez(buffer, **arrays)
        fh.write(buffer.getvalue())

    return write_atomically(path, write, binary=True)


__all__ = ["QUAT_NORM_TOL", "load_tool_use_demos", "save_tool_use_demos"]
