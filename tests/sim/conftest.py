"""Skip the sim tests cleanly when the ``sim`` extra (MuJoCo + robosuite files) is absent."""

import importlib.util
import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported
pytest.importorskip("mujoco")
if importlib.util.find_spec("robosuite") is None:
    pytest.skip("robosuite model files not installed (pip install --no-deps robosuite==1.5.2)",
                allow_module_level=True)


@pytest.fixture(scope="module")
def ball_scene():
    from graspds.sim import Sphere, build_scene

    return build_scene(objects=[Sphere("ball", position=(0.5, 0.2, 0.035)),
                                Sphere("ball2", position=(0.5, -0.2, 0.035))])
