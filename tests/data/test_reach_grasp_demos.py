"""Tests for graspds.data.reach_grasp_demos: ReachGraspDemoSet (validation, sub-system
demo sets) and reopening_stats."""

import pickle

import numpy as np
import pytest

from graspds.data import (
    FINGERS,
    ORIENTATION,
    Demo,
    DemoError,
    DemoSet,
    ReachGraspDemoSet,
    finite_difference,
    reopening_stats,
)

POSTURE = np.array([0.9, 0.8])


def demo(scale=1.0, posture=POSTURE, orientation=True, n=101, end_gap=0.0, o_end=0.0):
    t = np.linspace(0.0, 2.0, n)
    s = (1.0 - t / 2.0) ** 3
    x = scale * np.c_[0.3 * s, 0.1 * s, 0.2 * s]
    fingers = posture + end_gap - 0.6 * s[:, None]
    channels = {FINGERS: fingers}
    if orientation:
        channels[ORIENTATION] = np.c_[0.4 * s + o_end, 0.0 * s, -0.2 * s]
    return Demo.from_positions(t, x, channels)


def demoset(*demos):
    return DemoSet(tuple(demos), np.zeros(demos[0].dim))


def test_valid_set_and_defaults():
    rg = ReachGraspDemoSet(demoset(demo(), demo(1.2)))
    assert (rg.n_fingers, rg.hand_dim, rg.has_orientation, rg.joint_dim) == (2, 3, True, 8)
    np.testing.assert_allclose(rg.grasp_posture, POSTURE)
    np.testing.assert_array_equal(rg.grasp_quat, [1.0, 0.0, 0.0, 0.0])
    assert rg.perturbation_times == (None, None)
    assert len(rg) == 2 and isinstance(rg[1], Demo) and len(list(rg)) == 2
    assert not rg.grasp_posture.flags.writeable and not rg.grasp_quat.flags.writeable
    assert "n_fingers=2" in repr(rg)


@pytest.mark.parametrize(
    "kwargs, demos, match",
    [
        ({}, "not a set", "not a DemoSet"),
        ({}, "offset", "not the origin"),
        ({}, "no fingers", "no 'fingers' channel"),
        ({}, "wide orientation", "has 4 columns, expected 3"),
        ({"finger_tol": -1.0}, None, "finger_tol must be a number >= 0"),
        ({"orientation_tol": "x"}, None, "orientation_tol must be a number >= 0"),
        ({"grasp_posture": [0.9, 0.8, 0.7]}, None, "grasp_posture has shape"),
        ({"grasp_posture": [0.9, np.nan]}, None, "not finite"),
        ({"grasp_quat": [1.0, 0.0, 0.0]}, None, "finite .4,. quaternion"),
        ({"grasp_quat": [1.0, 1.0, 0.0, 0.0]}, None, "not 1; normalise"),
        ({"perturbation_times": (None,)}, None, "1 entries for 2 demos"),
        ({"perturbation_times": (None, np.inf)}, None,
         r"demo 1 \(0-based index\) has perturbation"),
        ({"perturbation_times": (None, "1.0")}, None, "give a finite time"),
        ({"perturbation_times": (5.0, None)}, None, r"demo 0 .* outside its time span"),
        ({"grasp_posture": [0.5, 0.8]}, None, r"demo 0 \(0-based index\) ends with fingers"),
    ],
)
def test_validation_errors(kwargs, demos, match):
    sets = {
        None: demoset(demo(), demo()),
        "not a set": (demo(), demo()),
        "offset": DemoSet((demo(), demo()), attractor=[0.0, 0.0, 0.01]),
        "no fingers": demoset(Demo.from_positions(demo().t, demo().x)),
        "wide orientation": demoset(Demo.from_positions(
            demo().t, demo().x, {FINGERS: demo().channels[FINGERS],
                                 ORIENTATION: np.zeros((101, 4))})),
    }
    with pytest.raises(DemoError, match=match):
        ReachGraspDemoSet(sets[demos], **kwargs)


def test_end_checks_name_the_demo_and_respect_the_tolerances():
    with pytest.raises(DemoError, match=r"demo 1 \(0-based index\) ends with fingers"):
        ReachGraspDemoSet(demoset(demo(), demo(end_gap=0.2)), grasp_posture=POSTURE)
    ReachGraspDemoSet(demoset(demo(), demo(end_gap=0.2)), grasp_posture=POSTURE, finger_tol=0.25)
    with pytest.raises(DemoError, match=r"demo 1 \(0-based index\) ends with orientation"):
        ReachGraspDemoSet(demoset(demo(), demo(o_end=0.3)))
    ReachGraspDemoSet(demoset(demo(), demo(o_end=0.3)), orientation_tol=0.3)


def test_finger_demos_are_relative_to_the_posture():
    rg = ReachGraspDemoSet(demoset(demo(), demo(1.5)), grasp_posture=POSTURE)
    fingers = rg.finger_demos()
    assert fingers.dim == 2 and fingers.channel_names == ()
    np.testing.assert_array_equal(fingers.attractor, [0.0, 0.0])
    for d, f in zip(rg, fingers):
        np.testing.assert_allclose(f.x, d.channels[FINGERS] - POSTURE)
        np.testing.assert_allclose(f.xdot, finite_difference(d.t, f.x))
        np.testing.assert_allclose(f.end, 0.0, atol=1e-12)


