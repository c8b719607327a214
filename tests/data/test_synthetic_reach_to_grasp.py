"""Tests for the synthetic reach-to-grasp generator: human-like features and the Fig. 2.11 lines."""

import numpy as np
import pytest

from graspds.data import FINGERS, ORIENTATION, reopening_stats, synthetic_reach_to_grasp
from graspds.data.synthetic_reach_to_grasp import hand_phase, min_jerk
from graspds.errors import ParameterError

CLEAN = dict(hand_noise=0.0, finger_noise=0.0, orientation_noise=0.0)


def test_min_jerk_derivatives_and_phase_inverse():
    u = np.linspace(-0.2, 1.2, 1401)
    h = u[1] - u[0]
    for order in (1, 2):
        numeric = np.gradient(min_jerk(u, order - 1), h)
        inside = (u > 0.01) & (u < 0.99)
        np.testing.assert_allclose(min_jerk(u, order)[inside], numeric[inside], atol=1e-3)
    assert min_jerk(-1.0) == 0.0 and min_jerk(2.0) == 1.0 and min_jerk(2.0, 1) == 0.0
    phases = np.linspace(0.0, 1.0, 51)
    np.testing.assert_allclose(hand_phase(min_jerk(phases)), phases, atol=1e-4)
    with pytest.raises(ParameterError, match="order must be 0, 1 or 2"):
        min_jerk(0.5, 3)


def test_defaults_shapes_units_and_ends():
    rg = synthetic_reach_to_grasp(6, random_state=0, **CLEAN)
    assert (len(rg), rg.hand_dim, rg.n_fingers, rg.has_orientation) == (6, 3, 6, False)
    assert rg.demos.frame == "object" and rg.perturbation_times == (None,) * 6
    np.testing.assert_array_equal(rg.grasp_posture, np.full(6, 0.9))
    for d in rg:
        np.testing.assert_allclose(np.diff(d.t), 0.01)
        assert 1.6 < d.duration < 4.8
        assert 0.25 < np.linalg.norm(d.x[0]) < 0.65  # reach of 0.3-0.5 m around (-0.3, 0.2, 0.25)
        np.testing.assert_allclose(d.x[-1], 0.0, atol=1e-12)
        np.testing.assert_allclose(d.channels[FINGERS][0], 0.2, atol=1e-12)
        np.testing.assert_allclose(d.channels[FINGERS][-1], 0.9, atol=1e-12)
        assert d.channels[FINGERS].min() >= 0.0 and d.channels[FINGERS].max() <= 1.0
        np.testing.assert_allclose(d.xdot[[0, -1]], 0.0, atol=2e-3)


@pytest.mark.parametrize("approach", [None, (0.0, 0.0, -1.0)])
def test_biphasic_aperture_peaks_after_peak_hand_speed(approach):
    rg = synthetic_reach_to_grasp(10, random_state=1, approach=approach, **CLEAN)
    for d in rg:
        speed = np.linalg.norm(d.xdot, axis=1)
        curl = d.channels[FINGERS].mean(axis=1)
        k_aperture, k_speed = int(np.argmin(curl)), int(np.argmax(speed))
        assert k_aperture > k_speed
        assert curl[k_aperture] < 0.1  # opened from rest 0.2 to about 0.05 ...
        # ... one opening phase, then one closing phase (no other turning point)
        assert np.all(np.diff(curl[: k_aperture + 1]) <= 1e-12)
        assert np.all(np.diff(curl[k_aperture:]) >= -1e-12)
        assert d.t[k_aperture] < 0.75 * d.duration


def test_approach_axis_and_orientation():
    rg = synthetic_reach_to_grasp(4, random_state=2, approach=(0.0, 0.0, -2.0),
                                  approach_distance=0.1, orientation=True, **CLEAN)
    for d in rg:
        last = d.t >= 0.76 * d.duration
        moving = last & (np.linalg.norm(d.xdot, axis=1) > 1e-4)
        np.testing.assert_allclose(d.x[last, :2], 0.0, atol=1e-9)  # straight down at the end
        assert np.all(d.xdot[moving, 2] < 0)
        o = d.channels[ORIENTATION]
        np.testing.assert_allclose(o[-1], 0.0, atol=1e-12)
        assert np.linalg.norm(o[0]) == pytest.approx(0.6, abs=0.3)
        # a fixed rotation axis, decaying monotonically
        np.testing.assert_allclose(np.cross(o[1:-1], o[0]), 0.0, atol=1e-12)
        assert np.all(np.diff(np.linalg.norm(o, axis=1)) <= 1e-12)
    assert rg.orientation_demos().dim == 3


