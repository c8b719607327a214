"""Constraint-aware dynamical system on SE(3) for tool-held, highly constrained tasks.

Constraint paper (seed 001, Sec. II): graspable configurations and the grasp point
(:mod:`.graspable`, Eq. (1)), critical configuration routes (:mod:`.routes`, Eqs. (3)-(4)),
weighted centroids (:mod:`.centroid`, Eq. (5)), GP motion constraints (:mod:`.motion_gp`,
Eqs. (6)-(7)), the via point and thresholds (:mod:`.learning`, Eqs. (8)-(10)), the
activation law (:mod:`.activation`, Algorithm 1 and Eqs. (11)-(14)), critical regions as
obstacles (:mod:`.obstacles`), the cross-validated choice of ``d_thrd`` and ``c_act``
(:mod:`.selection`) and the estimator :class:`ConstraintAwareDS` (:mod:`.model`).

Example::

    import numpy as np
    from graspds.constraints import ConstraintAwareDS
    from graspds.data import synthetic_tool_use

    demos = synthetic_tool_use(np.random.default_rng(0))      # 6 success + 3 fail demos
    model = ConstraintAwareDS().fit(demos)                     # d_thrd, c_act by cross-validation
    r_tar, R_tar = model.target_from_demos_                    # or any target pose
    r, R = model.via_pose(r_tar, R_tar)
    v, omega, active = model.step_pose(r, R, r_tar, R_tar)    # m/s and rad/s, world frame
"""

from .model import ConstraintAwareDS, CriticalRegion, PoseRollout
from .obstacles import Capsule
from .target_frame import TargetFrameDS

__all__ = ["Capsule", "ConstraintAwareDS", "CriticalRegion", "PoseRollout", "TargetFrameDS"]
