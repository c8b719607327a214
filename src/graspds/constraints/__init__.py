"""Constraint-aware dynamical system on SE(3) for tool-held, highly constrained tasks.

Constraint paper (seed 001, Sec. II): graspable configurations and the grasp point
(:mod:`.graspable`, Eq. (1)), critical configuration routes (:mod:`.routes`, Eqs. (3)-(4)),
weighted centroids (:mod:`.centroid`, Eq. (5)), GP motion constraints (:mod:`.motion_gp`,
Eqs. (6)-(7)), the via point and thresholds (:mod:`.learning`, Eqs. (8)-(10)), the
activation law (:mod:`.activation`, Algorithm 1 and Eqs. (11)-(14)), critical regions as
obstacles (:mod:`.obstacles`), the cross-validated choice of ``d_thrd`` and ``c_act``
(:mod:`.selection`) and the estimator :class:`ConstraintAwareDS` (:mod:`.model`).

>>> import numpy as np
>>> from graspds.data.synthetic_tool_use import synthetic_tool_use
>>> demos = synthetic_tool_use(np.random.default_rng(0))
>>> model = ConstraintAwareDS(d_thrd=0.05, c_act=1.5).fit(demos)   # doctest: +SKIP
>>> r_tar, R_tar = model.target_from_demos_                         # doctest: +SKIP
>>> v, omega, active = model.step_pose(*model.via_pose(r_tar, R_tar), r_tar, R_tar)  # doctest: +SKIP
"""

from .model import ConstraintAwareDS, CriticalRegion, PoseRollout
from .obstacles import Capsule

__all__ = ["Capsule", "ConstraintAwareDS", "CriticalRegion", "PoseRollout"]
