"""The converging peak figure and ensemble statistics (camchain.drive.statistics)."""

import math

import numpy as np
import pytest

from camchain.drive.statistics import (
    difference,
    equivalence,
    masked,
    mean_and_se,
    mean_of_revolution_maxima,
    per_revolution_maxima,
    rms,
)


def test_per_revolution_maxima_of_a_growing_sine_are_its_crests_and_drop_a_partial_turn():
    period = 0.01
    t = np.arange(1, 1401) * (period / 400)
    v = (1 + np.floor(t / period)) * np.sin(2 * np.pi * t / period)
    peaks = per_revolution_maxima(v, t, period)
    assert len(peaks) == 3
    np.testing.assert_allclose(peaks, [1, 2, 3], rtol=1e-4)
    est = mean_of_revolution_maxima(v, t, period)
    assert est.n == 3
    assert est.mean == pytest.approx(2.0, rel=1e-4)
    assert est.se == pytest.approx(1 / math.sqrt(3), rel=1e-3)


def test_maxima_are_taken_over_the_joints_of_a_span_only():
    t = np.linspace(0, 0.02, 201)
    tension = np.tile([10.0, 500.0, 20.0], (len(t), 1))
    in_span = np.tile([True, False, True], (len(t), 1))
    assert per_revolution_maxima(masked(tension, in_span), t, 0.01).tolist() == [20.0, 20.0]


def test_mean_and_se_is_the_sample_mean_and_std_over_root_n():
    est = mean_and_se([1.0, 2.0, 3.0, 4.0, math.nan])
    assert (est.mean, est.n) == (2.5, 4)
    assert est.se == pytest.approx(np.std([1, 2, 3, 4], ddof=1) / 2)
    d, se = difference(mean_and_se([1.0, 3.0]), mean_and_se([2.0, 4.0]))
    assert d == 1.0 and se == pytest.approx(math.sqrt(2))
    assert rms([3.0, -4.0, math.nan]) == pytest.approx(math.sqrt(12.5))


def test_a_period_that_is_not_positive_is_refused():
    with pytest.raises(ValueError, match="period"):
        per_revolution_maxima([1.0, 2.0], [0.0, 1.0], 0.0)


def test_equivalence_holds_only_when_the_whole_interval_is_inside_the_tolerance():
    a = [100.0, 101.0, 99.0, 100.5, 99.5, 100.0]
    b = [x + 0.4 for x in a[::-1]]
    e = equivalence(a, b, 0.02)
    assert e.change == pytest.approx(0.004)
    # Welch: equal spreads and sizes give 2 (n - 1) = 10 degrees of freedom.
    from scipy.stats import t

    se = math.hypot(mean_and_se(a).se, mean_and_se(b).se)
    half = t.ppf(0.975, 10) * se / 100.0
    assert (e.low, e.high) == pytest.approx((0.004 - half, 0.004 + half))
    assert e.holds
    assert not equivalence(a, b, 0.99 * e.high).holds


def test_paired_equivalence_cancels_what_each_pair_shares():
    # Each pair shares a large offset: unpaired, the spread of the offsets
    # hides a 0.5 % change; paired, the differences show it to +-0.03 %.
    offset = np.array([-8.0, 5.0, -3.0, 9.0, 0.0, -4.0])
    a = 100.0 + offset
    b = 100.5 + offset + np.array([0.02, -0.03, 0.01, 0.0, -0.01, 0.02])
    assert not equivalence(a, b, 0.01).holds
    e = equivalence(a, b, 0.01, paired=True)
    assert e.holds and e.change == pytest.approx(0.005, abs=2e-4)
    assert e.high - e.low < 1e-3
    with pytest.raises(ValueError, match="differ in size"):
        equivalence(a, b[:5], 0.01, paired=True)


def test_equivalence_fails_a_small_noisy_ensemble_that_2_se_would_accept():
    # Same mean, but 2 runs of 3 % scatter: 'difference within 2 SE' passes,
    # the equivalence test at 1 % does not (its interval is wide).
    a, b = [97.0, 103.0], [103.0, 97.0]
    d, se = difference(mean_and_se(a), mean_and_se(b))
    assert abs(d) <= 2 * se
    assert not equivalence(a, b, 0.01).holds


def test_equivalence_rejects_a_bias_of_the_tolerance_and_accepts_none():
    rng = np.random.default_rng(1)
    for _ in range(20):
        a = 100.0 + 0.5 * rng.standard_normal(6)
        noise = 0.5 * rng.standard_normal(6)
        assert equivalence(a, 100.0 + noise, 0.02).holds
        assert not equivalence(a, 102.5 + noise, 0.02).holds


def test_equivalence_needs_two_runs_each():
    with pytest.raises(ValueError, match="2 runs"):
        equivalence([1.0], [1.0, 2.0], 0.01)


def test_paired_equivalence_drops_incomplete_pairs_from_the_reference_mean_too():
    # Run 3 of `other` has no figure (NaN): its pair is dropped from the
    # differences, and its reference value (far off) must not set the scale.
    a = [100.0, 100.0, 100.0, 400.0]
    b = [101.0, 101.2, 100.8, math.nan]
    e = equivalence(a, b, 0.05, paired=True)
    assert e.change == pytest.approx(0.01)
