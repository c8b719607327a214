"""Tests for the NPZ and CSV demonstration files: round trips and malformed files."""

import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspds.data import Demo, DemoError, DemoSet, load_csv, load_lasa, load_npz, save_csv, save_npz

FORMATS = [(save_npz, load_npz, ".npz"), (save_csv, load_csv, ".csv")]


def assert_same_set(a, b):
    assert len(a) == len(b)
    np.testing.assert_array_equal(a.attractor, b.attractor)
    assert (a.frame, a.name) == (b.frame, b.name)
    for da, db in zip(a, b):
        for field in ("t", "x", "xdot"):
            np.testing.assert_array_equal(getattr(da, field), getattr(db, field))
        assert da.channels.keys() == db.channels.keys()
        for key in da.channels:
            np.testing.assert_array_equal(da.channels[key], db.channels[key])


@st.composite
def demo_sets(draw):
    d = draw(st.integers(1, 3))
    k = draw(st.integers(0, 2))
    floats = st.floats(-1e6, 1e6, allow_subnormal=False)
    demos = []
    for _ in range(draw(st.integers(1, 3))):
        n = draw(st.integers(3, 12))
        t = np.cumsum(draw(st.lists(st.floats(1e-3, 10.0), min_size=n, max_size=n)))
        x = np.array(draw(st.lists(st.lists(floats, min_size=d, max_size=d), min_size=n, max_size=n)))
        x[-1] = 0.0
        xdot = np.array(draw(st.lists(st.lists(floats, min_size=d, max_size=d), min_size=n, max_size=n)))
        chans = {"joint_q": np.full((n, k), draw(floats))} if k else {}
        demos.append(Demo(t, x, xdot, chans))
    frame = draw(st.text('abcXYZ _-,":#', min_size=1, max_size=8).map(str.strip).filter(bool))
    return DemoSet(tuple(demos), attractor=np.zeros(d), frame=frame, name="n1")


@pytest.mark.parametrize("save, load, suffix", FORMATS)
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(demos=demo_sets())
def test_round_trip_is_exact(tmp_path, save, load, suffix, demos):
    path = tmp_path / f"set{suffix}"
    assert save(demos, path) == path
    assert_same_set(demos, load(path))


@pytest.mark.parametrize("save, load, suffix", FORMATS)
def test_lasa_round_trip(tmp_path, save, load, suffix):
    demos = load_lasa("Leaf_1")
    path = save(demos, tmp_path / f"leaf{suffix}")
    assert_same_set(demos, load(path))
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("save, load, suffix", FORMATS)
def test_one_file_per_demo_list_and_folder(tmp_path, save, load, suffix):
    demos = load_lasa("Angle")[:3]
    paths = [save(demo, tmp_path / f"demo_{i}{suffix}") for i, demo in enumerate(demos)]
    from_list = load(paths, frame="lasa", name="Angle")
    from_folder = load(tmp_path, attractor=[0.0, 0.0], frame="lasa", name="Angle")
    for loaded in (from_list, from_folder):
        assert len(loaded) == 3
        np.testing.assert_array_equal(loaded[2].x, demos[2].x)
    single = load(paths[0])
    assert single.name == "demo_0" and single.frame == "world" and len(single) == 1


@pytest.mark.parametrize("save, load, suffix", FORMATS)
def test_metadata_arguments_override_the_file(tmp_path, save, load, suffix):
    path = save(load_lasa("Angle")[:2], tmp_path / f"a{suffix}")
    out = load(path, attractor=[0.1, 0.0], frame="tablet", name="mine", end_atol=1.0)
    np.testing.assert_array_equal(out.attractor, [0.1, 0.0])
    assert (out.frame, out.name) == ("tablet", "mine")
    with pytest.raises(DemoError, match=r"demo 0 \(0-based index\) ends at"):
        load(path, attractor=[5.0, 0.0])


