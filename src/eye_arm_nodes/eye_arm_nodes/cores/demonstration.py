"""The master's demonstration playback without ROS (mode ``demonstrate`` of ``master_arm``).

A demonstration is a trajectory sampled in time: normalised commands of a named task
(:func:`rtx_sim.poses.demo_trajectory`), or joint positions (rad, m) received as a
``trajectory_msgs/JointTrajectory``. :class:`Demonstration` plays it from a start time: the
target at a time is the newest sample at or before it (sample and hold); it is done
:data:`END_HOLD` seconds after its last sample, once the arm has had time to reach it.
:func:`with_lead_in` puts an approach before it: from where the arm is to the first sample in a
minimum-jerk move of :data:`APPROACH` s, held until :data:`LEAD_IN` s, as a person brings the
arm to where a task begins (the arm does not jump there, and a follower is not judged on a
jump no one can follow).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rtx_sim import poses

__all__ = ['APPROACH', 'END_HOLD', 'LEAD_IN', 'Demonstration', 'named_demonstration',
           'received_demonstration', 'with_lead_in']

#: Seconds a demonstration holds its last sample before it is done.
END_HOLD = 0.5
#: Seconds of the minimum-jerk approach from the arm's posture to a demonstration's start.
APPROACH = 1.5
#: Seconds from the start of a demonstration with a lead-in to its task's first sample.
LEAD_IN = 2.0


@dataclass(frozen=True)
class Demonstration:
    """A trajectory played from ``start``.

    Parameters
    ----------
    times : numpy.ndarray, shape (p,)
        Sample times (s), increasing; played relative to the first.
    values : numpy.ndarray, shape (p, k)
        The samples: normalised commands, or joint positions when ``joint_space``.
    name : str
        The task's name (``trajectory`` for a received one).
    joint_space : bool
        Whether ``values`` are joint positions (set as targets) rather than commands.
    start : float
        When it starts (s, the clock of :meth:`target`).

    Examples
    --------
    >>> demo = Demonstration(np.array([1.0, 2.0]), np.array([[0.1], [0.2]]), 'x', False, 10.0)
    >>> demo.target(10.5).tolist(), demo.target(11.0).tolist(), demo.done(11.5), demo.done(11.6)
    ([0.1], [0.2], False, True)
    """

    times: np.ndarray
    values: np.ndarray
    name: str
    joint_space: bool
    start: float
    lead_in: float = 0.0

    def __post_init__(self) -> None:
        times = np.asarray(self.times, dtype=float)
        values = np.asarray(self.values, dtype=float)
        if times.ndim != 1 or not len(times) or values.ndim != 2 or \
                len(values) != len(times):
            raise ValueError(f'a demonstration needs times (p >= 1,) and values (p, k), got '
                             f'{times.shape} and {values.shape}')
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(values))) or \
                np.any(np.diff(times) <= 0):
            raise ValueError('demonstration values must be finite and times increasing')
        object.__setattr__(self, 'times', times - times[0])
        object.__setattr__(self, 'values', values)

    @property
    def duration(self) -> float:
        """Time from the first sample to the last (s)."""
        return float(self.times[-1])

    def elapsed(self, now: float) -> float:
        """Seconds since the start."""
        return float(now - self.start)

    def target(self, now: float) -> np.ndarray:
        """The sample to hold at ``now``: the newest at or before it (the first before it)."""
        k = int(np.searchsorted(self.times, self.elapsed(now), side='right')) - 1
        return self.values[min(max(k, 0), len(self.times) - 1)]

    def done(self, now: float) -> bool:
        """Whether it ended: more than :data:`END_HOLD` s past its last sample."""
        return self.elapsed(now) > self.duration + END_HOLD

    def status(self, now: float) -> dict:
        """Name, duration and elapsed time, for the master's status."""
        return {'name': self.name, 'duration': self.duration, 'elapsed': self.elapsed(now),
                'lead_in': self.lead_in}


