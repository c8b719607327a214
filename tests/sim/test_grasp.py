import numpy as np
import pytest

from graspds.geometry import quat_to_matrix
from graspds.errors import ParameterError
from graspds.sim import HANDS, Sphere, Stand, build_scene
from graspds.sim.episode import run_episode
from graspds.sim.grasp import enclosure_margin, hand_hull_points, is_enclosed
from graspds.sim.objects import Cylinder
from graspds.sim.grasp_planner import (TopGraspPlanner, sphere_contact_curl,
                                       sphere_grasp_posture)
from graspds.sim.grasp_pose import sphere_hold_point, sphere_top_grasp, top_grasp_quat
from graspds.sim.grasp_trials import (HAND_GAP, RADIUS_RANGE, TRIAL_KINDS, BallTrial,
                                      ball_scene, run_trial, sample_trials)
from graspds.sim.lift import LIFT_HEIGHT
from graspds.sim.policies import HoldPolicy
from graspds.geometry import quat_to_matrix
from graspds.sim.scripted_grasp import ReachGraspPolicy


def test_top_grasp_puts_the_palm_on_top_of_the_ball():
    hand = HANDS["inspire"]
    centre, r = np.array([0.5, 0.2, 0.04]), 0.04
    p, quat = sphere_top_grasp(hand, centre, r)
    R = quat_to_matrix(quat)
    np.testing.assert_allclose(R[:, 2], [0, 0, -1], atol=1e-12)  # palm faces down
    np.testing.assert_allclose(p + R @ sphere_hold_point(hand, r), centre, atol=1e-12)
    heading = np.arctan2(R[1, 0], R[0, 0])
    np.testing.assert_allclose(heading, np.arctan2(0.2, 0.5) + hand.top_grasp_yaw, atol=1e-12)
    # the palm surface (palm_point) is r above the centre: the palm just touches the top
    palm = p + R @ np.asarray(hand.palm_point)
    np.testing.assert_allclose(palm[2] - centre[2], r, atol=1e-12)
    np.testing.assert_allclose(top_grasp_quat(0.0), [0, 1, 0, 0], atol=1e-12)


def test_sampled_trials_are_reproducible_and_inside_their_ranges():
    for kind in TRIAL_KINDS:
        a, b = sample_trials(6, kind, random_state=3), sample_trials(6, kind, random_state=3)
        assert a == b
        for setup in a:
            ball = setup.balls[0]
            assert RADIUS_RANGE[0] <= ball.radius <= RADIUS_RANGE[1]
            if kind == "drop":
                assert ball.held and ball.centre[2] >= 0.15 and len(setup.perturbations) == 1
            else:
                assert ball.centre[2] == ball.radius  # resting on the table
            if kind == "swap":
                other = setup.balls[1]
                gap = np.linalg.norm(np.subtract(ball.centre, other.centre)) - ball.radius \
                    - other.radius
                assert gap >= HAND_GAP
    with pytest.raises(ParameterError, match="kind"):
        sample_trials(1, "juggle")


@pytest.mark.sim
def test_open_hand_away_from_the_ball_does_not_enclose_it_and_the_lift_rises_10_cm():
    scene = ball_scene([BallTrial((0.5, -0.2, 0.04), 0.04)])
    assert enclosure_margin(scene, "ball") < -0.1 and not is_enclosed(scene, "ball")
    ep = run_episode(HoldPolicy(), scene, duration=0.2, lift_test=True)
    assert abs(ep.grasp.hand_rise - LIFT_HEIGHT) < 0.003
    assert abs(ep.grasp.object_rise) < 1e-3 and not ep.grasp.success


@pytest.mark.sim
def test_enclosure_is_judged_at_the_grasp_point_when_an_object_has_one():
    from scipy.spatial import ConvexHull

    tool = Cylinder("tool", position=(0.5, 0.0, 0.06), radius=0.008, half_height=0.06,
                    grasp_point=(0.0, 0.0, 0.04))
    scene = build_scene("panda", "inspire", objects=[tool])
    hull = ConvexHull(hand_hull_points(scene))

    def margin(point):
        return -np.max(hull.equations[:, :3] @ point + hull.equations[:, 3])

    top = np.array([0.5, 0.0, 0.10])
    assert enclosure_margin(scene, "tool") == pytest.approx(margin(top), abs=1e-9)
    assert abs(margin(top) - margin(np.array([0.5, 0.0, 0.06]))) > 1e-3
    with pytest.raises(ParameterError, match="grasp_point"):
        build_scene("panda", "inspire", objects=[Cylinder("bad", position=(0.5, 0, 0.06),
                                                          grasp_point=(0.0, 0.0))])