def test_files_that_disagree_on_metadata(tmp_path):
    a = save_npz(load_lasa("Angle")[:1], tmp_path / "a.npz")
    b = save_npz(load_lasa("Line")[:1], tmp_path / "b.npz")
    with pytest.raises(DemoError, match="name 'Line' differs from 'Angle'"):
        load_npz([a, b])
    assert len(load_npz([a, b], name="mixed")) == 2


def write(tmp_path, text, name="demo.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_csv_without_velocities_uses_finite_differences(tmp_path):
    path = write(tmp_path, "# a comment\nt,x0,x1\n0,0,4\n1,1,1\n2,4,0\n\n3,9,0\n")
    demos = load_csv(path)
    np.testing.assert_allclose(demos[0].xdot[:, 0], [0, 2, 4, 6], atol=1e-12)
    np.testing.assert_array_equal(demos.attractor, [9.0, 0.0])


def test_csv_columns_in_any_order_with_channels(tmp_path):
    text = ("# frame: hand\n# attractor: 1\nch_grip_1,x0,demo_id,t,ch_grip_0\n"
            "5,0,7,0,4\n5,1,7,1,4\n5,1,7,2,4\n6,1,3,0,1\n6,1,3,1,1\n6,1,3,2,1\n")
    demos = load_csv(write(tmp_path, text))
    assert len(demos) == 2 and demos.frame == "hand" and demos.dim == 1
    np.testing.assert_array_equal(demos[0].channels["grip"], [[4, 5]] * 3)
    np.testing.assert_array_equal(demos[1].channels["grip"], [[1, 6]] * 3)
    np.testing.assert_array_equal(demos.attractor, [1.0])


@pytest.mark.parametrize(
    "text, message",
    [
        ("t,x0\n0,0\n1,abc\n2,2\n", r"line 3, column 'x0': 'abc' is not a number"),
        ("t,x0\n0,0\n1,nan\n2,2\n", r"line 3, column 'x0': value 'nan' is not finite"),
        ("t,x0\n0,0\n1,\n2,2\n", r"line 3, column 'x0': '' is not a number"),
        ("t,x0\n0,0\n1,1,1\n2,2\n", r"line 3: 3 fields but the header has 2"),
        ("x0,x1\n0,0\n", r"line 1: required column 't' is missing"),
        ("t,y\n0,0\n", r"line 1: unknown column 'y'"),
        ("t,x0,x2\n0,0,0\n", r"column x1 is missing"),
        ("t,x0,x0\n0,0,0\n", r"column 'x0' appears twice"),
        ("t,x0,x1,xdot0\n0,0,0,0\n", r"1 xdot columns for 2 x columns"),
        ("t\n0\n1\n2\n", r"no position columns"),
        ("# only a comment\n", r"no header line"),
        ("t,x0\n", r"no data rows"),
        ("demo_id,t,x0\n0,0,0\n0.5,1,0\n", r"line 3, column 'demo_id': 0.5 is not an integer"),
        ("demo_id,t,x0\n0,0,1\n0,1,0\n1,0,1\n1,1,0\n0,2,0\n",
         r"rows of demo_id 0 are not contiguous \(at line 2 and again at line 6\)"),
        ("# attractor: zero\nt,x0\n0,1\n1,0\n2,0\n", r"metadata 'attractor: zero'"),
    ],
)
def test_malformed_csv_names_file_line_and_column(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(DemoError, match=message) as err:
        load_csv(path)
    assert str(path) in str(err.value)


def test_csv_demo_problems_name_the_demo_and_its_lines(tmp_path):
    text = "demo_id,t,x0\n4,0,1\n4,1,1\n4,2,0\n9,0,1\n9,0.5,1\n9,0.5,0\n"
    with pytest.raises(DemoError) as err:
        load_csv(write(tmp_path, text))
    msg = str(err.value)
    assert "demo 1 (0-based index; demo_id 9, line 5 to line 7)" in msg
    assert "t is not strictly increasing at sample 2" in msg
    with pytest.raises(DemoError, match=r"demo 0 \(0-based index; line 2 to line 3\): only 2 samples"):
        load_csv(write(tmp_path, "t,x0\n0,0\n1,0\n"))


def test_csv_over_several_files_numbers_demos_globally(tmp_path):
    good = write(tmp_path, "t,x0\n0,1\n1,0\n2,0\n", "a.csv")
    bad = write(tmp_path, "t,x0\n0,1\n1,0\n", "b.csv")
    with pytest.raises(DemoError, match=r"b\.csv: demo 1 \(0-based index"):
        load_csv([good, bad])


def test_empty_folder_and_missing_file(tmp_path):
    with pytest.raises(DemoError, match="holds no .csv files"):
        load_csv(tmp_path)
    with pytest.raises(FileNotFoundError):
        load_npz(tmp_path / "missing.npz")
    with pytest.raises(DemoError, match="empty"):
        load_csv([])


def npz(tmp_path, **arrays):
    path = tmp_path / "demo.npz"
    np.savez(path, **arrays)
    return path


T = np.arange(3.0)
X = np.array([[1.0, 1.0], [0.5, 0.5], [0.0, 0.0]])


@pytest.mark.parametrize(
    "arrays, message",
    [
        ({"x": X}, "required field 't' is missing"),
        ({"t": T}, "required field 'x' is missing"),
        ({"t": T, "x": X, "X2": X}, "unknown field 'X2'"),
        ({"t": T, "x": X[:, 0]}, r"field 'x' must have shape \(N, k\)"),
        ({"t": T, "x": X[:2]}, "field 'x' has 2 rows but 't' has 3"),
        ({"t": T, "x": X, "xdot": X[:, :1]}, "field 'xdot' has shape"),
        ({"t": T, "x": np.where(X == 0.5, np.nan, X)}, "field 'x' is NaN or inf at row 1, column 0"),
        ({"t": T, "x": X, "demo_id": np.array([0.0, 0.0, 1.0])}, "'demo_id' must hold integers"),
        ({"t": T, "x": X.astype(str)}, "field 'x' must be numeric"),
        ({"t": T, "x": X, "frame": np.array([1])}, "field 'frame' must be a 0-d string"),
        ({"t": T[::-1].copy(), "x": X}, r"demo 0 \(0-based index; row 0 to row 2\): t is not"),
    ],
)
def test_malformed_npz(tmp_path, arrays, message):
    with pytest.raises(DemoError, match=message):
        load_npz(npz(tmp_path, **arrays))


def test_npz_without_metadata_and_with_channels(tmp_path):
    demos = load_npz(npz(tmp_path, t=T, x=X, ch_grip=np.ones((3, 2))))
    assert demos.name == "demo" and demos.channel_names == ("grip",)
    np.testing.assert_allclose(demos[0].xdot, -0.5)


def test_foreign_and_pickled_npz_files(tmp_path):
    pickled = tmp_path / "pickled.npz"
    np.savez(pickled, t=T, x=np.array([{"a": 1}, None, 3], dtype=object))
    with pytest.raises(DemoError, match="pickled Python objects"):
        load_npz(pickled)
    text = tmp_path / "text.npz"
    text.write_text("hello")
    with pytest.raises(DemoError, match="not a readable .npz"):
        load_npz(text)
    single = tmp_path / "single.npz"
    with open(single, "wb") as fh:
        np.save(fh, X)
    with pytest.raises(DemoError, match="single .npy array"):
        load_npz(single)
    truncated = tmp_path / "truncated.npz"
    good = save_npz(load_lasa("Angle")[:1], tmp_path / "good.npz").read_bytes()
    truncated.write_bytes(good[: len(good) // 2])
    with pytest.raises(DemoError, match="not a readable .npz"):
        load_npz(truncated)
    assert zipfile.is_zipfile(tmp_path / "good.npz")
