"""Reach-to-grasp recordings in NPZ and CSV files (hand pose + finger joints).

One row per sample; every field is in the frame of the grasped object (grasp point at
the origin, see :mod:`graspds.data.reach_grasp_demos`):

=====================  ====================  ==========================================
CSV columns            NPZ field             meaning
=====================  ====================  ==========================================
``demo_id``            ``demo_id`` (N,)      integer label (optional: one demo per file)
``t``                  ``t`` (N,)            time, s, strictly increasing in a demo
``x``, ``y``, ``z``    ``hand`` (N, d)       hand position, m (``x`` only: d = 1; ...)
``vx``, ``vy``, ``vz`` ``hand_velocity``     hand velocity, m/s (optional: finite
                       (N, d)                differences of the positions if absent)
``rx``, ``ry``, ``rz`` ``orientation``       rotation vector of ``R_grasp^T R_hand``,
                       (N, 3)                rad (optional)
``qw`` ... ``qz``      ``quat`` (N, 4)       *or* the hand orientation as a unit
                                             quaternion (w, x, y, z) in the object
                                             frame, turned into the rotation vector with
                                             the grasp quaternion (optional)
``f0`` ... ``f<k>``    ``fingers`` (N, d_f)  finger joints, absolute (curl 0 open, 1
                                             closed, or the recording's unit)
``t_p``                ``t_p`` (N,)          perturbation (target switch) time of the
                                             row's demo, s, the same on all its rows;
                                             empty or ``nan``: unperturbed (optional)
``ch_<name>_<j>``      ``ch_<name>`` (N, k)  any other channel (optional)
=====================  ====================  ==========================================

Metadata (CSV: ``# key: value`` lines before the header; NPZ: arrays):
``grasp_posture`` (d_f numbers), ``grasp_quat`` (4 numbers, w x y z), ``frame`` and
``name``. Rows of a demo must be contiguous. Errors name the file and the CSV line
(1-based) or NPZ row (0-based), and the column or field. Files are written atomically,
CSV numbers in their shortest exact form (``repr``), so :func:`save_reach_grasp` then
:func:`load_reach_grasp` gives back the same numbers (orientation as a rotation
vector).
"""

from __future__ import annotations

import io
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ..errors import DemoError, ParameterError
from ..geometry import relative_rotation_vector
from .csvfile import demo_id_column, read_commented_csv
from .demoset import DEFAULT_END_TOL, DemoSet
from .npz import _check_numeric, _read_arrays
from .reach_grasp_demos import FINGERS, ORIENTATION, ReachGraspDemoSet
from .schema import CHANNEL_PREFIX, Table, _agreed, table_demos, write_atomically

HAND_COLUMNS = ("x", "y", "z")
VELOCITY_COLUMNS = ("vx", "vy", "vz")
ROTVEC_COLUMNS = ("rx", "ry", "rz")
QUAT_COLUMNS = ("qw", "qx", "qy", "qz")
QUAT_TOL = 1e-3
"""Allowed ``| ||q|| - 1 |`` of a recorded quaternion (it is then normalised)."""

_FINGER = re.compile(r"f(\d+)\Z")
_CHANNEL = re.compile(re.escape(CHANNEL_PREFIX) + r"([A-Za-z_][A-Za-z0-9_]*)_(\d+)\Z")
_META = ("grasp_posture", "grasp_quat", "frame", "name")
_NPZ_FIELDS = ("t", "hand", "hand_velocity", "orientation", "quat", "fingers", "demo_id", "t_p",
               "grasp_posture", "grasp_quat", "frame", "name")


class _File:
    """The parsed content of one file: a :class:`Table` plus the reach-grasp extras."""

    def __init__(self, table: Table, quat: np.ndarray | None, t_p: np.ndarray | None,
                 posture: np.ndarray | None, grasp_quat: np.ndarray | None) -> None:
        self.table, self.quat, self.t_p = table, quat, t_p
        self.posture, self.grasp_quat = posture, grasp_quat


def _numbers(path: Path, key: str, text: str) -> np.ndarray:
    try:
        return np.array([float(v) for v in re.split(r"[\s,]+", text.strip()) if v])
    except ValueError:
        raise DemoError(f"{path}: metadata '{key}: {text}' is not a list of numbers") from None


