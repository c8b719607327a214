"""The four-spiral problem of thesis Fig. 3.6, fitted once per test session."""

import numpy as np
import pytest

from graspds.data.synthetic_multi_attractor import synthetic_four_attractors
from graspds.ds import LinearDS
from graspds.multi import MultiAttractorDS

GAMMA = 1.0


@pytest.fixture(scope="session")
def four_spirals():
    sets, mats = synthetic_four_attractors(n_trajectories=8, turn=2.5, start_radius=0.9, random_state=3)
    bases = [LinearDS(mats[m], s.attractor) for m, s in enumerate(sets)]
    return sets, bases


@pytest.fixture(scope="session")
def asvm(four_spirals):
    sets, bases = four_spirals
    return MultiAttractorDS(gamma=GAMMA, C=10.0, base_ds=bases).fit(sets)


def grid(n=12, lo=-2.5, hi=2.5):
    g = np.linspace(lo, hi, n)
    return np.array(np.meshgrid(g, g)).reshape(2, -1).T
