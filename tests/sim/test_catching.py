"""Tests for graspds.sim.catching: the fall prediction, the CDS finger-curl time, the
catch point and the planner that frames it."""

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from graspds.errors import ParameterError
from graspds.sim.catching import (CatchPlanner, CatchRule, fall_time, intercept_alpha,
                                  plan_catch, time_to_curl)
from graspds.sim.coupled_policy import HeadingFrame

#: The rule of the cds bench's falling-object experiment (bench/cds/falling.py) with its
#: gravity, heights and speed floor; tests replace what they vary.
RULE = CatchRule(gravity=0.10, heights=(0.5, 0.3, 0.12), curl=0.3, dt=0.02, horizon=6.0,
                 min_speed=0.08, min_speed_radius=0.05, adapt_share=0.25,
                 max_alpha_factor=2.0)

CLOSE = 0.1  # m: the stub's fingers close linearly inside this distance


class StubCDS:
    """Hand DS xdot = -x; fingers at 0.8 - 0.8 min(1, |x| / CLOSE) mean curl, so they
    reach 0.3 curl at |x| = 0.0625 m, i.e. after ln(|x0| / 0.0625) s."""

    def __init__(self, alpha=10.0):
        self.alpha = alpha
        self.grasp_posture_ = np.full(6, 0.8)
        self.grasp_quat_ = np.array([1.0, 0.0, 0.0, 0.0])
        self.hand_ds_ = SimpleNamespace(velocity=lambda x: -np.asarray(x, float))

    def inferred_fingers(self, x):
        d = np.linalg.norm(np.atleast_2d(x), axis=1)
        return -0.8 * np.minimum(1.0, d / CLOSE)[:, None] * np.ones(6)

    def set_params(self, alpha):
        self.alpha = alpha
        return self


def curl_time_exact(distance):
    return np.log(np.maximum(distance, 0.0625) / 0.0625)


def curl_time(x0, *, dt, min_speed, max_speed=RULE.max_speed, horizon=RULE.horizon):
    return time_to_curl(StubCDS(), x0, RULE.curl, dt=dt, horizon=horizon, min_speed=min_speed,
                        min_speed_radius=RULE.min_speed_radius, max_speed=max_speed)


def test_fall_time_is_the_free_fall_from_rest():
    assert fall_time(0.3, 0.15) == pytest.approx(2.0)
    np.testing.assert_allclose(fall_time(np.array([0.0, -0.1, 4.905]), 9.81), [0.0, 0.0, 1.0])


def test_time_to_curl_follows_the_hand_ds_to_the_inferred_curl():
    x0 = np.array([[0.2, 0.0, 0.0], [0.0, 0.03, 0.0], [0.0, 0.0, -1.0]])
    t = time_to_curl(StubCDS(), x0, 0.3, dt=0.001, horizon=2.0, min_speed=0.0,
                     min_speed_radius=RULE.min_speed_radius, max_speed=10.0)
    assert t[0] == pytest.approx(np.log(0.2 / 0.0625), abs=0.01)
    assert t[1] == 0.0  # already closer than 6.25 cm
    assert np.isinf(t[2])  # from 1 m it takes ln(16) = 2.8 s > the 2 s horizon


def test_time_to_curl_speed_floor_and_clip_change_the_time():
    x0 = np.array([[0.3, 0.0, 0.0]])
    free = curl_time(x0, dt=0.001, min_speed=0.0, max_speed=10.0)[0]
    floored = curl_time(x0, dt=0.001, min_speed=0.5, max_speed=10.0)[0]
    clipped = curl_time(x0, dt=0.001, min_speed=0.0, max_speed=0.05)[0]
    assert floored < free < clipped
    assert clipped == pytest.approx((0.3 - 0.0625) / 0.05, abs=0.02)  # always clipped
    assert np.isinf(curl_time(x0, dt=0.01, horizon=0.5, min_speed=0.0)[0])


