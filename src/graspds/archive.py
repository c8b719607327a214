"""Bounded reading of ``.npz`` archives that may be malformed or hostile.

``np.load`` on an ``.npz`` member trusts the member's ``.npy`` header: a header that
declares an enormous shape makes it allocate that much before reading a byte. This
module reads the zip directory and each member's ``.npy`` header itself (with
:mod:`numpy.lib.format`'s header readers) and refuses, before any array is
allocated:

- files larger than ``max_bytes`` on disk, more than :data:`MAX_MEMBERS` members,
  duplicate, encrypted or oddly compressed members, member names not ending in
  ``.npy``;
- a total declared (uncompressed) member size above ``max_bytes``;
- ``.npy`` headers that cannot be parsed, of a version other than 1.0/2.0, with a
  dtype holding Python objects, fields or sub-arrays, or whose declared
  ``prod(shape) * itemsize`` differs from the bytes the member really holds.

So reading costs at most about ``max_bytes`` of memory plus the zip directory
(proportional to the file size), and time linear in the file size. Every failure
raises the caller's error class (``ModelFileError`` for model files, ``DemoError``
for demonstration files) with a message naming the member; no ``MemoryError``,
zip, zlib or NumPy error escapes.
"""

from __future__ import annotations

import os
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import IO

import numpy as np

MAX_ARCHIVE_BYTES = 512 * 2**20
"""Default bound on the file size and on the total uncompressed size of the members."""
MAX_MEMBERS = 10_000
"""Most members an archive may hold."""
MAX_NDIM = 32
"""Most dimensions a member array may declare."""
ARRAY_KINDS = "biufcSU"
"""dtype kinds accepted: booleans, integers, floats, complex, byte and unicode strings."""
_NPY_READERS = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}


@dataclass(frozen=True)
class MemberInfo:
    """What a member's ``.npy`` header declares (checked against its real size).

    Attributes
    ----------
    key : str
        Member name without the ``.npy`` suffix (the ``np.savez`` keyword).
    shape : tuple of int
    dtype : numpy.dtype
        As stored (possibly non-native byte order); :meth:`NpzArchive.read` returns
        native byte order.
    fortran_order : bool
    nbytes : int
        ``prod(shape) * dtype.itemsize``.
    """

    key: str
    shape: tuple[int, ...]
    dtype: np.dtype
    fortran_order: bool
    nbytes: int

    @property
    def ndim(self) -> int:
        return len(self.shape)

    def describe(self) -> str:
        """``"float64 (3, 4)"``."""
        return f"{self.dtype.newbyteorder('=').name} {self.shape}"


