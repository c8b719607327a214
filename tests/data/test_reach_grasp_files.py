"""Tests for reach-to-grasp NPZ/CSV files: exact round trips, quaternions and bad files."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from graspds.data import (
    FINGERS,
    ORIENTATION,
    Demo,
    DemoError,
    DemoSet,
    ReachGraspDemoSet,
    load_reach_grasp,
    save_reach_grasp,
    synthetic_reach_to_grasp,
)
from graspds.errors import ParameterError

SUFFIXES = [".npz", ".csv"]


def assert_same(a, b):
    assert len(a) == len(b)
    assert a.perturbation_times == b.perturbation_times
    assert (a.demos.frame, a.demos.name) == (b.demos.frame, b.demos.name)
    np.testing.assert_array_equal(a.grasp_posture, b.grasp_posture)
    np.testing.assert_array_equal(a.grasp_quat, b.grasp_quat)
    for da, db in zip(a, b):
        for field in ("t", "x", "xdot"):
            np.testing.assert_array_equal(getattr(da, field), getattr(db, field))
        assert da.channels.keys() == db.channels.keys()
        for key in da.channels:
            np.testing.assert_array_equal(da.channels[key], db.channels[key])


@pytest.fixture(scope="module")
def switched():
    rg = synthetic_reach_to_grasp(4, random_state=0, switch_times=[None, 2.0, None, 1.9],
                                  duration=(2.6, 3.0), orientation=True)
    quat = Rotation.from_rotvec([0.3, -0.2, 0.1]).as_quat(scalar_first=True)
    return ReachGraspDemoSet(rg.demos, rg.grasp_posture, quat, rg.perturbation_times)


@pytest.mark.parametrize("suffix", SUFFIXES)
def test_round_trip_is_exact(tmp_path, switched, suffix):
    path = save_reach_grasp(switched, tmp_path / f"set{suffix}")
    assert path == tmp_path / f"set{suffix}"
    assert_same(switched, load_reach_grasp(path))
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("suffix", SUFFIXES)
def test_round_trip_1d_without_switch_with_an_extra_channel(tmp_path, suffix):
    rg = synthetic_reach_to_grasp(3, random_state=1, hand_dim=1, n_fingers=1)
    demos = tuple(Demo(d.t, d.x, d.xdot, {**d.channels, "force": d.x * 2.0}) for d in rg)
    rg = ReachGraspDemoSet(DemoSet(demos, [0.0], "object", "minimal"), rg.grasp_posture)
    path = save_reach_grasp(rg, tmp_path / f"m{suffix}")
    if suffix == ".csv":
        header = [line for line in path.read_text().splitlines() if not line.startswith("#")][0]
        assert header == "demo_id,t,x,vx,f0,ch_force_0"
    assert_same(rg, load_reach_grasp(path))


@pytest.mark.parametrize("suffix", SUFFIXES)
def test_folder_list_and_overrides(tmp_path, switched, suffix):
    for i in range(2):
        save_reach_grasp(switched[2 * i:2 * i + 2], tmp_path / f"part{i}{suffix}")
    from_folder = load_reach_grasp(tmp_path)
    assert_same(switched, from_folder)
    paths = [tmp_path / f"part{i}{suffix}" for i in range(2)]
    out = load_reach_grasp(paths, grasp_posture=np.full(6, 0.89), frame="ball", name="two",
                           finger_tol=0.2)
    assert (out.demos.frame, out.demos.name, len(out)) == ("ball", "two", 4)
    np.testing.assert_array_equal(out.grasp_posture, np.full(6, 0.89))
    assert out.perturbation_times == switched.perturbation_times


def test_disagreeing_metadata_between_files(tmp_path, switched):
    save_reach_grasp(switched[:2], tmp_path / "a.csv")
    other = ReachGraspDemoSet(switched.demos[2:], np.full(6, 0.88), switched.grasp_quat,
                              finger_tol=0.1)
    save_reach_grasp(other, tmp_path / "b.npz")
    with pytest.raises(DemoError, match="grasp_posture .* differs"):
        load_reach_grasp(tmp_path, finger_tol=0.1)
    assert len(load_reach_grasp(tmp_path, grasp_posture=np.full(6, 0.9), finger_tol=0.1)) == 4


def csv_text(header, rows, meta=""):
    return meta + ",".join(header) + "\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n"


def rows(n=5, extra=()):
    t = np.linspace(0, 1, n)
    s = (1 - t) ** 3
    return [[f"{ti:.3f}", f"{0.3 * si:.5f}", f"{0.9 - 0.5 * si:.5f}", *extra]
            for ti, si in zip(t, s)]


def test_quaternion_columns_become_rotation_vectors(tmp_path):
    grasp = Rotation.from_rotvec([0.0, 0.0, 0.5])
    rel = np.array([[0.4, 0.1, 0.0], [0.2, 0.05, 0.0], [0.1, 0.0, 0.02], [0.0, 0.0, 0.0]])
    hand = (grasp * Rotation.from_rotvec(rel)).as_quat(scalar_first=True)
    hand[1] *= -1.0  # q and -q are the same rotation
    body = [[i * 0.1, 0.3 - 0.1 * i, 0.9 - 0.2 * (3 - i), *q] for i, q in enumerate(hand)]
    meta = "# grasp_quat: " + " ".join(str(float(v)) for v in grasp.as_quat(scalar_first=True))
    meta += "\n"
    path = tmp_path / "q.csv"
    path.write_text(csv_text(["t", "x", "f0", "qw", "qx", "qy", "qz"], body, meta))
    rg = load_reach_grasp(path)
    assert rg.has_orientation
    np.testing.assert_allclose(rg[0].channels[ORIENTATION], rel, atol=1e-12)
    np.testing.assert_allclose(rg.grasp_quat, grasp.as_quat(scalar_first=True))
    npz = tmp_path / "q.npz"
    np.savez(npz, t=np.arange(4) * 0.1, hand=np.array(body)[:, 1:2],
             fingers=np.array(body)[:, 2:3], quat=hand)
    out = load_reach_grasp(npz, grasp_quat=grasp.as_quat(scalar_first=True))
    np.testing.assert_allclose(out[0].channels[ORIENTATION], rel, atol=1e-12)


@pytest.mark.parametrize(
    "header, body, match",
    [
        (["t", "x", "f0", "w"], rows(extra=["1"]), r"line 1: unknown column 'w'"),
        (["x", "f0"], [r[1:] for r in rows()], "required column 't' is missing"),
        (["t", "x"], [r[:2] for r in rows()], "no finger columns"),
        (["t", "x", "f1"], rows(), "column f0 is missing"),
        (["t", "x", "z", "f0"], rows(extra=["0"]), "use x, or x,y, or x,y,z"),
        (["t", "x", "f0", "vx", "vy"], rows(extra=["0", "0"]), "velocity columns"),
        (["t", "x", "f0", "rx", "ry"], rows(extra=["0", "0"]), "orientation columns .* incomplete"),
        (["t", "x", "f0", "f0"], rows(extra=["0"]), "column 'f0' appears twice"),
        (["t", "x", "f0", "x"], rows(extra=["0"]), "column 'x' appears twice"),
        (["t", "x", "f0", "rx", "ry", "rz", "qw", "qx", "qy", "qz"], rows(extra=["0"] * 7),
         "both rotation-vector"),
    ],
)
def test_bad_csv_header(tmp_path, header, body, match):
    path = tmp_path / "bad.csv"
    path.write_text(csv_text(header, body))
    with pytest.raises(DemoError, match=match):
        load_reach_grasp(path)


def test_bad_csv_cells_name_file_line_and_column(tmp_path):
    path = tmp_path / "bad.csv"
    body = rows()
    body[2][1] = "abc"
    path.write_text(csv_text(["t", "x", "f0"], body, "# frame: ball\n"))
    with pytest.raises(DemoError, match=r"bad.csv, line 5, column 'x': 'abc' is not a number"):
        load_reach_grasp(path)
    body = rows()
    body[3][2] = "inf"
    path.write_text(csv_text(["t", "x", "f0"], body))
    with pytest.raises(DemoError, match=r"line 5, column 'f0': value 'inf' is not finite"):
        load_reach_grasp(path)
    body = rows()
    body[1] = body[1][:2]
    path.write_text(csv_text(["t", "x", "f0"], body))
    with pytest.raises(DemoError, match="line 3: 2 fields but the header has 3"):
        load_reach_grasp(path)
    path.write_text(csv_text(["t", "x", "f0", "demo_id"], rows(extra=["0.5"])))
    with pytest.raises(DemoError, match="line 2, column 'demo_id': 0.5 is not an integer"):
        load_reach_grasp(path)
    path.write_text("# grasp_posture: a b\n" + csv_text(["t", "x", "f0"], rows()))
    with pytest.raises(DemoError, match="metadata 'grasp_posture: a b' is not a list of numbers"):
        load_reach_grasp(path)
    path.write_text("# only comments\n")
    with pytest.raises(DemoError, match="no header line"):
        load_reach_grasp(path)
    path.write_text("t,x,f0\n")
    with pytest.raises(DemoError, match="no data rows"):
        load_reach_grasp(path)


def test_perturbation_time_column(tmp_path):
    path = tmp_path / "tp.csv"
    two = [["0", *r] for r in rows(extra=[""])] + [["1", *r] for r in rows(extra=["0.4"])]
    path.write_text(csv_text(["demo_id", "t", "x", "f0", "t_p"], two))
    assert load_reach_grasp(path).perturbation_times == (None, 0.4)
    body = rows(extra=["0.4"])
    body[3][3] = "0.5"
    path.write_text(csv_text(["t", "x", "f0", "t_p"], body))
    with pytest.raises(DemoError, match=r"line 5, column 't_p': 0.5 differs from 0.4 at line 2"):
        load_reach_grasp(path)
    body[3][3] = "nan"
    path.write_text(csv_text(["t", "x", "f0", "t_p"], body))
    with pytest.raises(DemoError, match="column 't_p'"):
        load_reach_grasp(path)
    path.write_text(csv_text(["t", "x", "f0", "t_p"], rows(extra=["7.0"])))
    with pytest.raises(DemoError, match=r"demo 0 .* outside its time span"):
        load_reach_grasp(path)


def test_demo_problems_name_the_file_and_demo(tmp_path):
    path = tmp_path / "d.csv"
    two = [["0", *r] for r in rows()] + [["1", *r] for r in rows()]
    two[6][1] = "0.0"  # demo 1 is not increasing in time at its second sample
    path.write_text(csv_text(["demo_id", "t", "x", "f0"], two))
    with pytest.raises(DemoError, match=r"d.csv: demo 1 \(0-based index; demo_id 1, line 7 to "
                                        r"line 11\): t is not strictly increasing"):
        load_reach_grasp(path)
    body = rows()
    body[-1][2] = "0.5"
    path.write_text(csv_text(["t", "x", "f0"], body, "# grasp_posture: 0.9\n"))
    with pytest.raises(DemoError, match=r"demo 0 \(0-based index\) ends with fingers"):
        load_reach_grasp(path)
    body = rows()
    body[-1][1] = "0.2"
    path.write_text(csv_text(["t", "x", "f0"], body))
    with pytest.raises(DemoError, match=r"demo 0 \(0-based index\) ends at"):
        load_reach_grasp(path)


def test_bad_quaternion_row(tmp_path):
    path = tmp_path / "q.csv"
    path.write_text(csv_text(["t", "x", "f0", "qw", "qx", "qy", "qz"],
                             rows(extra=["1", "0", "0", "0.1"])))
    with pytest.raises(DemoError, match=r"line 2, columns qw..qz: quaternion norm 1.00499 is "):
        load_reach_grasp(path)
    path.write_text(csv_text(["t", "x", "f0"], rows()))
    with pytest.raises(DemoError, match="finite unit .4,. quaternion"):
        load_reach_grasp(path, grasp_quat=[1.0, 0.0, 0.0])


def good_npz(**over):
    t = np.linspace(0, 1, 5)
    s = (1 - t) ** 3
    fields = dict(t=t, hand=0.3 * s[:, None], fingers=0.9 - 0.5 * s[:, None])
    fields.update(over)
    return {k: v for k, v in fields.items() if v is not None}


@pytest.mark.parametrize(
    "over, match",
    [
        (dict(extra=np.zeros(5)), "unknown field 'extra'"),
        (dict(fingers=None), "required field 'fingers' is missing"),
        (dict(hand=np.zeros(5)), r"field 'hand' must have shape \(N, k\)"),
        (dict(fingers=np.zeros((4, 1))), "field 'fingers' has 4 rows but 't' has 5"),
        (dict(hand=np.full((5, 1), np.nan)), "field 'hand' is NaN or inf at row 0"),
        (dict(t_p=np.array([np.inf] * 5)), "field 't_p' is inf at row 0"),
        (dict(orientation=np.zeros((5, 2))), "field 'orientation' must have 3 columns"),
        (dict(orientation=np.zeros((5, 3)), quat=np.zeros((5, 4))),
         "both 'orientation' and 'quat'"),
        (dict(hand_velocity=np.zeros((5, 2))), "field 'hand_velocity' has shape"),
        (dict(hand=np.zeros((5, 4))), "at most 3"),
        (dict(demo_id=np.zeros(5)), "'demo_id' must hold integers"),
        (dict(frame=np.array(["a", "b"])), "'frame' must be a 0-d string array"),
        (dict(ch_fingers=np.zeros((5, 1))), "use the fields 'fingers'"),
    ],
)
def test_bad_npz_fields(tmp_path, over, match):
    path = tmp_path / "bad.npz"
    np.savez(path, **good_npz(**over))
    with pytest.raises(DemoError, match=match):
        load_reach_grasp(path)


def test_unreadable_files_and_suffixes(tmp_path, switched):
    npz = tmp_path / "obj.npz"
    np.savez(npz, **good_npz(), junk=np.array([object()], dtype=object))
    with pytest.raises(DemoError, match="pickled Python objects"):
        load_reach_grasp(npz)
    txt = tmp_path / "a.txt"
    txt.write_text("t,x,f0\n")
    with pytest.raises(DemoError, match="unknown file type '.txt'"):
        load_reach_grasp(txt)
    with pytest.raises(FileNotFoundError):
        load_reach_grasp(tmp_path / "missing.csv")
    (tmp_path / "empty").mkdir()
    with pytest.raises(DemoError, match="folder holds no .npz or .csv files"):
        load_reach_grasp(tmp_path / "empty")
    with pytest.raises(ParameterError, match="use .npz or .csv"):
        save_reach_grasp(switched, tmp_path / "x.json")
    with pytest.raises(TypeError, match="expected a ReachGraspDemoSet"):
        save_reach_grasp(switched.demos, tmp_path / "x.csv")
