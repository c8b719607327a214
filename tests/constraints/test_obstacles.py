import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.constraints import ConstraintAwareDS
from graspds.constraints.obstacles import capsule_chain, modulate, modulate_into
from graspds.geometry import exp_so3

pt = st.tuples(*[st.floats(-1.0, 1.0)] * 3).map(np.array)


def _compiled(x, f, caps, r_tar, sign):
    out = np.empty(3)
    modulate_into(x, f, caps, r_tar, sign, out)
    return out


@settings(max_examples=80, deadline=None)
@given(x=pt, f=pt, sign=st.sampled_from([1.0, -1.0]), seed=st.integers(0, 1000))
def test_compiled_modulation_matches_numpy(x, f, sign, seed):
    rng = np.random.default_rng(seed)
    caps = np.column_stack([rng.uniform(-1, 1, (3, 6)), rng.uniform(0.05, 0.3, 3)])
    r_tar = rng.uniform(-0.2, 0.2, 3)
    np.testing.assert_allclose(_compiled(x, f, caps, r_tar, sign), modulate(x, f, caps, r_tar, sign), atol=1e-12)


def test_on_a_single_capsule_the_inward_velocity_vanishes_and_tangential_grows():
    caps = np.array([[0.0, 0, 0, 1.0, 0, 0, 0.1]])  # relative to r_tar = 0: world segment (0,0,0)-(-1,0,0)
    x = np.array([-0.5, 0.1 + 1e-9, 0.0])  # on the surface
    f = np.array([0.3, -1.0, 0.0])  # into it and along it
    g = modulate(x, f, caps, np.zeros(3))
    assert abs(g[1]) < 1e-6 and abs(g[0]) > abs(f[0])
    away = np.array([0.0, 1.0, 0.0])
    np.testing.assert_allclose(modulate(x, away, caps, np.zeros(3)), away)  # no tail effect
    inside = np.array([-0.5, 0.05, 0.0])
    np.testing.assert_allclose(modulate(inside, f, caps, np.zeros(3)), f)


def test_capsule_chain_leaves_the_entrance_free_and_follows_the_points():
    pts = np.column_stack([np.linspace(0.3, 0.0, 61), np.zeros(61), np.zeros(61)])
    caps = capsule_chain(pts, np.full(61, 0.01), pts[0], clearance=0.01)
    assert np.all(np.linalg.norm(caps[:, :3] - pts[0], axis=1) > 0.02)
    assert np.all(np.linalg.norm(caps[:, 3:6] - caps[:, :3], axis=1) >= 0.01 - 1e-12)
    np.testing.assert_allclose(caps[-1, 3:6], pts[-1])


def _gamma_min(positions, caps):
    out = []
    for x in positions:
        a, b = caps[:, :3], caps[:, 3:6]
        t = np.clip(((x - a) * (b - a)).sum(1) / ((b - a) ** 2).sum(1), 0, 1)
        out.append((np.linalg.norm(x - (a + t[:, None] * (b - a)), axis=1) / caps[:, 6]).min())
    return np.array(out)


def test_via_point_branch_goes_around_the_critical_region(demos, model):
    avoiding = ConstraintAwareDS(**{**model.get_params(), "avoid_regions": True, "region_margin": 0.01}).fit(demos)
    r_tar, R_tar = avoiding.target_from_demos_
    caps = np.array([[*c.start, *c.end, c.radius] for c in avoiding.region_obstacles(r_tar)])
    r_via, R_via = avoiding.via_pose(r_tar, R_tar)
    mid = 0.5 * (caps[len(caps) // 2, :3] + caps[len(caps) // 2, 3:6])
    start = r_via + 2.0 * (mid - r_via) + np.array([0.0, 0.0, 0.002])  # the straight way back crosses the region
    R0 = R_via @ exp_so3(np.array([0.0, 0.0, 1.0]))
    # steps well below the capsule radius near the surface (the field is continuous)
    plain = model.rollout_pose(start, R0, r_tar, R_tar, 0.001, 15000)
    around = avoiding.rollout_pose(start, R0, r_tar, R_tar, 0.001, 15000)
    free = ~around.active
    assert free[:50].all() and around.converged
    assert _gamma_min(plain.positions[~plain.active], caps).min() < 1.0  # the plain field cuts through
    assert _gamma_min(around.positions[free], caps).min() > 1.0
