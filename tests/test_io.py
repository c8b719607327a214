"""Model files: round trips and every kind of bad file raises ModelFileError."""

import json
import zipfile

import numpy as np
import pytest

import graspds
from graspds.ds import LinearDS
from graspds.errors import ModelFileError, NotFittedError
from graspds.io import HEADER_KEY, SCHEMA_VERSION


@pytest.fixture
def model_path(tmp_path):
    model = LinearDS(A=[[-1.0, 2.0], [-2.0, -1.0]], x_star=[1.0, -1.0])
    return graspds.save(model, tmp_path / "lin.npz")


def test_round_trip_gives_same_velocities(model_path):
    loaded = graspds.load(model_path)
    assert isinstance(loaded, LinearDS)
    X = np.random.default_rng(0).normal(size=(20, 2))
    ref = LinearDS(A=[[-1.0, 2.0], [-2.0, -1.0]], x_star=[1.0, -1.0])
    np.testing.assert_array_equal(loaded.velocity(X), ref.velocity(X))
    assert loaded.get_params() == ref.get_params()


def test_save_writes_exactly_the_given_path_and_no_temp_files(tmp_path):
    path = graspds.save(LinearDS(x_star=[0.0, 0.0]), tmp_path / "model.gds")
    assert path == tmp_path / "model.gds"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.gds"]


def test_unfitted_model_cannot_be_saved(tmp_path):
    with pytest.raises(NotFittedError):
        graspds.save(LinearDS(), tmp_path / "x.npz")


def test_header_is_plain_json(model_path):
    with np.load(model_path, allow_pickle=False) as z:
        header = json.loads(z[HEADER_KEY].tobytes())
    assert header["format"] == "graspds-model"
    assert header["schema_version"] == SCHEMA_VERSION
    assert header["model"]["class"] == "LinearDS"
    assert header["created_by"].startswith("graspds ")


def test_missing_file(tmp_path):
    with pytest.raises(ModelFileError, match="no such model file"):
        graspds.load(tmp_path / "nope.npz")


def test_truncated_file(model_path, tmp_path):
    data = model_path.read_bytes()
    bad = tmp_path / "truncated.npz"
    bad.write_bytes(data[: len(data) // 2])
    with pytest.raises(ModelFileError):
        graspds.load(bad)


def test_corrupted_bytes(model_path, tmp_path):
    data = bytearray(model_path.read_bytes())
    for i in range(40, len(data) - 40, 7):
        data[i] ^= 0xFF
    bad = tmp_path / "corrupt.npz"
    bad.write_bytes(bytes(data))
    with pytest.raises(ModelFileError):
        graspds.load(bad)


def test_foreign_npz(tmp_path):
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, a=np.arange(3))
    with pytest.raises(ModelFileError, match="not a graspds model file"):
        graspds.load(foreign)


def test_foreign_zip_and_text(tmp_path):
    z = tmp_path / "other.zip"
    with zipfile.ZipFile(z, "w") as zf:
        zf.writestr("hello.txt", "hi")
    with pytest.raises(ModelFileError):
        graspds.load(z)
    t = tmp_path / "text.npz"
    t.write_text("not a model")
    with pytest.raises(ModelFileError):
        graspds.load(t)


def _rewrite(path, out, mutate_header=None, extra=None):
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    header = json.loads(arrays[HEADER_KEY].tobytes())
    if mutate_header:
        mutate_header(header)
    arrays[HEADER_KEY] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    arrays.update(extra or {})
    np.savez(out, **arrays)
    return out


def test_newer_schema_version_is_refused(model_path, tmp_path):
    def bump(h):
        h["schema_version"] = SCHEMA_VERSION + 1

    bad = _rewrite(model_path, tmp_path / "newer.npz", bump)
    with pytest.raises(ModelFileError, match="upgrade graspds"):
        graspds.load(bad)


def test_unknown_class_is_refused(model_path, tmp_path):
    def rename(h):
        h["model"]["class"] = "os.system"

    bad = _rewrite(model_path, tmp_path / "cls.npz", rename)
    with pytest.raises(ModelFileError, match="unknown model class"):
        graspds.load(bad)


def test_pickled_object_array_is_refused(model_path, tmp_path):
    def point_to_pickle(h):
        h["model"]["state"]["A_"] = {"__array__": "evil"}

    bad = _rewrite(model_path, tmp_path / "pickle.npz", point_to_pickle,
                   extra={"evil": np.array([{"a": 1}], dtype=object)})
    with pytest.raises(ModelFileError, match="pickled"):
        graspds.load(bad)


def test_missing_array_reference(model_path, tmp_path):
    def dangling(h):
        h["model"]["state"]["A_"] = {"__array__": "nowhere"}

    bad = _rewrite(model_path, tmp_path / "dangling.npz", dangling)
    with pytest.raises(ModelFileError, match="missing"):
        graspds.load(bad)


def test_unknown_parameter_is_refused(model_path, tmp_path):
    def add_param(h):
        h["model"]["params"]["exec"] = "rm -rf /"

    bad = _rewrite(model_path, tmp_path / "param.npz", add_param)
    with pytest.raises(ModelFileError, match="no parameters"):
        graspds.load(bad)
