"""Keep a MuJoCo world in step with a clock: the wall clock, or the graph's ``/clock``.

:class:`ClockStepper` steps a world by the time a clock says has passed since its previous
call. A node passes its ROS clock (``node.get_clock()``), so that the world follows the wall
clock by default and the simulated clock of :mod:`eye_arm_nodes.nodes.sim_clock` when the
node's ``use_sim_time`` parameter is true (the ROS convention); without a clock it reads
:func:`time.monotonic`.
"""
from __future__ import annotations

from collections.abc import Callable
import time


class ClockStepper:
    """Step a :class:`rtx_sim.World` by the time elapsed on a clock since the previous call.

    Parameters
    ----------
    world : rtx_sim.World
        Anything with ``control_period`` (s) and ``step(seconds)``.
    max_periods : int
        At most this many control periods per call, so that a stalled process catches up
        gradually instead of freezing in a long burst; the time given up is counted in
        :attr:`skipped`.
    now : callable, optional
        Returns the clock's time in seconds (a node's ROS clock, say). Default
        :func:`time.monotonic`. A clock that goes back (a simulated clock started again)
        restarts the count from its new time.

    Examples
    --------
    >>> class World:
    ...     control_period = 0.01
    ...     def __init__(self):
    ...         self.t = 0.0
    ...     def step(self, seconds):
    ...         self.t += seconds
    >>> clock = [100.0]
    >>> stepper = ClockStepper(World(), now=lambda: clock[0])
    >>> clock[0] += 0.035
    >>> stepper(), round(stepper.world.t, 3)
    (3, 0.03)
    >>> clock[0] += 0.005
    >>> stepper(), round(stepper.world.t, 3)
    (1, 0.04)
    """

    def __init__(self, world, max_periods: int = 10,
                 now: Callable[[], float] | None = None) -> None:
        self.world = world
        self.max_periods = max_periods
        self._clock = now or time.monotonic
        self._last = self._clock()
        self._debt = 0.0
        self.skipped = 0.0

    def __call__(self) -> int:
        """Advance the world; return the number of control periods stepped."""
        now = self._clock()
        elapsed = now - self._last
        self._last = now
        if elapsed < 0.0:          # the clock went back: count afresh from its new time
            self._debt = 0.0
            return 0
        self._debt += elapsed
        period = self.world.control_period
        n = int(self._debt / period + 1e-9)
        if n > self.max_periods:
            self.skipped += (n - self.max_periods) * period
            n = self.max_periods
            self._debt = 0.0
        else:
            self._debt = max(self._debt - n * period, 0.0)
        if n:
            self.world.step(n * period)
        return n


def node_seconds(node) -> Callable[[], float]:
    """A callable giving ``node``'s ROS clock time in seconds (simulated with use_sim_time)."""
    clock = node.get_clock()
    return lambda: clock.now().nanoseconds * 1e-9


#: The former name, kept for its users.
RealTimeStepper = ClockStepper