def test_subjects_duration_and_noise():
    clean = synthetic_reach_to_grasp(6, random_state=3, n_subjects=2, duration_jitter=0.0,
                                     orientation=True, **CLEAN)
    durations = [d.duration for d in clean]
    assert durations[0] == durations[2] == durations[4] != durations[1]
    noisy = synthetic_reach_to_grasp(6, random_state=3, n_subjects=2, duration_jitter=0.0,
                                     orientation=True, hand_noise=1e-3, finger_noise=5e-3,
                                     orientation_noise=2e-3)
    res = np.concatenate([n.x - c.x for n, c in zip(noisy, clean)])
    assert res.std() == pytest.approx(1e-3, rel=0.05) and abs(res.mean()) < 1e-4
    res_f = noisy.demos.channel(FINGERS) - clean.demos.channel(FINGERS)
    assert res_f.std() == pytest.approx(5e-3, rel=0.05)
    res_o = noisy.demos.channel(ORIENTATION) - clean.demos.channel(ORIENTATION)
    assert res_o.std() == pytest.approx(2e-3, rel=0.05)


def test_reproducible_by_seed():
    a = synthetic_reach_to_grasp(3, random_state=7, switch_probability=0.5, orientation=True)
    b = synthetic_reach_to_grasp(3, random_state=np.random.default_rng(7),
                                 switch_probability=0.5, orientation=True)
    c = synthetic_reach_to_grasp(3, random_state=8, switch_probability=0.5, orientation=True)
    assert a.perturbation_times == b.perturbation_times
    for da, db, dc in zip(a, b, c):
        np.testing.assert_array_equal(da.x, db.x)
        np.testing.assert_array_equal(da.channels[FINGERS], db.channels[FINGERS])
        assert da.x.shape != dc.x.shape or not np.array_equal(da.x, dc.x)


def test_amplitude_switch_reopens_the_fingers_in_the_final_frame():
    offset = np.array([0.0, 0.2, 0.0])
    rg = synthetic_reach_to_grasp(6, random_state=4,
                                  switch_times=[None, 2.45, 2.55, 2.65, 2.75, 2.85],
                                  duration=(3.2, 3.4), duration_jitter=0.0, switch_offset=offset,
                                  switch_fingers="amplitude", **CLEAN)
    assert rg.perturbation_times == (None, 2.45, 2.55, 2.65, 2.75, 2.85)
    stats = reopening_stats(rg)
    assert stats.index.tolist() == [1, 2, 3, 4, 5]
    for k, i in enumerate(stats.index):
        d, t_p = rg[i], rg.perturbation_times[i]
        np.testing.assert_allclose(d.x[-1], 0.0, atol=1e-12)  # ends at the final target B
        assert np.linalg.norm(d.x[0] - offset - (-0.3, 0.2, 0.25)) < 0.2  # started for A
        curl = d.channels[FINGERS].mean(axis=1)
        after = d.t > t_p
        assert curl[after].min() < curl[after][0] - 0.05  # the fingers reopen ...
        assert d.t[after][np.argmin(curl[after])] < t_p + 0.6  # ... right after the switch
        np.testing.assert_allclose(curl[-1], 0.9, atol=1e-12)  # ... and close again
        assert stats.amplitude[k] > 0.05 and stats.peak_speed[k] > 0.2
        # the re-aiming reach lasts switch_duration = 0.7 of the reach's duration
        assert t_p + 0.7 * 3.2 - 0.01 < d.duration < t_p + 0.7 * 3.4 + 0.01


def test_amplitude_early_switch_still_reopens_a_little():
    rg = synthetic_reach_to_grasp(2, random_state=4, switch_times=[1.2, 1.8], duration=(3.2, 3.4),
                                  switch_fingers="amplitude", **CLEAN)
    stats = reopening_stats(rg)
    # the fingers are still opening or at their widest: they reopen only a little further,
    # never past the aperture that fits the new distance by more than MIN_AMPLITUDE
    assert np.all(stats.amplitude > 0.005) and np.all(stats.amplitude < 0.05)
    for d in rg:
        assert d.channels[FINGERS].min() >= 0.0


