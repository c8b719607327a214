import importlib.util
import os

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported
pytest.importorskip("mujoco")
if importlib.util.find_spec("robosuite") is None:
    pytest.skip("robosuite model files not installed", allow_module_level=True)

from graspds.bench.cds.falling import B_MIN_AZIMUTH, azimuth, falling_pair  # noqa: E402


def test_falling_pairs_put_b_left_of_a_and_off_the_x_axis():
    rng = np.random.default_rng(0)
    for _ in range(50):
        a, b = falling_pair(rng)
        assert azimuth(b) >= azimuth(a) and azimuth(b) >= B_MIN_AZIMUTH
