"""Demonstrations in NumPy ``.npz`` files (schema: :mod:`graspds.data.schema`).

One array per field: ``t`` (N,), ``x`` (N, d), optional ``xdot`` (N, d), optional
``demo_id`` (N,) integers, optional ``ch_<name>`` (N, k) per extra channel, and
optional metadata ``attractor`` (d,), ``frame`` and ``name`` (0-d string arrays).
Rows are numbered from 0 in error messages. Files are read within the bounds of
:class:`graspds.archive.NpzArchive` (never unpickling, never allocating what a
member merely declares) and written atomically (temporary file, then rename).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ..archive import NpzArchive
from ..errors import DemoError
from .demo import CHANNEL_NAME, Demo
from .demoset import DEFAULT_END_TOL, DemoSet
from .schema import (
    CHANNEL_PREFIX,
    Table,
    demoset_from_tables,
    expand_paths,
    table_from,
    write_atomically,
)

_NUMERIC = ("t", "x", "xdot", "demo_id", "attractor")
_STRINGS = ("frame", "name")


def _read_arrays(path: Path) -> dict[str, np.ndarray]:
    """Every array of the archive, read within the bounds of :class:`graspds.archive.NpzArchive`."""
    with open(path, "rb") as fh:
        magic = fh.read(6)
    if magic == b"\x93NUMPY":
        raise DemoError(f"{path}: is a single .npy array, not an .npz archive of fields")
    with NpzArchive(path, DemoError) as archive:
        return {key: archive.read(key) for key in archive.members}


def _check_numeric(path: Path, key: str, arr: np.ndarray, ndim: int) -> np.ndarray:
    if arr.dtype.kind not in "iuf":
        raise DemoError(f"{path}: field {key!r} must be numeric, got dtype {arr.dtype}")
    if arr.ndim != ndim:
        want = "(N,)" if ndim == 1 else "(N, k)"
        raise DemoError(f"{path}: field {key!r} must have shape {want}, got {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        pos = np.argwhere(bad)[0]
        where = f"row {pos[0]}" + (f", column {pos[1]}" if ndim == 2 else "")
        raise DemoError(f"{path}: field {key!r} is NaN or inf at {where}")
    return arr


def _table(path: Path) -> Table:
    arrays = _read_arrays(path)
    for key in arrays:
        ok = key in _NUMERIC or key in _STRINGS
        if key.startswith(CHANNEL_PREFIX):
            ok = bool(CHANNEL_NAME.match(key[len(CHANNEL_PREFIX):]))
        if not ok:
            raise DemoError(
                f"{path}: unknown field {key!r}; expected t, x, xdot, demo_id, "
                f"{CHANNEL_PREFIX}<name>, attractor, frame, name"
            )
    for key in ("t", "x"):
        if key not in arrays:
            raise DemoError(f"{path}: required field {key!r} is missing")
    t = _check_numeric(path, "t", arrays["t"], 1)
    n = t.shape[0]
    x = _check_numeric(path, "x", arrays["x"], 2)
    fields = {"x": x}
    xdot = None
    if "xdot" in arrays:
        xdot = fields["xdot"] = _check_numeric(path, "xdot", arrays["xdot"], 2)
        if xdot.shape != x.shape:
            raise DemoError(f"{path}: field 'xdot' has shape {xdot.shape} but 'x' has {x.shape}")
    demo_id = None
    if "demo_id" in arrays:
        demo_id = fields["demo_id"] = _check_numeric(path, "demo_id", arrays["demo_id"], 1)
        if demo_id.dtype.kind not in "iu":
            raise DemoError(f"{path}: field 'demo_id' must hold integers, got {demo_id.dtype}")
    channels = {}
    for key, arr in arrays.items():
        if key.startswith(CHANNEL_PREFIX):
            channels[key[len(CHANNEL_PREFIX):]] = fields[key] = _check_numeric(path, key, arr, 2)
    for key, arr in fields.items():
        if arr.shape[0] != n:
            raise DemoError(f"{path}: field {key!r} has {arr.shape[0]} rows but 't' has {n}")
    attractor = None
    if "attractor" in arrays:
        attractor = _check_numeric(path, "attractor", arrays["attractor"], 1)
    meta: dict[str, str] = {}
    for key in _STRINGS:
        if key in arrays:
            value = arrays[key]
            if value.dtype.kind != "U" or value.ndim != 0:
                raise DemoError(f"{path}: field {key!r} must be a 0-d string array")
            meta[key] = str(value)
    return Table(
        str(path), t, x, xdot, demo_id, channels, attractor, meta.get("frame"),
        meta.get("name"), lambda i: f"row {i}",
    )  # fmt: skip


def load_npz(
    paths: str | Path | Sequence[str | Path],
    *,
    attractor: ArrayLike | None = None,
    frame: str | None = None,
    name: str | None = None,
    end_tol: float = DEFAULT_END_TOL,
    end_atol: float | None = None,
) -> DemoSet:
    """Load demonstrations from one or more ``.npz`` files into one :class:`DemoSet`.

    Parameters
    ----------
    paths : path, folder or sequence of paths
        Each file holds one demo (no ``demo_id``) or several (with ``demo_id``). A
        folder means all its ``*.npz`` files sorted by name. Demos are numbered in
        file order, then row order.
    attractor : array_like, shape (d,), optional
        Overrides the files' ``attractor``; without either, the mean end point.
    frame, name : str, optional
        Override the files' metadata. Defaults ``"world"`` and the file stem (one
        file) or ``""``.
    end_tol, end_atol : float
        End-point tolerances, as for :class:`DemoSet`.

    Returns
    -------
    DemoSet
        Velocities are finite differences of ``x`` when a file has no ``xdot``.

    Raises
    ------
    DemoError
        Unreadable, pickled or malformed files (naming the file, field and row), and
        every demo problem :class:`Demo`/:class:`DemoSet` reject.
    FileNotFoundError
        A path does not exist.
    """
    tables = [_table(p) for p in expand_paths(paths, ".npz")]
    return demoset_from_tables(tables, attractor, frame, name, end_tol, end_atol)


def save_npz(data: Demo | DemoSet, path: str | Path) -> Path:
    """Write a demo or a set to one ``.npz`` file that :func:`load_npz` reads back.

    A ``DemoSet`` is stored with ``demo_id`` 0, 1, ... and its ``attractor``,
    ``frame`` and ``name``; a ``Demo`` without them. The write is atomic.

    Parameters
    ----------
    data : Demo or DemoSet
    path : path
        Destination; ``.npz`` is *not* appended automatically.

    Returns
    -------
    Path
        The written file.
    """
    table = table_from(data, str(path))
    arrays: dict[str, np.ndarray] = {"t": table.t, "x": table.x, "xdot": table.xdot}
    arrays.update({CHANNEL_PREFIX + k: v for k, v in table.channels.items()})
    if table.demo_id is not None:
        arrays["demo_id"] = table.demo_id
        arrays["attractor"] = table.attractor
        arrays["frame"] = np.array(table.frame)
        arrays["name"] = np.array(table.name)
    return write_atomically(path, lambda fh: np.savez(fh, **arrays), binary=True)
