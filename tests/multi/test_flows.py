"""Property: on the four-spiral example every flow stays in its region and ends at its attractor."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

coords = st.floats(min_value=-2.5, max_value=2.5, allow_nan=False)


@settings(max_examples=25, deadline=None)
@given(x=coords, y=coords)
def test_flow_stays_in_its_region_and_converges(asvm, x, y):
    x0 = np.array([x, y])
    start = asvm.region(x0)
    tr = asvm.rollout(x0, dt=0.01, max_steps=4000, tol=1e-3)
    assert tr.converged
    assert np.linalg.norm(tr.x[-1] - asvm.attractors_[start]) <= 1e-3
    assert np.all(asvm.region(tr.x) == start)


def test_naive_switching_crosses_somewhere(four_spirals, asvm):
    """The comparison of Fig. 3.2: the plain partition sends some grid starts across."""
    from graspds.multi import SVMSwitchingDS, boundary_crossings

    from .conftest import grid

    sets, bases = four_spirals
    naive = SVMSwitchingDS(gamma=asvm.gamma, base_ds=bases).fit(sets)
    X0 = grid(20)
    assert boundary_crossings(naive, X0, dt=0.01, max_steps=1500, tol=1e-2, chunk=150).rate > 0.0
    c = boundary_crossings(asvm, X0, dt=0.01, max_steps=1500, tol=1e-2, chunk=150)
    assert c.rate == 0.0 and c.converged.all()
    assert np.array_equal(c.end_class, c.start_region)
