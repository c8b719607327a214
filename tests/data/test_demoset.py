"""Tests for graspds.data.DemoSet: container behaviour and set-level checks."""

import copy
import pickle

import numpy as np
import pytest

from graspds.data import DEFAULT_END_TOL, Demo, DemoError, DemoSet


def demo_to(end, start=(10.0, 0.0), n=6, **channels):
    t = np.linspace(0.0, 1.0, n)
    x = np.linspace(start, end, n)
    return Demo.from_positions(t, x, channels or None)


@pytest.fixture
def three():
    return DemoSet((demo_to([0.0, 0.0]), demo_to([0.0, 0.0], start=(0.0, 5.0), n=4),
                    demo_to([0.0, 0.0], start=(-2.0, -2.0), n=5)), name="toy")


def test_container_protocol(three):
    assert len(three) == 3
    assert [d.n_samples for d in three] == [6, 4, 5]
    assert isinstance(three[1], Demo) and three[-1] is three.demos[2]
    assert three[np.int64(0)] is three.demos[0]
    for sub in (three[1:], three[[2, 1]], three[np.array([2, 1])]):
        assert isinstance(sub, DemoSet) and len(sub) == 2
        assert sub.name == "toy" and sub.frame == "world"
    assert three[[2, 1]][0] is three.demos[2]
    with pytest.raises(TypeError):
        three[[0.5]]
    with pytest.raises(IndexError):
        three[5]


def test_concatenations_and_boxes(three):
    assert three.dim == 2 and three.n_samples == 15
    assert three.positions().shape == three.velocities().shape == (15, 2)
    assert three.times().shape == (15,)
    np.testing.assert_array_equal(three.positions()[6:10], three[1].x)
    np.testing.assert_array_equal(three.velocities()[6:10], three[1].xdot)
    np.testing.assert_array_equal(three.demo_ids(), [0] * 6 + [1] * 4 + [2] * 5)
    lo, hi = three.bounding_box()
    np.testing.assert_array_equal(lo, [-2.0, -2.0])
    np.testing.assert_array_equal(hi, [10.0, 5.0])
    np.testing.assert_array_equal(three.starts(), [[10, 0], [0, 5], [-2, -2]])
    np.testing.assert_array_equal(three.ends(), np.zeros((3, 2)))
    assert repr(three).startswith("DemoSet(name='toy', frame='world', n_demos=3, dim=2")


def test_attractor_defaults_to_mean_end_point_and_subsets_keep_it():
    demos = DemoSet((demo_to([0.0, 0.0]), demo_to([0.2, 0.0]), demo_to([0.1, 0.3])))
    np.testing.assert_allclose(demos.attractor, [0.1, 0.1])
    np.testing.assert_allclose(demos[[1]].attractor, [0.1, 0.1])
    with pytest.raises(ValueError):
        demos.attractor[0] = 1.0


def test_channels_are_concatenated_and_must_agree():
    a = demo_to([0, 0], grip=np.zeros((6, 2)))
    b = demo_to([0, 0], grip=np.ones((6, 2)))
    demos = DemoSet((a, b))
    assert demos.channel_names == ("grip",)
    assert demos.channel("grip").shape == (12, 2)
    with pytest.raises(KeyError, match="no channel 'hand'"):
        demos.channel("hand")
    with pytest.raises(DemoError, match=r"demo 1 \(0-based index\) has channels"):
        DemoSet((a, demo_to([0, 0])))
    with pytest.raises(DemoError, match=r"demo 1 \(0-based index\) has channels"):
        DemoSet((a, demo_to([0, 0], grip=np.zeros((6, 3)))))


def test_end_point_tolerance_is_relative_to_the_bounding_box_diagonal():
    far = demo_to([0.0, 0.0], start=(3.0, 4.0))  # box diagonal 5 with the others
    assert DEFAULT_END_TOL == 0.05
    ok = DemoSet((far, demo_to([0.0, 0.0], start=(3.0, 4.0))), attractor=[0.0, 0.24])
    assert len(ok) == 2
    with pytest.raises(DemoError) as err:
        DemoSet((far, demo_to([0.0, 0.0], start=(3.0, 4.0))), attractor=[0.0, 0.26])
    assert "demo 0 (0-based index)" in str(err.value)
    assert "end_tol = 0.05" in str(err.value)
    DemoSet((far,), attractor=[0.0, 0.4], end_tol=0.1)


def test_end_point_disagreement_names_the_demo():
    demos = [demo_to([0, 0]), demo_to([0, 0]), demo_to([5, 5])]
    with pytest.raises(DemoError, match=r"demo 2 \(0-based index\) ends at \[5\. 5\.\]"):
        DemoSet(demos, attractor=[0.0, 0.0])


def test_absolute_end_tolerance_replaces_the_relative_one():
    demos = (demo_to([0.0, 0.0]), demo_to([0.0, 0.3]))
    with pytest.raises(DemoError, match="end_atol = 0.1"):
        DemoSet(demos, attractor=[0.0, 0.0], end_atol=0.1)
    assert len(DemoSet(demos, attractor=[0.0, 0.0], end_atol=0.3)) == 2
    with pytest.raises(DemoError, match="end_atol must be >= 0"):
        DemoSet(demos, end_atol=-1.0)


def test_set_level_errors():
    with pytest.raises(DemoError, match="empty"):
        DemoSet(())
    t = np.linspace(0, 1, 5)
    three_d = Demo.from_positions(t, np.c_[t, t, t][::-1])
    with pytest.raises(DemoError, match=r"demo 1 \(0-based index\) has dimension 3 but demo 0 has 2"):
        DemoSet((demo_to([0, 0]), three_d))
    with pytest.raises(DemoError, match=r"demo 1 \(0-based index\) is a ndarray"):
        DemoSet((demo_to([0, 0]), np.zeros((3, 2))))
    with pytest.raises(DemoError, match=r"attractor has shape \(3,\)"):
        DemoSet((demo_to([0, 0]),), attractor=[0, 0, 0])
    with pytest.raises(DemoError, match="not finite"):
        DemoSet((demo_to([0, 0]),), attractor=[0, np.nan])


def test_from_arrays_names_the_failing_demo():
    t = np.linspace(0, 1, 5)
    good = (t, np.linspace([1.0, 1.0], [0.0, 0.0], 5))
    demos = DemoSet.from_arrays([good, good], frame="robot", name="reach")
    assert demos.frame == "robot" and demos.name == "reach" and len(demos) == 2
    bad_x = good[1].copy()
    bad_x[3, 1] = np.nan
    with pytest.raises(DemoError, match=r"demo 1 \(0-based index\): x contains NaN at sample 3"):
        DemoSet.from_arrays([good, (t, bad_x)])


def test_pickle_and_deepcopy_round_trip():
    demos = DemoSet((demo_to([0, 0], grip=np.ones((6, 1))),), frame="robot", name="n")
    for clone in (pickle.loads(pickle.dumps(demos)), copy.deepcopy(demos)):
        assert (clone.frame, clone.name) == ("robot", "n")
        np.testing.assert_array_equal(clone[0].x, demos[0].x)
        np.testing.assert_array_equal(clone[0].channels["grip"], 1.0)
        assert not clone[0].x.flags.writeable and not clone.attractor.flags.writeable