def with_lead_in(demo: Demonstration, origin: np.ndarray, rate: float) -> Demonstration:
    """``demo`` preceded by the approach from ``origin`` to its first sample.

    Parameters
    ----------
    demo : Demonstration
        Without a lead-in (``ValueError`` otherwise).
    origin : numpy.ndarray, shape (k,)
        Where the arm is, in the demonstration's values (commands or joint positions).
    rate : float
        Samples per second of the approach, > 0.

    Returns
    -------
    Demonstration
        Starting at ``demo.start``: :data:`APPROACH` s of minimum-jerk move from ``origin``,
        the first sample held until :data:`LEAD_IN` s, then ``demo``'s samples;
        ``lead_in`` = :data:`LEAD_IN`.

    Examples
    --------
    >>> demo = Demonstration(np.array([0.0, 1.0]), np.array([[0.5], [0.6]]), 'x', False, 10.0)
    >>> led = with_lead_in(demo, np.array([0.1]), rate=4.0)    # half way at 0.75 s
    >>> led.target(10.0).tolist(), led.target(10.75).tolist(), led.target(11.6).tolist()
    ([0.1], [0.3], [0.5])
    >>> led.target(12.0).tolist(), led.target(13.0).tolist(), led.lead_in, led.duration
    ([0.5], [0.6], 2.0, 3.0)
    """
    if demo.lead_in:
        raise ValueError('the demonstration has a lead-in already')
    origin = np.asarray(origin, dtype=float)
    if origin.shape != demo.values.shape[1:] or not np.all(np.isfinite(origin)):
        raise ValueError(f'origin must be {demo.values.shape[1]} finite values, got '
                         f'{origin.tolist()}')
    if not np.isfinite(rate) or rate <= 0.0:
        raise ValueError(f'rate must be a finite number > 0 Hz, got {rate}')
    steps = max(1, int(round(APPROACH * rate)))
    s = np.arange(steps) / steps
    blend = (s**3 * (10.0 - 15.0 * s + 6.0 * s**2))[:, None]    # minimum jerk, 0 -> 1
    approach = origin * (1.0 - blend) + demo.values[0] * blend
    times = np.concatenate([s * APPROACH, [APPROACH], demo.times + LEAD_IN])
    values = np.vstack([approach, demo.values[:1], demo.values])
    return Demonstration(times, values, demo.name, demo.joint_space, demo.start, LEAD_IN)


def named_demonstration(name: str, scenario: str, rate: float, start: float) -> Demonstration:
    """A named task (``wave``, ``reach``, ``circle``) as normalised commands.

    ``ValueError`` (or ``TypeError``) for a name or a scenario :func:`~rtx_sim.poses.\
demo_trajectory` does not know.
    """
    t, cmds = poses.demo_trajectory(name, scenario=scenario, rate=rate)
    return Demonstration(np.asarray(t), np.asarray(cmds), name, False, start)


def received_demonstration(names: Sequence[str], times: Sequence[float],
                           points: Sequence[Sequence[float]], joints: Sequence[str],
                           limits: np.ndarray, current: np.ndarray,
                           start: float) -> Demonstration:
    """A received joint trajectory, checked, over all of the arm's joints.

    Parameters
    ----------
    names : sequence of str
        The trajectory's joint names (some of ``joints``; others are ignored).
    times : sequence of float
        Each point's time from the start (s).
    points : sequence of sequence of float
        Each point's positions, one per name (rad, m).
    joints : sequence of str
        The arm's joints, in the order of its targets.
    limits : numpy.ndarray, shape (len(joints), 2)
        Each joint's range.
    current : numpy.ndarray, shape (len(joints),)
        Where the arm is: joints the trajectory does not name stay there.
    start : float
        When it starts (s).

    Raises
    ------
    ValueError
        When it names none of ``joints`` or holds no point, a point has too few
        positions, a position is not finite, the times do not increase, or a position
        leaves its joint's range (the drives would refuse it mid-demonstration).

    Examples
    --------
    >>> demo = received_demonstration(['b', 'x'], [0.5, 1.0], [[0.1, 9.0], [0.2, 9.0]],
    ...                               ['a', 'b'], np.array([[-1.0, 1.0], [-1.0, 1.0]]),
    ...                               np.array([0.7, 0.0]), start=0.0)
    >>> demo.values.tolist(), demo.name, demo.joint_space
    ([[0.7, 0.1], [0.7, 0.2]], 'trajectory', True)
    """
    names = list(names)
    named = [n for n in joints if n in names]
    if not named or not len(points):
        raise ValueError(f'trajectory must name some of {list(joints)} and hold points')
    index = [names.index(n) for n in named]
    short = [k for k, p in enumerate(points) if len(p) < len(names)]
    if short:
        raise ValueError(f'trajectory point {short[0]} has {len(points[short[0]])} positions '
                         f'for {len(names)} joint names')
    q = np.array([[p[i] for i in index] for p in points], dtype=float)
    t = np.asarray(times, dtype=float)
    if not np.all(np.isfinite(q)) or np.any(np.diff(t) <= 0):
        raise ValueError('trajectory positions must be finite and times increasing')
    columns = [list(joints).index(n) for n in named]
    low, high = np.asarray(limits, dtype=float)[columns].T
    outside = (q < low) | (q > high)
    if np.any(outside):
        j = int(np.flatnonzero(outside.any(axis=0))[0])
        raise ValueError(f'trajectory positions of {named[j]} leave its range '
                         f'[{low[j]:.4g}, {high[j]:.4g}]')
    full = np.repeat(np.asarray(current, dtype=float)[None], len(t), axis=0)
    full[:, columns] = q
    return Demonstration(t, full, 'trajectory', True, start)
