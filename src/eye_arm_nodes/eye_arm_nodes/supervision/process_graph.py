"""Start a graph of ROS 2 nodes as separate processes and supervise them.

A small replacement for ``ros2 launch`` (launch is not on PyPI): each :class:`NodeSpec`
names an executable installed by an ament package (``<prefix>/lib/<package>/<exe>``, the
``ros2 run`` layout), its node name, parameters and remappings. :class:`ProcessGraph`
starts every node in its own process group, copies each output line to the console with a
``[name] `` prefix and to ``<log_dir>/<name>.log``, watches the processes, stops the whole
graph when a required node dies (or, for a node that asks for it, starts it again) and never
leaves a child behind: stopping escalates SIGINT, SIGTERM, SIGKILL to each process group.

A node may keep a *warm spare*: a second process of the same command that has done its
imports (rclpy, numpy, MuJoCo: most of a Python node's start-up) and waits, without any ROS
context, until the graph needs it. A restart or a respawn then starts the spare instead of a
cold process, and a new spare is started a few seconds later. The child's side of that
protocol is :func:`wait_if_warm_spare`, which ``eye_arm_nodes.nodes.spin.run_node`` calls.

Examples
--------
>>> specs = [NodeSpec('apprentice', 'rtx_driver'),
...          NodeSpec('recorder', 'recorder', parameters={'output': 'run.mcap'},
...               required=False)]
>>> with ProcessGraph(specs) as graph:  # doctest: +SKIP
...     graph.start()
...     graph.run_until(lambda: False, timeout=60.0)
"""
from __future__ import annotations

import atexit
from collections import deque
from collections.abc import Callable, Iterable, Sequence
import logging
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import threading
import time
from typing import IO

from eye_arm_nodes.supervision import dds_ports, fastdds_shm
from eye_arm_nodes.supervision.node_spec import (  # noqa: F401 (re-exported)
    NodeSpec,
    format_parameter,
    resolve_executable,
)
from eye_arm_nodes.supervision.warm_spare import (  # noqa: F401 (re-exported)
    _SPARE_START,
    SPARE_ENV,
    SPARE_READY,
    wait_if_warm_spare,
)

_LOG = logging.getLogger(__name__)

_SUPERVISE_PERIOD = 0.05
#: Seconds between reads of a starting node's DDS ports (until two reads agree).
_PORT_SCAN_PERIOD = 0.25
#: A node that exits sooner than this after its start is not respawned (seconds).
RESPAWN_MIN_UPTIME = 3.0
_TAIL_LINES = 40

class GraphDied(RuntimeError):
    """A required node of a :class:`ProcessGraph` exited.

    Parameters
    ----------
    name : str
        The node that exited.
    returncode : int
        Its exit status (negative: killed by that signal).
    last_lines : list of str
        Its last output lines.
    """

    def __init__(self, name: str, returncode: int, last_lines: Sequence[str]) -> None:
        self.name = name
        self.returncode = returncode
        self.last_lines = list(last_lines)
        tail = '\n'.join(f'  {line}' for line in self.last_lines) or '  (no output)'
        super().__init__(f"required node '{name}' exited with code {returncode}; "
                         f'its last output lines:\n{tail}')


