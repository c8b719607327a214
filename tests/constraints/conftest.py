"""Shared synthetic tool-use demonstrations and one fitted model (fixed thresholds)."""

import numpy as np
import pytest

from graspds.constraints import ConstraintAwareDS
from graspds.data.synthetic_tool_use import synthetic_tool_use

D_THRD = 0.035  # below the d_bound (about 0.052) of these demonstrations
C_ACT = 1.5


@pytest.fixture(scope="session")
def demos():
    return synthetic_tool_use(np.random.default_rng(0))


@pytest.fixture(scope="session")
def model(demos):
    return ConstraintAwareDS(d_thrd=D_THRD, c_act=C_ACT).fit(demos)