def _csv_layout(path: Path, header: list[str], line: int) -> dict:
    """Positions of every field's columns in the header."""
    layout: dict = {"fingers": {}, "channels": {}}
    known = ("demo_id", "t", "t_p") + HAND_COLUMNS + VELOCITY_COLUMNS + ROTVEC_COLUMNS \
        + QUAT_COLUMNS
    for pos, name in enumerate(header):
        finger, channel = _FINGER.match(name), _CHANNEL.match(name)
        if name in known:
            if name in layout:
                raise DemoError(f"{path}, line {line}: column {name!r} appears twice")
            layout[name] = pos
        elif finger:
            j = int(finger.group(1))
            if j in layout["fingers"]:
                raise DemoError(f"{path}, line {line}: column {name!r} appears twice")
            layout["fingers"][j] = pos
        elif channel:
            cols = layout["channels"].setdefault(channel.group(1), {})
            if int(channel.group(2)) in cols:
                raise DemoError(f"{path}, line {line}: column {name!r} appears twice")
            cols[int(channel.group(2))] = pos
        else:
            raise DemoError(
                f"{path}, line {line}: unknown column {name!r}; expected demo_id, t, x, y, z, "
                f"vx, vy, vz, rx, ry, rz or qw, qx, qy, qz, f0, f1, ..., t_p, "
                f"{CHANNEL_PREFIX}<name>_<j>"
            )
    for req in ("t", "x"):
        if req not in layout:
            raise DemoError(f"{path}, line {line}: required column {req!r} is missing")
    if not layout["fingers"]:
        raise DemoError(f"{path}, line {line}: no finger columns f0, f1, ...")
    hand = [c for c in HAND_COLUMNS if c in layout]
    if hand != list(HAND_COLUMNS[: len(hand)]):
        raise DemoError(f"{path}, line {line}: hand columns {hand}; use x, or x,y, or x,y,z")
    vel = [c for c in VELOCITY_COLUMNS if c in layout]
    if vel and vel != list(VELOCITY_COLUMNS[: len(hand)]):
        raise DemoError(
            f"{path}, line {line}: velocity columns {vel} do not match the hand columns "
            f"{hand}; give {list(VELOCITY_COLUMNS[: len(hand)])} or none"
        )
    for group in (ROTVEC_COLUMNS, QUAT_COLUMNS):
        present = [c for c in group if c in layout]
        if present and len(present) != len(group):
            raise DemoError(
                f"{path}, line {line}: orientation columns {present} are incomplete; give "
                f"all of {list(group)} or none"
            )
    if "rx" in layout and "qw" in layout:
        raise DemoError(
            f"{path}, line {line}: both rotation-vector (rx, ry, rz) and quaternion "
            "(qw, qx, qy, qz) columns; give one orientation"
        )
    for what, cols in [("f", layout["fingers"])] + [
        (f"{CHANNEL_PREFIX}{k}_", v) for k, v in layout["channels"].items()
    ]:
        if sorted(cols) != list(range(len(cols))):
            missing = sorted(set(range(max(cols) + 1)) - set(cols))[0]
            raise DemoError(
                f"{path}, line {line}: column {what}{missing} is missing (columns {what}<j> "
                "must be numbered 0, 1, ... without gaps)"
            )
    return layout


def _csv_values(path: Path, header: list[str], rows: list[list[str]],
                lines: list[int]) -> np.ndarray:
    width = len(header)
    out = np.empty((len(rows), width))
    for i, (row, line) in enumerate(zip(rows, lines)):
        if len(row) != width:
            raise DemoError(f"{path}, line {line}: {len(row)} fields but the header has {width}")
        for j, cell in enumerate(row):
            text = cell.strip()
            if header[j] == "t_p" and text == "":
                out[i, j] = np.nan
                continue
            try:
                value = float(text)
            except ValueError:
                raise DemoError(
                    f"{path}, line {line}, column {header[j]!r}: {cell!r} is not a number"
                ) from None
            if not np.isfinite(value) and not (header[j] == "t_p" and np.isnan(value)):
                raise DemoError(
                    f"{path}, line {line}, column {header[j]!r}: value {text!r} is not finite; "
                    "remove or fill the sample"
                )
            out[i, j] = value
    return out