def test_amplitude_fig_2_11_lines_are_recovered_by_linear_regression():
    relation_a, relation_s = (0.25, -0.6), (0.2, 4.0)
    exact = synthetic_reach_to_grasp(40, random_state=5, switch_probability=1.0,
                                     switch_fingers="amplitude", reopen_noise=(0.0, 0.0), **CLEAN)
    stats = reopening_stats(exact)
    assert len(stats.index) == 40
    np.testing.assert_allclose(np.polyfit(stats.mean_hand_speed, stats.amplitude, 1),
                               relation_a[::-1], atol=2e-3)
    np.testing.assert_allclose(np.polyfit(stats.amplitude, stats.peak_speed, 1),
                               relation_s[::-1], rtol=0.01, atol=0.01)
    noisy = reopening_stats(synthetic_reach_to_grasp(60, random_state=6, switch_probability=1.0,
                                                     switch_fingers="amplitude"), smooth_window=9)
    slope_a, icpt_a = np.polyfit(noisy.mean_hand_speed, noisy.amplitude, 1)
    slope_s, icpt_s = np.polyfit(noisy.amplitude, noisy.peak_speed, 1)
    assert slope_a == pytest.approx(-0.6, rel=0.15) and icpt_a == pytest.approx(0.25, rel=0.1)
    assert slope_s == pytest.approx(4.0, rel=0.15) and icpt_s == pytest.approx(0.2, abs=0.1)
    assert np.corrcoef(noisy.mean_hand_speed, noisy.amplitude)[0, 1] < -0.8


def test_amplitude_other_relation_coefficients():
    rg = synthetic_reach_to_grasp(20, random_state=9, switch_probability=1.0,
                                  switch_fingers="amplitude",
                                  reopen_amplitude=(0.3, -0.5), reopen_speed=(0.5, 2.0),
                                  reopen_noise=(0.0, 0.0), **CLEAN)
    stats = reopening_stats(rg)
    np.testing.assert_allclose(stats.amplitude, 0.3 - 0.5 * stats.mean_hand_speed, atol=2e-3)
    np.testing.assert_allclose(stats.peak_speed, 0.5 + 2.0 * stats.amplitude, atol=0.01)


def test_minimal_example_1d_hand_one_finger():
    rg = synthetic_reach_to_grasp(5, random_state=0, hand_dim=1, n_fingers=1,
                                  switch_probability=0.4, **CLEAN)
    assert (rg.hand_dim, rg.n_fingers, rg.joint_dim) == (1, 1, 2)
    for d in rg:
        assert d.x.shape[1] == 1 and d.channels[FINGERS].shape[1] == 1
        assert d.x[0, 0] > 0.2 and np.all(np.diff(d.x[:, 0]) <= 1e-12)  # monotone approach
    assert rg.joint_demos().dim == 2


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(n_demos=0), "n_demos must be an int >= 1"),
        (dict(hand_dim=4), "hand_dim must be 1, 2 or 3"),
        (dict(n_fingers=0), "n_fingers must be an int >= 1"),
        (dict(hand_dim=1, orientation=True), "orientation=True needs hand_dim=3"),
        (dict(hand_dim=2, approach=(0, 1)), "approach needs hand_dim=3"),
        (dict(approach=(0, 0, 0)), "non-zero"),
        (dict(start_mean=(0.1, 0.2)), r"start_mean must be a finite number or a \(3,\) array"),
        (dict(start_mean="near"), r"start_mean must be a number or a \(3,\) array"),
        (dict(duration="long"), "duration must be a pair of finite numbers"),
        (dict(open_posture=0.5), "open_posture .maximum aperture. must be below"),
        (dict(grasp_posture=1.2), r"grasp_posture must hold curls in \[0, 1\]"),
        (dict(duration=(3.0, 2.0)), "low <= high"),
        (dict(duration=(0.0, 2.0)), "positive times"),
        (dict(switch_window=(0.5, 1.0)), r"inside \(0, 1\)"),
        (dict(switch_probability=1.5), r"switch_probability must be in \[0, 1\]"),
        (dict(switch_times=[1.0]), "1 entries for 3 demos"),
        (dict(switch_times=[None, 9.0, None]), r"switch_times\[1\] = 9.0 s is outside"),
        (dict(hand_noise=-1.0), "hand_noise must be a number >= 0"),
        (dict(reaction_time=0.0), "reaction_time must be > 0"),
        (dict(reopen_noise=(-0.1, 0.0)), "reopen_noise must be >= 0"),
        (dict(sample_rate=0), "sample_rate must be > 0"),
        (dict(peak_lag=(0.5, 0.6)), "use a smaller peak_lag"),
        (dict(switch_duration=0), "switch_duration must be > 0"),
        (dict(switch_fingers="freeze"), "switch_fingers must be 'reset' or 'amplitude'"),
        (dict(reset_rate=(1.0,)), "reset_rate must be a pair of finite numbers"),
        (dict(reset_rate_range=(0.0, 5.0)), "reset_rate_range must be a range of rates > 0"),
        (dict(reset_rate_range=(5.0, 1.0)), "low <= high"),
        (dict(reset_rate_noise=-0.1), "reset_rate_noise must be a number >= 0"),
        (dict(resume_rate=0.0), "resume_rate must be None or a rate > 0"),
    ],
)
def test_parameter_errors(kwargs, match):
    kwargs = {"n_demos": 3, **kwargs}
    with pytest.raises(ParameterError, match=match):
        synthetic_reach_to_grasp(random_state=0, **kwargs)


