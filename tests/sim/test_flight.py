"""Tests for graspds.sim.flight: the free-flight prediction against MuJoCo's own free
flight, the joint-speed bound of the hand and the catch-point choice."""

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.errors import ParameterError
from graspds.geometry import quat_exp, quat_to_matrix, relative_rotation_vector
from graspds.sim import Dumbbell, build_scene
from graspds.sim.flight import (BodyInertia, CatchZone, FlightState, fall_time, max_hand_speed,
                                plan_interception, predict_flight, travel_time)

START = (0.3, -0.6, 1.2)  # m: away from the arm, high above the table


@pytest.fixture(scope="module")
def dumbbell_scene():
    return build_scene(objects=[Dumbbell("bell", position=START, hold=True)], target="bell")


def mujoco_flight(scene, quat, v, omega, steps):
    """Release the dumbbell at START with ``quat``, origin velocity ``v`` and world
    angular velocity ``omega``; poses (steps, 7) after each physics step (``qpos``: after
    ``mj_step``, ``xpos`` still holds the pose before the step's integration)."""
    scene.reset()
    h = scene.handles["bell"]
    d = scene.data
    d.qpos[h.qpos_adr:h.qpos_adr + 3] = START
    d.qpos[h.qpos_adr + 3:h.qpos_adr + 7] = quat
    scene.release("bell")
    mujoco.mj_forward(scene.model, d)
    R = d.xmat[h.body].reshape(3, 3)
    d.qvel[h.dof_adr:h.dof_adr + 3] = v
    d.qvel[h.dof_adr + 3:h.dof_adr + 6] = R.T @ omega
    out = np.empty((steps, 7))
    for k in range(steps):
        mujoco.mj_step(scene.model, d)
        out[k] = d.qpos[h.qpos_adr:h.qpos_adr + 7]
    return out


@settings(max_examples=8, deadline=None)
@given(tilt=st.floats(-0.6, 0.6), yaw=st.floats(-np.pi, np.pi),
       v=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
       omega=st.lists(st.floats(-6.0, 6.0), min_size=3, max_size=3))
def test_prediction_matches_mujoco_free_flight(dumbbell_scene, tilt, yaw, v, omega):
    quat = quat_exp([tilt, 0.0, yaw])
    steps = 300  # 0.3 s: the object stays well clear of the table and the arm
    sim = mujoco_flight(dumbbell_scene, quat, np.array(v), np.array(omega), steps)
    h = dumbbell_scene.model.opt.timestep
    t = h * np.arange(1, steps + 1)
    body = dumbbell_scene.handles["bell"].body
    inertia = BodyInertia.of_body(dumbbell_scene.model, body)
    pred = predict_flight(FlightState(START, quat, v, omega), t, 9.81, inertia)
    # MuJoCo's semi-implicit Euler step lags the parabola by g h t / 2 (1.5 mm at 0.3 s).
    assert np.max(np.linalg.norm(pred.position - sim[:, :3], axis=1)) < 2e-3
    angle = np.linalg.norm(relative_rotation_vector(pred.quat, sim[:, 3:]), axis=1)
    assert np.max(angle) < np.deg2rad(2.0)


def test_torque_free_spin_conserves_energy_and_momentum():
    inertia = BodyInertia(np.array([1e-4, 4e-4, 4.5e-4]))
    state = FlightState((0, 0, 0), (1, 0, 0, 0), (0, 0, 0), (3.0, 0.4, -1.0))
    f = predict_flight(state, np.linspace(0, 2.0, 50), 9.81, inertia)
    R = quat_to_matrix(f.quat)
    w_body = np.einsum("nji,nj->ni", R, f.angular_velocity)
    L = np.einsum("nij,nj->ni", R, inertia.principal * w_body)
    energy = 0.5 * np.sum(inertia.principal * w_body ** 2, axis=1)
    assert np.allclose(L, L[0], atol=1e-6 * np.linalg.norm(L[0]))
    assert np.allclose(energy, energy[0], rtol=1e-5)
    assert not np.allclose(f.angular_velocity, f.angular_velocity[0])  # the spin wobbles


def test_vertical_drop_is_the_fall_time():
    f = predict_flight(FlightState((0, 0, 1.0), (1, 0, 0, 0), (0, 0, 0), (0, 0, 0)),
                       [fall_time(0.4, 9.81)])
    assert f.position[0, 2] == pytest.approx(0.6)


