"""Small reach-to-grasp demonstrations with a known hand-finger coupling.

The hand follows a minimum-jerk path to the grasp point (object frame, grasp at 0);
the fingers are a fixed function of the distance ``d`` to the target, with
``r = d / d0``: biphasic ``f - posture = -A r exp(1 - r)`` (open widest at ``d = d0``,
closed at the target) or monotone ``-A (1 - exp(-r))`` (closing all the way, as in
the thesis' minimal example), and the orientation shrinks with the distance.
"""

import numpy as np
import pytest

from graspds.coupled import CDS
from graspds.data import Demo, DemoSet, ReachGraspDemoSet

POSTURE = np.array([0.8, 0.7, 0.6, 0.7, 0.6, 0.9])
APERTURE = np.array([0.5, 0.6, 0.4, 0.6, 0.4, 0.5])
D0 = 0.12
SMALL_SEDS = dict(n_init=1, max_iter=60)


def finger_curve(d, d_f, shape="biphasic"):
    r = np.asarray(d)[..., None] / D0
    if shape == "monotone":
        return -APERTURE[:d_f] * (1.0 - np.exp(-r))
    return -APERTURE[:d_f] * r * np.exp(1.0 - r)


def reach_grasp_demos(n_demos=4, hand_dim=3, n_fingers=6, orientation=True, n_samples=60, seed=0,
                      duration=1.5, rest=0.3, shape="biphasic"):
    rng = np.random.default_rng(seed)
    demos = []
    for _ in range(n_demos):
        if hand_dim == 1:
            x0 = np.array([rng.uniform(0.25, 0.35)])
        else:
            direction = rng.normal(size=hand_dim)
            direction[0] = abs(direction[0]) + 1.0
            x0 = rng.uniform(0.25, 0.35) * direction / np.linalg.norm(direction)
        T = duration * rng.uniform(0.9, 1.1)
        t = np.linspace(0.0, T + rest, n_samples)
        tau = np.clip(t / T, 0.0, 1.0)
        phase = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        x = x0 * (1.0 - phase)[:, None]
        d = np.linalg.norm(x, axis=1)
        channels = {"fingers": POSTURE[:n_fingers] + finger_curve(d, n_fingers, shape)}
        if orientation:
            channels["orientation"] = np.outer(d / d[0], [0.4, -0.2, 0.3])
        demos.append(Demo(t, x, np.gradient(x, t, axis=0, edge_order=2), channels))
    return ReachGraspDemoSet(DemoSet(tuple(demos), np.zeros(hand_dim)), grasp_posture=POSTURE[:n_fingers])


@pytest.fixture(scope="session")
def demos3d():
    return reach_grasp_demos()


@pytest.fixture(scope="session")
def cds3d(demos3d):
    return CDS(2, 2, 3, n_components_orientation=2, seds_options=SMALL_SEDS, random_state=0).fit(demos3d)


@pytest.fixture(scope="session")
def demos1d():
    return reach_grasp_demos(n_demos=4, hand_dim=1, n_fingers=1, orientation=False, n_samples=80, shape="monotone")


@pytest.fixture(scope="session")
def cds1d(demos1d):
    return CDS(2, 2, 3, orientation=False, seds_options=SMALL_SEDS, random_state=0).fit(demos1d)


@pytest.fixture(scope="session")
def make_demos():
    """The generator :func:`reach_grasp_demos` (test modules cannot import conftest)."""
    return reach_grasp_demos


@pytest.fixture(scope="session")
def small_seds():
    return dict(SMALL_SEDS)


@pytest.fixture(scope="session")
def posture():
    return POSTURE.copy()
