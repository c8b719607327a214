"""The library's own exceptions and warnings.

Every error raised at a boundary (loaders, ``fit``, model files, the CLI) is one of
these, with a message that names the offending demo, index or field and what would
fix it.
"""

from sklearn.exceptions import NotFittedError as _SklearnNotFittedError


class GraspdsError(Exception):
    """Base class of every error raised by graspds."""


class DemoError(GraspdsError, ValueError):
    """A demonstration or a set of demonstrations is malformed.

    The message names the demo index (0-based) and the problem, e.g.
    ``"demo 3: x contains NaN at sample 17"``.
    """


class ModelFileError(GraspdsError, OSError):
    """A model file is truncated, corrupted, foreign, pickled or from a newer version."""


class NotFittedError(GraspdsError, _SklearnNotFittedError):
    """A model was used before ``fit`` (also a scikit-learn ``NotFittedError``)."""


class MissingExtraError(GraspdsError, ImportError):
    """An optional dependency is not installed; the message names the extra that
    provides it (``pip install "graspds[EXTRA]"``)."""


class ParameterError(GraspdsError, ValueError):
    """A hyper-parameter or call argument is out of its valid range or of the wrong shape."""


class ConvergenceWarning(UserWarning):
    """An iterative solver stopped on its iteration limit or a safeguard changed a result."""
