"""Demonstrations: :class:`Demo`, :class:`DemoSet`, loaders, files and preprocessing.

>>> from graspds.data import load_lasa, subsample
>>> demos = load_lasa("Angle")
>>> len(demos), demos.dim, demos[0].x.shape
(7, 2, (1000, 2))
>>> subsample(demos[:4], 2)[0].n_samples
500

File schema (NPZ and CSV): :mod:`graspds.data.schema`.
"""

from ..errors import DemoError
from .csvfile import load_csv, save_csv
from .demo import MIN_SAMPLES, Demo, check_demo_arrays, finite_difference
from .demoset import DEFAULT_END_TOL, DemoSet
from .lasa import (
    LASA_FRAME,
    LASA_MULTI_SHAPES,
    LASA_SHAPES,
    LASA_SINGLE_SHAPES,
    lasa_data_dir,
    lasa_names,
    load_lasa,
)
from .npz import load_npz, save_npz
from .preprocessing import (
    finite_difference_velocities,
    resample,
    savgol_smooth,
    shift_to_attractor,
    subsample,
    trim_still,
)
from .reach_grasp_demos import FINGERS, ORIENTATION, ReachGraspDemoSet, ReopeningStats, reopening_stats
from .reach_grasp_files import load_reach_grasp, save_reach_grasp
from .synthetic_reach_to_grasp import synthetic_reach_to_grasp
from .synthetic_tool_use import synthetic_tool_use
from .tool_use_demos import ToolUseDemo, ToolUseDemoSet
from .tool_use_files import load_tool_use_demos, save_tool_use_demos

__all__ = [
    "DEFAULT_END_TOL",
    "FINGERS",
    "LASA_FRAME",
    "LASA_MULTI_SHAPES",
    "LASA_SHAPES",
    "LASA_SINGLE_SHAPES",
    "MIN_SAMPLES",
    "ORIENTATION",
    "ReachGraspDemoSet",
    "ReopeningStats",
    "Demo",
    "DemoError",
    "DemoSet",
    "check_demo_arrays",
    "finite_difference",
    "finite_difference_velocities",
    "lasa_data_dir",
    "lasa_names",
    "load_csv",
    "load_lasa",
    "load_npz",
    "load_reach_grasp",
    "reopening_stats",
    "resample",
    "save_csv",
    "save_npz",
    "save_reach_grasp",
    "savgol_smooth",
    "shift_to_attractor",
    "subsample",
    "synthetic_reach_to_grasp",
    "synthetic_tool_use",
    "ToolUseDemo",
    "ToolUseDemoSet",
    "load_tool_use_demos",
    "save_tool_use_demos",
    "trim_still",
]
