"""Tests for graspds.data.Demo: construction, checks, finite differences."""

import dataclasses

import numpy as np
import pytest

from graspds.data import Demo, DemoError, finite_difference
from graspds.errors import DemoError as RootDemoError


def line_demo(n=5, d=2, **channels):
    t = np.linspace(0.0, 1.0, n)
    x = np.outer(t, np.arange(1, d + 1, dtype=float))
    return Demo(t, x, np.tile(np.arange(1, d + 1, dtype=float), (n, 1)), channels)


def test_demo_error_is_the_library_error():
    assert DemoError is RootDemoError
    assert issubclass(DemoError, ValueError)


def test_fields_are_read_only_float64_copies():
    t = np.array([0, 1, 2])  # ints are accepted and converted
    x = np.array([[0, 0], [1, 1], [2, 2]])
    fingers = np.ones((3, 4), dtype=np.float32)
    demo = Demo(t, x, x, {"fingers": fingers})
    x[0, 0] = 99
    fingers[0, 0] = 7
    assert demo.x[0, 0] == 0.0 and demo.channels["fingers"][0, 0] == 1.0
    for arr in (demo.t, demo.x, demo.xdot, demo.channels["fingers"]):
        assert arr.dtype == np.float64
        with pytest.raises(ValueError):
            arr[0] = 1.0
    with pytest.raises(TypeError):
        demo.channels["other"] = np.ones((3, 1))
    with pytest.raises(dataclasses.FrozenInstanceError):
        demo.x = x


def test_properties_and_repr():
    demo = line_demo(n=7, d=3, fingers=np.zeros((7, 2)))
    assert demo.n_samples == demo.T == len(demo) == 7
    assert demo.dim == 3
    assert demo.duration == pytest.approx(1.0)
    np.testing.assert_array_equal(demo.start, [0, 0, 0])
    np.testing.assert_array_equal(demo.end, [1, 2, 3])
    assert repr(demo) == "Demo(T=7, dim=3, duration=1 s, channels={fingers: 2})"


def test_replace_revalidates():
    demo = line_demo()
    with pytest.raises(DemoError, match="x has 4 samples but t has 5"):
        dataclasses.replace(demo, x=demo.x[:4])


def test_from_positions_is_exact_for_quadratics_on_uneven_grids():
    t = np.array([0.0, 0.1, 0.35, 0.4, 0.9, 1.0])
    x = np.c_[3 * t**2 - t, 2 + t]
    demo = Demo.from_positions(t, x, channels={"grip": t[:, None]})
    np.testing.assert_allclose(demo.xdot, np.c_[6 * t - 1, np.ones_like(t)], atol=1e-12)
    np.testing.assert_allclose(finite_difference(t, x), demo.xdot)
    assert list(demo.channels) == ["grip"]


@pytest.mark.parametrize(
    "t, x, message",
    [
        ([0.0, 1.0], [[0.0], [1.0]], "only 2 samples, at least 3"),
        ([0.0, 1.0, 1.0], [[0.0], [1.0], [2.0]], r"not strictly increasing at sample 2"),
        ([0.0, 2.0, 1.0], [[0.0], [1.0], [2.0]], r"not strictly increasing at sample 2"),
        ([0.0, np.nan, 2.0], [[0.0], [1.0], [2.0]], "t contains NaN at sample 1"),
        ([0.0, 1.0, 2.0], [[0.0], [np.inf], [2.0]], "x contains inf at sample 1, column 0"),
        ([0.0, 1.0, 2.0], [[0.0], [1.0]], "x has 2 samples but t has 3"),
        ([0.0, 1.0, 2.0], [0.0, 1.0, 2.0], r"x must be 2-D .* a\[:, None\]"),
        ([[0.0, 1.0, 2.0]], [[0.0], [1.0], [2.0]], "t must be 1-D"),
        ([0.0, 1.0, 2.0], np.zeros((3, 0)), "x has no columns"),
        ([0.0, 1.0, 2.0], np.array([[1j], [2], [3]]), "x must hold real numbers"),
        (["a", "b", "c"], [[0.0], [1.0], [2.0]], "t must hold real numbers"),
    ],
)
def test_bad_arrays_raise_demo_error(t, x, message):
    with pytest.raises(DemoError, match=message):
        Demo.from_positions(t, x)


def test_bad_velocities_and_channels():
    t = np.arange(3.0)
    x = np.zeros((3, 2))
    with pytest.raises(DemoError, match="xdot has shape"):
        Demo(t, x, np.zeros((3, 3)))
    with pytest.raises(DemoError, match="xdot contains NaN at sample 2, column 1"):
        Demo(t, x, np.array([[0, 0], [0, 0], [0, np.nan]]))
    with pytest.raises(DemoError, match="Demo.from_positions"):
        Demo(t, x, None)
    with pytest.raises(DemoError, match="channel 'grip' has 2 samples"):
        Demo(t, x, x, {"grip": np.zeros((2, 1))})
    with pytest.raises(DemoError, match="channel 'grip' must be 2-D"):
        Demo(t, x, x, {"grip": np.zeros(3)})
    with pytest.raises(DemoError, match="channel name '2nd'"):
        Demo(t, x, x, {"2nd": np.zeros((3, 1))})
    with pytest.raises(DemoError, match="channel 'q' contains NaN"):
        Demo(t, x, x, {"q": np.full((3, 1), np.nan)})
