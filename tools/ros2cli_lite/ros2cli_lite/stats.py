"""Statistics of ``ros2 topic hz`` (receive rate), ``bw`` (bandwidth) and ``delay``.

The rate is the inverse of the mean interval between consecutive arrivals over a sliding
window of the last ``window`` intervals; min, max and the population standard deviation are
of the same intervals, in seconds.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RateStats:
    """The statistics printed by ``ros2 topic hz``.

    Parameters
    ----------
    rate : float
        Mean rate in Hz (0.0 when the mean interval is 0).
    min_s, max_s, std_s : float
        Shortest, longest interval and population standard deviation, in seconds.
    window : int
        Number of intervals used.
    """

    rate: float
    min_s: float
    max_s: float
    std_s: float
    window: int

    def format(self) -> str:
        r"""Return the two lines ros2cli prints (without a final newline).

        Returns
        -------
        str
            ``average rate: R\n\tmin: As max: Bs std dev: Cs window: N``.

        Examples
        --------
        >>> RateStats(10.0, 0.1, 0.1, 0.0, 3).format()
        'average rate: 10.000\n\tmin: 0.100s max: 0.100s std dev: 0.00000s window: 3'
        """
        return (f'average rate: {self.rate:.3f}\n\tmin: {self.min_s:.3f}s '
                f'max: {self.max_s:.3f}s std dev: {self.std_s:.5f}s window: {self.window}')


def interval_stats(intervals_ns: np.ndarray) -> RateStats:
    """Compute rate statistics from inter-arrival intervals.

    Parameters
    ----------
    intervals_ns : numpy.ndarray, shape (n,)
        Intervals between consecutive messages in nanoseconds, ``n >= 1``, all ``>= 0``.

    Returns
    -------
    RateStats
        ``rate = 1e9 / mean``, min, max and population standard deviation in seconds.

    Examples
    --------
    >>> s = interval_stats(np.array([1e8, 3e8]))
    >>> [round(v, 9) for v in (s.rate, s.min_s, s.max_s, s.std_s)]
    [5.0, 0.1, 0.3, 0.1]
    """
    arr = np.asarray(intervals_ns, dtype=np.float64)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f'intervals_ns must be a non-empty 1-D array, got shape {arr.shape}')
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError('intervals_ns must be finite and >= 0')
    mean = float(arr.mean())
    rate = 1e9 / mean if mean > 0.0 else 0.0
    return RateStats(rate, float(arr.min()) * 1e-9, float(arr.max()) * 1e-9,
                     float(arr.std()) * 1e-9, int(arr.size))


class RateWindow:
    """Sliding window of inter-arrival intervals.

    Parameters
    ----------
    window : int
        The number of most recent intervals kept, ``>= 1``.

    Examples
    --------
    >>> w = RateWindow(2)
    >>> for t in (0, 100, 300, 600):
    ...     w.add(t)
    >>> list(w.intervals)
    [200, 300]
    """

    def __init__(self, window: int) -> None:
        if isinstance(window, bool) or not isinstance(window, int):
            raise TypeError(f'window must be an int, got {type(window).__name__}')
        if window < 1:
            raise ValueError(f'window must be >= 1, got {window}')
        self.intervals: deque[int] = deque(maxlen=window)
        self.last_ns: int | None = None

    def add(self, stamp_ns: int) -> None:
        """Record one arrival time in nanoseconds (a time going back resets the window)."""
        if self.last_ns is not None and stamp_ns >= self.last_ns:
            self.intervals.append(stamp_ns - self.last_ns)
        elif self.last_ns is not None:
            self.intervals.clear()
        self.last_ns = stamp_ns

    def stats(self) -> RateStats | None:
        """Return the statistics, or None before two arrivals."""
        if not self.intervals:
            return None
        return interval_stats(np.fromiter(self.intervals, dtype=np.float64))


def format_bytes(num_bytes: float, unit: str) -> str:
    """Format a byte count in ``B`` (no decimals), ``KB`` or ``MB`` (two decimals, SI).

    Parameters
    ----------
    num_bytes : float
        The number of bytes.
    unit : {'B', 'KB', 'MB'}
        The unit.

    Returns
    -------
    str
        E.g. ``'17 B'``, ``'1.50 KB'``.

    Examples
    --------
    >>> format_bytes(17.4, 'B'), format_bytes(1500, 'KB'), format_bytes(2.5e6, 'MB')
    ('17 B', '1.50 KB', '2.50 MB')
    """
    scale = {'B': 1.0, 'KB': 1e3, 'MB': 1e6}.get(unit)
    if scale is None:
        raise ValueError(f"unit must be 'B', 'KB' or 'MB', got {unit!r}")
    return f'{num_bytes:.0f} B' if unit == 'B' else f'{num_bytes / scale:.2f} {unit}'


@dataclass(frozen=True)
class BandwidthStats:
    """The statistics printed by ``ros2 topic bw``.

    Parameters
    ----------
    bytes_per_s : float
        Bytes received in the window divided by the time from its first arrival to now.
    count : int
        Messages in the window.
    mean, min_size, max_size : float
        Mean, smallest and largest serialised message size in bytes.
    """

    bytes_per_s: float
    count: int
    mean: float
    min_size: float
    max_size: float

    def format(self) -> str:
        r"""Return the two lines ros2cli prints, all in the unit of the bandwidth.

        The unit is B below 1000 B/s, KB below 1e6 B/s, else MB (SI prefixes).

        Returns
        -------
        str
            ``'<bw>/s from N messages\n\tMessage size mean: M min: A max: B'``.

        Examples
        --------
        >>> BandwidthStats(340.0, 20, 17.0, 16, 18).format()
        '340 B/s from 20 messages\n\tMessage size mean: 17 B min: 16 B max: 18 B'
        """
        unit = 'B' if self.bytes_per_s < 1e3 else 'KB' if self.bytes_per_s < 1e6 else 'MB'
        bw, mean, low, high = (format_bytes(v, unit) for v in (
            self.bytes_per_s, self.mean, self.min_size, self.max_size))
        return (f'{bw}/s from {self.count} messages\n\tMessage size mean: {mean} '
                f'min: {low} max: {high}')


class BandwidthWindow:
    """Sliding window of the arrival times and sizes of the last ``window`` messages.

    Parameters
    ----------
    window : int
        The number of most recent messages kept, ``>= 1``.

    Examples
    --------
    >>> w = BandwidthWindow(2)
    >>> for t, size in ((0, 10), (10**9, 20), (2 * 10**9, 30)):
    ...     w.add(t, size)
    >>> w.stats(3 * 10**9)
    BandwidthStats(bytes_per_s=25.0, count=2, mean=25.0, min_size=20, max_size=30)
    """

    def __init__(self, window: int) -> None:
        if isinstance(window, bool) or not isinstance(window, int):
            raise TypeError(f'window must be an int, got {type(window).__name__}')
        if window < 1:
            raise ValueError(f'window must be >= 1, got {window}')
        self.times: deque[int] = deque(maxlen=window)
        self.sizes: deque[int] = deque(maxlen=window)

    def add(self, stamp_ns: int, size: int) -> None:
        """Record one message of ``size`` bytes received at ``stamp_ns``."""
        if size < 0:
            raise ValueError(f'size must be >= 0, got {size}')
        self.times.append(stamp_ns)
        self.sizes.append(size)

    def stats(self, now_ns: int) -> BandwidthStats | None:
        """Return the statistics at ``now_ns``, or None before two messages.

        A clock that went back before the window's first arrival empties the window.
        """
        if len(self.times) < 2:
            return None
        if now_ns <= self.times[0]:
            self.times.clear()
            self.sizes.clear()
            return None
        total = sum(self.sizes)
        count = len(self.sizes)
        return BandwidthStats(total / ((now_ns - self.times[0]) * 1e-9), count, total / count,
                              min(self.sizes), max(self.sizes))


class DelayWindow:
    r"""Sliding window of header-stamp delays for ``ros2 topic delay``.

    As ros2cli, the first message (and any after the clock went back) only starts the
    window: the delays of the following messages are kept, the last ``window`` of them.

    Parameters
    ----------
    window : int
        The number of most recent delays kept, ``>= 1``.

    Examples
    --------
    >>> w = DelayWindow(10)
    >>> for now, stamp in ((100, 90), (200, 150), (300, 280)):
    ...     w.add(now, stamp)
    >>> list(w.delays)
    [50, 20]
    >>> w.format()
    'average delay: 0.000\n\tmin: 0.000s max: 0.000s std dev: 0.00000s window: 2'
    """

    def __init__(self, window: int) -> None:
        if isinstance(window, bool) or not isinstance(window, int):
            raise TypeError(f'window must be an int, got {type(window).__name__}')
        if window < 1:
            raise ValueError(f'window must be >= 1, got {window}')
        self.delays: deque[int] = deque(maxlen=window)
        self.first_ns: int | None = None
        self.received = 0
        self.reported = 0

    def add(self, now_ns: int, stamp_ns: int) -> None:
        """Record a message stamped ``stamp_ns`` received at ``now_ns`` (both in ns)."""
        self.received += 1
        if self.first_ns is None or self.first_ns > now_ns:
            self.first_ns = now_ns
            self.delays.clear()
            return
        self.delays.append(now_ns - stamp_ns)

    def format(self) -> str | None:
        r"""The lines to print now: the statistics, ``no new messages``, or None (nothing yet).

        Returns
        -------
        str or None
            ``average delay: D\n\tmin: As max: Bs std dev: Cs window: N`` (seconds,
            population standard deviation) when messages came since the last call.
        """
        if not self.delays:
            return None
        if self.received == self.reported:
            return 'no new messages'
        self.reported = self.received
        arr = np.fromiter(self.delays, dtype=np.float64) * 1e-9
        return (f'average delay: {arr.mean():.3f}\n\tmin: {arr.min():.3f}s '
                f'max: {arr.max():.3f}s std dev: {arr.std():.5f}s window: {arr.size}')
