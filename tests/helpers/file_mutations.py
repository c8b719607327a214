"""Hypothesis strategies that damage ``.npz`` archives and text files structurally.

Used by the fuzz tests of the model-file and demo-file loaders. An archive is a list
of ``(member name, .npy bytes)``; :func:`mutated_archive` draws one structural change
(JSON header entries, array shapes, dtypes, values, member names, members added or
removed, compression) and optionally byte-level damage (flips, truncation, a forged
declared size), and returns the bytes of the zip file.
"""

from __future__ import annotations

import io
import json
import os
import struct
import tracemalloc
import warnings
import zipfile

import numpy as np
from hypothesis import strategies as st

FUZZ_EXAMPLES = int(os.environ.get("GRASPDS_FUZZ_EXAMPLES", "40"))
"""Examples per fuzz test (CI default; raise it locally to fuzz longer)."""
HUGE_DIMS = [2**31, 2**40, 2**62, 10**12]
DTYPES = ["<f4", ">f8", "<f8", "<i8", "<i4", "|u1", "|b1", "<U3", "|S4", "<c16", "|O", "|V8",
          "<M8[s]", [("a", "<f8"), ("b", "<i4")], ("<f8", (3,))]
SPECIAL_NUMBERS = [np.nan, np.inf, -np.inf, 1e308, -1e308, 0.0, -0.0, 1e-320, 2.0**63]

json_leaves = (st.none() | st.booleans() | st.integers(-3, 10) | st.sampled_from([10**30, -1, 2**63, 0])
               | st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=8)
               | st.sampled_from(["bic", "seds", "gmr", "rbf", "smo", "mse", "__array__", "__model__"]))
json_values = st.recursive(
    json_leaves,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3)
    | st.builds(lambda v: {"__list__": v}, st.lists(inner, max_size=3))
    | st.builds(lambda v: {"__dict__": v}, st.dictionaries(st.text(max_size=6), inner, max_size=3)),
    max_leaves=8,
)


MEMORY_BOUND = 64 * 2**20
"""Peak traced allocation allowed to one load of a damaged file (the files are kB)."""


def load_refusing(load, path, error: type[Exception]):
    """``load(path)``, or None when it raises ``error``; any other exception propagates.
    Asserts that the call's peak traced allocation stays below :data:`MEMORY_BOUND`."""
    tracemalloc.start()
    try:
        return load(path)
    except error:
        return None
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        assert peak < MEMORY_BOUND, f"loading {path} allocated {peak / 2**20:.1f} MB"


def npy_bytes(array: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array(buf, np.asanyarray(array), allow_pickle=True)
    return buf.getvalue()


def forged_npy(descr, fortran: bool, shape: tuple, data: bytes) -> bytes:
    """A ``.npy`` member whose header says ``descr``/``shape`` whatever ``data`` holds."""
    text = f"{{'descr': {descr!r}, 'fortran_order': {fortran!r}, 'shape': {shape!r}, }}"
    pad = -(10 + len(text) + 1) % 64
    header = (text + " " * pad + "\n").encode("latin1")
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header + data


def npy_parts(member: bytes) -> tuple[dict, bytes]:
    """The header dict and the data bytes of a ``.npy`` member."""
    buf = io.BytesIO(member)
    version = np.lib.format.read_magic(buf)
    reader = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
    shape, fortran, dtype = reader(buf)
    return {"shape": shape, "fortran": fortran, "dtype": dtype}, member[buf.tell():]


def zip_bytes(members: list[tuple[str, bytes]], compression: int = zipfile.ZIP_STORED) -> bytes:
    buf = io.BytesIO()
    with warnings.catch_warnings(), zipfile.ZipFile(buf, "w", compression=compression) as zf:
        warnings.simplefilter("ignore")  # duplicate member names are one of the mutations
        for name, data in members:
            zf.writestr(zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0)), data,
                        compress_type=compression)
    return buf.getvalue()


def read_members(path) -> list[tuple[str, bytes]]:
    with zipfile.ZipFile(path) as zf:
        return [(info.filename, zf.read(info)) for info in zf.infolist()]