def _read_csv(path: Path) -> _File:
    meta, header, rows, lines, header_line = read_commented_csv(path, _META, "t,x,y,z,f0,f1")
    if not rows:
        raise DemoError(f"{path}: no data rows after the header")
    layout = _csv_layout(path, header, header_line)
    values = _csv_values(path, header, rows, lines)

    def cols(names: Sequence[str]) -> np.ndarray | None:
        return values[:, [layout[c] for c in names]] if names[0] in layout else None

    def block(positions: dict[int, int]) -> np.ndarray:
        return values[:, [positions[j] for j in range(len(positions))]]

    d = sum(c in layout for c in HAND_COLUMNS)
    demo_id = demo_id_column(path, values, lines, layout.get("demo_id"))
    channels = {FINGERS: block(layout["fingers"])}
    rotvec = cols(ROTVEC_COLUMNS)
    if rotvec is not None:
        channels[ORIENTATION] = rotvec
    for name, positions in layout["channels"].items():
        channels[name] = block(positions)
    table = Table(str(path), values[:, layout["t"]], cols(HAND_COLUMNS[:d]),
                  cols(VELOCITY_COLUMNS[:d]), demo_id, channels,
                  row_label=lambda i: f"line {lines[i]}")
    posture = _numbers(path, "grasp_posture", meta["grasp_posture"]) \
        if "grasp_posture" in meta else None
    grasp_quat = _numbers(path, "grasp_quat", meta["grasp_quat"]) if "grasp_quat" in meta else None
    table.frame, table.name = meta.get("frame"), meta.get("name")
    t_p = values[:, layout["t_p"]] if "t_p" in layout else None
    return _File(table, cols(QUAT_COLUMNS), t_p, posture, grasp_quat)