def test_plan_catch_takes_the_highest_point_the_hand_reaches_in_time():
    frame = HeadingFrame()
    ball, ee = np.array([0.5, 0.0, 0.5]), np.array([0.5, 0.0, 0.0])
    heights = tuple(np.round(np.arange(0.45, 0.05, -0.01), 2))
    rule = replace(RULE, gravity=0.15, heights=heights)
    point, t_ball, reachable = plan_catch(StubCDS(), np.zeros(3), ee, ball, rule, frame)
    assert reachable
    np.testing.assert_allclose(point[:2], ball[:2])
    z = point[2]
    # the hand starts z below the grasp point, so its fingers reach 0.3 after ln(z/0.0625) s
    assert t_ball == pytest.approx(fall_time(0.5 - z, 0.15))
    assert curl_time_exact(z) <= t_ball + 0.05
    higher = z + 0.01
    assert curl_time_exact(higher) > fall_time(0.5 - higher, 0.15) - 0.05
    assert 0.06 < z < 0.45
    # at real gravity, from 0.6 m below, the fall is over before the fingers get there
    low, t_low, reachable = plan_catch(StubCDS(), np.zeros(3), np.array([0.5, 0.0, -0.6]),
                                       ball, replace(rule, gravity=9.81), frame)
    assert not reachable and low[2] == heights[-1]
    assert t_low == pytest.approx(fall_time(0.5 - heights[-1], 9.81))
    with pytest.raises(ParameterError, match="no catch height below"):
        plan_catch(StubCDS(), np.zeros(3), ee, np.array([0.5, 0.0, 0.04]),
                   replace(RULE, heights=heights), frame)


def state_of(target, ee, positions, time=1.0):
    return SimpleNamespace(target=target, time=time, ee_position=np.asarray(ee, float),
                           objects={k: SimpleNamespace(position=np.asarray(v, float))
                                    for k, v in positions.items()})


def test_catch_planner_plans_once_at_the_release_and_frames_the_catch_point():
    base = HeadingFrame()
    models = {"a": StubCDS(), "b": StubCDS()}
    plan = CatchPlanner(models, "b", np.zeros(3), replace(RULE, gravity=0.15), base,
                        dt_react=float("nan"))
    before = state_of("a", [0.4, 0.0, 0.3], {"a": [0.5, -0.2, 0.03], "b": [0.5, 0.2, 0.45]})
    assert plan.select(before) == "a" and plan.catch_point is None
    c, R = plan(before, "a")
    np.testing.assert_allclose(c, [0.5, -0.2, 0.03])
    np.testing.assert_allclose(R, base.rotation(c, "a"))
    at_release = state_of("b", [0.4, 0.0, 0.3], {"a": [0.5, -0.2, 0.03], "b": [0.5, 0.2, 0.45]})
    assert plan.select(at_release) == "b"
    point = plan.catch_point.copy()
    np.testing.assert_allclose(point[:2], [0.5, 0.2])
    assert point[2] < 0.45 and plan.time_to_intercept == pytest.approx(
        fall_time(0.45 - point[2], 0.15))
    assert plan.models["b"] is models["b"] and plan.alpha == 10.0  # no dt_react: alpha kept
    assert plan.reachable
    later = state_of("b", [0.45, 0.1, 0.2], {"a": [0.5, -0.2, 0.03], "b": [0.5, 0.2, 0.3]})
    plan.select(later)
    c, R = plan(later, "b")
    np.testing.assert_allclose(c, point)  # fixed at the catch point, not the ball
    np.testing.assert_allclose(R, base.rotation(point, "b"))


def test_catch_planner_speeds_up_alpha_for_a_short_intercept():
    models = {"b": StubCDS(alpha=10.0)}
    plan = CatchPlanner(models, "b", np.zeros(3), replace(RULE, gravity=0.15), HeadingFrame(),
                        dt_react=5.0)
    plan.select(state_of("b", [0.5, 0.2, 0.2], {"b": [0.5, 0.2, 0.45]}))
    assert plan.alpha == pytest.approx(10.0 * RULE.max_alpha_factor)
    assert plan.models["b"].alpha == plan.alpha and models["b"] is plan.models["b"]


def test_intercept_alpha_speeds_up_only_when_the_reaction_is_too_slow():
    share, most = RULE.adapt_share, RULE.max_alpha_factor
    assert intercept_alpha(10.0, 0.05, 2.0, share=share, max_factor=most) == 10.0
    assert intercept_alpha(10.0, 0.6, 2.0, share=share, max_factor=most) == pytest.approx(
        10.0 * 0.6 / (share * 2.0))
    assert intercept_alpha(10.0, 100.0, 2.0, share=share, max_factor=most) == 10.0 * most
    assert intercept_alpha(10.0, float("nan"), 2.0, share=share, max_factor=most) == 10.0
