"""Bounded .npz reading (graspds.archive): every malformed archive is refused with the
caller's error class before any array it declares is allocated."""

import struct
import zipfile

import numpy as np
import pytest
from file_mutations import forged_npy, npy_bytes, zip_bytes

from graspds.archive import NpzArchive
from graspds.errors import DemoError, ModelFileError


def _write(tmp_path, members, compression=zipfile.ZIP_STORED):
    path = tmp_path / "a.npz"
    path.write_bytes(zip_bytes(members, compression))
    return path


def test_reads_what_numpy_wrote_in_native_byte_order(tmp_path):
    path = tmp_path / "ok.npz"
    big = np.arange(6, dtype=">f8").reshape(2, 3)
    np.savez_compressed(path, a=big, f=np.asfortranarray(np.arange(6.0).reshape(2, 3)), s=np.array("pour"))
    with NpzArchive(path, ModelFileError) as archive:
        assert archive.members["a"].describe() == "float64 (2, 3)"
        a = archive.read("a")
        assert a.dtype == np.float64 and a.dtype.isnative and a.flags.writeable
        np.testing.assert_array_equal(a, big)
        np.testing.assert_array_equal(archive.read("f"), np.arange(6.0).reshape(2, 3))
        assert str(archive.read("s")) == "pour"


@pytest.mark.parametrize("members, message", [
    ([("a.npy", forged_npy("<f8", False, (2**40,), b"\0" * 8))], r"declares float64 \(1099511627776,\)"),
    ([("a.npy", forged_npy("<f8", False, (-1,), b""))], "invalid shape"),
    ([("a.npy", forged_npy("|O", False, (1,), b"\0" * 8))], "pickled Python objects"),
    ([("a.npy", forged_npy([("x", "<f8")], False, (1,), b"\0" * 8))], "unsupported dtype"),
    ([("a.npy", b"\x93NUMPY\x03\x00" + b"\0" * 60)], "unsupported .npy version"),
    ([("a.npy", b"not npy at all")], "unreadable .npy header"),
    ([("a.txt", npy_bytes(np.arange(3)))], "not a .npy array"),
    ([("a.npy", npy_bytes(np.arange(3))), ("a.npy", npy_bytes(np.arange(3)))], "appears more than once"),
])
def test_malformed_members_are_refused(tmp_path, members, message):
    with pytest.raises(DemoError, match=message):
        NpzArchive(_write(tmp_path, members), DemoError)


def test_size_bounds(tmp_path):
    path = _write(tmp_path, [("a.npy", npy_bytes(np.zeros(1000)))], zipfile.ZIP_DEFLATED)
    with pytest.raises(ModelFileError, match="more than the 100 bytes allowed"):
        NpzArchive(path, ModelFileError, max_bytes=100)
    with pytest.raises(ModelFileError, match="more than 2000 uncompressed bytes"):
        NpzArchive(path, ModelFileError, max_bytes=2000)  # the file is small, the member is not


def test_encrypted_and_exotic_compression_are_refused(tmp_path):
    data = bytearray(zip_bytes([("a.npy", npy_bytes(np.arange(3)))]))
    cd = data.find(b"PK\x01\x02")
    flagged = bytearray(data)
    flagged[cd + 8:cd + 10] = struct.pack("<H", 1)
    (tmp_path / "enc.npz").write_bytes(bytes(flagged))
    with pytest.raises(ModelFileError, match="encrypted"):
        NpzArchive(tmp_path / "enc.npz", ModelFileError)
    method = bytearray(data)
    method[cd + 10:cd + 12] = struct.pack("<H", 14)  # LZMA
    (tmp_path / "lzma.npz").write_bytes(bytes(method))
    with pytest.raises(ModelFileError, match="compression method 14"):
        NpzArchive(tmp_path / "lzma.npz", ModelFileError)


def test_corrupted_data_is_caught_by_the_crc(tmp_path):
    data = bytearray(zip_bytes([("a.npy", npy_bytes(np.arange(30.0)))]))
    data[200] ^= 0xFF  # inside the array data
    (tmp_path / "crc.npz").write_bytes(bytes(data))
    with pytest.raises(ModelFileError, match="Bad CRC-32"):
        with NpzArchive(tmp_path / "crc.npz", ModelFileError) as archive:
            archive.read("a")


def test_not_a_zip(tmp_path):
    (tmp_path / "t.npz").write_bytes(b"hello")
    with pytest.raises(ModelFileError, match="not a readable .npz archive"):
        NpzArchive(tmp_path / "t.npz", ModelFileError)
    with pytest.raises(ModelFileError, match="cannot be read"):
        NpzArchive(tmp_path / "missing.npz", ModelFileError)