def _read_npz(path: Path) -> _File:
    arrays = _read_arrays(path)
    for key in arrays:
        channel = key.startswith(CHANNEL_PREFIX) and re.fullmatch(
            r"[A-Za-z_][A-Za-z0-9_]*", key[len(CHANNEL_PREFIX):])
        if key not in _NPZ_FIELDS and not channel:
            raise DemoError(
                f"{path}: unknown field {key!r}; expected {', '.join(_NPZ_FIELDS)} or "
                f"{CHANNEL_PREFIX}<name>"
            )
    for key in ("t", "hand", "fingers"):
        if key not in arrays:
            raise DemoError(f"{path}: required field {key!r} is missing")
    if "orientation" in arrays and "quat" in arrays:
        raise DemoError(f"{path}: both 'orientation' and 'quat' fields; give one orientation")
    t = _check_numeric(path, "t", arrays["t"], 1)
    n = t.shape[0]
    fields: dict[str, np.ndarray] = {}
    for key, ndim in (("hand", 2), ("hand_velocity", 2), ("orientation", 2), ("quat", 2),
                      ("fingers", 2), ("demo_id", 1)):
        if key in arrays:
            fields[key] = _check_numeric(path, key, arrays[key], ndim)
    channels = {k[len(CHANNEL_PREFIX):]: _check_numeric(path, k, v, 2)
                for k, v in arrays.items() if k.startswith(CHANNEL_PREFIX)}
    t_p = None
    if "t_p" in arrays:
        t_p = arrays["t_p"]
        if t_p.dtype.kind not in "iuf" or t_p.ndim != 1:
            raise DemoError(f"{path}: field 't_p' must be numeric with shape (N,), got "
                            f"{t_p.dtype} {t_p.shape}")
        bad = np.isinf(t_p)
        if bad.any():
            raise DemoError(f"{path}: field 't_p' is inf at row {int(np.argmax(bad))}")
        fields["t_p"] = t_p = t_p.astype(np.float64)
    for key, arr in {**fields, **{CHANNEL_PREFIX + k: v for k, v in channels.items()}}.items():
        if arr.shape[0] != n:
            raise DemoError(f"{path}: field {key!r} has {arr.shape[0]} rows but 't' has {n}")
    if "demo_id" in fields and fields["demo_id"].dtype.kind not in "iu":
        raise DemoError(
            f"{path}: field 'demo_id' must hold integers, got {fields['demo_id'].dtype}"
        )
    widths = {"orientation": 3, "quat": 4}
    for key, width in widths.items():
        if key in fields and fields[key].shape[1] != width:
            raise DemoError(f"{path}: field {key!r} must have {width} columns, got "
                            f"{fields[key].shape[1]}")
    if "hand_velocity" in fields and fields["hand_velocity"].shape != fields["hand"].shape:
        raise DemoError(f"{path}: field 'hand_velocity' has shape {fields['hand_velocity'].shape} "
                        f"but 'hand' has {fields['hand'].shape}")
    if fields["hand"].shape[1] > 3:
        raise DemoError(f"{path}: field 'hand' has {fields['hand'].shape[1]} columns; at most 3")
    if FINGERS in channels or ORIENTATION in channels:
        raise DemoError(f"{path}: use the fields 'fingers' and 'orientation', not "
                        f"{CHANNEL_PREFIX}fingers or {CHANNEL_PREFIX}orientation")
    chans = {FINGERS: fields["fingers"]}
    if "orientation" in fields:
        chans[ORIENTATION] = fields["orientation"]
    chans.update(channels)
    meta: dict[str, object] = {}
    for key in ("frame", "name"):
        if key in arrays:
            if arrays[key].dtype.kind != "U" or arrays[key].ndim != 0:
                raise DemoError(f"{path}: field {key!r} must be a 0-d string array")
            meta[key] = str(arrays[key])
    for key in ("grasp_posture", "grasp_quat"):
        if key in arrays:
            meta[key] = _check_numeric(path, key, arrays[key], 1)
    table = Table(str(path), t, fields["hand"], fields.get("hand_velocity"), fields.get("demo_id"),
                  chans, None, meta.get("frame"), meta.get("name"), lambda i: f"row {i}")
    return _File(table, fields.get("quat"), t_p, meta.get("grasp_posture"),
                 meta.get("grasp_quat"))


def _runs(table: Table) -> list[tuple[int, int]]:
    n = table.t.shape[0]
    if table.demo_id is None:
        return [(0, n)]
    cuts = np.flatnonzero(table.demo_id[1:] != table.demo_id[:-1]) + 1
    bounds = np.concatenate([[0], cuts, [n]])
    return [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]


def _perturbation_times(f: _File) -> list[float | None]:
    runs = _runs(f.table)
    if f.t_p is None:
        return [None] * len(runs)
    out: list[float | None] = []
    for a, b in runs:
        values = f.t_p[a:b]
        same = np.isnan(values) if np.isnan(values[0]) else values == values[0]
        if not same.all():
            k = a + int(np.argmin(same))
            raise DemoError(
                f"{f.table.source}, {f.table.row_label(k)}, column 't_p': {float(values[k - a])!r} "
                f"differs from {float(values[0])!r} at {f.table.row_label(a)}; a demo has one "
                "perturbation time (the same on all its rows, empty if unperturbed)"
            )
        out.append(None if np.isnan(values[0]) else float(values[0]))
    return out


def _quat_to_rotvec(f: _File, grasp_quat: np.ndarray) -> np.ndarray:
    norms = np.linalg.norm(f.quat, axis=1)
    bad = np.abs(norms - 1.0) > QUAT_TOL
    if bad.any():
        i = int(np.argmax(bad))
        raise DemoError(
            f"{f.table.source}, {f.table.row_label(i)}, columns qw..qz: quaternion norm "
            f"{norms[i]:.6g} is not 1 (allowed: +-{QUAT_TOL:g}); store unit quaternions"
        )
    return relative_rotation_vector(grasp_quat, f.quat / norms[:, None])


def _expand(paths: str | Path | Sequence[str | Path]) -> list[Path]:
    if isinstance(paths, (str, Path)):
        path = Path(paths)
        if path.is_dir():
            found = sorted(p for p in path.iterdir() if p.suffix.lower() in (".npz", ".csv"))
            if not found:
                raise DemoError(f"{path}: folder holds no .npz or .csv files")
            return found
        return [path]
    return [Path(p) for p in paths]


