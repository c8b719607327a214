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


def _policy(scene, catch_time, close_lead=0.1, follow_lead=0.0):
    field = LinearDS(-8.0 * np.eye(3), np.zeros(3))
    catch = FlightState((0.5, 0.0, 0.4), (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, -2.0), (0.0, 0.0, 0.0))
    return ObjectFrameCatchPolicy(field, "bell", catch, catch_time, np.zeros(3), lambda c: np.eye(3),
                                  Kinematics(scene), scene.joint_speed_limit, np.full(6, 0.8), close_lead,
                                  follow_lead=follow_lead)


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


def test_bad_options_are_named(scene):
    with pytest.raises(ParameterError, match="frame"):
        ObjectFrameCatchPolicy(None, "bell", FlightState((0, 0, 0), (1, 0, 0, 0), (0, 0, 0), (0, 0, 0)), 0.1,
                               np.zeros(3), lambda c: np.eye(3), Kinematics(scene), scene.joint_speed_limit,
                               np.zeros(6), 0.1, frame="future")