def test_hand_orientation_and_joint_demos_layout():
    rg = ReachGraspDemoSet(demoset(demo(), demo(0.8)))
    hand = rg.hand_demos()
    assert hand.dim == 3 and hand.channel_names == ()
    np.testing.assert_array_equal(hand[1].xdot, rg[1].xdot)
    orient = rg.orientation_demos()
    np.testing.assert_array_equal(orient[0].x, rg[0].channels[ORIENTATION])
    joint = rg.joint_demos()
    assert joint.dim == rg.joint_dim == 3 + 3 + 2
    np.testing.assert_array_equal(joint.attractor, np.zeros(8))
    d, s = rg[1], joint[1]
    np.testing.assert_array_equal(s.x[:, :3], d.x)
    np.testing.assert_array_equal(s.x[:, 3:6], d.channels[ORIENTATION])
    np.testing.assert_allclose(s.x[:, 6:], d.channels[FINGERS] - rg.grasp_posture)
    np.testing.assert_array_equal(s.xdot[:, :3], d.xdot)
    np.testing.assert_allclose(s.xdot[:, 3:], finite_difference(d.t, s.x[:, 3:]))


def test_without_orientation():
    rg = ReachGraspDemoSet(demoset(demo(orientation=False)))
    assert not rg.has_orientation and rg.orientation_demos() is None
    assert rg.joint_demos().dim == 5


def test_perturbed_unperturbed_and_indexing():
    rg = ReachGraspDemoSet(demoset(demo(), demo(1.1), demo(0.9)), grasp_posture=POSTURE,
                           perturbation_times=(None, 1.0, 0))
    assert rg.perturbation_times == (None, 1.0, 0.0)
    pert, unpert = rg.perturbed(), rg.unperturbed()
    assert (len(pert), len(unpert)) == (2, 1)
    assert pert.perturbation_times == (1.0, 0.0) and unpert.perturbation_times == (None,)
    np.testing.assert_array_equal(pert.grasp_posture, rg.grasp_posture)
    assert rg[1:].perturbation_times == (1.0, 0.0)
    assert rg[[2, 0]].perturbation_times == (0.0, None)
    with pytest.raises(DemoError, match="no demo has a perturbation time"):
        unpert.perturbed()
    with pytest.raises(DemoError, match="every demo is perturbed"):
        pert.unperturbed()
    with pytest.raises(DemoError, match="holds no demos"):
        rg[3:]
    with pytest.raises(TypeError, match="indices must be"):
        rg[[0.5]]


def test_pickle_round_trip_keeps_read_only_arrays():
    rg = ReachGraspDemoSet(demoset(demo(), demo(1.1)), perturbation_times=(None, 1.0))
    back = pickle.loads(pickle.dumps(rg))
    assert back.perturbation_times == rg.perturbation_times
    np.testing.assert_array_equal(back.grasp_posture, rg.grasp_posture)
    assert not back.grasp_posture.flags.writeable


def test_reopening_stats_on_a_hand_made_dip():
    t = np.linspace(0.0, 3.0, 301)
    x = np.c_[0.3 * (1 - t / 3.0) ** 2, 0 * t, 0 * t]
    dip = 0.1 * np.exp(-0.5 * ((t - 1.6) / 0.1) ** 2) * (t > 1.0)
    fingers = np.c_[0.9 * t / 3.0 - dip, 0.9 * t / 3.0 - dip]
    d = Demo.from_positions(t, x, {FINGERS: fingers})
    stats = reopening_stats(ReachGraspDemoSet(demoset(d, d), perturbation_times=(None, 1.2)))
    assert stats.index.tolist() == [1]
    speed = np.linalg.norm(d.xdot, axis=1)[t <= 1.2]
    assert stats.mean_hand_speed[0] == pytest.approx(np.mean(speed), rel=0.02)
    # brute force: the largest drop f(t1) - f(t2), t1 <= t2, over the samples after T_p
    after = t >= 1.2
    f, ta = fingers[after, 0], t[after]
    drops = f[:, None] - f[None, :]
    i1, i2 = np.unravel_index(np.argmax(np.triu(drops)), drops.shape)
    assert stats.amplitude[0] == pytest.approx(drops[i1, i2], abs=1e-12)
    assert stats.time_of_minimum[0] == ta[i2]
    rate = -np.gradient(fingers[:, 0], t, edge_order=2)[after]
    assert stats.peak_speed[0] == pytest.approx(rate[i1:i2 + 1].max(), abs=1e-12)
    # the curl rises at 0.3/s, the dip falls at up to exp(-1/2) = 0.61/s
    assert 0.03 < stats.amplitude[0] < 0.1 and stats.peak_speed[0] == pytest.approx(0.31, abs=0.01)
    with pytest.raises(DemoError, match="no demo has a perturbation time"):
        reopening_stats(ReachGraspDemoSet(demoset(d)))
    with pytest.raises(DemoError, match="2 samples after its perturbation time"):
        reopening_stats(ReachGraspDemoSet(demoset(d), perturbation_times=(2.985,)))
