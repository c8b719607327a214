import importlib.util
import os

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported
pytest.importorskip("mujoco")
if importlib.util.find_spec("robosuite") is None:
    pytest.skip("robosuite model files not installed", allow_module_level=True)

from graspds.bench.cds.demos import CATCH_READY  # noqa: E402
from graspds.bench.cds.falling import (DROP_HEIGHT, DROP_RADIUS, MIN_BASE_DISTANCE,  # noqa: E402
                                       TIME_BINS, drop_points, time_table)
from graspds.bench.cds.models import RADIUS_RANGE  # noqa: E402


def test_drop_points_cover_the_disc_above_the_catch_zone_away_from_the_base():
    points, radii = drop_points(400, np.random.default_rng(0))
    offset = np.hypot(points[:, 0] - CATCH_READY[0], points[:, 1] - CATCH_READY[1])
    assert offset.max() <= DROP_RADIUS and offset.max() > 0.9 * DROP_RADIUS
    assert np.all(np.hypot(points[:, 0], points[:, 1]) >= MIN_BASE_DISTANCE)
    height = points[:, 2] - CATCH_READY[2]
    assert DROP_HEIGHT[0] <= height.min() < DROP_HEIGHT[0] + 0.05
    assert DROP_HEIGHT[1] - 0.05 < height.max() <= DROP_HEIGHT[1]
    assert np.all((radii >= RADIUS_RANGE[0]) & (radii <= RADIUS_RANGE[1]))


def test_time_table_counts_throws_reachable_and_caught_per_bin():
    times = np.array([0.1, 0.32, 0.33, 0.47, 0.9])
    success = np.array([False, True, False, True, True])
    reachable = np.array([False, True, True, True, False])
    table = time_table(times, success, reachable)
    assert [b["time_from"] for b in table] == list(TIME_BINS[:-1])
    assert [b["throws"] for b in table] == [1, 2, 0, 0, 1, 1]  # 0.9 s joins the last bin
    assert [b["reachable"] for b in table] == [0, 2, 0, 0, 1, 0]
    assert [b["caught"] for b in table] == [0, 1, 0, 0, 1, 1]
    assert table[1]["success_rate"] == 0.5 and np.isnan(table[2]["success_rate"])
