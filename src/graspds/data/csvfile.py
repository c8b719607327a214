"""Demonstrations in CSV files (schema: :mod:`graspds.data.schema`).

Layout: optional metadata comment lines, a header line, then one line per sample::

    # frame: world
    # name: pour
    # attractor: 0.52 -0.1 0.3
    demo_id,t,x0,x1,x2,xdot0,xdot1,xdot2,ch_fingers_0,ch_fingers_1
    0,0.00,0.10,0.20,0.40,0.0,0.0,0.0,0.1,0.1
    ...

Columns, in any order: ``t``; ``x0`` ... ``x{d-1}``; optionally ``xdot0`` ...
``xdot{d-1}`` (all or none); optionally ``demo_id`` (integers); optionally
``ch_<name>_<j>`` for column ``j`` (0, 1, ...) of channel ``<name>``. Metadata lines
are ``# key: value`` before the header, with keys ``frame``, ``name`` and
``attractor`` (numbers separated by spaces or commas); other comment lines are
ignored. Blank lines are skipped. Error messages give 1-based line numbers of the
file, as a text editor shows them. Files are written with 17 significant digits (exact
float64 round trip) and atomically.
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DemoError, ParameterError
from .demo import Demo
from .demoset import DEFAULT_END_TOL, DemoSet
from .schema import (
    CHANNEL_PREFIX,
    Table,
    demoset_from_tables,
    expand_paths,
    table_from,
    write_atomically,
)

_INDEXED = re.compile(r"(x|xdot)(\d+)\Z")
_CHANNEL = re.compile(re.escape(CHANNEL_PREFIX) + r"([A-Za-z_][A-Za-z0-9_]*)_(\d+)\Z")
_META_KEYS = ("frame", "name", "attractor")


def read_commented_csv(path: Path, meta_keys: tuple[str, ...], example: str
                       ) -> tuple[dict[str, str], list[str], list[list[str]], list[int], int]:
    """Read a CSV file with leading ``# key: value`` metadata comments.

    Returns the metadata whose keys are in ``meta_keys``, the header cells, the
    non-blank data rows, their 1-based line numbers and the header's line number.
    A missing header raises :class:`DemoError` naming ``example`` columns (e.g.
    ``"t,x0,x1"``); malformed CSV and non-UTF-8 text raise it with the line.
    """
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise DemoError(f"{path}: not a UTF-8 text file ({exc})") from None
    lines_in = text.splitlines(keepends=True)
    meta: dict[str, str] = {}
    skip = 0
    for raw in lines_in:
        stripped = raw.strip()
        if stripped and not stripped.startswith("#"):
            break
        key, sep, value = stripped[1:].partition(":")
        if sep and key.strip() in meta_keys:
            meta[key.strip()] = value.strip()
        skip += 1
    reader = csv.reader(lines_in[skip:])
    header: list[str] | None = None
    header_line = 0
    rows: list[list[str]] = []
    lines: list[int] = []
    try:
        for row in reader:
            if not row or all(not cell.strip() for cell in row):
                continue
            if header is None:
                header = [cell.strip() for cell in row]
                header_line = skip + reader.line_num
                continue
            rows.append(row)
            lines.append(skip + reader.line_num)
    except csv.Error as exc:
        raise DemoError(f"{path}, line {skip + reader.line_num}: malformed CSV ({exc})") from None
    if header is None:
        raise DemoError(f"{path}: no header line; expected columns like {example}")
    return meta, header, rows, lines, header_line


def _columns(path: Path, header: list[str], header_line: int) -> dict[str, object]:
    """Map each schema field to the column positions that hold it."""
    layout: dict[str, object] = {"x": {}, "xdot": {}, "channels": {}}
    seen: set[str] = set()
    for pos, name in enumerate(header):
        if name in seen:
            raise DemoError(f"{path}, line {header_line}: column {name!r} appears twice")
        seen.add(name)
        indexed = _INDEXED.match(name)
        channel = _CHANNEL.match(name)
        if name in ("t", "demo_id"):
            layout[name] = pos
        elif indexed:
            layout[indexed.group(1)][int(indexed.group(2))] = pos
        elif channel:
            layout["channels"].setdefault(channel.group(1), {})[int(channel.group(2))] = pos
        else:
            raise DemoError(
                f"{path}, line {header_line}: unknown column {name!r}; expected t, x0..x<d-1>, "
                f"xdot0..xdot<d-1>, demo_id, {CHANNEL_PREFIX}<name>_<j>"
            )
    if "t" not in layout:
        raise DemoError(f"{path}, line {header_line}: required column 't' is missing")
    if not layout["x"]:
        raise DemoError(f"{path}, line {header_line}: no position columns x0, x1, ...")
    d = len(layout["x"])
    for what, cols in [("x", layout["x"]), ("xdot", layout["xdot"])] + [
        (f"{CHANNEL_PREFIX}{k}_", v) for k, v in layout["channels"].items()
    ]:
        if cols and sorted(cols) != list(range(len(cols))):
            missing = sorted(set(range(max(cols) + 1)) - set(cols))
            raise DemoError(
                f"{path}, line {header_line}: column {what}{missing[0]} is missing "
                f"(columns {what}<j> must be numbered 0, 1, ... without gaps)"
            )
    if layout["xdot"] and len(layout["xdot"]) != d:
        raise DemoError(
            f"{path}, line {header_line}: {len(layout['xdot'])} xdot columns for {d} x "
            "columns; give a velocity column per position column, or none"
        )
    return layout


def _parse(path: Path, header: list[str], rows: list[list[str]], lines: list[int]) -> np.ndarray:
    width = len(header)
    for row, line in zip(rows, lines):
        if len(row) != width:
            raise DemoError(
                f"{path}, line {line}: {len(row)} fields but the header has {width}"
            )
    if not rows:
        raise DemoError(f"{path}: no data rows after the header")
    cells = np.array(rows, dtype=object)
    out = np.empty(cells.shape, dtype=np.float64)
    for j, name in enumerate(header):
        try:
            out[:, j] = np.array([c.strip() for c in cells[:, j]], dtype=np.float64)
        except ValueError:
            for i, cell in enumerate(cells[:, j]):
                try:
                    float(cell)
                except ValueError:
                    raise DemoError(
                        f"{path}, line {lines[i]}, column {name!r}: {cell!r} is not a number"
                    ) from None
        bad = ~np.isfinite(out[:, j])
        if bad.any():
            i = int(np.argmax(bad))
            raise DemoError(
                f"{path}, line {lines[i]}, column {name!r}: value {cells[i, j].strip()!r} is "
                "not finite; remove or fill the sample"
            )
    return out


def _attractor(path: Path, text: str) -> np.ndarray:
    try:
        return np.array([float(v) for v in re.split(r"[\s,]+", text.strip()) if v])
    except ValueError:
        raise DemoError(f"{path}: metadata 'attractor: {text}' is not a list of numbers") from None


def demo_id_column(path: Path, values: np.ndarray, lines: list[int], position: int | None
                   ) -> np.ndarray | None:
    """The integer ``demo_id`` column at ``position`` of the parsed ``values`` (rows at
    1-based ``lines``), or ``None`` without one; a non-integer id raises
    :class:`DemoError` naming its line."""
    if position is None:
        return None
    ids = values[:, position]
    frac = ids != np.round(ids)
    if frac.any():
        i = int(np.argmax(frac))
        raise DemoError(f"{path}, line {lines[i]}, column 'demo_id': {float(ids[i])!r} is not an integer")
    return ids.astype(np.int64)


def _table(path: Path) -> Table:
    meta, header, rows, lines, header_line = read_commented_csv(path, _META_KEYS, "t,x0,x1")
    layout = _columns(path, header, header_line)
    values = _parse(path, header, rows, lines)

    def block(cols: dict[int, int]) -> np.ndarray:
        return values[:, [cols[j] for j in range(len(cols))]]

    demo_id = demo_id_column(path, values, lines, layout.get("demo_id"))
    return Table(
        source=str(path),
        t=values[:, layout["t"]],
        x=block(layout["x"]),
        xdot=block(layout["xdot"]) if layout["xdot"] else None,
        demo_id=demo_id,
        channels={k: block(v) for k, v in layout["channels"].items()},
        attractor=_attractor(path, meta["attractor"]) if "attractor" in meta else None,
        frame=meta.get("frame"),
        name=meta.get("name"),
        row_label=lambda i: f"line {lines[i]}",
    )


def load_csv(
    paths: str | Path | Sequence[str | Path],
    *,
    attractor: ArrayLike | None = None,
    frame: str | None = None,
    name: str | None = None,
    end_tol: float = DEFAULT_END_TOL,
    end_atol: float | None = None,
) -> DemoSet:
    """Load demonstrations from one or more CSV files into one :class:`DemoSet`.

    Parameters
    ----------
    paths : path, folder or sequence of paths
        Each file holds one demo (no ``demo_id`` column) or several (with it). A
        folder means all its ``*.csv`` files sorted by name. Demos are numbered in
        file order, then line order.
    attractor : array_like, shape (d,), optional
        Overrides the files' ``# attractor:`` line; without either, the mean end point.
    frame, name : str, optional
        Override the files' metadata. Defaults ``"world"`` and the file stem (one
        file) or ``""``.
    end_tol, end_atol : float
        End-point tolerances, as for :class:`DemoSet`.

    Returns
    -------
    DemoSet
        Velocities are finite differences of ``x`` when there are no ``xdot`` columns.

    Raises
    ------
    DemoError
        Malformed files (naming the file, line and column) and every demo problem
        :class:`Demo`/:class:`DemoSet` reject.
    FileNotFoundError
        A path does not exist.
    """
    tables = [_table(p) for p in expand_paths(paths, ".csv")]
    return demoset_from_tables(tables, attractor, frame, name, end_tol, end_atol)


def _metadata_line(key: str, value: str) -> str:
    if "\n" in value or "\r" in value:
        raise ParameterError(f"{key} {value!r} contains a line break; it cannot be stored in CSV")
    return f"# {key}: {value}\n"


def save_csv(data: Demo | DemoSet, path: str | Path) -> Path:
    """Write a demo or a set to one CSV file that :func:`load_csv` reads back exactly.

    A ``DemoSet`` gets a ``demo_id`` column (0, 1, ...) and metadata lines for its
    ``frame``, ``name`` and ``attractor``; a ``Demo`` neither. Numbers are written with
    17 significant digits; the write is atomic.

    Parameters
    ----------
    data : Demo or DemoSet
    path : path
        Destination file.

    Returns
    -------
    Path
        The written file.
    """
    table = table_from(data, str(path))
    d = table.x.shape[1]
    names = ["t"] + [f"x{j}" for j in range(d)] + [f"xdot{j}" for j in range(d)]
    blocks = [table.t[:, None], table.x, table.xdot]
    for key, arr in table.channels.items():
        names += [f"{CHANNEL_PREFIX}{key}_{j}" for j in range(arr.shape[1])]
        blocks.append(arr)
    fmt = ["%.17g"] * len(names)
    head = ""
    if table.demo_id is not None:
        names.insert(0, "demo_id")
        blocks.insert(0, table.demo_id[:, None])
        fmt.insert(0, "%d")
        head = (
            _metadata_line("frame", table.frame)
            + _metadata_line("name", table.name)
            + _metadata_line("attractor", " ".join(repr(float(v)) for v in table.attractor))
        )
    buffer = io.StringIO()
    buffer.write(head + ",".join(names) + "\n")
    np.savetxt(buffer, np.hstack(blocks), fmt=fmt, delimiter=",")
    return write_atomically(path, lambda fh: fh.write(buffer.getvalue()), binary=False)
