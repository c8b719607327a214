"""Tests for graspds.data.preprocessing: exact cases, errors, invariants, purity."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspds.data import (
    Demo,
    DemoError,
    DemoSet,
    finite_difference_velocities,
    load_lasa,
    resample,
    savgol_smooth,
    shift_to_attractor,
    subsample,
    trim_still,
)
from graspds.errors import ParameterError


def polynomial_demo(n=41, t_end=2.0):
    t = np.linspace(0.0, t_end, n)
    x = np.c_[t**3 - t, 2 * t**2 + 1]
    xdot = np.c_[3 * t**2 - 1, 4 * t]
    return Demo(t, x, xdot, {"grip": np.c_[t, -t]})


def still_ends_demo():
    """Rests 3 samples, moves for 5 steps, rests 4 samples at (5, 0)."""
    t = np.arange(13.0)
    s = np.concatenate([np.zeros(3), np.arange(1.0, 6.0), np.full(5, 5.0)])
    return Demo.from_positions(t, np.c_[s, np.zeros_like(s)])


@st.composite
def demos(draw):
    n = draw(st.integers(3, 60))
    d = draw(st.integers(1, 3))
    steps = draw(st.lists(st.floats(1e-3, 1.0), min_size=n - 1, max_size=n - 1))
    t = np.concatenate([[draw(st.floats(-5, 5))], np.cumsum(steps)])
    t[1:] += t[0]
    x = np.cumsum(draw(st.lists(st.lists(st.floats(-10, 10), min_size=d, max_size=d),
                                min_size=n, max_size=n)), axis=0)
    return Demo.from_positions(t, x, {"q": x[:, :1] * 2})


def assert_same_demo(a, b):
    for field in ("t", "x", "xdot"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    assert a.channels.keys() == b.channels.keys()


# --- finite differences and smoothing ------------------------------------------------

def test_finite_difference_velocities_is_exact_for_quadratic_motion():
    t = np.linspace(0, 1, 9)
    demo = Demo(t, np.c_[t**2, 3 * t], np.zeros((9, 2)))
    out = finite_difference_velocities(demo)
    np.testing.assert_allclose(out.xdot, np.c_[2 * t, np.full(9, 3.0)], atol=1e-12)
    np.testing.assert_array_equal(demo.xdot, 0.0)  # input untouched


def test_savgol_keeps_polynomials_and_returns_their_derivative():
    demo = polynomial_demo()
    out = savgol_smooth(demo, window_length=11, polyorder=3)
    np.testing.assert_allclose(out.x, demo.x, atol=1e-10)
    np.testing.assert_allclose(out.xdot, demo.xdot, atol=1e-9)
    np.testing.assert_array_equal(out.channels["grip"], demo.channels["grip"])


def test_savgol_reduces_noise():
    rng = np.random.default_rng(0)
    clean = polynomial_demo(n=201)
    noisy = Demo(clean.t, clean.x + rng.normal(scale=0.01, size=clean.x.shape), clean.xdot)
    out = savgol_smooth(noisy, window_length=31)
    assert np.abs(out.x - clean.x).std() < 0.5 * np.abs(noisy.x - clean.x).std()


def test_savgol_errors():
    demo = polynomial_demo(n=9)
    with pytest.raises(ParameterError, match="odd"):
        savgol_smooth(demo, window_length=8)
    with pytest.raises(ParameterError, match="larger than polyorder"):
        savgol_smooth(demo, window_length=5, polyorder=5)
    with pytest.raises(DemoError, match="fewer than window_length=11"):
        savgol_smooth(demo, window_length=11)
    uneven = Demo.from_positions([0.0, 1.0, 3.0, 4.0, 5.0], np.zeros((5, 2)),
                                 {"grip": np.zeros((5, 2))})
    demos = DemoSet((polynomial_demo(n=9, t_end=1.0), uneven), end_atol=1e9)
    with pytest.raises(DemoError, match=r"demo 1 \(0-based index\): time steps range .* resample"):
        savgol_smooth(demos, window_length=3, polyorder=1)


# --- attractor frame ---------------------------------------------------------------

def test_shift_to_attractor():
    demos = DemoSet((still_ends_demo(), still_ends_demo()), frame="robot", name="push")
    out = shift_to_attractor(demos)
    np.testing.assert_array_equal(out.attractor, [0.0, 0.0])
    np.testing.assert_allclose(out[0].x, demos[0].x - [5.0, 0.0])
    np.testing.assert_array_equal(out[0].xdot, demos[0].xdot)
    assert out.frame == "attractor" and out.name == "push"
    np.testing.assert_array_equal(demos.attractor, [5.0, 0.0])
    other = shift_to_attractor(demos, attractor=[1.0, 1.0], frame="table")
    np.testing.assert_array_equal(other.attractor, [4.0, -1.0])
    assert other.frame == "table"
    single = shift_to_attractor(demos[0])
    np.testing.assert_array_equal(single.end, [0.0, 0.0])
    with pytest.raises(ParameterError, match="shape"):
        shift_to_attractor(demos, attractor=[1.0])


# --- trimming ------------------------------------------------------------------------

def test_trim_still_keeps_one_resting_sample_each_side():
    demo = still_ends_demo()
    out = trim_still(demo, speed_threshold=0.1)
    speed = np.linalg.norm(demo.xdot, axis=1)
    moving = np.flatnonzero(speed >= 0.1 * speed.max())
    np.testing.assert_array_equal(out.t, demo.t[moving[0] - 1: moving[-1] + 2])
    np.testing.assert_array_equal(out.end, [5.0, 0.0])
    assert out.x[0, 0] == 0.0 and out.n_samples < demo.n_samples


def test_trim_still_absolute_threshold_and_set():
    demo = still_ends_demo()
    out = trim_still(demo, speed_threshold=0.9, relative=False)
    assert out.t[0] == 2.0 and out.t[-1] == 7.0  # speeds 0.5, 1, 1, 1, 1, 0.5 at t = 2..7
    np.testing.assert_array_equal(out.end, [5.0, 0.0])
    demos = trim_still(DemoSet((demo, demo)), speed_threshold=0.9, relative=False)
    np.testing.assert_array_equal(demos.attractor, [5.0, 0.0])


def test_trim_still_errors_name_the_demo():
    still = Demo(np.arange(4.0), np.ones((4, 2)), np.zeros((4, 2)))
    with pytest.raises(DemoError, match=r"demo 1 \(0-based index\): never moves"):
        trim_still(DemoSet((still_ends_demo(), still), attractor=[5, 0], end_atol=10))
    jump = Demo(np.arange(5.0), np.c_[[0.0, 1, 1, 1, 1], np.zeros(5)],
                np.c_[[1.0, 0, 0, 0, 0], np.zeros(5)])  # moves only at sample 0
    with pytest.raises(DemoError, match="only 2 samples would remain .* lower speed_threshold"):
        trim_still(jump)
    with pytest.raises(ParameterError):
        trim_still(still_ends_demo(), speed_threshold=0.0)


# --- resampling ----------------------------------------------------------------------

def test_resample_in_time_is_exact_for_linear_motion():
    t = np.array([0.0, 0.1, 0.5, 0.6, 2.0])
    demo = Demo(t, np.c_[1 + 2 * t, -t], np.tile([2.0, -1.0], (5, 1)), {"q": t[:, None]})
    out = resample(demo, n_samples=9)
    np.testing.assert_allclose(out.t, np.linspace(0, 2, 9))
    np.testing.assert_allclose(out.x, np.c_[1 + 2 * out.t, -out.t])
    np.testing.assert_allclose(out.channels["q"][:, 0], out.t)
    np.testing.assert_allclose(out.xdot, np.tile([2.0, -1.0], (9, 1)))


def test_resample_with_a_time_step():
    demo = polynomial_demo(n=5, t_end=1.0)
    out = resample(demo, dt=0.3)
    np.testing.assert_allclose(out.t, [0.0, 0.3, 0.6, 0.9])
    out = resample(demo, dt=0.25)
    np.testing.assert_allclose(out.t, [0.0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_array_equal(out.x[-1], demo.x[-1])


def test_resample_by_arc_length_spaces_points_evenly():
    t = np.array([0.0, 1.0, 1.5, 4.0])
    x = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [1.0, 3.0]])  # length 4
    out = resample(Demo.from_positions(t, x), n_samples=9, by="arc_length")
    steps = np.linalg.norm(np.diff(out.x, axis=0), axis=1)
    np.testing.assert_allclose(steps, 0.5)
    np.testing.assert_allclose(out.t[[0, 2, 6, 8]], [0.0, 1.0, 1.5, 4.0])
    assert np.all(np.diff(out.t) > 0)


def test_resample_by_arc_length_collapses_still_stretches():
    out = resample(still_ends_demo(), n_samples=6, by="arc_length")
    np.testing.assert_allclose(out.x[:, 0], [0, 1, 2, 3, 4, 5])
    assert np.all(np.diff(out.t) > 0)


def test_resample_errors():
    demo = polynomial_demo()
    with pytest.raises(ParameterError, match="by must be"):
        resample(demo, by="space")
    with pytest.raises(ParameterError, match="dt works only"):
        resample(demo, n_samples=10, dt=0.1)
    with pytest.raises(ParameterError, match="n_samples"):
        resample(demo, n_samples=2)
    with pytest.raises(DemoError, match="only 2 samples of dt=1.5"):
        resample(demo, dt=1.5)
    still = Demo(np.arange(3.0), np.ones((3, 2)), np.zeros((3, 2)))
    with pytest.raises(DemoError, match="zero path length"):
        resample(still, by="arc_length")


# --- subsampling ---------------------------------------------------------------------

def test_subsample_like_matlab_strides():
    demos = load_lasa("Angle")
    out = subsample(demos[0:4], 2)
    assert len(out) == 4 and all(d.n_samples == 500 for d in out)
    np.testing.assert_array_equal(out[0].x, demos[0].x[::2])
    np.testing.assert_array_equal(out[0].channels["acc"], demos[0].channels["acc"][::2])
    np.testing.assert_array_equal(subsample(demos[0], 3, offset=2).t, demos[0].t[2::3])
    assert demos[0].n_samples == 1000


def test_subsample_errors():
    demo = polynomial_demo(n=7)
    with pytest.raises(DemoError, match="only 2 of its 7 samples"):
        subsample(demo, 4)
    with pytest.raises(ParameterError, match="factor"):
        subsample(demo, 0)
    with pytest.raises(ParameterError, match="offset"):
        subsample(demo, 2, offset=2)
    with pytest.raises(TypeError, match="Demo or a DemoSet"):
        subsample(np.zeros((5, 2)), 2)


# --- properties ----------------------------------------------------------------------

@settings(max_examples=60, deadline=None)
@given(demos(), st.integers(1, 5), st.data())
def test_subsample_invariants(demo, factor, data):
    offset = data.draw(st.integers(0, factor - 1))
    expected = len(range(offset, demo.n_samples, factor))
    if expected < 3:
        with pytest.raises(DemoError):
            subsample(demo, factor, offset)
        return
    out = subsample(demo, factor, offset)
    assert out.n_samples == expected
    np.testing.assert_array_equal(out.x, demo.x[offset::factor])
    np.testing.assert_array_equal(out.channels["q"], demo.channels["q"][offset::factor])
    if factor == 1:
        assert_same_demo(out, demo)


@settings(max_examples=60, deadline=None)
@given(demos(), st.integers(3, 80), st.sampled_from(["time", "arc_length"]))
def test_resample_invariants(demo, n, by):
    if by == "arc_length" and np.all(np.linalg.norm(np.diff(demo.x, axis=0), axis=1) == 0):
        return
    out = resample(demo, n_samples=n, by=by)
    assert out.n_samples == n
    assert np.all(np.diff(out.t) > 0)
    np.testing.assert_allclose(out.x[-1], demo.x[-1], rtol=1e-12, atol=1e-9)
    lo, hi = demo.x.min(axis=0), demo.x.max(axis=0)
    span = 1e-9 * (1 + np.abs(demo.x).max())
    assert np.all(out.x >= lo - span) and np.all(out.x <= hi + span)
    if by == "time":
        assert out.t[0] == demo.t[0] and out.t[-1] == demo.t[-1]
        np.testing.assert_array_equal(out.x[0], demo.x[0])


def test_functions_are_pure_on_sets():
    demos = load_lasa("CShape")[:3]
    before = [d.x.copy() for d in demos]
    for fn in (lambda s: subsample(s, 2), lambda s: resample(s, 100),
               lambda s: resample(s, 100, by="arc_length"), finite_difference_velocities,
               lambda s: savgol_smooth(s, 15), trim_still, shift_to_attractor):
        out = fn(demos)
        assert isinstance(out, DemoSet) and out is not demos and len(out) == 3
        assert out.name == "CShape"
    for demo, x in zip(demos, before):
        np.testing.assert_array_equal(demo.x, x)
