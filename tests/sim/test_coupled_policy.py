import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.errors import ParameterError
from graspds.geometry import (exp_so3, left_jacobian, matrix_to_quat, quat_to_matrix,
                              relative_rotation_vector, rotation_about_z)
from graspds.sim import Sphere, build_scene
from graspds.sim.coupled_policy import CoupledPolicy, HeadingFrame, sphere_hold_points
from graspds.sim.episode import run_episode
from graspds.sim.grasp_pose import sphere_top_grasp, top_grasp_quat
from graspds.sim.robots import HANDS
from graspds.sim.state import ObjectState, RobotState


class LayoutDS:
    """Stand-in with the CDS joint-state layout: sdot = -gains * s (per block)."""

    hand_slice = slice(0, 3)
    finger_slice = slice(6, 12)

    def __init__(self, posture=0.8, quat=None, gains=(2.0, 2.0, 1.0), orientation=True):
        self.orientation_slice = slice(3, 6) if orientation else None
        if not orientation:
            self.finger_slice = slice(3, 9)
        self.grasp_posture_ = np.full(6, posture)
        self.grasp_quat_ = top_grasp_quat(0.0) if quat is None else np.asarray(quat)
        self.gains = np.asarray(gains, float)
        self.calls = []

    def step(self, s, dt):
        self.calls.append(s.copy())
        out = -1.5 * s
        out[self.hand_slice] = -self.gains * s[self.hand_slice]
        return out


def make_state(ee=(0.4, 0.0, 0.3), quat=(1.0, 0.0, 0.0, 0.0), fingers=None, t=0.0,
               target="ball", grasp_type="power", ball=(0.5, 0.1, 0.04)):
    objects = {"ball": ObjectState(np.array(ball, float), np.array([1.0, 0, 0, 0]),
                                   np.zeros(3)),
               "ball2": ObjectState(np.array([0.5, -0.2, 0.04]), np.array([1.0, 0, 0, 0]),
                                    np.zeros(3))}
    z = np.zeros(7)
    return RobotState(t, z, z, np.array(ee, float), np.array(quat, float), np.zeros(3),
                      np.zeros(3), np.zeros(6) if fingers is None else np.array(fingers, float),
                      np.zeros(6), objects, target, grasp_type, frozenset())


def test_heading_frame_reproduces_the_top_grasp_of_grasp_pose():
    hand = HANDS["inspire"]
    centre, r = np.array([0.55, 0.12, 0.04]), 0.04
    frame = HeadingFrame(yaw_offset=hand.top_grasp_yaw)
    c, R_f = frame(make_state(ball=centre), "ball")
    R_g = R_f @ quat_to_matrix(top_grasp_quat(0.0))
    p_g = c - R_g @ sphere_hold_points(hand, {"ball": r})["ball"]
    p_ref, q_ref = sphere_top_grasp(hand, centre, r, yaw_offset=hand.top_grasp_yaw)
    np.testing.assert_allclose(p_g, p_ref, atol=1e-12)
    np.testing.assert_allclose(R_g, quat_to_matrix(q_ref), atol=1e-12)


def test_press_moves_the_grasp_point_into_the_sphere_along_the_palm_normal():
    hand = HANDS["inspire"]
    h0 = sphere_hold_points(hand, {"b": 0.04})["b"]
    h1 = sphere_hold_points(hand, {"b": 0.04}, press=0.01)["b"]
    np.testing.assert_allclose(h0 - h1, [0.0, 0.0, 0.01])


