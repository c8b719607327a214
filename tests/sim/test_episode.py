import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.sim import Sphere, build_scene
from graspds.sim.episode import run_episode
from graspds.sim.perturbations import (ChangeGraspType, DropObject, MoveObject,
                                       PushEndEffector, SwapTarget)
from graspds.sim.policies import DSPolicy, HoldPolicy
from graspds.sim.state import Command


class LinearDS:
    """Stand-in for graspds.ds.LinearDS: xdot = A (x - attractor)."""

    def __init__(self, A, attractor):
        self.A, self.attractor = np.asarray(A, float), np.asarray(attractor, float)
        self.dim = len(self.attractor)

    def step(self, x, dt):
        return self.A @ (x - self.attractor)


@pytest.mark.sim
def test_displacement_push_changes_the_state_at_the_scheduled_time(ball_scene):
    push = PushEndEffector(0.2, displacement=(0.0, 0.0, 0.05))
    ep = run_episode(HoldPolicy(), ball_scene, rate_hz=100, duration=0.4, perturbations=[push])
    k = int(np.argmin(np.abs(ep.time - 0.2)))
    assert ep.events and abs(ep.events[0][0] - 0.2) < 1e-9
    np.testing.assert_allclose(ep.ee_position[k] - ep.ee_position[k - 1], [0, 0, 0.05],
                               atol=1e-3)
    np.testing.assert_allclose(ep.ee_position[k - 1], ep.ee_position[0], atol=1e-4)


@pytest.mark.sim
def test_impulse_push_moves_the_hand_and_the_arm_recovers(ball_scene):
    push = PushEndEffector(0.1, impulse=(0.0, 3.0, 0.0), duration=0.02)
    ep = run_episode(HoldPolicy(), ball_scene, rate_hz=100, duration=1.5, perturbations=[push])
    before = ep.ee_position[ep.time < 0.1][-1]
    peak = np.max(np.abs(ep.ee_position[:, 1] - before[1]))
    assert peak > 0.002
    assert np.all(np.abs(ep.ee_position[ep.time < 0.1] - before) < 1e-4)


@pytest.mark.sim
def test_move_swap_drop_and_grasp_type_events():
    scene = build_scene(objects=[Sphere("a", position=(0.5, 0.2, 0.035)),
                                 Sphere("b", position=(0.5, -0.2, 0.3), hold=True)])
    events = [MoveObject(0.1, "a", (0.45, 0.25, 0.035)), SwapTarget(0.2, "b"),
              DropObject(0.3, "b"), ChangeGraspType(0.2, "pinch")]
    ep = run_episode(HoldPolicy(), scene, rate_hz=100, duration=0.6, perturbations=events)
    t = ep.time
    np.testing.assert_allclose(ep.objects["a"][t >= 0.1][0, :2], [0.45, 0.25], atol=1e-6)
    assert list(ep.target[t < 0.2 - 1e-9]) == ["a"] * int(np.sum(t < 0.2 - 1e-9))
    assert set(ep.target[t >= 0.2 - 1e-9]) == {"b"}
    assert set(ep.grasp_type[t >= 0.2 - 1e-9]) == {"pinch"}
    z = ep.objects["b"][:, 2]
    assert np.allclose(z[t < 0.3 - 1e-9], 0.3, atol=1e-3)
    k = int(np.argmin(np.abs(t - 0.4)))  # 0.1 s of free fall after the drop
    np.testing.assert_allclose(z[k], 0.3 - 0.5 * 9.81 * (t[k] - 0.3) ** 2, atol=5e-3)
    assert z[-1] < 0.05  # landed on the table
    assert len(ep.events) == 4


@pytest.mark.sim
def test_ds_adapter_drives_the_hand_to_the_attractor_in_the_object_frame(ball_scene):
    goal = np.array([0.0, 0.0, 0.15])  # 15 cm above the ball
    policy = DSPolicy(LinearDS(-2.0 * np.eye(3), goal), target="ball")
    ep = run_episode(policy, ball_scene, rate_hz=100, duration=3.0)
    ball = ep.objects["ball"][-1, :3]
    np.testing.assert_allclose(ep.ee_position[-1] - ball, goal, atol=5e-3)
    assert np.all(np.isfinite(ep.policy_time)) and np.all(ep.policy_time > 0)


@pytest.mark.sim
def test_impedance_mode_tracks_a_commanded_velocity(ball_scene):
    class Down:
        def step(self, state, dt):
            return Command(linear_velocity=(0.0, 0.0, -0.05 if state.time < 1.0 else 0.0))

    ep = run_episode(Down(), ball_scene, rate_hz=100, duration=1.5, mode="impedance")
    np.testing.assert_allclose(ep.ee_position[-1] - ep.ee_position[0], [0, 0, -0.05],
                               atol=5e-3)


@pytest.mark.sim
def test_run_episode_validates_its_inputs(ball_scene):
    with pytest.raises(ParameterError, match="rate_hz"):
        run_episode(HoldPolicy(), ball_scene, rate_hz=300, duration=0.1)
    with pytest.raises(ParameterError, match="step"):
        run_episode(object(), ball_scene, duration=0.1)

    class Bad:
        def step(self, state, dt):
            return np.zeros(3)

    with pytest.raises(ParameterError, match="Command"):
        run_episode(Bad(), ball_scene, duration=0.1)
    with pytest.raises(ParameterError, match="finger_target"):
        Command(finger_target=np.zeros(3))


@pytest.mark.sim
def test_watches_run_every_step_until_they_fire_and_are_logged_once():
    from graspds.sim.perturbations import Perturbation

    calls = []

    class WatchAfter(Perturbation):
        def apply(self, ctx):
            ctx.watch(lambda c: (calls.append(c.scene.data.time)
                                 or ("fired" if len(calls) == 5 else None)))
            return "watching"

    scene = build_scene("panda", "inspire", objects=[Sphere("b", position=(0.5, 0.0, 0.04))])
    ep = run_episode(HoldPolicy(), scene, duration=0.2, perturbations=[WatchAfter(0.05)])
    assert len(calls) == 5 and np.all(np.diff(calls) > 0)
    fired = [(t, what) for t, what in ep.events if what == "fired"]
    assert len(fired) == 1 and fired[0][0] == pytest.approx(0.05 + 0.04, abs=0.011)


@pytest.mark.sim
def test_arm_controller_clips_joint_speeds_to_the_arms_per_joint_limits(ball_scene):
    from graspds.sim.control import ArmController

    limits = ball_scene.joint_speed_limit
    ball_scene.reset()
    arm = ArmController(ball_scene, max_joint_speed=tuple(limits))  # a sequence works too
    arm.set_command(Command(linear_velocity=np.array([0.0, 20.0, 0.0]),
                            angular_velocity=np.array([0.0, 0.0, 30.0])))
    assert np.all(np.abs(arm.qdot_ref) <= limits + 1e-12)
    assert np.any(np.isclose(np.abs(arm.qdot_ref), limits))  # the command saturates a joint
    assert np.any(np.abs(arm.qdot_ref) > 2.2)  # above the shoulder's 2.175: a wrist limit
