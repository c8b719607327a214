"""Tests for graspds.sim.catch_policy and the throw of graspds.sim.perturbations: a
thrown dumbbell flies as graspds.sim.flight predicts, and the catch policy's frame,
speed bound and finger timing."""

import numpy as np
import pytest

from graspds.ds import LinearDS
from graspds.errors import ParameterError
from graspds.geometry import quat_exp, quat_to_matrix
from graspds.sim import Dumbbell, build_scene
from graspds.sim.catch_policy import ObjectFrameCatchPolicy
from graspds.sim.episode import run_episode
from graspds.sim.flight import BodyInertia, FlightState, max_hand_speed, predict_flight
from graspds.sim.grasp import grasp_sites
from graspds.sim.kinematics import Kinematics
from graspds.sim.observation import StateReader
from graspds.sim.perturbations import ThrowObject
from graspds.sim.policies import HoldPolicy

START = (0.3, -0.6, 1.0)


@pytest.fixture(scope="module")
def scene():
    return build_scene(objects=[Dumbbell("bell", position=START, quat=tuple(quat_exp([0.2, 0.0, 0.7])),
                                         hold=True)], target="bell")


def test_dumbbell_has_two_grasp_sites(scene):
    names = sorted(scene.model.site(k).name for k in grasp_sites(scene, "bell"))
    assert names == ["bell/grasp/a", "bell/grasp/b"]


def test_thrown_object_flies_as_predicted(scene):
    v, omega = (0.3, 0.2, 1.5), (1.0, -0.5, 4.0)
    ep = run_episode(HoldPolicy(), scene, duration=0.3, perturbations=[ThrowObject(0.0, "bell", v, omega)])
    scene.reset()
    body = scene.handles["bell"].body
    release = FlightState(START, scene.data.xquat[body], v, omega)
    pose = ep.objects["bell"]
    pred = predict_flight(release, ep.time - ep.time[0] + 0.0, 9.81, BodyInertia.of_body(scene.model, body))
    # the episode records the pose read before each control period's physics steps
    assert np.max(np.linalg.norm(pred.position[1:] - pose[1:, :3], axis=1)) < 0.01
    R_pred, R_sim = quat_to_matrix(pred.quat), quat_to_matrix(pose[:, 3:])
    cos = (np.einsum("nij,nij->n", R_pred, R_sim) - 1.0) / 2.0
    assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 3.0


def _policy(scene, catch_time, close_lead=0.1, follow_lead=0.0, **options):
    field = LinearDS(-8.0 * np.eye(3), np.zeros(3))
    catch = FlightState((0.5, 0.0, 0.4), (1.0, 0.0, 0.0, 0.0), (0.3, 0.0, -2.0), (0.0, 0.0, 3.0))
    return ObjectFrameCatchPolicy(field, "bell", catch, catch_time, np.zeros(3), lambda c: np.eye(3),
                                  Kinematics(scene), scene.joint_speed_limit, np.full(6, 0.8), close_lead,
                                  follow_lead=follow_lead, **options)


def test_frame_speed_bound_and_fingers(scene):
    scene.reset()
    state = StateReader(scene).read(0.01, set())
    early = _policy(scene, catch_time=1.0)
    p, R, v = early.attractor_frame(state)
    assert np.allclose(p, (0.5, 0.0, 0.4)) and np.allclose(v, 0.0)
    cmd = early.step(state, 0.01)
    assert np.all(cmd.finger_target == 0.0)
    J = Kinematics(scene).jacobian(state.q)[:3]
    desired = -8.0 * (state.ee_position - p)
    assert np.linalg.norm(cmd.linear_velocity) <= max_hand_speed(J, desired, scene.joint_speed_limit) + 1e-9
    late = _policy(scene, catch_time=0.05)  # state.time = 0 >= 0.05 - 0.1: fingers closing
    assert np.all(late.step(state, 0.01).finger_target == 0.8)
    following = _policy(scene, catch_time=0.05, follow_lead=0.1)  # frame on the current pose
    p, _, _ = following.attractor_frame(state)
    assert np.allclose(p, state.objects["bell"].position)


def test_matched_frame_follows_the_flight_then_brakes(scene):
    from types import SimpleNamespace

    t_c, T, d = 0.5, 0.125, 0.1  # t_c - T exact in binary: the -T pose already moves
    policy = _policy(scene, t_c, frame="matched", match_time=T, brake_distance=d, gravity=9.81)
    catch = policy.catch
    release = FlightState(catch.position, catch.quat, catch.linear_velocity, catch.angular_velocity)

    def frame(t):
        return policy.attractor_frame(SimpleNamespace(time=t))

    p, R, v = frame(t_c)  # at the catch: the catch pose, moving with the object
    assert np.allclose(p, catch.position) and np.allclose(R, np.eye(3)) and np.allclose(v, catch.linear_velocity)
    # before the catch: the flight backward from the catch (forward from the -T pose lands on it)
    p0, R0, v0 = frame(t_c - T)
    ahead = predict_flight(FlightState(p0, tuple(release.quat), v0, catch.angular_velocity), [T], 9.81)
    assert np.allclose(ahead.position[0], catch.position) and np.allclose(ahead.linear_velocity[0], v)
    assert np.allclose(R0[:, 0], (np.cos(-3.0 * T), np.sin(-3.0 * T), 0.0))  # turned back by omega_c T
    early = frame(0.0)
    assert np.allclose(early[0], p0) and np.allclose(early[2], 0.0)  # at rest where the object will be
    for t in (t_c - 0.1, t_c + 0.02):  # the feed-forward is the frame's velocity
        h = 1e-5
        assert np.allclose((frame(t + h)[0] - frame(t - h)[0]) / (2 * h), frame(t)[2], atol=1e-4)
    p_end, _, v_end = frame(t_c + 1.0)  # stopped brake_distance past the catch, along v_c
    u = catch.linear_velocity / np.linalg.norm(catch.linear_velocity)
    assert np.allclose(p_end, catch.position + d * u) and np.allclose(v_end, 0.0)


def test_bad_options_are_named(scene):
    with pytest.raises(ParameterError, match="frame"):
        ObjectFrameCatchPolicy(None, "bell", FlightState((0, 0, 0), (1, 0, 0, 0), (0, 0, 0), (0, 0, 0)), 0.1,
                               np.zeros(3), lambda c: np.eye(3), Kinematics(scene), scene.joint_speed_limit,
                               np.zeros(6), 0.1, frame="future")
    with pytest.raises(ParameterError, match="brake_distance"):
        _policy(scene, 0.5, frame="matched", brake_distance=0.0)
    with pytest.raises(ParameterError, match="gravity"):
        _policy(scene, 0.5, frame="matched", gravity=(0.0, -9.81))