# --------------------------------------------------------------- JSON headers
def _locations(node, path=()):
    """Every (container, key) pair of a JSON tree, depth first."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield node, k
            yield from _locations(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield node, i
            yield from _locations(v, path + (i,))


@st.composite
def mutated_header(draw, header: dict, member_names: list[str]) -> bytes:
    """The JSON header text with one entry deleted, replaced, retyped, renamed or nested."""
    tree = json.loads(json.dumps(header))
    locations = list(_locations(tree))
    container, key = draw(st.sampled_from(locations))
    op = draw(st.sampled_from(["delete", "replace", "wrap", "array", "add", "rename", "deep"]))
    deep = None
    if op == "delete":
        if isinstance(container, dict):
            del container[key]
        else:
            container.pop(key)
    elif op == "replace":
        container[key] = draw(json_values)
    elif op == "wrap":
        container[key] = draw(st.sampled_from([
            {"__list__": [container[key]]}, {"__dict__": {"x": container[key]}}, [container[key]],
            {"__model__": container[key]}, {"__array__": container[key]}]))
    elif op == "array":
        container[key] = {"__array__": draw(st.sampled_from(member_names + ["nowhere", "__graspds_header__"]))}
    elif op == "add":
        target = container[key] if isinstance(container[key], dict) else container
        if isinstance(target, dict):
            target[draw(st.text(max_size=8))] = draw(json_values)
    elif op == "rename":
        if isinstance(container, dict):
            container[draw(st.text(max_size=8))] = container.pop(key)
    else:
        deep = draw(st.sampled_from([30, 70, 1000, 100_000]))
        container[key] = "@@DEEP@@"
    text = json.dumps(tree)
    if deep is not None:
        opener = draw(st.sampled_from(["[", '{"a":']))
        closer = "]" if opener == "[" else "}"
        text = text.replace('"@@DEEP@@"', opener * deep + "1" + closer * deep)
    return text.encode()


# --------------------------------------------------------------- archives
@st.composite
def mutated_member(draw, member: bytes) -> bytes:
    """A ``.npy`` member with a forged shape or dtype, or consistent new contents."""
    meta, data = npy_parts(member)
    shape, dtype = meta["shape"], meta["dtype"]
    op = draw(st.sampled_from(["shape", "huge", "dtype", "values", "reshape", "fortran", "data"]))
    if op == "shape":
        new = tuple(draw(st.lists(st.integers(0, 6), max_size=4)))
        return forged_npy(np.lib.format.dtype_to_descr(dtype), meta["fortran"], new, data)
    if op == "huge":
        new = tuple(draw(st.lists(st.sampled_from(HUGE_DIMS + [0, 1, 3]), min_size=1, max_size=3)))
        return forged_npy(np.lib.format.dtype_to_descr(dtype), meta["fortran"], new, data)
    if op == "dtype":
        return forged_npy(draw(st.sampled_from(DTYPES)), meta["fortran"], shape, data)
    if op == "fortran":
        return forged_npy(np.lib.format.dtype_to_descr(dtype), not meta["fortran"], shape, data)
    if op == "data":
        cut = draw(st.integers(0, len(data)))
        return forged_npy(np.lib.format.dtype_to_descr(dtype), meta["fortran"], shape,
                          data[:cut] + draw(st.binary(max_size=16)))
    array = np.frombuffer(data, dtype=dtype).reshape(shape, order="F" if meta["fortran"] else "C").copy()
    if op == "values" and array.size and array.dtype.kind in "fiub":
        flat = array.reshape(-1)
        idx = draw(st.integers(0, flat.size - 1))
        value = draw(st.sampled_from(SPECIAL_NUMBERS)) if flat.dtype.kind == "f" else draw(st.integers(-2, 10**6))
        with np.errstate(all="ignore"):
            flat[idx] = value if flat.dtype.kind == "f" else np.asarray(value).astype(flat.dtype)
        return npy_bytes(array)
    new_shape = draw(st.sampled_from([array.T.shape, (array.size,), array.shape + (1,), (0,) + array.shape[1:],
                                      array.shape[:-1]]))
    if op == "reshape" or array.size == 0:
        size = int(np.prod(new_shape))
        flat = np.resize(array.reshape(-1), size) if array.size else np.zeros(size, dtype=array.dtype)
        return npy_bytes(flat.reshape(new_shape))
    return npy_bytes(array)


@st.composite
def mutated_archive(draw, members: list[tuple[str, bytes]], header_name: str | None = None,
                    header: dict | None = None) -> bytes:
    """Bytes of a zip archive: ``members`` after one structural change and maybe byte damage."""
    members = list(members)
    names = [n for n, _ in members]
    ops = ["member", "rename", "delete", "duplicate", "add", "compress", "none"]
    if header is not None:
        ops += ["header", "header", "header", "header_raw"]
    op = draw(st.sampled_from(ops))
    compression = zipfile.ZIP_STORED
    if op == "header":
        keys = [n[:-4] for n in names]
        text = draw(mutated_header(header, keys))
        members = [(n, npy_bytes(np.frombuffer(text, dtype=np.uint8)) if n == header_name else d)
                   for n, d in members]
    elif op == "header_raw":
        raw = draw(st.sampled_from([b"", b"{", b"[" * 200_000, b'{"format": "graspds-model"}',
                                    b'{"format": "graspds-model", "schema_version": 1, "model": 5}',
                                    b"\xff\xfe", b"null", b'"x"' * 1000])) + draw(st.binary(max_size=8))
        members = [(n, npy_bytes(np.frombuffer(raw, dtype=np.uint8)) if n == header_name else d)
                   for n, d in members]
    elif op == "member":
        i = draw(st.integers(0, len(members) - 1))
        members[i] = (members[i][0], draw(mutated_member(members[i][1])))
    elif op == "rename":
        i = draw(st.integers(0, len(members) - 1))
        new = draw(st.sampled_from(["x.npy", "x", members[i][0][:-4], "../evil.npy", names[-1], "a/b.npy",
                                    members[i][0].upper(), ".npy"]))
        members[i] = (new, members[i][1])
    elif op == "delete":
        members.pop(draw(st.integers(0, len(members) - 1)))
    elif op == "duplicate":
        members.append(members[draw(st.integers(0, len(members) - 1))])
    elif op == "add":
        members.append((draw(st.sampled_from(["extra.npy", "__graspds_header__.npy", "notes.txt"])),
                        draw(st.sampled_from([npy_bytes(np.arange(3)), b"hello",
                                              npy_bytes(np.array([{"a": 1}], dtype=object))]))))
    elif op == "compress":
        compression = zipfile.ZIP_DEFLATED
    data = bytearray(zip_bytes(members, compression))
    damage = draw(st.sampled_from(["none", "none", "flip", "truncate", "size"]))
    if damage == "flip":
        for _ in range(draw(st.integers(1, 4))):
            pos = draw(st.integers(0, len(data) - 1))
            data[pos] ^= draw(st.integers(1, 255))
    elif damage == "truncate":
        data = data[: draw(st.integers(0, len(data) - 1))]
    elif damage == "size":
        data = _forge_declared_size(data, draw(st.sampled_from([0, 7, 2**31, 2**32 - 1])))
    return bytes(data)


def _forge_declared_size(data: bytearray, size: int) -> bytearray:
    """Set the uncompressed size of the first central-directory entry to ``size``."""
    pos = data.find(b"PK\x01\x02")
    if pos >= 0:
        data[pos + 24:pos + 28] = struct.pack("<I", size)
    return data


# --------------------------------------------------------------- text files
TOKENS = ["nan", "inf", "-inf", "1e999", "", "abc", "-0", "9" * 400, "0x10", '"', "1,2", " ", "\t", "1e-400",
          "True", "#", "3.", "demo_id", "x9", "ch__0"]


@st.composite
def mutated_text(draw, text: str) -> bytes:
    """A CSV text with a damaged cell, line, header or encoding."""
    lines = text.splitlines()
    op = draw(st.sampled_from(["cell", "cell", "delete", "duplicate", "insert", "header", "column",
                               "meta", "bytes", "truncate", "long"]))
    i = draw(st.integers(0, len(lines) - 1))
    if op == "cell":
        cells = lines[i].split(",")
        j = draw(st.integers(0, len(cells) - 1))
        cells[j] = draw(st.sampled_from(TOKENS) | st.text(max_size=6))
        lines[i] = ",".join(cells)
    elif op == "delete":
        lines.pop(i)
    elif op == "duplicate":
        lines.insert(i, lines[i])
    elif op == "insert":
        lines.insert(i, draw(st.sampled_from(["", "#", "# attractor: 1 2 nan", "# attractor: ", "# frame:",
                                              ",,,", "1", "# grasp_posture: x", "# grasp_quat: 1 0 0"])))
    elif op == "header":
        h = next(k for k, line in enumerate(lines) if line and not line.startswith("#"))
        cells = lines[h].split(",")
        j = draw(st.integers(0, len(cells) - 1))
        cells[j] = draw(st.sampled_from(TOKENS + [cells[(j + 1) % len(cells)]]))
        lines[h] = ",".join(cells)
    elif op == "column":
        lines = [line + ",1" if line and not line.startswith("#") else line for line in lines]
    elif op == "meta":
        lines.insert(0, "# " + draw(st.sampled_from(["attractor", "frame", "name", "grasp_posture", "grasp_quat"]))
                     + ": " + draw(st.sampled_from(TOKENS) | st.text(max_size=10)))
    elif op == "long":
        lines[i] = ",".join(["1"] * draw(st.sampled_from([100, 10_000])))
    out = "\n".join(lines).encode("utf-8", "surrogatepass")
    if op == "bytes":
        pos = draw(st.integers(0, len(out)))
        out = out[:pos] + draw(st.sampled_from([b"\xff", b"\x00", b"\xc3", b"\r", b"\x1a"])) + out[pos:]
    elif op == "truncate":
        out = out[: draw(st.integers(0, len(out)))]
    return out