@pytest.mark.sim
def test_scripted_top_grasp_of_a_ball_on_the_table_from_home():
    result, ep, _ = run_trial(BallTrial((0.55, 0.1, 0.04), 0.04))
    g = result.outcome
    assert g.success, g
    assert g.enclosure_margin > 0.005 and len(g.fingers) >= 3 and "thumb" in g.fingers
    assert abs(g.object_rise - g.hand_rise) < 0.005
    assert result.final_phase == "hold"
    assert any(e.kind == "begin" and e.object == "ball" and e.part == "palm"
               for e in ep.contact_events)


@pytest.mark.sim
def test_a_randomized_batch_of_five_trials_all_succeed():
    for setup in sample_trials(5, "plain", random_state=11):
        result = run_trial(setup)[0]
        assert result.success, (setup, result.outcome)


@pytest.mark.sim
@pytest.mark.parametrize("kind", ["push", "swap", "drop"])
def test_perturbed_trials_succeed(kind):
    setup = sample_trials(1, kind, random_state=5)[0]
    result, ep, _ = run_trial(setup)
    assert ep.events and result.success, (setup, result.outcome)
    assert result.outcome.object == ("ball2" if kind == "swap" else "ball")


@pytest.mark.sim
def test_ball_on_a_stand_is_grasped_from_above():
    radius = 0.035
    stand = Stand("stand", position=(0.55, 0.0, 0.0), height=0.15, cup_radius=0.6 * radius)
    scene = build_scene(objects=[Sphere("ball", position=stand.ball_position(radius),
                                        radius=radius), stand])
    ep = run_episode(ReachGraspPolicy.for_scene(scene), scene, duration=5.0, lift_test=True)
    assert ep.grasp.success, ep.grasp


@pytest.mark.sim
def test_planner_turns_the_wrist_away_from_the_other_ball():
    """Measured case: with the default heading the wrist lands on the first ball."""
    first = BallTrial((0.529, 0.013, 0.0447), 0.0447)
    target = BallTrial((0.609, -0.188, 0.0378), 0.0378)
    scene = ball_scene([first, target])
    planner = TopGraspPlanner(scene)
    default = scene.hand.top_grasp_yaw
    assert not planner.is_clear("ball2", target.centre, target.radius, default)
    poses = {n: scene.object_pose(n) for n in scene.free_objects}
    offset = planner.yaw_offset("ball2", target.centre, target.radius, poses)
    assert offset != default
    assert planner.is_clear("ball2", target.centre, target.radius, offset)
    alone = TopGraspPlanner(ball_scene([target]))
    assert alone.yaw_offset("ball", target.centre, target.radius, {}) == default


@pytest.mark.sim
def test_the_fingers_touch_a_larger_sphere_at_a_smaller_curl():
    radii = np.linspace(RADIUS_RANGE[0], RADIUS_RANGE[1], 4)
    curls = [sphere_contact_curl("inspire", r) for r in radii]
    assert np.all(np.diff(curls) < 0) and 0.2 < curls[-1] < curls[0] < 0.5
    assert sphere_contact_curl("inspire", 0.045, "pinch") < curls[-1]  # the thumb swings in
    posture = sphere_grasp_posture(HANDS["inspire"], radii[0], 0.25)
    np.testing.assert_allclose(posture, np.full(6, curls[0] + 0.25))
    np.testing.assert_allclose(sphere_grasp_posture("inspire", radii[0], 0.9), np.ones(6))
    for bad in (dict(radius=-0.01, squeeze=0.2), dict(radius=0.04, squeeze=-0.1)):
        with pytest.raises(ParameterError, match="radius|squeeze"):
            sphere_grasp_posture("inspire", **bad)
    with pytest.raises(ParameterError, match="grasp type"):
        sphere_contact_curl("inspire", 0.04, "hook")


def test_reach_grasp_policy_validates_its_inputs():
    with pytest.raises(ParameterError, match="gain"):
        ReachGraspPolicy(gain=0.0)
    with pytest.raises(ParameterError, match="hand"):
        ReachGraspPolicy(hand="claw")
    with pytest.raises(ParameterError, match="radius"):
        ReachGraspPolicy(radius={"ball": 0.04}).target_radius("cube")


@pytest.mark.sim
@pytest.mark.parametrize("hand,radius", [("panda_gripper", 0.03), ("jaco3", 0.04)])
def test_other_hands_grasp_a_ball_from_above(hand, radius):
    """The parallel-jaw gripper opens 7.8 cm (balls up to r = 3.9 cm); the Jaco's three
    long fingers hold balls from r = 3.3 cm (smaller ones slip between the fingertips)."""
    result, _, scene = run_trial(BallTrial((0.5, -0.1, radius), radius), hand=hand)
    assert result.success, result.outcome
    assert len(result.outcome.fingers) == len(scene.hand.fingers) - 1  # every finger
