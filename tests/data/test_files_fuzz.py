"""Fuzz test of the demonstration-file loaders (NPZ and CSV, plain and reach-to-grasp):
a written file, damaged at random (fields, shapes, dtypes, values, member names,
byte flips, truncation; CSV cells, lines, headers, metadata and encoding), either
loads or is refused with DemoError; never another exception, never more than a
bounded amount of memory."""

from datetime import timedelta

import numpy as np
import pytest
from file_mutations import FUZZ_EXAMPLES, forged_npy, load_refusing, mutated_archive, mutated_text, npy_parts, read_members, zip_bytes
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from graspds.data import (
    Demo,
    DemoSet,
    ReachGraspDemoSet,
    load_csv,
    load_npz,
    load_reach_grasp,
    save_csv,
    save_npz,
    save_reach_grasp,
)
from graspds.errors import DemoError

def _demos():
    demos = []
    for k in range(2):
        t = np.linspace(0.0, 1.0, 12)
        x = np.column_stack([(1 - t) * (1 + k), (1 - t) ** 2])
        demos.append(Demo(t, x, np.gradient(x, t, axis=0), {"grip": np.column_stack([t, 1 - t])}))
    return DemoSet(tuple(demos), np.zeros(2), name="fuzz")


def _reach_grasp():
    demos = []
    for k in range(2):
        t = np.linspace(0.0, 1.0, 12)
        x = np.outer(1 - t, [0.2 + 0.05 * k, 0.1, 0.0])
        d = np.linalg.norm(x, axis=1)
        channels = {"fingers": np.column_stack([0.8 - d, 0.7 - d]),
                    "orientation": np.outer(d, [0.3, -0.2, 0.1])}
        demos.append(Demo(t, x, np.gradient(x, t, axis=0), channels))
    return ReachGraspDemoSet(DemoSet(tuple(demos), np.zeros(3)), grasp_posture=np.array([0.8, 0.7]))


class _Files(dict):
    def __repr__(self) -> str:
        return "<saved demo files>"


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("demos")
    plain, rg = _demos(), _reach_grasp()
    return _Files({
        "npz": (load_npz, save_npz(plain, folder / "plain.npz")),
        "csv": (load_csv, save_csv(plain, folder / "plain.csv")),
        "reach_grasp_npz": (load_reach_grasp, save_reach_grasp(rg, folder / "rg.npz")),
        "reach_grasp_csv": (load_reach_grasp, save_reach_grasp(rg, folder / "rg.csv")),
    })


@pytest.mark.parametrize("kind", ["npz", "csv", "reach_grasp_npz", "reach_grasp_csv"])
@settings(max_examples=FUZZ_EXAMPLES, deadline=timedelta(seconds=10),
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_damaged_demo_files_only_raise_demo_error(kind, files, tmp_path, data):
    loader, path = files[kind]
    damaged = tmp_path / f"damaged{path.suffix}"
    if path.suffix == ".npz":
        damaged.write_bytes(data.draw(mutated_archive(read_members(path))))
    else:
        damaged.write_bytes(data.draw(mutated_text(path.read_text())))
    load_refusing(loader, damaged, DemoError)


def test_declared_enormous_shape_in_a_demo_file_is_refused(files, tmp_path):
    _, path = files["npz"]
    members = read_members(path)
    meta, data = npy_parts(dict(members)["x.npy"])
    forged = forged_npy("<f8", False, (2**40, 2), data)
    damaged = tmp_path / "huge.npz"
    damaged.write_bytes(zip_bytes([(n, forged if n == "x.npy" else m) for n, m in members]))
    with pytest.raises(DemoError, match="declares float64"):
        load_npz(damaged)
