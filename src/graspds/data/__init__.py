"""Demonstrations: :class:`Demo`, :class:`DemoSet`, loaders and preprocessing.

>>> from graspds.data import load_lasa
>>> demos = load_lasa("Angle")
>>> len(demos), demos.dim, demos[0].x.shape
(7, 2, (1000, 2))
"""

from ..errors import DemoError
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

__all__ = [
    "DEFAULT_END_TOL",
    "LASA_FRAME",
    "LASA_MULTI_SHAPES",
    "LASA_SHAPES",
    "LASA_SINGLE_SHAPES",
    "MIN_SAMPLES",
    "Demo",
    "DemoError",
    "DemoSet",
    "check_demo_arrays",
    "finite_difference",
    "lasa_data_dir",
    "lasa_names",
    "load_lasa",
]
