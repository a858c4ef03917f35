"""Faults across the whole main job: a node killed now and then, and the time until it resumed.

``apprentice_scenario --faults`` runs the graph with respawn (each node restarted from its
warm spare when its process dies, as ``bringup --respawn`` does) and a :class:`FaultInjector`
beside it, which kills (SIGKILL) one node of the graph at a time, chosen at random among the
driver, the master, a camera, the neuron and TINMAN, every ``interval`` seconds of wall time
(drawn uniformly) for the whole run. :func:`fault_schedule` is the schedule of a seed, so that
a test can choose a seed whose first faults kill the nodes it wants.

Each fault is logged with three times, in wall seconds from the kill:

* ``respawned``: the supervisor has started a new process for the node (its pid changed);
* ``resumed``: the graph hears the node again, i.e. the job's client receives a message on
  the node's own output topic (:data:`HEARD_TOPICS`: the driver's ``driver_status``, the
  master's ``status``, the camera's ``camera_info``, the neuron's ``master_eye``, TINMAN's
  ``state``) received after the new process was started, so sent by it;
* ``moved``: after that, TINMAN's state (behaviour, progress, status, example counts)
  differs from the last one heard before the kill: the behaviour goes on (None when it did
  not change within :attr:`FaultInjector.moved_within` s, e.g. when TINMAN was idle, waiting
  for a training).

The kills are ROS-free (the ProcessGraph's pids); :func:`subscribe` makes the client's
subscriptions that tell when a node is heard. The injector waits, before each kill, until no
node is dead and the target has run for :data:`MIN_UPTIME` s (a node that dies sooner than
the supervisor's respawn threshold after its start is not respawned).
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
import os
import random
import signal
import threading
import time

#: The nodes a fault may kill, as the fault's kinds; ``camera`` is one of the cameras.
FAULT_KINDS = ('rtx_driver', 'master_arm', 'camera', 'eye_arm_neuron', 'tinman')
#: Seconds a node must have run before it is killed (the respawn threshold is 3 s).
MIN_UPTIME = 4.0
#: The topic that tells the graph hears a node again (cameras: ``/<name>/camera_info``).
HEARD_TOPICS = {'rtx_driver': '/apprentice/driver_status', 'master_arm': '/master/status',
                'eye_arm_neuron': '/eye_arm/master_eye', 'tinman': '/tinman/state'}


def fault_schedule(seed: int, interval: tuple[float, float], cameras: Sequence[str],
                   duration: float = 3600.0) -> list[tuple[float, str]]:
    """The faults of a seed: (seconds after the injector starts, node), up to ``duration``.

    Each gap is uniform in ``interval``; each node is one of :data:`FAULT_KINDS` with equal
    chances, a camera one of ``cameras`` with equal chances.

    Examples
    --------
    >>> faults = fault_schedule(3, (10.0, 20.0), ['human_overhead', 'apprentice_overhead'], 60)
    >>> all(10.0 <= b - a <= 20.0 for (a, _), (b, _) in zip(faults, faults[1:]))
    True
    >>> faults == fault_schedule(3, (10.0, 20.0), ['human_overhead', 'apprentice_overhead'], 60)
    True
    """
    low, high = interval
    if not 0 < low <= high:
        raise ValueError(f'the fault interval must be 0 < low <= high, got {interval}')
    rng = random.Random(seed)
    out: list[tuple[float, str]] = []
    t = rng.uniform(low, high)
    while t <= duration:
        kind = rng.choice(FAULT_KINDS)
        out.append((t, rng.choice(list(cameras)) if kind == 'camera' else kind))
        t += rng.uniform(low, high)
    return out


def parse_interval(text: str) -> tuple[float, float]:
    """``'10,20'`` -> (10.0, 20.0); ``ValueError`` unless 0 < low <= high.

    Examples
    --------
    >>> parse_interval('5,10')
    (5.0, 10.0)
    """
    parts = [float(v) for v in text.split(',')]
    if len(parts) != 2 or not 0 < parts[0] <= parts[1]:
        raise ValueError(f'a fault interval is LOW,HIGH seconds with 0 < LOW <= HIGH, got '
                         f'{text!r}')
    return parts[0], parts[1]


@dataclass
class Fault:
    """One kill: when (wall s since the job started), which node, and its times (s after it)."""

    t: float
    node: str
    pid: int
    phase: str = ''
    respawned: float | None = None
    resumed: float | None = None
    moved: float | None = None
    #: TINMAN's state when the node was killed (not reported)
    state_before: tuple | None = None
    #: monotonic times of the kill and of the respawn (not reported)
    killed_at: float = 0.0
    respawned_at: float | None = None

    def report(self) -> dict:
        """The fault as report data."""
        d = asdict(self)
        for k in ('state_before', 'killed_at', 'respawned_at'):
            d.pop(k)
        return d


class FaultInjector:
    """Kill a node of a running graph now and then, and time each until it is heard again.

    Parameters
    ----------
    graph : ProcessGraph
        The running graph (with respawn).
    schedule : list of (float, str)
        :func:`fault_schedule`: when (s after :meth:`start`) to kill which node.
    t0 : float
        The job's start (``time.monotonic()``); the faults' ``t`` count from it.
    say : callable
        Prints a line (each kill, each resume).
    phase : callable
        The job's step at the time (recorded with each fault).
    moved_within : float
        Seconds after a resume within which TINMAN's state moving is recorded.
    """

    def __init__(self, graph, schedule: list[tuple[float, str]], t0: float,
                 say: Callable[[str], None] = print, phase: Callable[[], str] = lambda: '',
                 moved_within: float = 60.0) -> None:
        self.graph, self.schedule, self.t0 = graph, list(schedule), t0
        self.say, self.phase, self.moved_within = say, phase, moved_within
        self.faults: list[Fault] = []
        self.state: tuple | None = None        # TINMAN's last state, from the client
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._started_at = 0.0

    # ------------------------------------------------------------------ the kills
    def start(self) -> None:
        """Start the schedule now."""
        self._started_at = time.monotonic()
        self._thread = threading.Thread(target=self._run, name='fault-injector', daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """No more faults (the one under way is still timed by the client's messages)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=30.0)

    def _uptime_ok(self, node: str, seen: dict[str, tuple[int, float]]) -> bool:
        try:
            pid = self.graph.pid(node)
        except (ValueError, AssertionError):
            return False
        if seen.get(node, (None,))[0] != pid:
            seen[node] = (pid, time.monotonic())
        return time.monotonic() - seen[node][1] >= MIN_UPTIME

    def _run(self) -> None:
        seen: dict[str, tuple[int, float]] = {}
        for _at, node in self.schedule:      # up since long before the first fault
            if node not in seen:
                try:
                    seen[node] = (self.graph.pid(node), float('-inf'))
                except (ValueError, AssertionError):
                    pass
        for at, node in self.schedule:
            if self._stop.wait(max(0.0, self._started_at + at - time.monotonic())):
                return
            # no node dead and the target up long enough to be respawned
            while not self._stop.is_set() and (self.graph.dead() or not self._uptime_ok(
                    node, seen) or any(f.respawned is None for f in self.faults)):
                self._stop.wait(0.1)
            if self._stop.is_set():
                return
            pid = self.graph.pid(node)
            with self._lock:
                fault = Fault(t=time.monotonic() - self.t0, node=node, pid=pid,
                              phase=self.phase(), state_before=self.state,
                              killed_at=time.monotonic())
                self.faults.append(fault)
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.say(f'fault {len(self.faults)}: killed {node} (pid {pid}) at '
                     f'{fault.t:.1f} s, during {fault.phase or "start-up"}')
            while not self._stop.is_set():     # until the supervisor has a new process
                try:
                    new = self.graph.pid(node)
                except (ValueError, AssertionError):
                    new = pid
                if new != pid and self.graph.poll().get(node) is None:
                    with self._lock:
                        fault.respawned_at = time.monotonic()
                        fault.respawned = fault.respawned_at - fault.killed_at
                    seen[node] = (new, fault.respawned_at)
                    break
                self._stop.wait(0.05)

    # ------------------------------------------------------------------ what is heard
    def heard(self, node: str) -> None:
        """The client received a message on ``node``'s own topic (:data:`HEARD_TOPICS`)."""
        now = time.monotonic()
        with self._lock:
            for fault in self.faults:
                if fault.node == node and fault.resumed is None and \
                        fault.respawned_at is not None and now > fault.respawned_at:
                    fault.resumed = now - fault.killed_at
                    self.say(f'fault {self.faults.index(fault) + 1}: {node} heard again '
                             f'{fault.resumed:.1f} s after the kill (respawned after '
                             f'{fault.respawned:.1f} s)')

    def tinman_state(self, state: tuple) -> None:
        """TINMAN's state as (behaviour, progress, status, n_train, n_test)."""
        now = time.monotonic()
        with self._lock:
            self.state = state
            for fault in self.faults:
                if fault.resumed is not None and fault.moved is None and \
                        now - fault.killed_at - fault.resumed <= self.moved_within and \
                        state != fault.state_before:
                    fault.moved = now - fault.killed_at

    def settled(self) -> bool:
        """Whether every node killed so far has been heard again."""
        with self._lock:
            return all(f.resumed is not None for f in self.faults)

    def respawns(self, nodes: Sequence[str]) -> dict[str, int]:
        """How many times each of ``nodes`` was killed so far."""
        with self._lock:
            return {n: sum(f.node == n for f in self.faults) for n in nodes}

    def report(self) -> list[dict]:
        """Every fault as report data, in order."""
        with self._lock:
            return [f.report() for f in self.faults]


def subscribe(node, injector: FaultInjector, cameras: Sequence[str]) -> list:
    """Subscriptions of ``node`` (the job's client) telling ``injector`` what it hears."""
    from apprentice_msgs.msg import EyeImage, TinmanState
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import CameraInfo
    from std_msgs.msg import String

    subs = [node.create_subscription(String, HEARD_TOPICS['rtx_driver'],
                                     lambda _m: injector.heard('rtx_driver'), 10),
            node.create_subscription(String, HEARD_TOPICS['master_arm'],
                                     lambda _m: injector.heard('master_arm'), 10),
            node.create_subscription(EyeImage, HEARD_TOPICS['eye_arm_neuron'],
                                     lambda _m: injector.heard('eye_arm_neuron'), 10)]

    def on_state(msg) -> None:
        injector.heard('tinman')
        injector.tinman_state((msg.behaviour, round(float(msg.progress), 4), msg.status,
                               int(msg.n_train), int(msg.n_test)))

    subs.append(node.create_subscription(TinmanState, HEARD_TOPICS['tinman'], on_state, 10))
    for camera in cameras:
        subs.append(node.create_subscription(
            CameraInfo, f'/{camera}/camera_info',
            lambda _m, c=camera: injector.heard(c), qos_profile_sensor_data))
    return subs


class Respawned(RuntimeError):
    """A node a call depended on was killed while the call was awaited."""


def surviving(call: Callable[[Callable[[], None]], object], injector: FaultInjector,
              nodes: Sequence[str], settle: Callable[[], None], say: Callable[[str], None],
              retry_on: tuple[type[BaseException], ...] = (), what: str = 'a call',
              attempts: int = 10):
    """Run ``call(tick)`` until no node of ``nodes`` is killed meanwhile; return its result.

    ``tick`` raises :class:`Respawned` once one of ``nodes`` was killed after the call began;
    that, or an exception of ``retry_on`` (a timeout), makes it wait for the graph to resume
    (``settle()``) and call again, up to ``attempts`` times.
    """
    for attempt in range(1, attempts + 1):
        before = injector.respawns(nodes)

        def tick(before=before) -> None:
            now = injector.respawns(nodes)
            if now != before:
                raise Respawned(', '.join(n for n in nodes if now[n] != before[n]) +
                                ' killed')

        try:
            return call(tick)
        except (Respawned, *retry_on) as exc:
            if attempt == attempts:
                raise
            say(f'{what}: {exc}; again once the graph has resumed (attempt {attempt + 1})')
            settle()
    raise AssertionError('unreachable')
