import importlib.util
import os
from types import SimpleNamespace

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported
pytest.importorskip("mujoco")
if importlib.util.find_spec("robosuite") is None:
    pytest.skip("robosuite model files not installed", allow_module_level=True)

import graspds.bench.cds.falling as falling  # noqa: E402
import graspds.bench.cds.trials as trials  # noqa: E402
from graspds.bench.cds.falling import (B_MIN_AZIMUTH, CatchPlanner,  # noqa: E402
                                           azimuth, fall_time, falling_pair, plan_catch,
                                           time_to_curl)
from graspds.bench.cds.trials import SlowFall  # noqa: E402
from graspds.errors import ParameterError  # noqa: E402
from graspds.sim.coupled_policy import HeadingFrame  # noqa: E402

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


def test_fall_time_is_the_free_fall_from_rest():
    assert fall_time(0.3, 0.15) == pytest.approx(2.0)
    np.testing.assert_allclose(fall_time(np.array([0.0, -0.1, 4.905]), 9.81), [0.0, 0.0, 1.0])


def test_time_to_curl_follows_the_hand_ds_to_the_inferred_curl():
    x0 = np.array([[0.2, 0.0, 0.0], [0.0, 0.03, 0.0], [0.0, 0.0, -1.0]])
    t = time_to_curl(StubCDS(), x0, 0.3, dt=0.001, horizon=2.0, min_speed=0.0, max_speed=10.0)
    assert t[0] == pytest.approx(np.log(0.2 / 0.0625), abs=0.01)
    assert t[1] == 0.0  # already closer than 6.25 cm
    assert np.isinf(t[2])  # from 1 m it takes ln(16) = 2.8 s > the 2 s horizon


def test_time_to_curl_speed_floor_and_clip_change_the_time():
    x0 = np.array([[0.3, 0.0, 0.0]])
    free = time_to_curl(StubCDS(), x0, dt=0.001, min_speed=0.0, max_speed=10.0)[0]
    floored = time_to_curl(StubCDS(), x0, dt=0.001, min_speed=0.5, max_speed=10.0)[0]
    clipped = time_to_curl(StubCDS(), x0, dt=0.001, min_speed=0.0, max_speed=0.05)[0]
    assert floored < free < clipped
    assert clipped == pytest.approx((0.3 - 0.0625) / 0.05, abs=0.02)  # always clipped
    assert np.isinf(time_to_curl(StubCDS(), x0, dt=0.01, horizon=0.5, min_speed=0.0)[0])


def test_plan_catch_takes_the_highest_point_the_hand_reaches_in_time():
    frame = HeadingFrame()
    ball, ee = np.array([0.5, 0.0, 0.5]), np.array([0.5, 0.0, 0.0])
    heights = tuple(np.round(np.arange(0.45, 0.05, -0.01), 2))
    point, t_ball = plan_catch(StubCDS(), np.zeros(3), ee, ball, gravity=0.15,
                               heights=heights, frame=frame)
    np.testing.assert_allclose(point[:2], ball[:2])
    z = point[2]
    # the hand starts z below the grasp point, so its fingers reach 0.3 after ln(z/0.0625) s
    assert t_ball == pytest.approx(fall_time(0.5 - z, 0.15))
    assert curl_time_exact(z) <= t_ball + 0.05
    higher = z + 0.01
    assert curl_time_exact(higher) > fall_time(0.5 - higher, 0.15) - 0.05
    assert 0.06 < z < 0.45
    with pytest.raises(ParameterError, match="no catch height below"):
        plan_catch(StubCDS(), np.zeros(3), ee, np.array([0.5, 0.0, 0.04]), heights=heights,
                   frame=frame)


def state_of(target, ee, positions, time=1.0):
    return SimpleNamespace(target=target, time=time, ee_position=np.asarray(ee, float),
                           objects={k: SimpleNamespace(position=np.asarray(v, float))
                                    for k, v in positions.items()})


def test_catch_planner_plans_once_at_the_release_and_frames_the_catch_point():
    base = HeadingFrame()
    models = {"a": StubCDS(), "b": StubCDS()}
    plan = CatchPlanner(models, "b", np.zeros(3), dt_react=float("nan"), gravity=0.15,
                        base=base)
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
    later = state_of("b", [0.45, 0.1, 0.2], {"a": [0.5, -0.2, 0.03], "b": [0.5, 0.2, 0.3]})
    plan.select(later)
    c, R = plan(later, "b")
    np.testing.assert_allclose(c, point)  # fixed at the catch point, not the ball
    np.testing.assert_allclose(R, base.rotation(point, "b"))


def test_catch_planner_speeds_up_alpha_for_a_short_intercept():
    models = {"b": StubCDS(alpha=10.0)}
    plan = CatchPlanner(models, "b", np.zeros(3), dt_react=5.0, gravity=0.15,
                        base=HeadingFrame())
    plan.select(state_of("b", [0.5, 0.2, 0.2], {"b": [0.5, 0.2, 0.45]}))
    assert plan.alpha == pytest.approx(10.0 * falling.MAX_ALPHA_FACTOR)
    assert plan.models["b"].alpha == plan.alpha and models["b"] is plan.models["b"]


class FakeScene:
    def __init__(self):
        self.handles = {"ball2": SimpleNamespace(body=3)}
        self.data = SimpleNamespace(xfrc_applied=np.zeros((5, 6)))
        self.model = SimpleNamespace(body_subtreemass=np.full(5, 0.1))


class FakeContext:
    def __init__(self):
        self.scene, self.watches = FakeScene(), []

    def watch(self, check):
        self.watches.append(check)


def test_slow_fall_until_touch_restores_the_full_weight_at_the_first_touch(monkeypatch):
    ctx = FakeContext()
    touching = []
    monkeypatch.setattr(trials, "fingers_touching", lambda scene, name: tuple(touching))
    assert "until it touches" in SlowFall(1.0, "ball2", 0.9, until_touch=True).apply(ctx)
    force = ctx.scene.data.xfrc_applied
    assert force[3, 2] == pytest.approx(0.9 * 0.1 * 9.81) and len(ctx.watches) == 1
    check = ctx.watches[0]
    assert check(ctx) is None and force[3, 2] > 0.0  # not touched yet: still slowed
    touching.append("palm")
    assert "full weight" in check(ctx) and force[3, 2] == 0.0
    SlowFall(1.0, "ball2", 0.9).apply(ctx)
    assert len(ctx.watches) == 1  # without until_touch nothing is watched


def test_falling_pairs_put_b_left_of_a_and_off_the_x_axis():
    rng = np.random.default_rng(0)
    for _ in range(50):
        a, b = falling_pair(rng)
        assert azimuth(b) >= azimuth(a) and azimuth(b) >= B_MIN_AZIMUTH