class ClockPacer:
    """When a simulated clock may advance: never ahead of the graph, nor of a real-time factor.

    The graph's simulated time (``/clock``) advances in steps of ``step`` seconds, as fast as
    the graph keeps up: a step is taken only while every paced topic (the joint states, the
    cameras) has a message stamped no more than its lead plus its own period before the
    clock, so that the slowest of those nodes sets the pace. A *source* topic is stamped with
    its publisher's clock at publishing (a joint state): its lead is ``max_lead``. Any other
    topic is stamped with the time of what it shows (a camera's image, with the joint state
    of the scene it renders), which may lag its publisher's clock by a source's lead, period
    and a step: its lead is :attr:`derived_lead`, larger by those, so that the clock never
    waits for a message that itself waits for the clock. With a ``real_time_factor`` > 0 the
    clock is also never more than that factor faster than the wall clock (1: real time).

    A topic that holds the clock back without a new message for ``stall_timeout`` seconds of
    wall time (its node died, or publishes only now and then) is no longer waited for until
    it has caught up with the clock again. While a topic of ``topics`` has not been heard
    from yet, or is set aside as stalled, the clock runs at most at real time (the graph is
    starting, or a node is down: nothing paces the clock then, and timeouts in simulated
    time must not expire in an instant).

    Parameters
    ----------
    start : float
        Simulated time of the first step (s).
    wall_start : float
        Wall time at ``start`` (s, the clock the caller passes to the methods).
    step : float
        Simulated seconds per step (> 0).
    real_time_factor : float
        At most this many simulated seconds per wall second; 0 for no limit but the graph's.
    max_lead : float
        How far (s) the clock may run ahead of a paced topic's next expected message.
    stall_timeout : float
        Wall seconds after which a topic that holds the clock back is no longer waited for.
    topics : sequence of str
        The paced topics expected; see above.

    Examples
    --------
    >>> pacer = ClockPacer(start=10.0, wall_start=0.0, step=0.01, max_lead=0.02,
    ...                    topics=['/apprentice/joint_states'])
    >>> pacer.wait(0.0)             # nothing heard yet: real time, 0.01 s per step
    0.01
    >>> pacer.observe('/apprentice/joint_states', wall=0.0, stamp=10.0, source=True)
    >>> [round(pacer.advance(0.0), 2) for _ in range(3) if pacer.wait(0.0) == 0.0]
    [10.01, 10.02]
    >>> pacer.blocking(0.0)         # one message, no period known yet: 0.02 s of lead
    ['/apprentice/joint_states']
    >>> pacer.observe('/apprentice/joint_states', wall=0.01, stamp=10.02, source=True)
    >>> pacer.wait(0.01), round(pacer.period('/apprentice/joint_states'), 3)
    (0.0, 0.02)
    """

    #: Intervals a topic's period is estimated from (the largest of the last ones).
    PERIOD_WINDOW = 8
    #: Longest period assumed for a topic (s): slower topics are not waited for beyond this.
    MAX_PERIOD = 0.5
    #: Wall seconds to wait before looking again while a topic holds the clock back.
    POLL = 0.002

    def __init__(self, start: float, wall_start: float, step: float = 0.01,
                 real_time_factor: float = 0.0, max_lead: float = 0.02,
                 stall_timeout: float = 1.0, topics=()) -> None:
        if not step > 0.0:
            raise ValueError(f'step must be > 0 s, got {step}')
        if not real_time_factor >= 0.0:
            raise ValueError('real_time_factor must be >= 0 (0: no limit), got '
                             f'{real_time_factor}')
        self.start = float(start)
        self.time = float(start)
        self.wall_start = float(wall_start)
        self.step = float(step)
        self.real_time_factor = float(real_time_factor)
        self.max_lead = float(max_lead)
        self.stall_timeout = float(stall_timeout)
        self._heard: dict[str, float] = {}      # topic -> stamp of its newest message
        self._source: dict[str, bool] = {}
        self._heard_wall: dict[str, float] = {}
        self._intervals: dict[str, list[float]] = {}
        #: Topics not waited for at present (stalled until they publish again).
        self.stalled: set[str] = set()
        #: How many times each topic was set aside as stalled.
        self.stalls: dict[str, int] = {}
        self.topics = list(topics)
        self._last_step_wall = float(wall_start)

    def observe(self, topic: str, wall: float, stamp: float, source: bool = False) -> None:
        """Count a message of a paced topic, stamped ``stamp`` (s), received at ``wall``.

        ``source``: the topic is stamped with its publisher's clock at publishing (a joint
        state); otherwise with the time of what it shows (an image, stamped with the joint
        state of the scene it renders; an eye, with its image's stamp), which may lag a
        source by the source's own lead and period: such a topic is given
        :attr:`derived_lead` instead of ``max_lead``. Stamps before the clock's start
        (messages published before the first ``/clock``) count as arrivals only.
        """
        self._source[topic] = source
        self._heard_wall.setdefault(topic, wall)
        if stamp < self.start:
            return
        last = self._heard.get(topic)
        if last is not None and stamp <= last:
            return
        if last is not None:
            window = self._intervals.setdefault(topic, [])
            window.append(stamp - last)
            del window[:-self.PERIOD_WINDOW]
        self._heard[topic] = stamp
        self._heard_wall[topic] = wall
        if topic in self.stalled and self.time - stamp <= self._lead(topic):
            self.stalled.discard(topic)     # caught up: waited for again

    def _lead(self, topic: str) -> float:
        lead = self.max_lead if self._source.get(topic) else self.derived_lead
        return lead + self.period(topic)

    @property
    def derived_lead(self) -> float:
        """The lead of a topic stamped with a source's time (s).

        ``max_lead`` plus the largest source period plus one step, and ``max_lead`` again
        as a margin.
        """
        periods = [self.period(t) for t, src in self._source.items() if src]
        return 2.0 * self.max_lead + max(periods, default=0.0) + self.step

    def period(self, topic: str) -> float:
        """The topic's period (s of the clock) as its messages show it (0 before two)."""
        window = self._intervals.get(topic)
        return min(max(window), self.MAX_PERIOD) if window else 0.0

    def blocking(self, wall: float) -> list[str]:
        """The topics that hold the clock back now (newly stalled ones are set aside)."""
        held = []
        for topic, heard in self._heard.items():
            if topic in self.stalled or self.time + self.step - heard <= self._lead(topic) + 1e-9:
                continue
            if wall - self._heard_wall[topic] > self.stall_timeout:
                self.stalled.add(topic)
                self.stalls[topic] = self.stalls.get(topic, 0) + 1
            else:
                held.append(topic)
        return held

    def unpaced(self) -> list[str]:
        """The expected topics that pace nothing now: not heard from yet, or stalled."""
        return [t for t in self.topics if t not in self._heard or t in self.stalled]

    def wait(self, wall: float) -> float:
        """Wall seconds to wait before the next step may be taken (0: take it now)."""
        if self.blocking(wall):
            return self.POLL
        factor = self.real_time_factor
        if self.unpaced():
            factor = min(factor, 1.0) if factor > 0.0 else 1.0
        if factor > 0.0:
            return max(self._last_step_wall + self.step / factor - wall, 0.0)
        return 0.0

    def advance(self, wall: float | None = None) -> float:
        """Take one step (at wall time ``wall``); return the new simulated time (s)."""
        self.time += self.step
        self._last_step_wall = self._last_step_wall + self.step if wall is None else wall
        return self.time

    def real_time_factor_since(self, wall: float) -> float:
        """Simulated seconds per wall second since the start."""
        elapsed = wall - self.wall_start
        return (self.time - self.start) / elapsed if elapsed > 0.0 else 0.0
