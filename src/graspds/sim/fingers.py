"""The thesis' 6-D finger state mapped onto a hand's actuated joints (thesis Sec. 2.5.1).

See :mod:`graspds.sim.robots` for the components. With ``n_j`` the normalised position
of actuated joint ``j`` (0 open, 1 closed) and ``c(j)`` the component driving it::

    target_j = lo_j + n_j (hi_j - lo_j),   n_j = s[c(j)]           (driven joints)
    n_j = fixed_j(grasp type)                                    (posture joints)
    s[c] = mean_{j : c(j) = c} n_j                               (read-out)

and ``n_j`` is replaced by ``1 - n_j`` for joints whose open position is the upper limit.
"""

from __future__ import annotations

import mujoco
import numpy as np

from ..errors import ParameterError
from .robots import FINGER_DIM, HandSpec


class FingerMap:
    """Maps the 6-D finger state to actuator targets of one compiled hand and back.

    Parameters
    ----------
    hand : HandSpec
        The hand description.
    model : mujoco.MjModel
        The compiled scene holding the hand.
    prefix : str
        Name prefix the hand's elements got when attached (``"hand/"``).

    Attributes
    ----------
    actuators : ndarray of int, shape (na,)
        Actuator ids of the hand (position actuators, one per actuated joint).
    qpos_adr : ndarray of int, shape (na,)
        qpos addresses of the actuated joints.
    driven : ndarray of bool, shape (6,)
        Components that move at least one joint (the others are virtual).
    """

    def __init__(self, hand: HandSpec, model: mujoco.MjModel, prefix: str) -> None:
        self.hand = hand
        acts, qadr, lo, hi, comp, inv, names = [], [], [], [], [], [], []
        for a in range(model.nu):
            name = model.actuator(a).name
            if not name.startswith(prefix):
                continue
            joint = int(model.actuator_trnid[a, 0])
            jname = model.joint(joint).name[len(prefix):]
            acts.append(a)
            qadr.append(int(model.jnt_qposadr[joint]))
            lo.append(float(model.jnt_range[joint, 0]))
            hi.append(float(model.jnt_range[joint, 1]))
            comp.append(hand.component.get(jname, -1))
            inv.append(jname in hand.open_at_upper)
            names.append(jname)
        if not acts:
            raise ParameterError(f"hand {hand.name!r}: no actuators with prefix {prefix!r}")
        self.joint_names = tuple(names)
        self.actuators = np.array(acts, dtype=np.intp)
        self.qpos_adr = np.array(qadr, dtype=np.intp)
        self.lower = np.array(lo)
        self.span = np.array(hi) - self.lower
        self.component = np.array(comp, dtype=np.intp)
        self.inverted = np.array(inv, dtype=bool)
        self.driven = np.zeros(FINGER_DIM, dtype=bool)
        self.driven[self.component[self.component >= 0]] = True
        self._is_driven = self.component >= 0
        self._comp_driven = self.component[self._is_driven]
        counts = np.bincount(self._comp_driven, minlength=FINGER_DIM).astype(float)
        self._count = np.maximum(counts, 1.0)
        self._fixed = {}
        for grasp in hand.grasp_types:
            fixed = np.zeros(len(acts))
            for jname, value in grasp.fixed.items():
                if jname not in names:
                    raise ParameterError(
                        f"hand {hand.name!r}, grasp type {grasp.name!r}: joint {jname!r} "
                        f"is not actuated; actuated joints are {names}"
                    )
                fixed[names.index(jname)] = value
            self._fixed[grasp.name] = fixed

    def normalised_targets(self, fingers: np.ndarray, grasp_type: str) -> np.ndarray:
        """Normalised joint targets n_j (na,) for finger state ``fingers`` (6,)."""
        if grasp_type not in self._fixed:
            self.hand.grasp_type(grasp_type)  # raises with the list of choices
        n = self._fixed[grasp_type].copy()
        n[self._is_driven] = fingers[self._comp_driven]
        return n

    def joint_targets(self, fingers: np.ndarray, grasp_type: str) -> np.ndarray:
        """Joint position targets (rad or m), shape (na,), for finger state (6,)."""
        n = self.normalised_targets(fingers, grasp_type)
        n = np.where(self.inverted, 1.0 - n, n)
        return self.lower + n * self.span

    def read(self, qpos: np.ndarray, virtual: np.ndarray) -> np.ndarray:
        """Finger state (6,) from the joint positions ``qpos`` (nq,).

        Virtual components (not driven by any joint) are copied from ``virtual`` (6,).
        """
        n = (qpos[self.qpos_adr] - self.lower) / self.span
        n = np.where(self.inverted, 1.0 - n, n)
        sums = np.bincount(self._comp_driven, weights=n[self._is_driven], minlength=FINGER_DIM)
        return np.where(self.driven, sums / self._count, virtual)
