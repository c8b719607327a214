"""Locate the robot model files shipped in the ``robosuite`` wheel, without importing it.

robosuite itself breaks with MuJoCo 4 and would pull in a large dependency tree, so the
wheel is installed with ``pip install --no-deps robosuite==1.5.2`` and only its MJCF and
mesh files are read: :func:`importlib.util.find_spec` finds the package directory.
"""

from __future__ import annotations

import importlib.util
from functools import lru_cache
from pathlib import Path

from ..errors import GraspdsError, ParameterError

INSTALL_HINT = "install them with `pip install --no-deps robosuite==1.5.2`"

ARM_FILES = {
    "panda": "robots/panda/robot.xml",
    "iiwa": "robots/iiwa/robot.xml",
}
HAND_FILES = {
    "inspire": "grippers/inspire_right_hand.xml",
    "jaco3": "grippers/jaco_three_finger_gripper.xml",
    "panda_gripper": "grippers/panda_gripper.xml",
}


class RobotAssetsNotFound(GraspdsError, FileNotFoundError):
    """The robosuite robot model files are not installed."""


@lru_cache(maxsize=1)
def assets_dir() -> Path:
    """Directory ``robosuite/models/assets`` of the installed robosuite wheel.

    Raises
    ------
    RobotAssetsNotFound
        If robosuite is not installed or its model files are missing.
    """
    spec = importlib.util.find_spec("robosuite")
    if spec is None or not spec.submodule_search_locations:
        raise RobotAssetsNotFound(f"robosuite robot model files not found; {INSTALL_HINT}")
    path = Path(list(spec.submodule_search_locations)[0]) / "models" / "assets"
    if not path.is_dir():
        raise RobotAssetsNotFound(f"{path} does not exist; {INSTALL_HINT}")
    return path


def _model_file(table: dict[str, str], kind: str, name: str) -> Path:
    if name not in table:
        raise ParameterError(f"{kind}={name!r} is unknown; choose one of {sorted(table)}")
    path = assets_dir() / table[name]
    if not path.is_file():
        raise RobotAssetsNotFound(f"{kind} model file {path} is missing; {INSTALL_HINT}")
    return path


def arm_file(name: str) -> Path:
    """MJCF file of the arm ``name`` (one of :data:`ARM_FILES`)."""
    return _model_file(ARM_FILES, "arm", name)


def hand_file(name: str) -> Path:
    """MJCF file of the hand ``name`` (one of :data:`HAND_FILES`)."""
    return _model_file(HAND_FILES, "hand", name)
