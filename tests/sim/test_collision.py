import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.sim import Sphere, WallWithWindow, build_scene
from graspds.sim.collision import PlannerRobot, _bisection_order


@pytest.fixture(scope="module")
def robot():
    scene = build_scene(objects=[Sphere("ball", position=(0.5, 0.3, 0.035)),
                                 WallWithWindow("wall", position=(0.75, 0.0, 0.0),
                                                thickness=0.01)])
    return PlannerRobot(scene)


@pytest.mark.sim
def test_known_free_and_colliding_configurations(robot):
    home = robot.scene.home
    assert robot.is_free(home)
    into_table = home.copy()
    into_table[1] = 1.2  # shoulder pitched forward: links 5-7 go through the table
    assert not robot.is_free(into_table)
    assert any("table" in a or "table" in b for a, b in robot.contacts(into_table))
    outside = home.copy()
    outside[3] = 0.5  # beyond the Panda's joint-4 limit
    assert not robot.is_free(outside)


@pytest.mark.sim
def test_thin_wall_is_not_tunnelled(robot):
    """A 1 cm wall: the hand pushed through it (wall centre plane) must collide."""
    from graspds.sim.kinematics import solve_ik

    _, quat = robot.fk(robot.scene.home)
    inside = solve_ik(robot.kinematics, np.array([0.75, 0.25, 0.3]), quat)
    assert inside.success
    assert not robot.is_free(inside.q)
    assert any("wall" in a or "wall" in b for a, b in robot.contacts(inside.q))
    before = solve_ik(robot.kinematics, np.array([0.6, 0.25, 0.3]), quat, q0=inside.q)
    assert robot.is_free(before.q)
    beyond = solve_ik(robot.kinematics, np.array([0.87, 0.25, 0.3]), quat, q0=inside.q)
    # both ends may be free, but the straight motion between them crosses the wall
    assert not robot.motion_is_free(before.q, beyond.q, resolution=0.01)
    assert robot.motion_is_free(robot.scene.home, before.q, resolution=0.01)


@pytest.mark.sim
def test_ignored_objects_and_margin(robot):
    scene = robot.scene
    from graspds.sim.kinematics import solve_ik

    _, quat = robot.fk(scene.home)
    at_ball = solve_ik(robot.kinematics, np.array([0.5, 0.3, 0.05]), quat)
    assert not robot.is_free(at_ball.q)
    ignoring = PlannerRobot(scene, ignore=("ball",))
    assert all("ball" not in a + b for a, b in ignoring.contacts(at_ball.q))
    with pytest.raises(ParameterError):
        PlannerRobot(scene, ignore=("nope",))
    near = solve_ik(robot.kinematics, np.array([0.5, 0.0, 0.1]), quat).q
    assert robot.is_free(near) and not PlannerRobot(scene, margin=0.2).is_free(near)


def test_bisection_order_covers_each_interior_index_once():
    for n in range(1, 40):
        order = _bisection_order(n)
        assert sorted(order) == list(range(1, n))