# One subject, one duration, one start: an unperturbed demo of the set is the distance ->
# fingers mapping every perturbed demo expects for its hand's distance to the new target.
SAME = dict(n_subjects=1, duration=(3.0, 3.0), duration_jitter=0.0, start_spread=0.0, **CLEAN)


def _expected(reference, demo):
    """The reference (unperturbed) demo's fingers at the demo's hand distances, (T, d_f)."""
    r_ref = np.linalg.norm(reference.x, axis=1)[::-1]
    f_ref = reference.channels[FINGERS][::-1]
    r = np.linalg.norm(demo.x, axis=1)
    return np.column_stack([np.interp(r, r_ref, f_ref[:, j]) for j in range(f_ref.shape[1])])


def _rate(f, f_exp, rows):
    """Measured ``(df/dt) / (f_exp - f)`` (1/s, 100 Hz, midpoints) on the sample pairs ``rows``."""
    slope = (f[rows + 1] - f[rows]) * 100.0
    gap = 0.5 * (f_exp[rows + 1] + f_exp[rows] - f[rows + 1] - f[rows])
    return slope / gap


def test_reset_fingers_lag_to_the_expected_posture_then_resume():
    rg = synthetic_reach_to_grasp(4, random_state=3, switch_times=[None, 2.2, 2.45, 2.7],
                                  reset_rate_noise=0.0, **SAME)
    ref, stats = rg[0], reopening_stats(rg)
    for k, i in enumerate(stats.index):
        d, t_p = rg[i], rg.perturbation_times[i]
        f, f_exp = d.channels[FINGERS], _expected(ref, d)
        assert f.min() >= 0.0 and f.max() <= 1.0
        # the plan for A until T_p + reaction_time (0.1 s): the unperturbed fingers
        plan = np.flatnonzero(d.t <= t_p + 0.1)
        np.testing.assert_allclose(f[plan], ref.channels[FINGERS][plan], atol=1e-12)
        onset, arrival = plan[-1] + 1, np.flatnonzero(np.linalg.norm(d.x, axis=1) > 0)[-1]
        k_reset = np.clip(8.0 - 30.0 * stats.mean_hand_speed[k], 0.5, 30.0)
        for j in range(f.shape[1]):
            low = onset + int(np.argmin(f[onset:, j]))
            assert f[low, j] < f[onset, j] - 0.2  # the joint reopens a lot ...
            # ... staying between its pre-switch curl and the expected posture ...
            reset = slice(onset, low + 1)
            assert np.all(f[reset, j] <= f[onset, j] + 1e-12)
            assert np.all(f[reset, j] >= f_exp[reset, j] - 1e-3)
            # ... on the first-order lag at k = k_0 + k_1 vbar, then at the resume rate
            far = np.arange(onset, low - 1)
            far = far[np.abs(f_exp[far, j] - f[far, j]) > 0.05]
            np.testing.assert_allclose(_rate(f[:, j], f_exp[:, j], far), k_reset, rtol=2e-3)
            near = np.arange(low + 1, arrival)
            near = near[np.abs(f_exp[near, j] - f[near, j]) > 0.01]
            np.testing.assert_allclose(_rate(f[:, j], f_exp[:, j], near), 10.0, rtol=5e-3)
            assert np.all(f[low:, j] <= f_exp[low:, j] + 3e-3)  # lagging behind the closing
        # the hand holds still at the grasp until the fingers are at the posture
        assert 0.0 < d.t[-1] - d.t[arrival] < 0.5
        np.testing.assert_allclose(d.x[arrival + 1:], 0.0, atol=1e-12)
        assert np.abs(f[-1] - 0.9).max() <= 1e-3 < np.abs(f[-2] - 0.9).max()