def _read(path: Path) -> _File:
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    suffix = path.suffix.lower()
    if suffix == ".npz":
        return _read_npz(path)
    if suffix == ".csv":
        return _read_csv(path)
    raise DemoError(f"{path}: unknown file type {path.suffix!r}; expected .npz or .csv")


def load_reach_grasp(
    paths: str | Path | Sequence[str | Path],
    *,
    grasp_posture: ArrayLike | None = None,
    grasp_quat: ArrayLike | None = None,
    frame: str | None = None,
    name: str | None = None,
    end_tol: float = DEFAULT_END_TOL,
    end_atol: float | None = None,
    finger_tol: float = 0.05,
    orientation_tol: float = 0.1,
) -> ReachGraspDemoSet:
    """Load reach-to-grasp recordings (schema: module docstring) into one set.

    Parameters
    ----------
    paths : path, folder or sequence of paths
        ``.npz`` or ``.csv`` files, each with one demo (no ``demo_id``) or several. A
        folder means all its ``.npz`` and ``.csv`` files sorted by name. Demos are
        numbered in file order, then row order.
    grasp_posture : array_like, shape (d_f,), optional
        Overrides the files' ``grasp_posture``; without either, the mean final finger
        sample (:class:`ReachGraspDemoSet`).
    grasp_quat : array_like, shape (4,), optional
        Overrides the files' ``grasp_quat`` (w, x, y, z); default identity. Quaternion
        columns are turned into rotation vectors of ``R_grasp^T R_hand`` with it.
    frame, name : str, optional
        Override the files' metadata. Defaults ``"object"`` and the file stem (one
        file) or ``""``.
    end_tol, end_atol : float
        Hand end-point tolerances around the origin, as for :class:`DemoSet`.
    finger_tol, orientation_tol : float
        As for :class:`ReachGraspDemoSet`.

    Returns
    -------
    ReachGraspDemoSet
        Hand attractor at the origin; ``perturbation_times`` from ``t_p``.

    Raises
    ------
    DemoError
        Malformed files (naming file, line or row, and column or field), metadata that
        differ between files, and every problem :class:`Demo`, :class:`DemoSet` and
        :class:`ReachGraspDemoSet` reject.
    FileNotFoundError
        A path does not exist.
    """
    files = [_read(p) for p in _expand(paths)]
    if not files:
        raise DemoError("reach-grasp set is empty: no files were given")
    sources = [f.table.source for f in files]
    if grasp_quat is None:
        grasp_quat = _agreed([f.grasp_quat for f in files], "grasp_quat", sources)
    quat = np.array([1.0, 0.0, 0.0, 0.0] if grasp_quat is None else grasp_quat, dtype=np.float64)
    if quat.shape != (4,) or not np.all(np.isfinite(quat)) or abs(np.linalg.norm(quat) - 1) > 1e-6:
        raise DemoError(
            f"grasp_quat must be a finite unit (4,) quaternion (w, x, y, z), got {quat}"
        )
    demos, times = [], []
    for f in files:
        if f.quat is not None:
            f.table.channels = {FINGERS: f.table.channels[FINGERS],
                                ORIENTATION: _quat_to_rotvec(f, quat),
                                **{k: v for k, v in f.table.channels.items() if k != FINGERS}}
        demos.extend(table_demos(f.table, len(demos)))
        times.extend(_perturbation_times(f))
    if grasp_posture is None:
        grasp_posture = _agreed([f.posture for f in files], "grasp_posture", sources)
    if frame is None:
        frame = _agreed([f.table.frame for f in files], "frame", sources) or "object"
    if name is None:
        name = _agreed([f.table.name for f in files], "name", sources)
        if name is None:
            name = Path(sources[0]).stem if len(files) == 1 else ""
    demo_set = DemoSet(tuple(demos), np.zeros(demos[0].dim), frame, name, end_tol, end_atol)
    return ReachGraspDemoSet(demo_set, grasp_posture, quat, tuple(times), finger_tol,
                             orientation_tol)


