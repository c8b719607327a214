import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.sim import (BoltSlot, Box, Cylinder, FINGER_DIM, Pitcher, Sphere, Stand, StaticBox,
                         ToolOnBoard, WallWithWindow, build_scene)


def all_objects():
    return [Sphere("ball", position=(0.5, 0.2, 0.035)),
            Box("box", position=(0.4, -0.3, 0.03)),
            Cylinder("glass", position=(0.3, 0.35, 0.06)),
            Pitcher("pitcher", position=(0.45, -0.1, 0.08)),
            ToolOnBoard("tool", position=(0.35, 0.0, 0.02)),
            WallWithWindow("wall", position=(0.8, 0.0, 0.0)),
            BoltSlot("slot", position=(0.6, 0.4, 0.0)),
            Stand("stand", position=(0.6, -0.4, 0.0)),
            StaticBox("block", position=(0.2, 0.5, 0.05))]


@pytest.mark.sim
@pytest.mark.parametrize("arm,hand", [("panda", "inspire"), ("iiwa", "jaco3"),
                                      ("panda", "panda_gripper")])
def test_scenes_compile_with_every_object(arm, hand):
    scene = build_scene(arm, hand, objects=all_objects())
    assert scene.model.nu == 7 + len(scene.fingers.actuators)
    assert set(scene.free_objects) == {"ball", "box", "glass", "pitcher", "tool"}
    assert scene.robot_geom.sum() > 8
    for site in ("pitcher/handle", "tool/grip", "wall/window", "slot/entry"):
        scene.model.site(site)
    pos, _ = scene.object_pose("ball")
    np.testing.assert_allclose(pos, [0.5, 0.2, 0.035])


@pytest.mark.sim
def test_home_pose_is_collision_free_for_every_arm():
    from graspds.sim.collision import PlannerRobot

    for arm in ("panda", "iiwa"):
        scene = build_scene(arm, "inspire")
        assert PlannerRobot(scene).is_free(scene.home), arm


@pytest.mark.sim
def test_inspire_finger_state_maps_onto_its_twelve_joints(ball_scene):
    fm = ball_scene.fingers
    assert len(fm.actuators) == 12 and fm.driven.all()
    rng = np.random.default_rng(0)
    for grasp in ("power", "pinch"):
        s = rng.uniform(0, 1, FINGER_DIM)
        targets = fm.joint_targets(s, grasp)
        qpos = ball_scene.data.qpos.copy()
        qpos[fm.qpos_adr] = targets
        np.testing.assert_allclose(fm.read(qpos, np.zeros(FINGER_DIM), grasp), s, atol=1e-12)
    closed = fm.joint_targets(np.ones(FINGER_DIM), "power")
    np.testing.assert_allclose(closed[fm.joint_names.index("joint_r_index_proximal")], 1.62)
    np.testing.assert_allclose(fm.joint_targets(np.zeros(FINGER_DIM), "power")
                               [fm.joint_names.index("joint_r_index_distal")], 0.0)


@pytest.mark.sim
def test_virtual_components_of_a_two_finger_gripper_echo_the_command():
    scene = build_scene("panda", "panda_gripper")
    assert scene.fingers.driven.tolist() == [True, True, False, False, False, False]
    virtual = np.full(FINGER_DIM, 0.3)
    state = scene.fingers.read(scene.data.qpos, virtual, "power")
    np.testing.assert_allclose(state[2:], 0.3)
    np.testing.assert_allclose(state[:2], 0.0, atol=1e-9)


@pytest.mark.sim
def test_bad_parameters_name_the_field():
    with pytest.raises(ParameterError, match="arm="):
        build_scene("ur5", "inspire")
    with pytest.raises(ParameterError, match="unique"):
        build_scene(objects=[Sphere("a", position=(0.5, 0, 0.04)),
                             Sphere("a", position=(0.4, 0, 0.04))])
    with pytest.raises(ParameterError, match="thickness"):
        build_scene(objects=[WallWithWindow("wall", position=(0.7, 0, 0), thickness=0.002)])
    with pytest.raises(ParameterError, match="window"):
        WallWithWindow("w", position=(0, 0, 0), window_size=(2.0, 0.1)).build(None)
    scene = build_scene(table=None)
    with pytest.raises(ParameterError, match="joint limits"):
        scene.reset(np.zeros(7))