def test_reset_rate_sets_reopening_speed_and_amplitude():
    stats = [
        reopening_stats(synthetic_reach_to_grasp(8, random_state=4, switch_probability=1.0,
                                                 reset_rate=(k, 0.0), reset_rate_noise=0.0,
                                                 **CLEAN))
        for k in (1.0, 3.0, 9.0)
    ]
    # Fig. 2.11(b): a larger rate reopens both faster and further, in every demo
    assert np.all(np.diff([s.amplitude for s in stats], axis=0) > 0.01)
    assert np.all(np.diff([s.peak_speed for s in stats], axis=0) > 0.1)


def test_reset_fig_2_11_correlations():
    stats = reopening_stats(synthetic_reach_to_grasp(60, random_state=6, switch_probability=1.0),
                            smooth_window=9)
    # (a) the faster the hand before the switch, the less the fingers reopen
    assert np.corrcoef(stats.mean_hand_speed, stats.amplitude)[0, 1] < -0.5
    # (b) the faster the fingers reopen, the larger the amplitude
    assert np.corrcoef(stats.amplitude, stats.peak_speed)[0, 1] > 0.7
    assert np.polyfit(stats.amplitude, stats.peak_speed, 1)[0] > 0


def test_reset_without_resume_keeps_the_reset_rate():
    kwargs = dict(random_state=3, switch_times=[None, 2.45], reset_rate=(3.0, 0.0),
                  reset_rate_noise=0.0, **SAME)
    single = synthetic_reach_to_grasp(2, resume_rate=None, **kwargs)
    resumed = synthetic_reach_to_grasp(2, **kwargs)
    d, f = single[1], single[1].channels[FINGERS]
    f_exp = _expected(single[0], d)
    arrival = np.flatnonzero(np.linalg.norm(d.x, axis=1) > 0)[-1]
    onset = int(np.searchsorted(d.t, 2.45 + 0.1, side="right"))
    low = onset + int(np.argmin(f[onset:, 1]))
    near = np.arange(low + 1, arrival)
    near = near[np.abs(f_exp[near, 1] - f[near, 1]) > 0.01]
    np.testing.assert_allclose(_rate(f[:, 1], f_exp[:, 1], near), 3.0, rtol=5e-3)
    assert np.abs(f[-1] - 0.9).max() <= 1e-3
    # the slow lag closes late: a longer hold at the grasp than with the resumed coupling
    assert single[1].duration > resumed[1].duration + 0.5
    np.testing.assert_array_equal(single[0].x, resumed[0].x)


def test_both_finger_models_share_hands_and_switch_times():
    kwargs = dict(random_state=12, switch_probability=0.5, orientation=True)
    reset = synthetic_reach_to_grasp(6, **kwargs)
    scripted = synthetic_reach_to_grasp(6, switch_fingers="amplitude", **kwargs)
    assert reset.perturbation_times == scripted.perturbation_times
    assert sum(t is not None for t in reset.perturbation_times) >= 2
    for a, b, t_p in zip(reset, scripted, reset.perturbation_times):
        n = min(len(a.t), len(b.t))
        np.testing.assert_array_equal(a.x[:n], b.x[:n])  # same noise stream too
        np.testing.assert_array_equal(a.channels[ORIENTATION][:n], b.channels[ORIENTATION][:n])
        before = a.t[:n] <= (np.inf if t_p is None else t_p)
        np.testing.assert_array_equal(a.channels[FINGERS][:n][before],
                                      b.channels[FINGERS][:n][before])


def test_reset_with_an_approach_axis():
    rg = synthetic_reach_to_grasp(4, random_state=2, switch_probability=1.0,
                                  approach=(0.0, 0.0, -1.0), orientation=True, **CLEAN)
    for d, t_p in zip(rg, rg.perturbation_times):
        f = d.channels[FINGERS]
        assert f.min() >= 0.0 and f.max() <= 1.0
        curl = f.mean(axis=1)
        after = d.t > t_p + 0.1
        assert curl[after].min() < curl[after][0] - 0.1
        np.testing.assert_allclose(d.x[-1], 0.0, atol=1e-12)
        np.testing.assert_allclose(d.channels[ORIENTATION][-1], 0.0, atol=1e-12)
        assert np.abs(f[-1] - 0.9).max() <= 1e-3