def test_max_hand_speed_is_the_joint_limit_bound():
    J = np.array([[1.0, 0.0], [0.0, 2.0], [0.0, 0.0]])
    assert max_hand_speed(J, [1, 0, 0], np.array([2.0, 1.0])) == pytest.approx(2.0)
    assert max_hand_speed(J, [0, 1, 0], np.array([2.0, 1.0])) == pytest.approx(2.0)
    assert max_hand_speed(J, [0, 3, 0], np.array([2.0, 0.5])) == pytest.approx(1.0)


def test_travel_time_ramps_then_cruises():
    assert travel_time(1.0, 2.0) == pytest.approx(0.5)
    assert travel_time(1.0, 2.0, 4.0) == pytest.approx(0.5 + 0.25)  # ramp 0.5 m in 0.5 s
    assert travel_time(0.02, 2.0, 4.0) == pytest.approx(0.1)  # never reaches 2 m/s
    assert travel_time(0.0, 2.0, 4.0) == 0.0


def test_acceleration_limit_makes_a_catch_later():
    free = plan_interception(drop(0.8), ZONE, (0.5, 0.0, 0.3), J_ARM, LIMIT, gravity=9.81)
    slow = plan_interception(drop(0.8), ZONE, (0.5, 0.0, 0.3), J_ARM, LIMIT, gravity=9.81,
                             joint_acceleration_limit=np.full(3, 3.0))
    assert slow.time > free.time and slow.time_needed > free.time_needed - 1e-12


ZONE = CatchZone((0.3, -0.3, 0.1), (0.7, 0.3, 0.5))
J_ARM = np.array([[0.5, 0.0, 0.1], [0.0, 0.5, 0.0], [0.1, 0.0, 0.5]])
LIMIT = np.full(3, 2.0)


def drop(height, xy=(0.5, 0.0)):
    return FlightState((xy[0], xy[1], height), (1, 0, 0, 0), (0, 0, 0), (0, 0, 0))


@settings(max_examples=20, deadline=None)
@given(h1=st.floats(0.55, 1.5), h2=st.floats(0.55, 1.5))
def test_catch_time_is_monotone_in_height(h1, h2):
    lo, hi = sorted((h1, h2))
    a = plan_interception(drop(lo), ZONE, (0.5, 0.0, 0.3), J_ARM, LIMIT, gravity=9.81)
    b = plan_interception(drop(hi), ZONE, (0.5, 0.0, 0.3), J_ARM, LIMIT, gravity=9.81)
    assert a.reachable and b.reachable
    assert a.time <= b.time + 1e-12
    assert ZONE.contains(a.state.position)


def test_a_later_hand_catches_lower_or_not_at_all():
    hand = (0.5, 0.0, 0.3)
    near = plan_interception(drop(0.8), ZONE, hand, J_ARM, LIMIT, gravity=9.81)
    far = plan_interception(drop(0.8), ZONE, hand, J_ARM, LIMIT, gravity=9.81, lead_time=0.15)
    never = plan_interception(drop(0.8), ZONE, hand, J_ARM, np.full(3, 0.01), gravity=9.81)
    assert near.reachable and far.reachable
    assert far.state.position[2] < near.state.position[2]
    assert far.time_needed >= 0.15 and far.time_needed <= far.time
    assert not never.reachable and never.time_needed > never.time


def test_speed_cap_moves_the_catch_to_a_toss_apex():
    toss = FlightState((0.5, 0.0, 0.2), (1, 0, 0, 0), (0, 0, 2.0), (0, 0, 0))
    hand = (0.5, 0.0, 0.3)
    fast = plan_interception(toss, ZONE, hand, J_ARM, LIMIT, gravity=9.81)
    slow = plan_interception(toss, ZONE, hand, J_ARM, LIMIT, gravity=9.81, max_object_speed=0.5)
    assert slow.time > fast.time
    assert np.linalg.norm(slow.state.linear_velocity) <= 0.5
    assert slow.time == pytest.approx(2.0 / 9.81, abs=0.06)  # around the apex


def test_path_outside_the_zone():
    out = plan_interception(drop(0.8, xy=(2.0, 0.0)), ZONE, (0.5, 0, 0.3), J_ARM, LIMIT)
    assert out.state is None and not out.reachable and np.isnan(out.time)


def test_bad_input_is_named():
    with pytest.raises(ParameterError, match="quat"):
        FlightState((0, 0, 0), (2, 0, 0, 0), (0, 0, 0), (0, 0, 0))
    with pytest.raises(ParameterError, match="lower"):
        CatchZone((0, 0, 1), (1, 1, 0))
    with pytest.raises(ParameterError, match="jacobian"):
        plan_interception(drop(1.0), ZONE, (0, 0, 0), np.eye(2), LIMIT)
    with pytest.raises(ParameterError, match="times"):
        predict_flight(drop(1.0), [0.2, 0.1])
