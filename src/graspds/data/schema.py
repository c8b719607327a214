"""The column schema shared by the NPZ and CSV demonstration files.

A file is a table with one row per sample:

==============  ==========  ================================================
field           shape       meaning
==============  ==========  ================================================
``t``           (N,)        time in seconds, strictly increasing within a demo
``x``           (N, d)      positions
``xdot``        (N, d)      velocities (optional: finite differences if absent)
``demo_id``     (N,)        integer label of the demo a row belongs to (optional)
``ch_<name>``   (N, k)      extra channel ``<name>`` (optional, any number)
==============  ==========  ================================================

Without ``demo_id`` the file holds one demo. With it, the rows of each demo must be
contiguous; demos are numbered 0, 1, ... in their order of appearance (the labels
themselves are not kept). Optional metadata: ``attractor`` (d,), ``frame`` and
``name`` (strings). How the fields are spelled in each format is described in
:mod:`graspds.data.npz` and :mod:`graspds.data.csvfile`.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import DemoError
from .demo import Demo, check_demo_arrays
from .demoset import DEFAULT_END_TOL, DemoSet

CHANNEL_PREFIX = "ch_"
"""Prefix of extra-channel fields in files (``ch_fingers`` holds channel ``fingers``)."""


@dataclass
class Table:
    """The parsed content of one demonstration file (before validation as demos).

    ``row_label(i)`` names data row ``i`` the way the file's user would find it,
    e.g. ``"line 12"`` in a CSV file.
    """

    source: str
    t: np.ndarray
    x: np.ndarray
    xdot: np.ndarray | None = None
    demo_id: np.ndarray | None = None
    channels: dict[str, np.ndarray] = field(default_factory=dict)
    attractor: np.ndarray | None = None
    frame: str | None = None
    name: str | None = None
    row_label: Callable[[int], str] = lambda i: f"row {i}"


def _runs(table: Table) -> list[tuple[int, int, object]]:
    """Contiguous ``(start, stop, label)`` row ranges, one per demo."""
    n = table.t.shape[0]
    if table.demo_id is None:
        return [(0, n, None)]
    ids = table.demo_id
    cuts = np.flatnonzero(ids[1:] != ids[:-1]) + 1
    starts = np.concatenate([[0], cuts])
    stops = np.concatenate([cuts, [n]])
    seen: dict[object, int] = {}
    runs = []
    for a, b in zip(starts, stops):
        label = ids[a].item()
        if label in seen:
            raise DemoError(
                f"{table.source}: rows of demo_id {label} are not contiguous (at "
                f"{table.row_label(seen[label])} and again at {table.row_label(int(a))}); "
                "keep the rows of each demo together"
            )
        seen[label] = int(a)
        runs.append((int(a), int(b), label))
    return runs


def table_demos(table: Table, first_index: int = 0) -> list[Demo]:
    """Split a table into validated demos; errors name the demo index and rows.

    Parameters
    ----------
    table : Table
    first_index : int
        0-based index of the table's first demo in the set being built (when several
        files are loaded into one set).
    """
    demos = []
    for k, (a, b, label) in enumerate(_runs(table)):
        where = f"{table.row_label(a)} to {table.row_label(b - 1)}"
        tag = "" if label is None else f"demo_id {label}, "
        ctx = f"{table.source}: demo {first_index + k} (0-based index; {tag}{where})"
        xdot = None if table.xdot is None else table.xdot[a:b]
        chans = {name: v[a:b] for name, v in table.channels.items()}
        t, x, xdot, chans = check_demo_arrays(table.t[a:b], table.x[a:b], xdot, chans, ctx)
        demos.append(Demo.from_positions(t, x, chans) if xdot is None else Demo(t, x, xdot, chans))
    return demos


def _agreed(values: Sequence[object], what: str, sources: Sequence[str]) -> object:
    """The common value of a metadata field over files (``None`` if no file sets it)."""
    given = [(v, s) for v, s in zip(values, sources) if v is not None]
    if not given:
        return None
    first, src = given[0]
    for value, other in given[1:]:
        same = np.array_equal(value, first) if isinstance(first, np.ndarray) else value == first
        if not same:
            raise DemoError(
                f"{other}: {what} {value!r} differs from {first!r} in {src}; files loaded "
                f"into one set must agree, or pass {what}= explicitly"
            )
    return first


def demoset_from_tables(
    tables: Sequence[Table],
    attractor: np.ndarray | None,
    frame: str | None,
    name: str | None,
    end_tol: float = DEFAULT_END_TOL,
    end_atol: float | None = None,
) -> DemoSet:
    """Build one :class:`DemoSet` from the tables of one or more files.

    Explicit ``attractor``/``frame``/``name`` win over the files' metadata, which must
    agree across files. Defaults: the mean end point, ``"world"``, and the file stem
    (one file) or ``""``.
    """
    if not tables:
        raise DemoError("demo set is empty: no demonstration files were given")
    demos: list[Demo] = []
    for table in tables:
        demos.extend(table_demos(table, len(demos)))
    sources = [t.source for t in tables]
    if attractor is None:
        attractor = _agreed([t.attractor for t in tables], "attractor", sources)
    if frame is None:
        frame = _agreed([t.frame for t in tables], "frame", sources)
        frame = "world" if frame is None else frame
    if name is None:
        name = _agreed([t.name for t in tables], "name", sources)
        if name is None:
            name = Path(tables[0].source).stem if len(tables) == 1 else ""
    return DemoSet(tuple(demos), attractor, frame, name, end_tol, end_atol)


def table_from(data: Demo | DemoSet, source: str = "") -> Table:
    """The table of a demo (no ``demo_id``) or of a set (``demo_id`` 0, 1, ...)."""
    if isinstance(data, Demo):
        return Table(source, data.t, data.x, data.xdot, None, dict(data.channels))
    if isinstance(data, DemoSet):
        chans = {n: data.channel(n) for n in data.channel_names}
        return Table(
            source, data.times(), data.positions(), data.velocities(), data.demo_ids(),
            chans, data.attractor, data.frame, data.name,
        )  # fmt: skip
    raise TypeError(f"expected a Demo or a DemoSet, got {type(data).__name__}")


def expand_paths(paths: str | Path | Sequence[str | Path], suffix: str) -> list[Path]:
    """One path, a sequence of paths, or a folder (all ``*suffix`` files, sorted by name)."""
    if isinstance(paths, (str, Path)):
        path = Path(paths)
        if path.is_dir():
            found = sorted(path.glob(f"*{suffix}"))
            if not found:
                raise DemoError(f"{path}: folder holds no {suffix} files")
            return found
        return [path]
    return [Path(p) for p in paths]


def write_atomically(path: str | Path, content: Callable[[object], None], binary: bool) -> Path:
    """Write a file through a temporary file in the same folder, then rename it.

    ``content(fh)`` writes to the open temporary file; readers never see a partial
    file, and an error leaves any previous file in place.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        mode = "wb" if binary else "w"
        encoding = None if binary else "utf-8"
        with os.fdopen(fd, mode, encoding=encoding, newline=None if binary else "") as fh:
            content(fh)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
