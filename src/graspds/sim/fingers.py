"""The thesis' 6-D finger state mapped onto a hand's actuated joints (thesis Sec. 2.5.1).

See :mod:`graspds.sim.robots` for the components. With ``n_j`` the normalised position
of actuated joint ``j`` (0 open, 1 closed) and ``c(j)`` the component driving it::

    target_j = lo_j + n_j (hi_j - lo_j),   n_j = a_j + b_j s[c(j)]
    s[c] = mean_{j : c(j) = c} (n_j - a_j) / b_j                  (read-out)

with (a_j, b_j) the grasp type's coupling of joint j (default (0, 1)). Actuated joints
that no component drives hold n_j = a_j.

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
        self._coupling = {}
        for grasp in hand.grasp_types:
            offset, gain = np.zeros(len(acts)), np.where(self._is_driven, 1.0, 0.0)
            for jname, (a, b) in grasp.coupling.items():
                if jname not in names:
                    raise ParameterError(
                        f"hand {hand.name!r}, grasp type {grasp.name!r}: joint {jname!r} "
                        f"is not actuated; actuated joints are {names}"
                    )
                if b <= 0 and self._is_driven[names.index(jname)]:
                    raise ParameterError(f"grasp type {grasp.name!r}: gain of {jname!r} "
                                         "must be > 0")
                offset[names.index(jname)], gain[names.index(jname)] = a, b
            self._coupling[grasp.name] = (offset, gain)

    def _grasp(self, grasp_type: str) -> tuple[np.ndarray, np.ndarray]:
        if grasp_type not in self._coupling:
            self.hand.grasp_type(grasp_type)  # raises with the list of choices
        return self._coupling[grasp_type]

    def normalised_targets(self, fingers: np.ndarray, grasp_type: str) -> np.ndarray:
        """Normalised joint targets n_j (na,) for finger state ``fingers`` (6,)."""
        offset, gain = self._grasp(grasp_type)
        s = np.zeros(len(offset))
        s[self._is_driven] = fingers[self._comp_driven]
        return offset + gain * s

    def joint_targets(self, fingers: np.ndarray, grasp_type: str) -> np.ndarray:
        """Joint position targets (rad or m), shape (na,), for finger state (6,)."""
        n = self.normalised_targets(fingers, grasp_type)
        n = np.where(self.inverted, 1.0 - n, n)
        return self.lower + n * self.span

    def read(self, qpos: np.ndarray, virtual: np.ndarray, grasp_type: str) -> np.ndarray:
        """Finger state (6,) from the joint positions ``qpos`` (nq,) under ``grasp_type``.

        Virtual components (not driven by any joint) are copied from ``virtual`` (6,).
        """
        offset, gain = self._grasp(grasp_type)
        n = (qpos[self.qpos_adr] - self.lower) / self.span
        n = np.where(self.inverted, 1.0 - n, n)
        n = (n - offset) / np.where(gain > 0, gain, 1.0)
        sums = np.bincount(self._comp_driven, weights=n[self._is_driven], minlength=FINGER_DIM)
        return np.where(self.driven, sums / self._count, virtual)
