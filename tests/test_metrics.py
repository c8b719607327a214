"""Tests for graspds.metrics: hand-made cases, a NumPy DTW reference, invariants."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from graspds.errors import ParameterError
from graspds.metrics import (
    cosine_error,
    dimensionless_jerk,
    dtw_distance,
    dtw_path,
    final_point_error,
    finger_rejoin_time,
    reach_time,
    reaction_time,
    recovery_time,
    reopening,
    swept_error_area,
    time_to_converge,
    velocity_rmse,
)


def dtw_reference(a, b):
    """Full-matrix DTW in NumPy: (sum of distances, length of the optimal path).

    Ties between equally cheap predecessors go to the shorter path, as documented.
    """
    n, m = len(a), len(b)
    dist = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    cost = np.full((n + 1, m + 1), np.inf)
    length = np.zeros((n + 1, m + 1), dtype=int)
    cost[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            options = [(cost[i - 1, j - 1], length[i - 1, j - 1]),
                       (cost[i - 1, j], length[i - 1, j]),
                       (cost[i, j - 1], length[i, j - 1])]
            best = min(options)
            cost[i, j] = dist[i - 1, j - 1] + best[0]
            length[i, j] = best[1] + 1
    return cost[n, m], length[n, m]


def curves(max_rows=25, dim=None):
    d = st.integers(1, 3) if dim is None else st.just(dim)
    return d.flatmap(
        lambda k: st.tuples(
            arrays(np.float64, st.tuples(st.integers(1, max_rows), st.just(k)),
                   elements=st.floats(-100, 100)),
            arrays(np.float64, st.tuples(st.integers(1, max_rows), st.just(k)),
                   elements=st.floats(-100, 100)),
        )
    )


# --- velocity RMSE -------------------------------------------------------------------

def test_velocity_rmse_is_mean_of_per_point_rms():
    v_true = np.zeros((2, 2))
    v_pred = np.array([[3.0, 4.0], [0.0, 0.0]])
    # per point: sqrt((9 + 16) / 2) and 0; a global RMS would give 2.5 instead
    assert velocity_rmse(v_true, v_pred) == pytest.approx(math.sqrt(12.5) / 2)


def test_velocity_rmse_one_dimension_is_mean_absolute_error():
    assert velocity_rmse([[1.0], [2.0], [3.0]], [[2.0], [0.0], [3.0]]) == pytest.approx(1.0)


def test_velocity_rmse_rejects_mismatched_shapes_and_nan():
    with pytest.raises(ParameterError, match="same points"):
        velocity_rmse(np.zeros((3, 2)), np.zeros((2, 2)))
    with pytest.raises(ParameterError, match="NaN"):
        velocity_rmse([[np.nan, 0.0]], [[0.0, 0.0]])
    with pytest.raises(ParameterError, match="shape"):
        velocity_rmse(np.zeros(3), np.zeros(3))


# --- cosine error --------------------------------------------------------------------

def test_cosine_error_aligned_orthogonal_opposite():
    v = np.array([[1.0, 0.0]])
    assert cosine_error(v, 7 * v) == pytest.approx(0.0)
    assert cosine_error(v, [[0.0, 2.0]]) == pytest.approx(1.0)
    assert cosine_error(v, [[-3.0, 0.0]]) == pytest.approx(2.0)


def test_cosine_error_counts_zero_velocities_as_zero_in_the_mean():
    v_true = np.array([[1.0, 0.0], [0.0, 0.0], [1.0, 0.0], [2.0, 2.0]])
    v_pred = np.array([[0.0, 1.0], [5.0, 5.0], [-1.0, 0.0], [0.0, 0.0]])
    # errors 1, 0 (true zero), 2, 0 (predicted zero); mean over all 4 points
    assert cosine_error(v_true, v_pred) == pytest.approx(3.0 / 4.0)


def test_cosine_error_45_degrees():
    assert cosine_error([[1.0, 0.0]], [[1.0, 1.0]]) == pytest.approx(1 - math.sqrt(0.5))


# --- DTW -----------------------------------------------------------------------------

def test_dtw_hand_made_cases():
    a = np.array([[0.0], [2.0]])
    b = np.array([[0.0], [1.0], [2.0]])
    # optimal path (0,0) (0|1,1) (1,2): 0 + 1 + 0, three pairs
    assert dtw_distance(a, b) == pytest.approx(1.0)
    assert dtw_distance(a, b, normalize=True) == pytest.approx(1.0 / 3.0)
    lo = np.array([[0.0, 0.0], [1.0, 0.0]])
    assert dtw_distance(lo, lo + [0.0, 1.0]) == pytest.approx(2.0)
    assert dtw_distance(lo, lo + [0.0, 1.0], normalize=True) == pytest.approx(1.0)


def test_dtw_absorbs_repeated_samples():
    a = np.array([[0.0], [1.0], [2.0]])
    b = np.array([[0.0], [1.0], [1.0], [1.0], [2.0]])
    assert dtw_distance(a, b) == 0.0


@settings(max_examples=150, deadline=None)
@given(curves())
def test_dtw_matches_numpy_reference(pair):
    a, b = pair
    cost, length = dtw_reference(a, b)
    assert dtw_distance(a, b) == pytest.approx(cost, rel=1e-12, abs=1e-9)
    assert dtw_distance(a, b, normalize=True) == pytest.approx(cost / length, rel=1e-12, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(curves())
def test_dtw_invariants(pair):
    a, b = pair
    assert dtw_distance(a, a) == 0.0
    assert dtw_distance(a, b) == pytest.approx(dtw_distance(b, a), rel=1e-12, abs=1e-9)
    ends = max(np.linalg.norm(a[0] - b[0]), np.linalg.norm(a[-1] - b[-1]))
    assert dtw_distance(a, b) >= ends - 1e-9
    dists = np.linalg.norm(a[:, None] - b[None], axis=2)
    mean = dtw_distance(a, b, normalize=True)
    assert dists.min() - 1e-9 <= mean <= dists.max() + 1e-9


def test_dtw_on_bench_sized_curves_matches_reference_on_a_sample():
    rng = np.random.default_rng(0)
    a = np.cumsum(rng.normal(size=(60, 2)), axis=0)
    b = np.cumsum(rng.normal(size=(45, 2)), axis=0)
    assert dtw_distance(a, b) == pytest.approx(dtw_reference(a, b)[0], rel=1e-12)
    big = rng.normal(size=(500, 2))
    assert np.isfinite(dtw_distance(big, big[::-1]))


def test_dtw_rejects_mismatched_dimensions():
    with pytest.raises(ParameterError, match="dimension"):
        dtw_distance(np.zeros((3, 2)), np.zeros((3, 3)))
    with pytest.raises(ParameterError, match="at least 1 rows"):
        dtw_distance(np.zeros((0, 2)), np.zeros((3, 2)))


# --- swept error area ----------------------------------------------------------------

@pytest.mark.parametrize("n_points", [2, 3, 11, 200])
def test_sea_of_parallel_segments_is_the_rectangle(n_points):
    a = np.array([[0.0, 0.0], [3.0, 0.0]])
    b = np.array([[0.0, 2.0], [1.0, 2.0], [1.5, 2.0], [3.0, 2.0]])  # other sampling
    assert swept_error_area(a, b, n_points) == pytest.approx(6.0)


@pytest.mark.parametrize("n_points", [2, 3, 10])
def test_sea_of_two_legs_is_the_triangle(n_points):
    a = np.array([[0.0, 0.0], [1.0, 0.0]])
    b = np.array([[0.0, 0.0], [0.0, 1.0]])
    assert swept_error_area(a, b, n_points) == pytest.approx(0.5)


def test_sea_crossing_curves_add_both_lobes():
    a = np.array([[0.0, 0.0], [1.0, 1.0]])
    b = np.array([[0.0, 1.0], [1.0, 0.0]])
    assert swept_error_area(a, b, 2) == pytest.approx(0.5)  # shoelace alone gives 0


def test_sea_crossing_rungs_add_both_lobes():
    a = np.array([[0.0, 0.0], [1.0, 0.0]])
    b = np.array([[1.0, 1.0], [0.0, 1.0]])  # runs the other way
    assert swept_error_area(a, b, 2) == pytest.approx(0.5)


def test_sea_non_convex_quadrilateral_is_exact_in_2d():
    a = np.array([[0.0, 0.0], [2.0, 0.0]])
    b = np.array([[0.0, 2.0], [1.0, 0.5]])
    assert swept_error_area(a, b, 2) == pytest.approx(1.5)


def test_sea_in_3d_equals_planar_area_for_a_rotated_rectangle():
    a = np.array([[0.0, 0.0], [3.0, 0.0]])
    b = np.array([[0.0, 2.0], [3.0, 2.0]])
    q, _ = np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))
    lift = lambda p: np.c_[p, np.zeros(len(p))] @ q.T + [1.0, -2.0, 0.5]  # noqa: E731
    assert swept_error_area(lift(a), lift(b), 7) == pytest.approx(6.0)


def test_sea_default_resolution_and_identity():
    a = np.cumsum(np.random.default_rng(2).normal(size=(40, 2)), axis=0)
    assert swept_error_area(a, a) == pytest.approx(0.0, abs=1e-9)
    shifted = a + [0.0, 1e-3]
    assert swept_error_area(a, shifted) == pytest.approx(swept_error_area(shifted, a))


@settings(max_examples=60, deadline=None)
@given(curves(max_rows=15, dim=2).filter(lambda p: len(p[0]) > 1 and len(p[1]) > 1),
       st.integers(2, 30))
def test_sea_is_symmetric_and_nonnegative(pair, n_points):
    a, b = pair
    ab = swept_error_area(a, b, n_points)
    assert ab >= 0.0
    assert ab == pytest.approx(swept_error_area(b, a, n_points), rel=1e-9, abs=1e-6)


def test_sea_rejects_bad_arguments():
    a = np.zeros((3, 2))
    with pytest.raises(ParameterError, match="n_points"):
        swept_error_area(a, a, 1)
    with pytest.raises(ParameterError, match="d >= 2"):
        swept_error_area(np.zeros((3, 1)), np.zeros((3, 1)))
    with pytest.raises(ParameterError, match="at least 2 rows"):
        swept_error_area(np.zeros((1, 2)), a)


# --- final point and convergence -----------------------------------------------------

def test_final_point_error():
    assert final_point_error([[9.0, 9.0], [3.0, 4.0]], [0.0, 0.0]) == pytest.approx(5.0)
    assert final_point_error([4.0, 6.0], [1.0, 2.0]) == pytest.approx(5.0)
    with pytest.raises(ParameterError, match="attractor"):
        final_point_error([[1.0, 2.0]], [0.0, 0.0, 0.0])


def test_time_to_converge_needs_to_stay_inside():
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0]) + 10.0
    x = np.array([[5.0], [0.5], [2.0], [0.5], [0.1]])
    assert time_to_converge(t, x, [0.0], tol=1.0) == pytest.approx(3.0)  # leaves again at t=2
    assert time_to_converge(t, x, [0.0], tol=10.0) == 0.0
    assert time_to_converge(t, x + 1.0, [0.0], tol=1.0) == math.inf


def test_time_to_converge_rejects_bad_input():
    x = np.zeros((3, 2))
    with pytest.raises(ParameterError, match="tol"):
        time_to_converge([0, 1, 2], x, [0, 0], tol=0.0)
    with pytest.raises(ParameterError, match="matching x"):
        time_to_converge([0, 1], x, [0, 0], tol=1.0)
    with pytest.raises(ParameterError, match="non-decreasing"):
        time_to_converge([0, 2, 1], x, [0, 0], tol=1.0)


def _minimum_jerk(n=2001, duration=1.5, start=(0.0, 0.0), end=(3.0, 4.0)):
    t = np.linspace(0.0, duration, n)
    tau = t / duration
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    x = np.asarray(start) + np.outer(s, np.subtract(end, start))
    return t, x


def test_dimensionless_jerk_of_a_minimum_jerk_motion_is_720():
    t, x = _minimum_jerk()
    assert dimensionless_jerk(t, x) == pytest.approx(720.0, rel=1e-2)  # finite-difference ends


def test_dimensionless_jerk_is_scale_free_and_ranks_a_jerky_motion_higher():
    t, x = _minimum_jerk()
    base = dimensionless_jerk(t, x)
    assert dimensionless_jerk(2.5 * t, 7.0 * x) == pytest.approx(base, rel=1e-9)
    wobbly = x + 0.05 * np.sin(40 * t)[:, None]
    assert dimensionless_jerk(t, wobbly) > 10 * base


def test_dimensionless_jerk_rejects_bad_input():
    t, x = _minimum_jerk(n=50)
    with pytest.raises(ParameterError, match="strictly increasing"):
        dimensionless_jerk(t[::-1], x)
    with pytest.raises(ParameterError, match="zero length"):
        dimensionless_jerk(t, np.zeros_like(x))
    with pytest.raises(ParameterError):
        dimensionless_jerk(t[:-1], x)



def test_premature_closure_flags_fingers_closed_ahead_of_the_reference():
    from graspds.metrics import premature_closure

    d = np.linspace(1.0, 0.0, 11)
    ref_d, ref_open = np.array([0.0, 1.0]), np.array([0.0, 1.0])  # opening = distance
    in_step = -d  # opening shrinks with the distance, like the reference
    early = np.where(d > 0.5, -0.2, -d)  # nearly closed while the hand is still far
    assert not premature_closure(d, in_step, ref_d, ref_open, margin=0.1)
    assert premature_closure(d, early, ref_d, ref_open, margin=0.1)
    assert not premature_closure(d, early, ref_d, ref_open, margin=0.9)
    # skipping the samples where it is early clears it; rows are reduced to their norm
    assert not premature_closure(d, early, ref_d, ref_open, margin=0.1, skip=5)
    assert not premature_closure(d, np.column_stack([in_step, 0 * d]), ref_d, ref_open, margin=0.1)
    # hand distances outside the reference range are not judged
    assert not premature_closure(d + 2.0, early, ref_d, ref_open, margin=0.1)


def test_premature_closure_rejects_bad_input():
    from graspds.metrics import premature_closure

    ref = (np.array([0.0, 1.0]), np.array([0.0, 1.0]))
    with pytest.raises(ParameterError, match="same T"):
        premature_closure(np.ones(3), np.ones(4), *ref, margin=0.1)
    with pytest.raises(ParameterError, match="strictly increasing"):
        premature_closure(np.ones(3), np.ones(3), np.array([1.0, 0.0]), ref[1], margin=0.1)
    with pytest.raises(ParameterError, match="margin"):
        premature_closure(np.ones(3), np.ones(3), *ref, margin=-1.0)


# Perturbed-reach measures, with the cds bench's constants (bench/cds/trials.py).
ADAPT_TOL, ADAPT_FLOOR, REACH_RADIUS = 0.05, 0.01, 0.02
REACTION = {"fraction": 0.1, "floor": ADAPT_FLOOR, "peak_window": 0.5}


def test_finger_rejoin_time_waits_until_the_fingers_stay_within_the_tolerance():
    t = np.arange(0.0, 5.0, 0.01)
    ref = np.zeros((t.size, 6))
    err = np.where(t < 1.0, 0.0, 0.4 * np.exp(-(t - 1.0) / 0.5))
    err = err + np.where((t > 2.5) & (t < 3.0), 0.1, 0.0)  # a second excursion
    fingers = ref + err[:, None]
    assert finger_rejoin_time(t, fingers, ref, 1.0, ADAPT_TOL) == pytest.approx(2.0, abs=0.011)
    never = ref + np.where(t < 1.0, 0.0, 0.4)[:, None]
    assert np.isnan(finger_rejoin_time(t, never, ref, 1.0, ADAPT_TOL))
    assert finger_rejoin_time(t, ref + 0.5 * ADAPT_TOL, ref, 1.0, ADAPT_TOL) == 0.0


def test_reaction_time_is_the_90_percent_recovery_after_the_peak():
    t = np.arange(0.0, 5.0, 0.01)
    ref = np.zeros((t.size, 6))
    err = np.where(t < 1.0, 0.0, 0.4 * np.exp(-(t - 1.0) / 0.5))
    fingers = ref + err[:, None]
    assert reaction_time(t, fingers, ref, 1.0, **REACTION) == pytest.approx(0.5 * np.log(10.0),
                                                                          abs=0.011)
    never = ref + np.where(t < 1.0, 0.0, 0.4)[:, None]
    assert np.isnan(reaction_time(t, never, ref, 1.0, **REACTION))
    assert reaction_time(t, ref + 0.5 * ADAPT_FLOOR, ref, 1.0, **REACTION) == 0.0


def test_reopening_and_reach_time():
    t = np.arange(0.0, 4.0, 0.01)
    fbar = np.where(t < 2.0, 0.5 + 0.1 * t, 0.7 - 0.3 * np.sin(np.pi * np.clip(t - 2, 0, 1)))
    fingers = np.repeat(fbar[:, None], 6, axis=1)
    assert reopening(t, fingers.mean(axis=1), 1.5).amplitude == pytest.approx(0.3, abs=1e-3)
    x = np.zeros((t.size, 3))
    x[:, 2] = np.maximum(0.3 - 0.1 * t, 0.0)
    assert reach_time(t, x, 1.0, REACH_RADIUS) == pytest.approx((0.3 - REACH_RADIUS) / 0.1 - 1.0,
                                                                abs=0.011)
    assert np.isnan(reach_time(t, x + 1.0, 1.0, REACH_RADIUS))


def test_recovery_is_the_later_of_fingers_and_reach():
    assert recovery_time(0.1, 3.0) == 3.0
    assert recovery_time(4.5, 3.0) == 4.5
    assert np.isnan(recovery_time(float("nan"), 3.0))
    assert np.isnan(recovery_time(0.1, float("nan")))


def test_reopening_is_peak_to_trough_with_the_level_at_t_p_interpolated():
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    c = np.array([0.2, 0.6, 0.7, 0.3, 0.5])
    drop = reopening(t, c, 1.0)  # keeps closing to 0.7 at t = 2, then reopens to 0.3
    assert drop.amplitude == pytest.approx(0.4) and (drop.start, drop.end) == (2, 3)
    falling = np.array([0.2, 0.8, 0.4, 0.3, 0.5])
    drop = reopening(t, falling, 0.5)  # reopening already: from the sample 0.8 at t = 1
    assert drop.amplitude == pytest.approx(0.5) and (drop.start, drop.end) == (1, 3)
    drop = reopening(t, falling, 1.5)  # the top is c(1.5) = 0.6 itself, not a sample
    assert drop.amplitude == pytest.approx(0.3) and (drop.start, drop.end) == (2, 3)
    assert reopening(t, np.arange(5.0), 1.0).amplitude == 0.0  # closing only
    with pytest.raises(ParameterError, match="no sample at or after"):
        reopening(t, c, 4.5)
    with pytest.raises(ParameterError, match="same n"):
        reopening(t, c[:3], 1.0)


def test_path_length_and_cost_integral():
    from graspds.metrics import path_cost, path_length

    path = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 4.0], [3.0, 6.0]])
    assert path_length(path) == pytest.approx(7.0)
    assert path_cost(path, lambda X: np.ones(len(X)), 0.1) == pytest.approx(7.0)
    # cost = x on the first segment (x from 0 to 3 over length 5): integral = 5 * 1.5
    assert path_cost(path[:2], lambda X: X[:, 0], 0.01) == pytest.approx(7.5, rel=1e-9)
    with pytest.raises(ParameterError):
        path_cost(path, lambda X: X[:, 0], 0.0)
    with pytest.raises(ParameterError):
        path_length(np.zeros(3))


def test_dtw_path_is_the_optimal_alignment():
    rng = np.random.default_rng(5)
    for _ in range(10):
        a = rng.normal(size=(int(rng.integers(1, 30)), 3))
        b = rng.normal(size=(int(rng.integers(1, 30)), 3))
        path = dtw_path(a, b)
        assert tuple(path[0]) == (0, 0) and tuple(path[-1]) == (len(a) - 1, len(b) - 1)
        steps = np.diff(path, axis=0)
        assert np.all((steps >= 0) & (steps <= 1)) and np.all(steps.sum(axis=1) >= 1)
        cost = np.linalg.norm(a[path[:, 0]] - b[path[:, 1]], axis=1).sum()
        assert cost == pytest.approx(dtw_distance(a, b))
        assert cost / len(path) == pytest.approx(dtw_distance(a, b, normalize=True))


def test_acceleration_smoothness_of_a_minimum_jerk_motion():
    """S = (120/7) L^2 for a minimum-jerk motion, whatever its duration; a jerky path
    along the same line scores lower."""
    from graspds.metrics import acceleration_smoothness

    tau = np.linspace(0.0, 1.0, 4001)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    L = 0.3
    x = np.column_stack([L * s, np.zeros_like(s)])
    for duration in (1.0, 7.0):
        assert acceleration_smoothness(duration * tau, x) == pytest.approx(
            1 / (1 + 120 / 7 * L**2), rel=1e-3)
    wobbly = x + np.column_stack([np.zeros_like(s), 0.01 * np.sin(40 * np.pi * tau)])
    assert acceleration_smoothness(tau, wobbly) < 0.5 * acceleration_smoothness(tau, x)
    with pytest.raises(ParameterError, match="increasing"):
        acceleration_smoothness(tau[::-1], x)
