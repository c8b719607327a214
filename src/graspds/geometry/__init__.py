"""SO(3) and SE(3): the one implementation of rotations used across graspds.

Conventions
-----------
* Quaternions are **scalar first, (w, x, y, z)**, as in MuJoCo. SciPy's
  ``Rotation.from_quat`` is scalar last unless ``scalar_first=True``.
* Rotation vectors (exponential coordinates) ``xi = theta u`` are in rad with
  ``|xi| <= pi`` from every logarithm.
* Relative rotations are ``R_a^T R_b`` (``b`` seen from ``a``); relative poses
  ``T_a^-1 T_b``.
* Every function takes one element or a stack with leading axes; the SO(3) kernels are
  compiled (numba, cached), so a call on a single rotation costs about a microsecond and
  can sit in a 1 kHz control loop.

Modules: :mod:`.quaternion` (conversions, product), :mod:`.exponential` (exp/log),
:mod:`.so3` (hat/vee, left Jacobian, rotation about z), :mod:`.relative` (relative
rotations, distances, world-frame errors), :mod:`.se3` (homogeneous poses),
:mod:`.relative_state` (the constraint paper's ``[r, xi]`` and its map T, Eq. (2)).
"""

from .exponential import exp_so3, log_so3, quat_exp, quat_log
from .quaternion import (matrix_to_quat, quat_conjugate, quat_from_axes, quat_multiply,
                         quat_to_matrix)
from .relative import (relative_rotation, relative_rotation_vector, rotate_by_quat,
                       rotate_quat_world, rotation_distance, world_rotation_error)
from .relative_state import (pose_from_relative_state, relative_from_world_state,
                             relative_state, world_state)
from .se3 import homogeneous, pose_inverse, relative_pose, transform_points
from .so3 import hat, left_jacobian, rotation_about_z, vee

__all__ = [
    "exp_so3", "log_so3", "quat_exp", "quat_log",
    "matrix_to_quat", "quat_conjugate", "quat_from_axes", "quat_multiply", "quat_to_matrix",
    "relative_rotation", "relative_rotation_vector", "rotate_by_quat", "rotate_quat_world",
    "rotation_distance", "world_rotation_error",
    "pose_from_relative_state", "relative_from_world_state", "relative_state", "world_state",
    "homogeneous", "pose_inverse", "relative_pose", "transform_points",
    "hat", "left_jacobian", "rotation_about_z", "vee",
]
