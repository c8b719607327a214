"""graspds: reach-to-grasp and tool-use motions learned from demonstrations as
time-invariant dynamical systems."""

__version__ = "0.1.0"

from .errors import (  # noqa: E402
    ConvergenceWarning,
    DemoError,
    GraspdsError,
    ModelFileError,
    NotFittedError,
    ParameterError,
)
from .io import load, save  # noqa: E402

__all__ = [
    "__version__",
    "ConvergenceWarning",
    "DemoError",
    "GraspdsError",
    "ModelFileError",
    "NotFittedError",
    "ParameterError",
    "load",
    "save",
]
