"""The JSON header of a model file, read within size and nesting bounds.

The header (see :mod:`graspds.io`) is a ``uint8`` member of the archive holding UTF-8
JSON. It is refused when larger than :data:`MAX_HEADER_BYTES`, when its brackets nest
deeper than :data:`MAX_HEADER_DEPTH` (checked on the raw text, before ``json.loads``,
whose recursive parser would otherwise raise ``RecursionError``), when it is not
valid JSON, not a graspds header, or from a newer schema version.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from .archive import NpzArchive
from .errors import ModelFileError

FORMAT_NAME = "graspds-model"
SCHEMA_VERSION = 1
HEADER_KEY = "__graspds_header__"
MAX_HEADER_BYTES = 4 * 2**20
"""Largest JSON header read (arrays are separate members; real headers are a few kB)."""
MAX_HEADER_DEPTH = 64
"""Deepest bracket nesting read (a CDS file, with its nested SEDS and mixture models, nests 7 deep)."""

def nesting_depth(text: bytes) -> int:
    """Deepest nesting of ``[``/``{`` in JSON ``text``, ignoring brackets inside strings.

    Vectorised and linear in ``len(text)``: a ``"`` opens or closes a string unless an
    odd run of backslashes precedes it. On text that is not valid JSON the count may
    be off past the first error, where ``json.loads`` stops anyway.
    """
    b = np.frombuffer(text, dtype=np.uint8)
    if b.size == 0:
        return 0
    pos = np.arange(b.size)
    backslash = b == ord("\\")
    last_other = np.maximum.accumulate(np.where(backslash, -1, pos))
    run_before = np.concatenate([[0], pos[:-1] - last_other[:-1]])
    quote = (b == ord('"')) & (run_before % 2 == 0)
    in_string = (np.cumsum(quote) % 2).astype(bool)
    step = ((b == ord("[")) | (b == ord("{"))).astype(np.int64) - ((b == ord("]")) | (b == ord("}")))
    step[in_string] = 0
    return int(np.max(np.cumsum(step), initial=0))


def read_header(archive: NpzArchive) -> dict[str, Any]:
    """The validated header dict of a model archive.

    Raises
    ------
    ModelFileError
        Foreign archive (no header, wrong ``format``), oversized, too deeply nested,
        non-UTF-8 or invalid JSON, missing or newer ``schema_version``.
    """
    where = archive.where
    member = archive.members.get(HEADER_KEY)
    if member is None:
        raise ModelFileError(f"{where}: not a graspds model file (no graspds header)")
    if member.dtype != np.uint8 or member.ndim != 1:
        raise ModelFileError(f"{where}: corrupted header (a {member.describe()} array, expected uint8 bytes)")
    if member.nbytes > MAX_HEADER_BYTES:
        raise ModelFileError(f"{where}: header of {member.nbytes} bytes is larger than the "
                             f"{MAX_HEADER_BYTES} bytes allowed")
    raw = archive.read(HEADER_KEY).tobytes()
    depth = nesting_depth(raw)
    if depth > MAX_HEADER_DEPTH:
        raise ModelFileError(f"{where}: header nests {depth} levels deep, more than the "
                             f"{MAX_HEADER_DEPTH} allowed")
    try:
        header = json.loads(raw.decode("utf-8"))
    except (ValueError, RecursionError) as exc:  # JSONDecodeError, UnicodeDecodeError, int digits
        raise ModelFileError(f"{where}: corrupted header (not UTF-8 JSON: {exc})") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT_NAME:
        raise ModelFileError(f"{where}: not a graspds model file (format is not {FORMAT_NAME!r})")
    version = header.get("schema_version")
    if type(version) is not int or version < 1:
        raise ModelFileError(f"{where}: corrupted header (schema_version is {version!r}, "
                             "expected a positive integer)")
    if version > SCHEMA_VERSION:
        raise ModelFileError(
            f"{where}: written with schema version {version} by "
            f"{created_by(header)}; this graspds reads up to "
            f"version {SCHEMA_VERSION} — upgrade graspds to load it"
        )
    return header


def created_by(header: dict[str, Any]) -> str:
    """The header's ``created_by`` as printable text (at most 80 characters)."""
    value = header.get("created_by")
    text = value if isinstance(value, str) else "an unknown writer"
    return text if len(text) <= 80 else text[:77] + "..."