class NpzArchive:
    """An ``.npz`` archive opened for bounded reading (a context manager).

    Parameters
    ----------
    path : path
    error : exception class
        Raised, with a message starting with ``where``, for every malformed input.
    where : str, optional
        Prefix of error messages (default: the path).
    max_bytes : int
        Bound on the file size and on the total declared uncompressed size.

    Attributes
    ----------
    members : dict of str to MemberInfo
        Every member, by key, in archive order; headers already validated.
    """

    def __init__(self, path: str | os.PathLike, error: type[Exception], where: str | None = None,
                 max_bytes: int = MAX_ARCHIVE_BYTES) -> None:
        self.path = Path(path)
        self.error = error
        self.where = str(path) if where is None else where
        self.max_bytes = int(max_bytes)
        self._zip: zipfile.ZipFile | None = None
        self._infos: dict[str, zipfile.ZipInfo] = {}
        self._offsets: dict[str, int] = {}
        self.members: dict[str, MemberInfo] = {}
        self._open()

    def fail(self, msg: str) -> Exception:
        return self.error(f"{self.where}: {msg}")

    def __enter__(self) -> NpzArchive:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self._zip is not None:
            self._zip.close()
            self._zip = None

    # ------------------------------------------------------------ directory
    def _open(self) -> None:
        try:
            size = self.path.stat().st_size
        except OSError as exc:
            raise self.fail(f"cannot be read ({exc.strerror or exc})") from None
        if size > self.max_bytes:
            raise self.fail(f"is {size} bytes, more than the {self.max_bytes} bytes allowed")
        try:
            self._zip = zipfile.ZipFile(self.path)
            infos = self._zip.infolist()
        except Exception as exc:  # noqa: BLE001 - zipfile raises many types on bad bytes
            self.close()
            raise self.fail(f"not a readable .npz archive ({_reason(exc)})") from None
        try:
            self._check_directory(infos)
            for info in infos:
                self._read_header(info)
        except BaseException:
            self.close()
            raise

    def _check_directory(self, infos: list[zipfile.ZipInfo]) -> None:
        if len(infos) > MAX_MEMBERS:
            raise self.fail(f"holds {len(infos)} members, more than {MAX_MEMBERS}")
        total = 0
        for info in infos:
            name = info.filename
            if not name.endswith(".npy") or len(name) == len(".npy"):
                raise self.fail(f"member {name!r} is not a .npy array (names must end in .npy)")
            key = name[: -len(".npy")]
            if key in self._infos:
                raise self.fail(f"member {name!r} appears more than once")
            if info.flag_bits & 0x1:
                raise self.fail(f"member {name!r} is encrypted")
            if info.compress_type not in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED):
                raise self.fail(f"member {name!r} uses zip compression method {info.compress_type} "
                                "(only stored or deflated members are read)")
            total += info.file_size
            if total > self.max_bytes:
                raise self.fail(f"members declare more than {self.max_bytes} uncompressed bytes "
                                f"(at member {name!r})")
            self._infos[key] = info

    def _read_header(self, info: zipfile.ZipInfo) -> None:
        key = info.filename[: -len(".npy")]
        try:
            with self._zip.open(info) as fp:
                version = np.lib.format.read_magic(fp)
                reader = _NPY_READERS.get(version)
                if reader is None:
                    raise self.fail(f"member {info.filename!r} has unsupported .npy version {version}")
                shape, fortran, dtype = reader(fp)
                offset = fp.tell()
        except self.error:
            raise
        except Exception as exc:  # noqa: BLE001 - header text is parsed by ast/numpy
            raise self.fail(f"member {info.filename!r} is corrupted or has an unreadable .npy header "
                            f"({_reason(exc)})") from None
        self._check_declared(info, shape, dtype)
        nbytes = _product(shape) * dtype.itemsize
        if nbytes != info.file_size - offset:
            raise self.fail(f"member {info.filename!r} declares {dtype.name} {tuple(shape)} "
                            f"({nbytes} bytes) but holds {info.file_size - offset} bytes of data")
        self._offsets[key] = offset
        self.members[key] = MemberInfo(key, tuple(int(n) for n in shape), dtype, bool(fortran), nbytes)

    def _check_declared(self, info: zipfile.ZipInfo, shape: object, dtype: np.dtype) -> None:
        name = info.filename
        if not isinstance(shape, tuple) or len(shape) > MAX_NDIM or \
                not all(type(n) is int and n >= 0 for n in shape):
            raise self.fail(f"member {name!r} declares an invalid shape {shape!r}")
        if dtype.hasobject:
            raise self.fail(f"member {name!r} holds pickled Python objects, which are never loaded")
        if dtype.fields is not None or dtype.subdtype is not None or dtype.kind not in ARRAY_KINDS:
            raise self.fail(f"member {name!r} has unsupported dtype {dtype!s} "
                            "(plain numbers, booleans and strings only)")

    # ------------------------------------------------------------ data
    def read(self, key: str) -> np.ndarray:
        """The array of member ``key``: native byte order, writable, owning its data."""
        member = self.members.get(key)
        if member is None:
            raise self.fail(f"array {key!r} is missing from the archive")
        info = self._infos[key]
        try:
            with self._zip.open(info) as fp:
                _skip(fp, self._offsets[key])
                data = _read_exactly(fp, member.nbytes)
        except Exception as exc:  # noqa: BLE001 - CRC, zlib and truncation errors
            raise self.fail(f"member {info.filename!r} is corrupted or truncated ({_reason(exc)})") from None
        if data is None:
            raise self.fail(f"member {info.filename!r} is truncated")
        flat = np.frombuffer(data, dtype=member.dtype)
        order = "F" if member.fortran_order else "C"
        return flat.reshape(member.shape, order=order).astype(member.dtype.newbyteorder("="), order=order)


def _product(shape: tuple[int, ...]) -> int:
    n = 1
    for s in shape:
        n *= s
    return n


def _skip(fp: IO[bytes], n: int) -> None:
    while n > 0:
        chunk = fp.read(min(n, 1 << 20))
        if not chunk:
            raise EOFError("member ends inside its header")
        n -= len(chunk)


def _read_exactly(fp: IO[bytes], n: int) -> bytes | None:
    """``n`` bytes, then the end of the member (which makes zipfile check the CRC)."""
    data = fp.read(n)
    if len(data) != n:
        return None
    fp.read(1)
    return data


def _reason(exc: BaseException) -> str:
    text = str(exc) or type(exc).__name__
    return text if len(text) <= 200 else text[:200] + "..."
