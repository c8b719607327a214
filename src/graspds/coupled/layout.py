"""The joint state layout ``s = [x, o?, f]`` shared by the CDS, its baseline and the
robot adapters, and the selection of the demonstrations they are fitted on.

Units (thesis Sec. 2.4.3): hand position ``x`` in the target object's frame with the
grasp point at 0 (m); orientation ``o`` the rotation vector of ``R_grasp^T R_hand`` (rad);
fingers ``f = fingers - grasp_posture`` (curl units, 0 at the grasp).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..data import ReachGraspDemoSet
from ..errors import DemoError, ParameterError
from ..fitted_state import Array, Int

JOINT_STATE_SPEC = {
    "grasp_posture_": Array(("f",)),
    "grasp_quat_": Array((4,)),
    "hand_dim_": Int(minimum=1),
    "orientation_dim_": Int(),
    "n_fingers_": Int(dim="f", minimum=1),
    "attractor_": Array(("n",)),
}
"""State entries of the joint layout, in the ``_state_spec`` of the models mixing in :class:`JointLayout`."""


def check_joint_state(params: dict[str, Any], state: dict[str, Any]) -> None:
    """ParameterError unless a loaded layout state agrees with itself and ``params``:
    ``orientation_dim_`` 3 with orientation (else 0), ``attractor_`` zeros of length
    ``hand_dim_ + orientation_dim_ + n_fingers_``, a unit ``grasp_quat_``."""
    if state["orientation_dim_"] != (3 if params["orientation"] else 0):
        raise ParameterError(f"orientation_dim_={state['orientation_dim_']} does not match "
                             f"orientation={params['orientation']}")
    n = state["hand_dim_"] + state["orientation_dim_"] + state["n_fingers_"]
    if state["attractor_"].shape != (n,) or np.any(state["attractor_"] != 0):
        raise ParameterError(f"attractor_ must be {n} zeros (hand, orientation and finger dimensions)")
    if not np.isclose(np.linalg.norm(state["grasp_quat_"]), 1.0, atol=1e-6):
        raise ParameterError("grasp_quat_ must be a unit quaternion")


class JointLayout:
    """Slices of the joint state, from the fitted ``hand_dim_``, ``orientation_dim_``
    (0 without orientation) and ``n_fingers_`` of the model it is mixed into."""

    @property
    def hand_slice(self) -> slice:
        """Hand position ``x``: ``slice(0, d_x)``."""
        self.check_fitted()
        return slice(0, self.hand_dim_)

    @property
    def orientation_slice(self) -> slice | None:
        """Orientation ``o`` (rotation vector, rad), or None for a model without it."""
        self.check_fitted()
        if not self.orientation_dim_:
            return None
        return slice(self.hand_dim_, self.hand_dim_ + self.orientation_dim_)

    @property
    def finger_slice(self) -> slice:
        """Fingers ``f`` relative to ``grasp_posture_``: the last ``d_f`` entries."""
        self.check_fitted()
        start = self.hand_dim_ + self.orientation_dim_
        return slice(start, start + self.n_fingers_)


def training_set(owner: str, demos: object, include_perturbed: bool, orientation: bool) -> ReachGraspDemoSet:
    """The demonstrations a model is fitted on.

    Parameters
    ----------
    owner : str
        Model name for error messages.
    demos : ReachGraspDemoSet
        All demonstrations.
    include_perturbed : bool
        Keep demos with a perturbation time; by default only the unperturbed ones
        are used (thesis Sec. 2.5.2: the CDS is built from unperturbed trials).
    orientation : bool
        Whether the model couples the orientation, which the demos must then carry.

    Raises
    ------
    DemoError
        Not a ReachGraspDemoSet, every demo perturbed (with ``include_perturbed``
        False), or no ``"orientation"`` channel although ``orientation`` is True.
    """
    if not isinstance(demos, ReachGraspDemoSet):
        raise DemoError(f"{owner}.fit takes a graspds.data.ReachGraspDemoSet (hand, finger and optional "
                        f"orientation demos of one grasp), got {type(demos).__name__}")
    if orientation and not demos.has_orientation:
        raise DemoError(f"{owner}.fit: orientation=True but the demos carry no 'orientation' channel; "
                        "add it (rotation vector of R_grasp^T R_hand, rad) or pass orientation=False")
    if include_perturbed:
        return demos
    if all(tp is not None for tp in demos.perturbation_times):
        raise DemoError(f"{owner}.fit: every demo is perturbed and the model is fitted on unperturbed demos; "
                        "add unperturbed demos or pass include_perturbed=True")
    return demos.unperturbed()
