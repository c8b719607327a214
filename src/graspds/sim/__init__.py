"""Simulated robots (optional extra ``[sim]``): MuJoCo arm + hand scenes, task-space
control, closed-loop episodes with perturbations, collision checking and rendering.

Importing this package sets ``MUJOCO_GL=egl`` (unless already set) so that rendering
works off-screen; the robot models come from the robosuite wheel's files
(:mod:`graspds.sim.assets`), robosuite itself is never imported.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from .assets import RobotAssetsNotFound  # noqa: E402
from .objects import (  # noqa: E402
    BoltSlot,
    Box,
    Cylinder,
    Dumbbell,
    Pitcher,
    SceneObject,
    Sphere,
    Stand,
    StaticBox,
    Table,
    ToolOnBoard,
    WallWithWindow,
)
from .render import CameraView, SceneRenderer, default_view, save_clip, save_png  # noqa: E402
from .robots import (  # noqa: E402
    ARMS,
    FINGER_COMPONENTS,
    FINGER_DIM,
    HANDS,
    ArmSpec,
    GraspType,
    HandSpec,
)
from .scene import Scene, build_scene  # noqa: E402
from .joint_impedance import VariableImpedanceController, compliance_gain  # noqa: E402
from .tool_path_monitor import JamThresholds  # noqa: E402
from .plate_rack_scene import PlateRackConfig, PlateRackScene  # noqa: E402
from .tool_path_scene import ToolPathConfig, ToolPathScene  # noqa: E402
from .tool_path_teaching import (  # noqa: E402
    ScriptedToolPathPolicy,
    TrackerModel,
    record_tool_path_demos,
)
from .tool_path_trial import ToolPathPolicy, ToolPathResult, run_tool_path_trial  # noqa: E402

__all__ = [
    "ARMS",
    "FINGER_COMPONENTS",
    "FINGER_DIM",
    "HANDS",
    "ArmSpec",
    "BoltSlot",
    "Box",
    "CameraView",
    "Cylinder",
    "Dumbbell",
    "GraspType",
    "HandSpec",
    "JamThresholds",
    "Pitcher",
    "PlateRackConfig",
    "PlateRackScene",
    "RobotAssetsNotFound",
    "Scene",
    "SceneObject",
    "SceneRenderer",
    "ScriptedToolPathPolicy",
    "Sphere",
    "Stand",
    "StaticBox",
    "Table",
    "ToolOnBoard",
    "ToolPathConfig",
    "ToolPathPolicy",
    "ToolPathResult",
    "ToolPathScene",
    "TrackerModel",
    "VariableImpedanceController",
    "WallWithWindow",
    "build_scene",
    "compliance_gain",
    "default_view",
    "record_tool_path_demos",
    "run_tool_path_trial",
    "save_clip",
    "save_png",
]