def _metadata_line(key: str, value: str) -> str:
    if "\n" in value or "\r" in value:
        raise ParameterError(f"{key} {value!r} contains a line break; it cannot be stored in CSV")
    return f"# {key}: {value}\n"


def save_reach_grasp(data: ReachGraspDemoSet, path: str | Path) -> Path:
    """Write a reach-to-grasp set to one ``.npz`` or ``.csv`` file (by the suffix).

    Stores ``demo_id`` 0, 1, ..., the hand (and its velocity), the rotation-vector
    orientation if present, the fingers, ``t_p`` if any demo is perturbed, any other
    channel, and the metadata ``grasp_posture``, ``grasp_quat``, ``frame`` and
    ``name``; :func:`load_reach_grasp` reads back the same numbers. The write is
    atomic.

    Parameters
    ----------
    data : ReachGraspDemoSet
    path : path
        Destination, ending in ``.npz`` or ``.csv``.

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    ParameterError
        Another suffix, more than 3 hand dimensions, or a frame/name with a line break
        (CSV).
    """
    if not isinstance(data, ReachGraspDemoSet):
        raise TypeError(f"expected a ReachGraspDemoSet, got {type(data).__name__}")
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".npz", ".csv"):
        raise ParameterError(f"{path}: unknown file type {path.suffix!r}; use .npz or .csv")
    demos = data.demos
    if demos.dim > 3:
        raise ParameterError(f"hand dimension {demos.dim} > 3 cannot be stored as x, y, z")
    t_p = None
    if any(tp is not None for tp in data.perturbation_times):
        t_p = np.repeat([np.nan if tp is None else tp for tp in data.perturbation_times],
                        [d.n_samples for d in demos])
    extras = [k for k in demos.channel_names if k not in (FINGERS, ORIENTATION)]
    if suffix == ".npz":
        arrays = {"t": demos.times(), "hand": demos.positions(),
                  "hand_velocity": demos.velocities(), "fingers": demos.channel(FINGERS),
                  "demo_id": demos.demo_ids(), "grasp_posture": data.grasp_posture,
                  "grasp_quat": data.grasp_quat, "frame": np.array(demos.frame),
                  "name": np.array(demos.name)}
        if data.has_orientation:
            arrays["orientation"] = demos.channel(ORIENTATION)
        if t_p is not None:
            arrays["t_p"] = t_p
        arrays.update({CHANNEL_PREFIX + k: demos.channel(k) for k in extras})
        return write_atomically(path, lambda fh: np.savez(fh, **arrays), binary=True)
    d = demos.dim
    names = ["demo_id", "t", *HAND_COLUMNS[:d], *VELOCITY_COLUMNS[:d]]
    blocks = [demos.demo_ids()[:, None], demos.times()[:, None], demos.positions(),
              demos.velocities()]
    if data.has_orientation:
        names += list(ROTVEC_COLUMNS)
        blocks.append(demos.channel(ORIENTATION))
    names += [f"f{j}" for j in range(data.n_fingers)]
    blocks.append(demos.channel(FINGERS))
    for key in extras:
        arr = demos.channel(key)
        names += [f"{CHANNEL_PREFIX}{key}_{j}" for j in range(arr.shape[1])]
        blocks.append(arr)
    body = np.hstack(blocks)
    head = (_metadata_line("frame", demos.frame) + _metadata_line("name", demos.name)
            + _metadata_line("grasp_posture", " ".join(repr(float(v)) for v in data.grasp_posture))
            + _metadata_line("grasp_quat", " ".join(repr(float(v)) for v in data.grasp_quat)))
    buffer = io.StringIO()
    buffer.write(head + ",".join(names + (["t_p"] if t_p is not None else [])) + "\n")
    for k, row in enumerate(body):
        cells = [str(int(row[0]))] + [repr(float(v)) for v in row[1:]]
        if t_p is not None:
            cells.append("" if np.isnan(t_p[k]) else repr(float(t_p[k])))
        buffer.write(",".join(cells) + "\n")
    return write_atomically(path, lambda fh: fh.write(buffer.getvalue()), binary=False)
