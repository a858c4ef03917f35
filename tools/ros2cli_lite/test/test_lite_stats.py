"""Rate statistics of ``ros2 topic hz`` against a plain-Python reference."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from ros2cli_lite.stats import RateStats, RateWindow, interval_stats


def reference(intervals):
    n = len(intervals)
    mean = sum(intervals) / n
    std = math.sqrt(sum((x - mean) ** 2 for x in intervals) / n)
    return (1e9 / mean if mean > 0 else 0.0, min(intervals) * 1e-9, max(intervals) * 1e-9,
            std * 1e-9, n)


@settings(max_examples=80, deadline=None)
@given(st.lists(st.integers(0, 10**10), min_size=1, max_size=50))
def test_interval_stats_matches_reference(intervals):
    got = interval_stats(np.array(intervals, dtype=float))
    want = reference(intervals)
    assert got.window == want[4]
    for a, b in zip((got.rate, got.min_s, got.max_s, got.std_s), want[:4], strict=True):
        assert a == pytest.approx(b, rel=1e-9, abs=1e-12)
    if got.rate > 0:
        # the mean interval lies between the shortest and the longest one
        assert got.min_s - 1e-12 <= 1.0 / got.rate <= got.max_s + 1e-12


def test_format_matches_ros2cli_layout():
    assert RateStats(9.9987, 0.0999, 0.1004, 0.000123456, 42).format() == (
        'average rate: 9.999\n\tmin: 0.100s max: 0.100s std dev: 0.00012s window: 42')


def test_window_keeps_the_latest_intervals_and_resets_on_time_going_back():
    window = RateWindow(3)
    assert window.stats() is None
    for stamp in (0, 10, 30, 60, 100):
        window.add(stamp)
    assert list(window.intervals) == [20, 30, 40]
    window.add(50)
    assert list(window.intervals) == [] and window.stats() is None
    window.add(70)
    assert list(window.intervals) == [20]


def test_validation():
    with pytest.raises(ValueError, match=r'intervals_ns must be a non-empty 1-D array, got '
                                         r'shape \(0,\)'):
        interval_stats(np.array([]))
    with pytest.raises(ValueError, match='intervals_ns must be finite and >= 0'):
        interval_stats(np.array([1.0, -2.0]))
    with pytest.raises(ValueError, match='window must be >= 1, got 0'):
        RateWindow(0)
    with pytest.raises(TypeError, match='window must be an int, got float'):
        RateWindow(2.0)


def test_bandwidth_window_against_a_hand_computation():
    from ros2cli_lite.stats import BandwidthStats, BandwidthWindow
    w = BandwidthWindow(3)
    assert w.stats(10) is None
    for t_ns, size in ((0, 100), (500_000_000, 300), (10**9, 200), (2 * 10**9, 400)):
        w.add(t_ns, size)
    # the window keeps the last 3 messages: 300 + 200 + 400 bytes from t = 0.5 s to now = 2.5 s
    got = w.stats(2_500_000_000)
    assert got == BandwidthStats(900 / 2.0, 3, 300.0, 200, 400)
    assert got.format() == ('450 B/s from 3 messages\n'
                            '\tMessage size mean: 300 B min: 200 B max: 400 B')
    # a clock that goes back before the first arrival resets the window
    assert w.stats(0) is None and w.stats(3 * 10**9) is None


def test_bandwidth_units():
    from ros2cli_lite.stats import BandwidthStats
    assert BandwidthStats(999.4, 2, 10.0, 5, 15).format().startswith('999 B/s')
    assert BandwidthStats(1000.0, 2, 1500.0, 1000, 2000).format() == (
        '1.00 KB/s from 2 messages\n\tMessage size mean: 1.50 KB min: 1.00 KB max: 2.00 KB')
    assert BandwidthStats(2.5e6, 2, 1.0e6, 0, 2e6).format().startswith('2.50 MB/s')


def test_delay_window_against_a_hand_computation():
    from ros2cli_lite.stats import DelayWindow
    w = DelayWindow(2)
    assert w.format() is None
    # (receive, stamp) in ns; the first message only starts the window
    for now, stamp in ((10**9, 0), (2 * 10**9, 10**9 + 5 * 10**8), (3 * 10**9, 2 * 10**9),
                       (4 * 10**9, 2 * 10**9)):
        w.add(now, stamp)
    # the window keeps the last two delays: 1.0 s and 2.0 s
    assert w.format() == ('average delay: 1.500\n\tmin: 1.000s max: 2.000s std dev: 0.50000s '
                          'window: 2')
    assert w.format() == 'no new messages'
    w.add(5 * 10**8, 0)  # the clock went back: start again
    assert w.format() is None
