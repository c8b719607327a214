import numpy as np
import pytest

from graspds.geometry import world_rotation_error
from graspds.sim import build_scene
from graspds.sim.kinematics import Kinematics, solve_ik


@pytest.fixture(scope="module")
def kin():
    return Kinematics(build_scene(table=None))


@pytest.mark.sim
def test_jacobian_matches_finite_differences(kin):
    q = kin.scene.home + 0.1
    J = kin.jacobian(q)
    p0, r0 = kin.fk(q)
    eps = 1e-6
    for j in range(7):
        dq = np.zeros(7)
        dq[j] = eps
        p1, r1 = kin.fk(q + dq)
        np.testing.assert_allclose((p1 - p0) / eps, J[:3, j], atol=1e-5)
        np.testing.assert_allclose(world_rotation_error(r1, r0) / eps, J[3:, j], atol=1e-5)


@pytest.mark.sim
@pytest.mark.parametrize("arm,hand", [("panda", "inspire"), ("iiwa", "inspire")])
def test_ik_reaches_95_of_100_random_reachable_poses(arm, hand):
    kin = Kinematics(build_scene(arm, hand, table=None))
    rng = np.random.default_rng(1)
    hits = 0
    for i in range(100):
        q = rng.uniform(kin.lower, kin.upper)
        p, quat = kin.fk(q)
        result = solve_ik(kin, p, quat, random_state=i)
        p_hat, quat_hat = kin.fk(result.q)
        pos_err = np.linalg.norm(p_hat - p)
        rot_err = np.linalg.norm(world_rotation_error(quat, quat_hat))
        hits += pos_err <= 1e-3 and rot_err <= np.deg2rad(1.0)
        assert np.all(result.q >= kin.lower) and np.all(result.q <= kin.upper)
    assert hits >= 95