class _Spare:
    """A warm spare of a node: its process, output reader and readiness."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.proc = proc
        self.ready = threading.Event()
        self.started = False
        self.reader: threading.Thread | None = None


class _Child:
    """One running (or finished) process of the graph, and its warm spare."""

    def __init__(self, spec: NodeSpec, command: list[str]) -> None:
        self.spec = spec
        self.command = command
        self.proc: subprocess.Popen | None = None
        self.reader: threading.Thread | None = None
        self.tail: deque[str] = deque(maxlen=_TAIL_LINES)
        self.returncode: int | None = None
        self.expected_exit = False
        self.started_at = 0.0
        self.respawns = 0
        self.spare: _Spare | None = None
        self.spare_due: float | None = None
        # the DDS unicast ports the current process has bound (see dds_ports)
        self.port_range: range | None = None
        self.ports: frozenset[int] = frozenset()
        self.port_scan_due: float | None = None


def _live_groups() -> set[int]:
    """Process group ids that still hold a live (non-zombie) process, from /proc (Linux).

    Zombies are left out: in a container without an init that reaps orphans they would
    stay forever, but they hold no resources and cannot be signalled away.
    """
    groups: set[int] = set()
    try:
        entries = os.listdir('/proc')
    except OSError:
        return groups
    for entry in entries:
        if not entry.isdigit():
            continue
        try:
            with open(f'/proc/{entry}/stat', 'rb') as stat:
                fields = stat.read().rsplit(b')', 1)[-1].split()
        except OSError:
            continue
        # fields[0] is the state, fields[2] the process group id.
        if len(fields) > 2 and fields[0] != b'Z':
            groups.add(int(fields[2]))
    return groups


class ProcessGraph:
    """A supervised set of node processes.

    Parameters
    ----------
    specs : Iterable[NodeSpec]
        The nodes, with unique names; started in this order.
    log_dir : pathlib.Path, optional
        Folder for ``<name>.log`` files (created if missing); no log files if None.
    prefix_output : bool
        Prefix each echoed line with ``[name] `` (True) or echo it unchanged (False).
    echo : bool
        Copy the children's output lines to ``stream``.
    stream : IO[str], optional
        Where to echo, default ``sys.stdout`` at the time of writing.
    stop_timeout : float
        Seconds each stop stage waits when the graph stops itself (a required node died).
    spare_delay : float
        Seconds after a node's start (and after each restart or respawn) before its warm
        spare is started, so that the spare's imports do not slow the node's own start.
    clean_shm : bool
        Remove the Fast DDS shared-memory segments that killed processes left in
        ``/dev/shm`` (see :mod:`eye_arm_nodes.supervision.fastdds_shm`): once after the start,
        and twice after each death of a node (1 s and a few seconds later).

    Notes
    -----
    Each child runs in a new session (own process group, no controlling terminal), with
    stdin from /dev/null and stdout+stderr on one pipe read by a thread. A supervisor thread
    polls the children; when one exits unexpectedly it is respawned if its spec says so,
    else, if it is required, the failure is recorded (see :class:`GraphDied`) and the rest of
    the graph is stopped. It also keeps the warm spares. The supervision is meant for one
    controlling thread (the test or the bringup script).

    A warm spare runs the node's command with ``EYE_ARM_NODES_WARM_SPARE=1`` and stdin on a
    pipe, in its own session; it is stopped with the graph. Its output goes to the node's log
    and console with ``(warm spare)`` before it is started, unchanged after.

    The supervisor also reads which DDS unicast ports each node's process binds (Linux,
    ``/proc``). When a node's process dies or is restarted, the graph binds those ports for
    :data:`eye_arm_nodes.supervision.dds_ports.HOLD_SECONDS`, so that the process started in its
    place takes a fresh DDS participant index instead of the dead one's; other processes would
    keep writing to the dead one's shared-memory port for a second or two (see
    :mod:`eye_arm_nodes.supervision.dds_ports`).
    """

    def __init__(self, specs: Iterable[NodeSpec], log_dir: Path | None = None,
                 prefix_output: bool = True, echo: bool = True,
                 stream: IO[str] | None = None, stop_timeout: float = 10.0,
                 spare_delay: float = 5.0, clean_shm: bool = True) -> None:
        specs = list(specs)
        for spec in specs:
            if not isinstance(spec, NodeSpec):
                raise TypeError(f'specs must be NodeSpec instances, got {type(spec).__name__}')
        names = [s.name for s in specs]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f'node names must be unique, repeated: {duplicates}')
        if not specs:
            raise ValueError('specs must name at least one node')
        if not (isinstance(stop_timeout, (int, float)) and stop_timeout >= 0):
            raise ValueError(f'stop_timeout must be >= 0, got {stop_timeout!r}')
        if not (isinstance(spare_delay, (int, float)) and math.isfinite(spare_delay)
                and spare_delay >= 0):
            raise ValueError(f'spare_delay must be a finite number >= 0, got {spare_delay!r}')
        self._spare_delay = float(spare_delay)
        self._specs = {s.name: s for s in specs}
        self._log_dir = None if log_dir is None else Path(log_dir)
        self._prefix = prefix_output
        self._echo = echo
        self._stream = stream
        self._stop_timeout = float(stop_timeout)
        self._children: dict[str, _Child] = {}
        self._lock = threading.RLock()
        self._output_lock = threading.Lock()
        self._failure: GraphDied | None = None
        self._started = False
        self._stopping = False
        self._stop_event = threading.Event()
        self._supervisor: threading.Thread | None = None
        self._port_hold = dds_ports.PortHold()
        self._clean_shm = bool(clean_shm)
        self._shm_sweeps: list[float] = []   # monotonic times when to sweep /dev/shm

    # ------------------------------------------------------------------ start
    def start(self) -> None:
        """Resolve every executable, then start all nodes.

        Raises
        ------
        ValueError
            If an executable cannot be found (nothing is started then).
        RuntimeError
            If the graph was already started.
        """
        with self._lock:
            if self._started:
                raise RuntimeError('the graph was already started; make a new ProcessGraph')
            commands = {name: [os.fspath(resolve_executable(s.package, s.executable)),
                               *s.arguments()]
                        for name, s in self._specs.items()}
            if self._log_dir is not None:
                self._log_dir.mkdir(parents=True, exist_ok=True)
            self._started = True
            if self._clean_shm:
                self._shm_sweeps.append(time.monotonic())
            try:
                for name, spec in self._specs.items():
                    child = _Child(spec, commands[name])
                    # the node's DDS domain, hence where its unicast ports lie (dds_ports)
                    domain = dds_ports.domain_of(self._environment(child))
                    if domain is not None:
                        child.port_range = dds_ports.unicast_ports(domain)
                    self._children[name] = child
                    self._launch(child)
            except BaseException:
                self._stop_children(self._stop_timeout)
                raise
        self._supervisor = threading.Thread(target=self._supervise, name='graph-supervisor',
                                            daemon=True)
        self._supervisor.start()
        # Children live in their own sessions: without this, a script that forgets stop()
        # would leave them running after it exits.
        atexit.register(self._stop_at_exit)

    def _stop_at_exit(self) -> None:
        self.stop(self._stop_timeout)

    def _environment(self, child: _Child) -> dict[str, str]:
        env = dict(os.environ)
        env.setdefault('PYTHONUNBUFFERED', '1')
        env.setdefault('RCUTILS_COLORIZED_OUTPUT', '0')
        env.update(child.spec.env)
        env.pop(SPARE_ENV, None)
        return env

    def _open_log(self, child: _Child) -> IO[str] | None:
        if self._log_dir is None:
            return None
        return open(self._log_dir / f'{child.spec.name}.log', 'a', encoding='utf-8')

    def _launch(self, child: _Child, use_spare: bool = True) -> None:
        """Start the node: its warm spare if it has a live one (and may), else a new process."""
        spare = child.spare if use_spare else None
        if spare is not None:
            child.spare = None
        warm = spare is not None and self._start_spare(child, spare)
        if not warm:
            if spare is not None:
                self._discard_spare(child, spare, 'it could not be started')
            child.proc = subprocess.Popen(
                child.command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT, env=self._environment(child),
                start_new_session=True, close_fds=True)
            log_file = self._open_log(child)
            if log_file is not None:
                log_file.write(f'--- started pid {child.proc.pid}: {" ".join(child.command)}\n')
                log_file.flush()
            child.reader = threading.Thread(
                target=self._pump, args=(child, child.proc, log_file),
                name=f'graph-output-{child.spec.name}', daemon=True)
            child.reader.start()
        child.returncode = None
        child.expected_exit = False
        child.started_at = time.monotonic()
        child.ports, child.port_scan_due = frozenset(), child.started_at
        child.spare_due = (child.started_at + self._spare_delay
                           if child.spec.warm_spare and child.spare is None else None)
        _LOG.info('started %s (pid %d%s)', child.spec.name, child.proc.pid,
                  ', its warm spare' if warm else '')

    def _spawn_spare(self, child: _Child) -> None:
        """Start a warm spare of ``child`` (it imports, then waits for its start line)."""
        env = self._environment(child)
        env[SPARE_ENV] = '1'
        spare = _Spare(subprocess.Popen(
            child.command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, env=env, start_new_session=True, close_fds=True))
        spare.reader = threading.Thread(
            target=self._pump, args=(child, spare.proc, self._open_log(child), spare),
            name=f'graph-output-{child.spec.name}-spare', daemon=True)
        spare.reader.start()
        child.spare = spare
        _LOG.info('warm spare of %s started (pid %d)', child.spec.name, spare.proc.pid)

    def _start_spare(self, child: _Child, spare: _Spare) -> bool:
        """Hand the node over to its spare; False if the spare has died."""
        if spare.proc.poll() is not None:
            return False
        assert spare.proc.stdin is not None
        log_file = self._open_log(child)
        if log_file is not None:   # before the start line: the node's first lines follow it
            with log_file:
                log_file.write(f'--- started pid {spare.proc.pid} (warm spare): '
                               f'{" ".join(child.command)}\n')
        spare.started = True
        try:
            # a spare still importing reads the line when its imports are done
            spare.proc.stdin.write(_SPARE_START)
            spare.proc.stdin.close()
        except OSError:   # it died just now
            spare.started = False
            return False
        child.proc, child.reader = spare.proc, spare.reader
        return True

    def _discard_spare(self, child: _Child, spare: _Spare, why: str) -> None:
        code = spare.proc.poll()
        if code is None:
            try:
                os.killpg(spare.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            code = spare.proc.wait(timeout=10.0)
        if spare.reader is not None:
            spare.reader.join(timeout=2.0)
        _LOG.warning('warm spare of %s (pid %d, code %d) discarded: %s', child.spec.name,
                     spare.proc.pid, code, why)

    def _pump(self, child: _Child, proc: subprocess.Popen, log_file: IO[str] | None,
              spare: _Spare | None = None) -> None:
        """Copy one child's output lines to the console, its log file and its tail."""
        assert proc.stdout is not None
        try:
            for raw in iter(proc.stdout.readline, b''):
                line = raw.decode('utf-8', errors='replace').rstrip('\r\n')
                if spare is not None and not spare.ready.is_set() and line == SPARE_READY:
                    spare.ready.set()
                    continue
                if spare is not None and not spare.started:
                    line = f'(warm spare) {line}'
                child.tail.append(line)
                if log_file is not None:
                    log_file.write(line + '\n')
                    log_file.flush()
                if self._echo:
                    text = f'[{child.spec.name}] {line}\n' if self._prefix else line + '\n'
                    with self._output_lock:
                        stream = self._stream if self._stream is not None else sys.stdout
                        try:
                            stream.write(text)
                            stream.flush()
                        except (ValueError, OSError):  # stream closed (interpreter exit)
                            pass
        finally:
            proc.stdout.close()
            if log_file is not None:
                log_file.close()

    # ------------------------------------------------------------------ supervision
    def _supervise(self) -> None:
        while not self._stop_event.wait(_SUPERVISE_PERIOD):
            failed = None
            with self._lock:
                if self._stopping:
                    return
                self._port_hold.release_expired()
                self._sweep_shm()
                for name, child in self._children.items():
                    self._keep_spare(child)
                    if child.returncode is not None or child.proc is None:
                        continue
                    code = child.proc.poll()
                    if code is None:
                        self._scan_ports(child)
                        continue
                    child.returncode = code
                    self._hold_ports(child)
                    self._schedule_shm_sweeps()
                    if child.reader is not None:
                        child.reader.join(timeout=1.0)
                    uptime = time.monotonic() - child.started_at
                    _LOG.warning('node %s exited with code %d after %.1f s', name, code, uptime)
                    if child.expected_exit:
                        continue
                    if child.spec.respawn and uptime >= RESPAWN_MIN_UPTIME:
                        child.respawns += 1
                        _LOG.warning('respawning %s (respawn %d)', name, child.respawns)
                        self._launch(child)
                        continue
                    if child.spec.respawn:
                        _LOG.error('node %s exited %.1f s after its start, sooner than %.1f s: '
                                   'not respawned (it would fail again)', name, uptime,
                                   RESPAWN_MIN_UPTIME)
                    if child.spec.required and failed is None and self._failure is None:
                        failed = GraphDied(name, code, list(child.tail))
                if failed is not None:
                    self._failure = failed
                    _LOG.error('%s; stopping the graph', failed)
            if failed is not None:
                self._stop_children(self._stop_timeout)
                return

    def _scan_ports(self, child: _Child, now: bool = False) -> None:
        """Read the DDS ports of a running node when due (or ``now``), until two reads agree."""
        due = child.port_scan_due
        if child.proc is None or child.port_range is None or (
                not now and (due is None or time.monotonic() < due)):
            return
        found = dds_ports.process_udp_ports(child.proc.pid, child.port_range)
        settled = bool(found) and found == child.ports
        if found:
            child.ports = found
        if not now:
            child.port_scan_due = None if settled else time.monotonic() + _PORT_SCAN_PERIOD

    def _hold_ports(self, child: _Child) -> None:
        """Keep the dead process's DDS ports from its replacement (see dds_ports)."""
        if not child.ports:
            return
        assert child.proc is not None   # ports are read from a started process only
        held = self._port_hold.hold(child.ports)
        if held:
            _LOG.info('holding UDP ports %s of %s (pid %d) for %.0f s: its replacement takes '
                      'a fresh DDS participant index', ', '.join(map(str, held)),
                      child.spec.name, child.proc.pid, dds_ports.HOLD_SECONDS)
        child.ports = frozenset()

    def _schedule_shm_sweeps(self) -> None:
        if self._clean_shm:
            now = time.monotonic()
            self._shm_sweeps += [now + 1.0, now + fastdds_shm.MIN_AGE + 1.0]

    def _sweep_shm(self) -> None:
        """Remove stale Fast DDS shared-memory segments when a sweep is due."""
        now = time.monotonic()
        if not self._shm_sweeps or min(self._shm_sweeps) > now:
            return
        self._shm_sweeps = [t for t in self._shm_sweeps if t > now]
        count, size = fastdds_shm.remove_stale_segments()
        if count:
            _LOG.info('removed %d Fast DDS shared-memory segment(s) (%.1f MiB) that killed '
                      'processes had left in %s', count, size / 2**20, fastdds_shm.SHM_DIR)

    def _keep_spare(self, child: _Child) -> None:
        """Start a node's warm spare when due; replace one that died."""
        spare = child.spare
        if spare is not None:
            if spare.proc.poll() is not None:
                child.spare = None
                self._discard_spare(child, spare, 'it exited while waiting; its last lines: '
                                    + ' | '.join(list(child.tail)[-3:]))
                child.spare_due = time.monotonic() + max(self._spare_delay, 10.0)
            return
        if (child.spare_due is not None and time.monotonic() >= child.spare_due
                and child.proc is not None and child.proc.poll() is None):
            child.spare_due = None
            self._spawn_spare(child)

    def _check_failure(self) -> None:
        if self._failure is not None:
            raise self._failure

    def poll(self) -> dict[str, int | None]:
        """Return each node's exit status, None while it runs.

        Returns
        -------
        dict[str, int or None]
            ``{name: returncode}``; negative codes mean killed by that signal.
        """
        with self._lock:
            result: dict[str, int | None] = {}
            for name in self._specs:
                child = self._children.get(name)
                if child is None or child.proc is None:
                    result[name] = None
                    continue
                code = child.proc.poll()
                result[name] = code
            return result

    def dead(self) -> list[str]:
        """Return the names of the nodes whose process has exited (in start order)."""
        return [name for name, code in self.poll().items()
                if code is not None and name in self._children]

    def spare_pid(self, name: str) -> int | None:
        """Return the pid of a node's warm spare once it waits ready, else None.

        Raises
        ------
        ValueError
            If the name is unknown or the graph is not started.
        """
        with self._lock:
            spare = self._child(name).spare
            if spare is None or not spare.ready.is_set() or spare.proc.poll() is not None:
                return None
            return spare.proc.pid

    def ports(self, name: str) -> frozenset[int]:
        """Return the DDS unicast ports a node's current process has bound, as last read.

        Empty until the supervisor has read them (a few tenths of a second after the node's
        DDS participant exists), and where ``/proc`` cannot tell (see
        :mod:`eye_arm_nodes.supervision.dds_ports`).

        Raises
        ------
        ValueError
            If the name is unknown or the graph is not started.
        """
        with self._lock:
            return self._child(name).ports

    def respawns(self, name: str) -> int:
        """Return how many times the graph has respawned a node after it exited."""
        return self._child(name).respawns

    def pid(self, name: str) -> int:
        """Return the process id of a node's current process.

        Raises
        ------
        ValueError
            If the name is unknown or the graph is not started.
        """
        child = self._child(name)
        assert child.proc is not None
        return child.proc.pid

    def cpu_seconds(self) -> dict[str, float]:
        """CPU time (user + system, s) each node's current process has used so far.

        Read from ``/proc/<pid>/stat`` (Linux); a node whose process has ended, or was
        started again (then only its newest process counts), is left out or counted from
        its restart. Processes a node started itself are not included.

        Returns
        -------
        dict[str, float]
            Node name to seconds, for the nodes running now.
        """
        ticks = os.sysconf('SC_CLK_TCK')
        with self._lock:
            pids = {name: child.proc.pid for name, child in self._children.items()
                    if child.proc is not None and child.proc.poll() is None}
        used = {}
        for name, pid in pids.items():
            try:
                stat = Path(f'/proc/{pid}/stat').read_text()
            except OSError:
                continue
            # the command name (2nd field) is in parentheses and may hold spaces
            fields = stat[stat.rindex(')') + 2:].split()
            used[name] = (int(fields[11]) + int(fields[12])) / ticks   # utime, stime
        return used

    def output(self, name: str) -> list[str]:
        """Return the last output lines of a node (up to 40)."""
        return list(self._child(name).tail)

    def _child(self, name: str) -> _Child:
        if name not in self._specs:
            raise ValueError(f'no node {name!r} in the graph; nodes: {sorted(self._specs)}')
        child = self._children.get(name)
        if child is None or child.proc is None:
            raise ValueError(f'node {name!r} is not started; call start() first')
        return child

    def run_until(self, predicate: Callable[[], bool], timeout: float,
                  poll: float = 0.2) -> bool:
        """Wait until ``predicate()`` is true, a required node dies, or the timeout.

        Parameters
        ----------
        predicate : Callable[[], bool]
            Checked every ``poll`` seconds.
        timeout : float
            Seconds to wait at most, >= 0.
        poll : float
            Seconds between checks, > 0.

        Returns
        -------
        bool
            True when the predicate became true, False on timeout.

        Raises
        ------
        GraphDied
            As soon as a required node has exited (with its name and last output lines).
        """
        if not callable(predicate):
            raise TypeError(f'predicate must be callable, got {type(predicate).__name__}')
        if not (isinstance(timeout, (int, float)) and timeout >= 0):
            raise ValueError(f'timeout must be >= 0, got {timeout!r}')
        if not (isinstance(poll, (int, float)) and poll > 0):
            raise ValueError(f'poll must be > 0, got {poll!r}')
        deadline = time.monotonic() + timeout
        while True:
            self._check_failure()
            if predicate():
                return True
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                self._check_failure()
                return False
            time.sleep(min(poll, remaining))

    def wait_ready(self, check: Callable[[], bool], timeout: float) -> bool:
        """Wait until ``check()`` says the graph is ready (e.g. its topics are up).

        Parameters
        ----------
        check : Callable[[], bool]
            Readiness test, called every 0.1 s.
        timeout : float
            Seconds to wait at most, >= 0.

        Returns
        -------
        bool
            True when ready, False on timeout.

        Raises
        ------
        GraphDied
            If a required node exits while waiting.
        """
        return self.run_until(check, timeout, poll=0.1)

    # ------------------------------------------------------------------ stop, restart
    def stop(self, timeout: float = 10.0) -> dict[str, int]:
        """Stop every node: SIGINT, wait, SIGTERM, wait, SIGKILL, to each process group.

        Parameters
        ----------
        timeout : float
            Seconds each of the first two stages waits, >= 0.

        Returns
        -------
        dict[str, int]
            Exit status of every started node (negative: killed by that signal).

        Notes
        -----
        Safe to call more than once, from a signal handler or after the graph stopped by
        itself. After the group leader exits, any process left in its group (a grandchild)
        gets SIGTERM and then SIGKILL too.
        """
        if not (isinstance(timeout, (int, float)) and timeout >= 0):
            raise ValueError(f'timeout must be >= 0, got {timeout!r}')
        self._stop_event.set()
        atexit.unregister(self._stop_at_exit)
        self._stop_children(float(timeout))
        supervisor = self._supervisor
        if supervisor is not None and supervisor is not threading.current_thread():
            supervisor.join(timeout=timeout * 2 + 5.0)
        with self._lock:
            self._port_hold.close()
            return {name: child.proc.returncode
                    for name, child in self._children.items()
                    if child.proc is not None and child.proc.returncode is not None}

    def _stop_children(self, timeout: float) -> None:
        with self._lock:
            self._stopping = True
            children = [c for c in self._children.values() if c.proc is not None]
            spares = [c.spare for c in self._children.values() if c.spare is not None]
            for child in children:
                child.expected_exit = True
                child.spare, child.spare_due = None, None
            for spare in spares:   # a waiting spare exits at the end of its stdin
                try:
                    assert spare.proc.stdin is not None
                    spare.proc.stdin.close()
                except OSError:
                    pass
            self._terminate([c.proc for c in children] + [s.proc for s in spares], timeout)
            for child in children:
                child.returncode = child.proc.returncode
                if child.reader is not None:
                    child.reader.join(timeout=2.0)
            for spare in spares:
                if spare.reader is not None:
                    spare.reader.join(timeout=2.0)

    @staticmethod
    def _terminate(procs: list[subprocess.Popen], timeout: float) -> None:
        """Escalate SIGINT, SIGTERM, SIGKILL over the process groups of ``procs``."""
        groups = {p.pid: p for p in procs}   # each child leads its own group: pgid == pid

        def running() -> list[int]:
            live = _live_groups()
            return [g for g, p in groups.items() if p.poll() is None or g in live]

        pending = running()
        for sig in (signal.SIGINT, signal.SIGTERM):
            if not pending:
                break
            for pgid in pending:
                try:
                    os.killpg(pgid, sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + timeout
            while True:
                pending = running()
                if not pending or time.monotonic() >= deadline:
                    break
                time.sleep(0.05)
        for pgid in pending:
            _LOG.warning('process group %d did not stop on SIGINT and SIGTERM: SIGKILL', pgid)
            try:
                os.killpg(pgid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for proc in groups.values():
            try:
                proc.wait(timeout=10.0)
            except subprocess.TimeoutExpired:
                _LOG.error('process %d survived SIGKILL', proc.pid)

    def restart(self, name: str, use_spare: bool = True) -> None:
        """Kill a node's process group with SIGKILL and start the same spec again.

        The new process is the node's warm spare when it has one (see ``warm_spare`` of
        :class:`NodeSpec`) and ``use_spare`` is true, else a new process.

        Parameters
        ----------
        name : str
            The node; its new pid is :meth:`pid` afterwards.
        use_spare : bool
            False: start a new process even when a warm spare waits (the spare stays).

        Raises
        ------
        ValueError
            If the name is unknown or the graph is not started.
        RuntimeError
            If the graph is stopping or stopped.
        """
        with self._lock:
            child = self._child(name)
            if self._stopping:
                raise RuntimeError(f'cannot restart {name!r}: the graph is stopped')
            assert child.proc is not None
            child.expected_exit = True
            self._scan_ports(child, now=True)
            try:
                os.killpg(child.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            child.proc.wait(timeout=10.0)
            if child.reader is not None:
                child.reader.join(timeout=2.0)
            self._hold_ports(child)
            self._schedule_shm_sweeps()
            _LOG.info('restarting %s (old pid %d, code %d)', name, child.proc.pid,
                      child.proc.returncode)
            self._launch(child, use_spare)

    def __enter__(self) -> ProcessGraph:
        return self

    def __exit__(self, *exc_info: object) -> None:
        if self._started:
            self.stop(self._stop_timeout)


def install_signal_handlers(graph: ProcessGraph, timeout: float = 10.0) -> None:
    """Make SIGINT and SIGTERM stop the graph, then exit with status 130 or 143.

    Parameters
    ----------
    graph : ProcessGraph
        The graph to stop.
    timeout : float
        Seconds each stop stage waits.

    Notes
    -----
    Call from the main thread. The exit status is 128 + the signal number, as a shell
    reports a process ended by that signal.

    Examples
    --------
    >>> graph = ProcessGraph([NodeSpec('apprentice', 'rtx_driver')])
    >>> install_signal_handlers(graph)  # doctest: +SKIP
    """
    if not isinstance(graph, ProcessGraph):
        raise TypeError(f'graph must be a ProcessGraph, got {type(graph).__name__}')

    def handler(signum: int, frame: object) -> None:
        # A second SIGINT/SIGTERM must not cut the stop short (it escalates by itself).
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        _LOG.info('signal %d: stopping the graph', signum)
        graph.stop(timeout)
        sys.exit(128 + signum)

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