def test_model_state_and_command_follow_the_module_equations():
    model = LayoutDS()
    hold = {"ball": np.array([0.01, 0.0, 0.005])}
    policy = CoupledPolicy(model, hold, HeadingFrame(yaw_offset=0.3), max_speed=10.0,
                           max_angular_speed=10.0)
    R_hand = exp_so3(np.array([0.3, -0.2, 0.5]))
    state = make_state(quat=matrix_to_quat(R_hand), fingers=[0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    command = policy.step(state, 0.01)
    s = model.calls[-1]
    R_f = rotation_about_z(np.arctan2(0.1, 0.5) + 0.3)
    R_g = R_f @ quat_to_matrix(model.grasp_quat_)
    p_g = state.objects["ball"].position - R_g @ hold["ball"]
    np.testing.assert_allclose(s[:3], R_f.T @ (state.ee_position - p_g), atol=1e-12)
    o = s[3:6]
    np.testing.assert_allclose(R_g @ exp_so3(o), R_hand, atol=1e-9)
    np.testing.assert_allclose(s[6:], state.fingers - 0.8, atol=1e-12)
    np.testing.assert_allclose(command.linear_velocity, R_f @ (-model.gains * s[:3]))
    np.testing.assert_allclose(command.angular_velocity, R_g @ left_jacobian(o) @ (-1.5 * o))
    np.testing.assert_allclose(command.finger_target, state.fingers - 1.5 * s[6:] * 0.01)
    assert command.grasp_type is None


def test_finger_reference_integrates_the_model_and_ignores_blocked_fingers():
    model = LayoutDS(orientation=False)
    policy = CoupledPolicy(model, {"ball": np.zeros(3)})
    first = policy.step(make_state(fingers=np.zeros(6), t=0.0), 0.01)
    second = policy.step(make_state(fingers=np.zeros(6), t=0.01), 0.01)  # fingers stuck
    np.testing.assert_allclose(first.finger_target, 1.5 * 0.8 * 0.01)
    expected = first.finger_target + 0.01 * 1.5 * (0.8 - first.finger_target)
    np.testing.assert_allclose(second.finger_target, expected)
    assert model.finger_slice == slice(3, 9) and len(model.calls[-1]) == 9
    restarted = policy.step(make_state(fingers=np.full(6, 0.5), t=0.0), 0.01)
    np.testing.assert_allclose(restarted.finger_target, 0.5 + 0.01 * 1.5 * 0.3)


def test_substeps_integrate_the_finger_reference_in_smaller_euler_steps():
    model = LayoutDS(posture=1.0)
    policy = CoupledPolicy(model, {"ball": np.zeros(3)}, substeps=4)
    command = policy.step(make_state(fingers=np.zeros(6)), 0.02)
    np.testing.assert_allclose(command.finger_target, 1.0 - (1.0 - 1.5 * 0.005) ** 4)
    assert len(model.calls) == 4
    with pytest.raises(ParameterError, match="substeps"):
        CoupledPolicy(model, {"ball": np.zeros(3)}, substeps=0)


def test_speeds_are_clipped_and_the_trace_records_every_step():
    model = LayoutDS()
    policy = CoupledPolicy(model, {"ball": np.zeros(3)}, max_speed=0.05,
                           max_angular_speed=0.1, record=True)
    for k in range(3):
        command = policy.step(make_state(t=0.01 * k), 0.01)
    assert np.linalg.norm(command.linear_velocity) == pytest.approx(0.05)
    assert np.linalg.norm(command.angular_velocity) <= 0.1 + 1e-12
    trace = policy.trace()
    assert trace.x.shape == (3, 3) and trace.fingers.shape == (3, 6)
    np.testing.assert_allclose(trace.time, [0.0, 0.01, 0.02])
    np.testing.assert_allclose(trace.x[-1], model.calls[-1][:3])
    np.testing.assert_allclose(trace.finger_state, trace.fingers - 0.8)


def test_grasp_postures_set_the_finger_zero_of_their_targets_only():
    model = LayoutDS(posture=0.8)
    policy = CoupledPolicy(model, {"ball": np.zeros(3), "ball2": np.zeros(3)},
                           grasp_postures={"ball": np.full(6, 0.55)}, record=True)
    fingers = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    first = policy.step(make_state(fingers=fingers), 0.01)
    np.testing.assert_allclose(model.calls[-1][6:], fingers - 0.55, atol=1e-12)
    np.testing.assert_allclose(first.finger_target, fingers - 1.5 * (fingers - 0.55) * 0.01)
    policy.step(make_state(fingers=fingers, target="ball2", t=0.01), 0.01)
    np.testing.assert_allclose(model.calls[-1][6:], first.finger_target - 0.8, atol=1e-12)
    trace = policy.trace()
    np.testing.assert_allclose(trace.posture[:, 0], [0.55, 0.8])
    np.testing.assert_allclose(trace.finger_state, trace.fingers - trace.posture)
    for bad in (np.full(5, 0.5), np.full(6, 1.2)):
        with pytest.raises(ParameterError, match="grasp_postures"):
            CoupledPolicy(model, {"ball": np.zeros(3)}, grasp_postures={"ball": bad})


@pytest.fixture(scope="module")
def reach_models():
    """A CDS and the single-GMM baseline fitted on the same synthetic reaches (posture
    0.8), small enough for a unit test."""
    from graspds.coupled import CDS, ImplicitCouplingDS
    from graspds.data.synthetic_reach_to_grasp import synthetic_reach_to_grasp

    demos = synthetic_reach_to_grasp(4, random_state=0, n_subjects=2, orientation=True,
                                     grasp_posture=0.8, grasp_quat=top_grasp_quat(0.0),
                                     duration=(1.5, 2.0))
    small = dict(n_init=1, max_iter=60)
    return (CDS(2, 2, 2, n_components_orientation=2, alpha=10.0, seds_options=small,
                random_state=0).fit(demos),
            ImplicitCouplingDS(2, seds_options=small, random_state=0).fit(demos))


@pytest.mark.parametrize("which", ["cds", "single_gmm"])
def test_fingers_of_both_models_come_to_rest_at_the_objects_posture(reach_models, which):
    model = reach_models[0 if which == "cds" else 1]
    hold = {"ball": np.zeros(3)}
    target = np.array([0.55, 0.6, 0.5, 0.6, 0.5, 0.55])
    for postures, expected in ((None, model.grasp_posture_), ({"ball": target}, target)):
        policy = CoupledPolicy(model, hold, grasp_postures=postures)
        state = make_state(fingers=np.zeros(6))
        p_g, _, R_g = policy.grasp_frame(state, model)
        fingers = np.zeros(6)
        for k in range(800):  # 8 s with the hand held at the grasp (x = 0, o = 0)
            state = make_state(ee=p_g, quat=matrix_to_quat(R_g), fingers=fingers, t=0.01 * k)
            fingers = policy.step(state, 0.01).finger_target
        np.testing.assert_allclose(fingers, expected, atol=0.02)
    assert not np.allclose(model.grasp_posture_, target, atol=0.1)


def test_finger_substeps_follow_the_models_euler_limit():
    model = LayoutDS()
    policy = CoupledPolicy(model, {"ball": np.zeros(3)}, substeps=4)
    assert policy.finger_substeps(model, 0.01) == 4  # no limit reported
    model.euler_dt_limit = lambda: 0.001  # a stiff slave: 0.5 ms per step at most
    assert policy.finger_substeps(model, 0.01) == 20
    model.euler_dt_limit = lambda: 1.0
    assert policy.finger_substeps(model, 0.01) == 4


def test_speed_floor_rescales_slow_hand_velocities_without_turning_them():
    policy = CoupledPolicy(LayoutDS(), {"ball": np.zeros(3)}, min_speed=0.1, min_speed_radius=0.05)
    slow = np.array([0.0, -0.003, -0.004])  # 5 mm/s
    np.testing.assert_allclose(policy.floored(slow, 0.2), slow * 20.0)  # far: the full floor
    np.testing.assert_allclose(policy.floored(slow, 0.025), slow * 10.0)  # floor fades to the grasp
    np.testing.assert_allclose(policy.floored(slow, 0.001), slow)  # the model's own approach
    fast = np.array([0.3, 0.0, 0.0])
    np.testing.assert_allclose(policy.floored(fast, 0.2), fast)
    np.testing.assert_allclose(policy.floored(np.zeros(3), 0.2), np.zeros(3))
    with pytest.raises(ParameterError, match="min_speed"):
        CoupledPolicy(LayoutDS(), {"ball": np.zeros(3)}, min_speed=1.0, max_speed=0.5)


def test_models_are_selected_by_target_or_grasp_type_and_set_the_grasp_type():
    a, b = LayoutDS(posture=0.5), LayoutDS(posture=0.9)
    hold = {"ball": np.zeros(3), "ball2": np.zeros(3)}
    policy = CoupledPolicy({"ball": a, "ball2": b}, hold,
                           grasp_types={"ball": "pinch", "ball2": "power"})
    assert policy.step(make_state(target="ball"), 0.01).grasp_type == "pinch"
    command = policy.step(make_state(target="ball2", t=0.01), 0.01)
    assert command.grasp_type == "power" and len(a.calls) == 1 and len(b.calls) == 1
    by_type = CoupledPolicy({"pinch": a, "power": b}, hold, select="grasp_type")
    by_type.step(make_state(grasp_type="power"), 0.01)
    assert len(b.calls) == 2
    custom = CoupledPolicy({"k": a}, hold, select=lambda state: "k")
    custom.step(make_state(), 0.01)
    assert len(a.calls) == 2


def test_bad_models_keys_and_targets_are_refused_by_name():
    with pytest.raises(ParameterError, match="layout"):
        CoupledPolicy(object(), {"ball": np.zeros(3)})
    with pytest.raises(ParameterError, match="select"):
        CoupledPolicy({"a": LayoutDS()}, {"ball": np.zeros(3)}, select="colour")
    with pytest.raises(ParameterError, match="no model for key 'ball'"):
        CoupledPolicy({"a": LayoutDS()}, {"ball": np.zeros(3)}).step(make_state(), 0.01)
    with pytest.raises(ParameterError, match="no hold point for target 'ball'"):
        CoupledPolicy(LayoutDS(), {"ball2": np.zeros(3)}).step(make_state(), 0.01)
    with pytest.raises(ParameterError, match="hold_points"):
        CoupledPolicy(LayoutDS(), {"ball": np.zeros(2)})
    bad = LayoutDS()
    bad.grasp_posture_ = np.zeros(5)
    bad.finger_slice = slice(6, 11)
    with pytest.raises(ParameterError, match="finger_slice"):
        CoupledPolicy(bad, {"ball": np.zeros(3)})
    with pytest.raises(ParameterError, match="record=True"):
        CoupledPolicy(LayoutDS(), {"ball": np.zeros(3)}).trace()


@pytest.mark.sim
def test_closed_loop_reaches_the_top_grasp_pose_of_the_ball():
    hand = HANDS["inspire"]
    centre, r = (0.5, 0.1, 0.04), 0.04
    scene = build_scene(objects=[Sphere("ball", position=centre, radius=r)])
    policy = CoupledPolicy(LayoutDS(posture=0.0, gains=(3.0, 3.0, 3.0)),
                           sphere_hold_points(hand, {"ball": r}, press=-0.03),
                           HeadingFrame(yaw_offset=hand.top_grasp_yaw), record=True)
    episode = run_episode(policy, scene, rate_hz=100.0, duration=3.0)
    p_ref, q_ref = sphere_top_grasp(hand, centre, r, yaw_offset=hand.top_grasp_yaw)
    assert np.linalg.norm(episode.ee_position[-1] - (p_ref + [0, 0, 0.03])) < 0.01
    assert np.linalg.norm(relative_rotation_vector(q_ref, episode.ee_quat[-1])) < 0.05
    assert np.linalg.norm(policy.trace().orientation[0]) > 1.0


def test_floor_speed_raises_only_slow_nonzero_velocities():
    from graspds.sim.coupled_policy import floor_speed

    v = np.array([[0.01, 0.0, 0.0], [0.0, 0.3, 0.0], [0.0, 0.0, 0.0], [0.0, 0.01, 0.0]])
    out = floor_speed(v, np.array([1.0, 1.0, 1.0, 0.025]), 0.08, 0.05)
    np.testing.assert_allclose(out[0], [0.08, 0.0, 0.0])  # raised to the floor
    np.testing.assert_allclose(out[1], v[1])  # already faster
    np.testing.assert_allclose(out[2], 0.0)  # a still model stays still
    np.testing.assert_allclose(out[3], [0.0, 0.04, 0.0])  # floor fades inside the radius
    np.testing.assert_allclose(floor_speed(v[0], 1.0, 0.08, 0.05), [0.08, 0.0, 0.0])
