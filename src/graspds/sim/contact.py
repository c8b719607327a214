"""The contact model every scene uses: stiff, well-damped soft contacts.

MuJoCo's contacts are soft constraints whose stiffness is set per unit of *effective
mass* (``solref`` = (time constant s, damping ratio)). The defaults (0.02 s) suit heavy
bodies; a finger phalanx weighs ~10-100 g, so a finger actuator pressing on a ball with
a few newtons sinks 1-2 cm into it, and a "grasp" then holds the ball by interpenetration
(the values below are chosen by that depth, well under a millimetre). The time constant
``SOLREF[0]`` = 4 ms is twice the recommended minimum of two physics steps at 1 kHz;
``SOLIMP`` makes the constraint reach 95-99 % of its impedance within 1 mm.

Friction (sliding, torsional m, rolling m) is combined by MuJoCo as the element-wise
maximum of the two geoms; graspable objects carry ``condim = 6`` so that torsional and
rolling friction act against a ball spinning or rolling out of the fingers.
"""

from __future__ import annotations

import mujoco

#: (time constant s, damping ratio) of every contact.
SOLREF = (0.004, 1.0)
#: (d0, dwidth, width m, midpoint, power) of every contact.
SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)


def apply_contact_model(spec: mujoco.MjSpec) -> None:
    """Give every geom of ``spec`` the shared ``SOLREF``/``SOLIMP`` (in place)."""
    for geom in spec.geoms:
        geom.solref = list(SOLREF)
        geom.solimp = list(SOLIMP)

