"""Tests of eye_arm_nodes.supervision.process_graph with throw-away child programs in a tmp
ament prefix."""
from __future__ import annotations

import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import textwrap
import threading
import time

from hypothesis import given, settings
from hypothesis import strategies as st
import pytest
import yaml

from eye_arm_nodes.supervision import process_graph
from eye_arm_nodes.supervision.process_graph import (
    GraphDied,
    NodeSpec,
    ProcessGraph,
    format_parameter,
    resolve_executable,
)

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
PKG = 'fake_nodes'

PROGRAMS = {
    # Prints its arguments, then waits; exits 0 on SIGINT.
    'talker': """
        import json, os, signal, sys, time
        signal.signal(signal.SIGINT, lambda *a: (print('bye', flush=True), sys.exit(0)))
        print('hello', flush=True)
        print('ARGS ' + json.dumps(sys.argv[1:]), flush=True)
        print('ENV ' + os.environ.get('FAKE_VALUE', '-'), flush=True)
        print('to stderr', file=sys.stderr, flush=True)
        while True:
            time.sleep(0.1)
    """,
    # Prints two lines and exits with CRASH_CODE (default 3), once the file CRASH_AFTER names
    # exists (at once without CRASH_AFTER).
    'crasher': """
        import os, sys, time
        print('boom line 1', flush=True)
        print('boom line 2', flush=True)
        trigger = os.environ.get('CRASH_AFTER')
        deadline = time.monotonic() + 60
        while trigger and not os.path.exists(trigger) and time.monotonic() < deadline:
            time.sleep(0.02)
        sys.exit(int(os.environ.get('CRASH_CODE', '3')))
    """,
    # Ignores SIGINT (and SIGTERM with IGNORE_TERM=1); with SPAWN=1 starts a grandchild that
    # ignores both and prints its pid.
    'stubborn': """
        import os, signal, subprocess, sys, time
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        if os.environ.get('IGNORE_TERM') == '1':
            signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if os.environ.get('SPAWN') == '1':
            code = ('import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); '
                    'signal.signal(signal.SIGTERM, signal.SIG_IGN); time.sleep(600)')
            child = subprocess.Popen([sys.executable, '-c', code])
            print(f'grandchild {child.pid}', flush=True)
        print('ready', flush=True)
        while True:
            time.sleep(0.1)
    """,
    # Waits as a warm spare (with EYE_ARM_NODES_WARM_SPARE=1), then says hello with its pid;
    # with SPARE_FAILS=1 a spare exits before it is ready (a broken spare); with
    # EXIT_AFTER_HELLO=1 it exits after its hello.
    'sparer': """
        import os, signal, sys, time
        from eye_arm_nodes.supervision.process_graph import SPARE_ENV, wait_if_warm_spare
        if os.environ.get(SPARE_ENV) == '1' and os.environ.get('SPARE_FAILS') == '1':
            print('spare cannot start', flush=True)
            sys.exit(5)
        wait_if_warm_spare()
        signal.signal(signal.SIGINT, lambda *a: sys.exit(0))
        print(f'hello {os.getpid()}', flush=True)
        while os.environ.get('EXIT_AFTER_HELLO') != '1':
            time.sleep(0.1)
    """,
    # Burns 0.3 s of CPU, says how much it used (time.process_time), then sleeps.
    'burner': """
        import signal, sys, time
        signal.signal(signal.SIGINT, lambda *a: sys.exit(0))
        while time.process_time() < 0.3:
            pass
        print(f'burnt {time.process_time():.3f}', flush=True)
        while True:
            time.sleep(0.1)
    """,
    # Takes the lowest free participant index of its domain as a DDS participant does (the
    # discovery and user-data unicast ports of the index both free) and prints it.
    'participant': """
        import os, signal, socket, sys, time
        signal.signal(signal.SIGINT, lambda *a: sys.exit(0))
        base = 7400 + 250 * int(os.environ.get('ROS_DOMAIN_ID', '0')) + 10
        for index in range(120):
            socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(2)]
            try:
                for offset, s in enumerate(socks):
                    s.bind(('0.0.0.0', base + 2 * index + offset))
                break
            except OSError:
                for s in socks:
                    s.close()
        print(f'index {index}', flush=True)
        while True:
            time.sleep(0.1)
    """,
}


class Lines:
    """A thread-safe text stream that keeps what was written."""

    def __init__(self) -> None:
        self._parts: list[str] = []
        self._lock = threading.Lock()

    def write(self, text: str) -> int:
        with self._lock:
            self._parts.append(text)
        return len(text)

    def flush(self) -> None:
        pass

    def lines(self) -> list[str]:
        with self._lock:
            return ''.join(self._parts).splitlines()


@pytest.fixture
def prefix(tmp_path, monkeypatch):
    """A tmp ament prefix with package fake_nodes and its executables."""
    root = tmp_path / 'prefix'
    index = root / 'share' / 'ament_index' / 'resource_index' / 'packages'
    index.mkdir(parents=True)
    (index / PKG).write_text('')
    lib = root / 'lib' / PKG
    lib.mkdir(parents=True)
    for name, body in PROGRAMS.items():
        path = lib / name
        path.write_text(f'#!{sys.executable}\n' + textwrap.dedent(body))
        path.chmod(0o755)
    (lib / 'not_executable').write_text('print(1)\n')
    monkeypatch.setenv('AMENT_PREFIX_PATH',
                       f"{root}{os.pathsep}{os.environ.get('AMENT_PREFIX_PATH', '')}")
    return root


def _alive(pid: int) -> bool:
    try:
        with open(f'/proc/{pid}/stat') as stat:
            return stat.read().rsplit(')', 1)[-1].split()[0] != 'Z'
    except FileNotFoundError:
        return False


def _wait(predicate, timeout: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return predicate()


def _spec(name: str, exe: str, **kw) -> NodeSpec:
    return NodeSpec(name=name, executable=exe, package=PKG, **kw)


# ---------------------------------------------------------------- start and output
def test_start_prefixes_output_writes_logs_and_passes_arguments(prefix, tmp_path):
    out = Lines()
    params = {'gain': 2.5, 'count': 3, 'label': "it's 1.0", 'flag': True,
              'names': ['a', 'b c']}
    spec = _spec('talker_one', 'talker', parameters=params, remaps={'/in': '/out'},
                 params_file='/tmp/p.yaml', env={'FAKE_VALUE': 'xyz'})
    with ProcessGraph([spec], log_dir=tmp_path / 'logs', stream=out) as graph:
        graph.start()
        assert graph.run_until(lambda: '[talker_one] to stderr' in out.lines(), timeout=20)
        assert graph.run_until(lambda: any(x.startswith('[talker_one] ENV') for x in out.lines()),
                               timeout=20)
        assert graph.poll() == {'talker_one': None}
        assert graph.dead() == []
        pid = graph.pid('talker_one')
        codes = graph.stop(timeout=10)
    assert codes == {'talker_one': 0}
    assert not _alive(pid)
    lines = out.lines()
    assert '[talker_one] hello' in lines
    assert '[talker_one] bye' in lines
    assert '[talker_one] ENV xyz' in lines
    (args_line,) = [x for x in lines if x.startswith('[talker_one] ARGS ')]
    args = json.loads(args_line[len('[talker_one] ARGS '):])
    assert args[:3] == ['--ros-args', '-r', '__node:=talker_one']
    pairs = [args[i + 1] for i, a in enumerate(args) if a == '-p']
    parsed = {p.split(':=', 1)[0]: yaml.safe_load(p.split(':=', 1)[1]) for p in pairs}
    assert parsed == params
    assert isinstance(parsed['gain'], float) and isinstance(parsed['count'], int)
    assert args[args.index('--params-file') + 1] == '/tmp/p.yaml'
    assert '/in:=/out' in args
    log = (tmp_path / 'logs' / 'talker_one.log').read_text().splitlines()
    assert 'hello' in log and 'to stderr' in log and 'bye' in log


def test_output_without_prefix(prefix):
    out = Lines()
    with ProcessGraph([_spec('plain', 'talker')], prefix_output=False, stream=out) as graph:
        graph.start()
        assert graph.run_until(lambda: 'hello' in out.lines(), timeout=20)
    assert not any(line.startswith('[plain]') for line in out.lines())


def test_cpu_seconds_are_each_nodes_own(prefix):
    """A node that burnt 0.3 s of CPU is counted at least that (its own process_time), one
    that only sleeps far less; a node that has ended is left out."""
    out = Lines()
    specs = [_spec('burner', 'burner'), _spec('sleeper', 'talker', required=False)]
    with ProcessGraph(specs, stream=out) as graph:
        graph.start()
        assert graph.run_until(lambda: any('burnt' in x for x in out.lines()), timeout=30)
        burnt = float(next(x for x in out.lines() if 'burnt' in x).split()[-1])
        cpu = graph.cpu_seconds()
        assert set(cpu) <= {'burner', 'sleeper'} and 'burner' in cpu
        assert cpu['burner'] >= burnt - 0.011           # clock ticks of 10 ms
        assert cpu.get('sleeper', 0.0) < 0.5 * cpu['burner']
        os.kill(graph.pid('sleeper'), signal.SIGKILL)
        assert _wait(lambda: graph.poll()['sleeper'] is not None)
        assert set(graph.cpu_seconds()) == {'burner'}


# ---------------------------------------------------------------- deaths
def test_required_death_stops_the_graph_and_reports_the_output(prefix, tmp_path):
    out = Lines()
    trigger = tmp_path / 'crash_now'
    specs = [_spec('sleeper', 'talker'),
             _spec('crasher', 'crasher', env={'CRASH_AFTER': str(trigger), 'CRASH_CODE': '7'})]
    with ProcessGraph(specs, stream=out, stop_timeout=5.0) as graph:
        graph.start()
        sleeper = graph.pid('sleeper')
        # The sleeper has installed its SIGINT handler once it said hello.
        assert graph.run_until(lambda: '[sleeper] hello' in out.lines(), timeout=30)
        trigger.write_text('')
        with pytest.raises(GraphDied) as info:
            graph.run_until(lambda: False, timeout=60)
        assert info.value.name == 'crasher'
        assert info.value.returncode == 7
        assert info.value.last_lines == ['boom line 1', 'boom line 2']
        assert "required node 'crasher' exited with code 7" in str(info.value)
        assert 'boom line 2' in str(info.value)
        # The supervisor stops the other nodes by itself.
        assert _wait(lambda: graph.poll()['sleeper'] is not None)
        assert graph.poll() == {'sleeper': 0, 'crasher': 7}
        assert graph.dead() == ['sleeper', 'crasher']
        with pytest.raises(GraphDied):
            graph.wait_ready(lambda: True, timeout=1)
        with pytest.raises(RuntimeError, match='the graph is stopped'):
            graph.restart('sleeper')
    assert not _alive(sleeper)


def test_optional_death_leaves_the_others_running(prefix):
    out = Lines()
    specs = [_spec('sleeper', 'talker'), _spec('crasher', 'crasher', required=False)]
    with ProcessGraph(specs, stream=out) as graph:
        graph.start()
        assert graph.run_until(lambda: '[sleeper] hello' in out.lines(), timeout=30)
        assert _wait(lambda: graph.poll()['crasher'] is not None)
        assert graph.poll() == {'sleeper': None, 'crasher': 3}
        assert graph.dead() == ['crasher']
        # Several supervision periods later nothing was raised and sleeper still runs.
        assert graph.run_until(lambda: False, timeout=0.5, poll=0.1) is False
        assert graph.poll()['sleeper'] is None
        assert graph.output('crasher') == ['boom line 1', 'boom line 2']
        codes = graph.stop(timeout=10)
    assert codes == {'sleeper': 0, 'crasher': 3}


# ---------------------------------------------------------------- stop escalation
@pytest.mark.parametrize('ignore_term, expected', [('0', -signal.SIGTERM),
                                                   ('1', -signal.SIGKILL)])
def test_stop_escalates_and_leaves_no_grandchild(prefix, ignore_term, expected):
    out = Lines()
    spec = _spec('stubborn', 'stubborn', env={'IGNORE_TERM': ignore_term, 'SPAWN': '1'})
    graph = ProcessGraph([spec, _spec('polite', 'talker')], stream=out)
    try:
        graph.start()
        assert graph.run_until(lambda: {'[stubborn] ready', '[polite] hello'} <= set(out.lines()),
                               timeout=30)
        (line,) = [x for x in out.lines() if x.startswith('[stubborn] grandchild ')]
        grandchild = int(line.split()[-1])
        assert _alive(grandchild)
        codes = graph.stop(timeout=0.5)
    finally:
        graph.stop(timeout=0.5)
    assert codes == {'stubborn': expected, 'polite': 0}
    assert _wait(lambda: not _alive(grandchild), timeout=10)


def test_stop_is_idempotent_and_exit_on_exception_stops(prefix):
    out = Lines()
    with pytest.raises(KeyError):
        with ProcessGraph([_spec('t', 'talker')], stream=out) as graph:
            graph.start()
            pid = graph.pid('t')
            assert graph.run_until(lambda: '[t] hello' in out.lines(), timeout=20)
            raise KeyError('boom')
    assert not _alive(pid)
    assert graph.stop() == {'t': 0}


# ---------------------------------------------------------------- restart
def test_restart_gives_a_new_pid_without_stopping_the_graph(prefix, tmp_path):
    out = Lines()
    with ProcessGraph([_spec('t', 'talker'), _spec('other', 'talker')], stream=out,
                      log_dir=tmp_path / 'logs') as graph:
        graph.start()
        assert graph.run_until(lambda: out.lines().count('[t] hello') == 1, timeout=20)
        old = graph.pid('t')
        graph.restart('t')
        new = graph.pid('t')
        assert new != old
        assert not _alive(old)
        assert graph.run_until(lambda: out.lines().count('[t] hello') == 2, timeout=20)
        # A restart is not a death: no GraphDied, both nodes run.
        assert graph.run_until(lambda: False, timeout=0.5, poll=0.1) is False
        assert graph.poll() == {'t': None, 'other': None}
    log = (tmp_path / 'logs' / 't.log').read_text()
    assert log.count('--- started pid') == 2 and log.count('hello') == 2
    with pytest.raises(ValueError, match="no node 'x' in the graph"):
        graph.pid('x')


# ---------------------------------------------------------------- respawn, warm spares
def _hellos(out: Lines, name: str) -> list[int]:
    return [int(x.split()[-1]) for x in out.lines() if x.startswith(f'[{name}] hello ')]


def test_a_killed_node_is_respawned_and_the_graph_goes_on(prefix, monkeypatch):
    monkeypatch.setattr(process_graph, 'RESPAWN_MIN_UPTIME', 0.5)
    out = Lines()
    with ProcessGraph([_spec('s', 'sparer', respawn=True), _spec('other', 'talker')],
                      stream=out) as graph:
        graph.start()
        assert graph.run_until(lambda: len(_hellos(out, 's')) == 1, timeout=20)
        first = graph.pid('s')
        time.sleep(0.6)
        os.killpg(first, signal.SIGKILL)   # from outside, as a crash would
        assert graph.run_until(lambda: len(_hellos(out, 's')) == 2, timeout=20)
        second = graph.pid('s')
        assert second != first and _hellos(out, 's') == [first, second]
        assert graph.respawns('s') == 1
        assert graph.poll() == {'s': None, 'other': None}
        assert graph.spare_pid('s') is None     # no warm spare was asked for


def test_a_node_that_dies_at_once_is_not_respawned(prefix):
    out = Lines()
    with ProcessGraph([_spec('crasher', 'crasher', respawn=True)], stream=out,
                      stop_timeout=2.0) as graph:
        graph.start()
        with pytest.raises(GraphDied) as info:
            graph.run_until(lambda: False, timeout=30)
        assert info.value.name == 'crasher' and info.value.returncode == 3
        assert graph.respawns('crasher') == 0


def test_restart_and_respawn_start_the_warm_spare(prefix, tmp_path, monkeypatch):
    monkeypatch.setattr(process_graph, 'RESPAWN_MIN_UPTIME', 0.5)
    out = Lines()
    spec = _spec('s', 'sparer', respawn=True, warm_spare=True)
    with ProcessGraph([spec], stream=out, log_dir=tmp_path / 'logs',
                      spare_delay=0.0) as graph:
        graph.start()
        assert graph.run_until(lambda: graph.spare_pid('s') is not None, timeout=30)
        spare = graph.spare_pid('s')
        assert _hellos(out, 's') == [graph.pid('s')]   # the spare waits: no hello from it
        graph.restart('s', use_spare=False)   # a cold start leaves the spare waiting
        assert graph.pid('s') != spare and graph.spare_pid('s') == spare
        assert graph.run_until(lambda: len(_hellos(out, 's')) == 2, timeout=20)
        graph.restart('s')
        assert graph.pid('s') == spare
        assert graph.run_until(lambda: _hellos(out, 's')[-1:] == [spare], timeout=20)
        # a new spare is made for the next time; a crash (respawn) starts it
        assert graph.run_until(lambda: graph.spare_pid('s') not in (None, spare), timeout=30)
        second_spare = graph.spare_pid('s')
        time.sleep(0.6)
        os.killpg(spare, signal.SIGKILL)
        assert graph.run_until(lambda: _hellos(out, 's')[-1:] == [second_spare], timeout=20)
        assert graph.pid('s') == second_spare and graph.respawns('s') == 1
        assert graph.run_until(lambda: graph.spare_pid('s') not in (None, second_spare),
                               timeout=30)
        waiting = graph.spare_pid('s')
        codes = graph.stop(timeout=5)
    assert codes == {'s': 0}
    assert not _alive(waiting)     # a waiting spare ends with the graph
    log = (tmp_path / 'logs' / 's.log').read_text()
    assert log.count('(warm spare):') == 2 and log.count('--- started pid') == 4
    assert process_graph.SPARE_READY not in log


def _indices(out: Lines, name: str) -> list[int]:
    return [int(x.split()[-1]) for x in out.lines() if x.startswith(f'[{name}] index ')]


def _udp_taken(port: int) -> bool:
    import socket
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.bind(('0.0.0.0', port))
        except OSError:
            return True
    return False


def test_a_replacement_process_takes_a_fresh_participant_index(prefix, monkeypatch):
    """The ports of a killed node stay held, so its replacement does not reuse its index."""
    monkeypatch.setattr(process_graph, 'RESPAWN_MIN_UPTIME', 0.5)
    # a domain no other test of the package uses: five above the session's
    domain = int(os.environ.get('ROS_DOMAIN_ID') or 150) + 5
    base = 7400 + 250 * domain + 10
    out = Lines()
    spec = _spec('p', 'participant', respawn=True, env={'ROS_DOMAIN_ID': str(domain)})
    with ProcessGraph([spec], stream=out) as graph:
        graph.start()
        assert graph.run_until(lambda: len(_indices(out, 'p')) == 1, timeout=20)
        first = _indices(out, 'p')[0]
        first_ports = {base + 2 * first, base + 2 * first + 1}
        assert graph.run_until(lambda: graph.ports('p') == first_ports, timeout=20)
        graph.restart('p', use_spare=False)     # killed by the graph
        assert graph.run_until(lambda: len(_indices(out, 'p')) == 2, timeout=20)
        second = _indices(out, 'p')[1]
        assert second != first
        assert all(_udp_taken(port) for port in first_ports)   # held by the graph
        second_ports = {base + 2 * second, base + 2 * second + 1}
        assert graph.run_until(lambda: graph.ports('p') == second_ports, timeout=20)
        time.sleep(0.6)
        os.killpg(graph.pid('p'), signal.SIGKILL)   # from outside: respawned
        assert graph.run_until(lambda: len(_indices(out, 'p')) == 3, timeout=20)
        assert _indices(out, 'p')[2] not in (first, second)
        assert graph.respawns('p') == 1
    # the graph lets go of every port it held when it stops
    assert not any(_udp_taken(port) for port in first_ports | second_ports)


def test_a_broken_spare_is_discarded_and_the_restart_is_cold(prefix, caplog):
    out = Lines()
    spec = _spec('s', 'sparer', warm_spare=True, env={'SPARE_FAILS': '1'})
    with ProcessGraph([spec], stream=out, spare_delay=0.0) as graph:
        graph.start()
        assert graph.run_until(lambda: '[s] (warm spare) spare cannot start' in out.lines(),
                               timeout=30)
        assert graph.run_until(lambda: 'discarded' in caplog.text, timeout=10)
        assert graph.spare_pid('s') is None
        old = graph.pid('s')
        graph.restart('s')
        assert graph.run_until(lambda: len(_hellos(out, 's')) == 2, timeout=20)
        assert graph.pid('s') != old and graph.poll() == {'s': None}


@pytest.mark.parametrize('stdin, said_hello', [(b'start\n', True), (b'', False),
                                               (b'stop\n', False)])
def test_a_warm_spare_starts_only_on_its_start_line(prefix, stdin, said_hello):
    program = prefix / 'lib' / PKG / 'sparer'
    env = dict(os.environ, **{process_graph.SPARE_ENV: '1', 'EXIT_AFTER_HELLO': '1'})
    done = subprocess.run([str(program)], input=stdin, capture_output=True, env=env,
                          timeout=60)
    lines = done.stdout.decode().splitlines()
    assert lines[0] == process_graph.SPARE_READY
    assert any(x.startswith('hello ') for x in lines) is said_hello
    if not said_hello:
        assert done.returncode == 0 and done.stderr == b''


def test_without_the_spare_flag_a_node_starts_at_once():
    env = {k: v for k, v in os.environ.items() if k != process_graph.SPARE_ENV}
    code = ('from eye_arm_nodes.supervision.process_graph import wait_if_warm_spare; '
            'wait_if_warm_spare(); print("started")')
    done = subprocess.run([sys.executable, '-c', code], stdin=subprocess.DEVNULL,
                          capture_output=True, env=env, timeout=60)
    assert done.stdout.decode().split() == ['started']


# ---------------------------------------------------------------- errors
def test_missing_executable_and_package_errors(prefix):
    with pytest.raises(ValueError, match=(
            r"executable 'nope' of package 'fake_nodes' not found: .*lib/fake_nodes/nope "
            r'does not exist; the package installs: burner, crasher, participant, sparer, '
            r'stubborn, talker')):
        resolve_executable(PKG, 'nope')
    with pytest.raises(ValueError, match='not_executable is not executable'):
        resolve_executable(PKG, 'not_executable')
    with pytest.raises(ValueError, match="package 'no_such_pkg_q' is not in the ament index"):
        resolve_executable('no_such_pkg_q', 'x')
    assert resolve_executable(PKG, 'talker') == prefix / 'lib' / PKG / 'talker'
    graph = ProcessGraph([_spec('a', 'talker'), _spec('b', 'nope')])
    with pytest.raises(ValueError, match="executable 'nope'"):
        graph.start()
    assert graph.poll() == {'a': None, 'b': None}   # nothing was started
    with pytest.raises(ValueError, match="node 'a' is not started"):
        graph.pid('a')


def test_spec_and_graph_validation():
    with pytest.raises(ValueError, match="NodeSpec.name must be a valid ROS node name"):
        NodeSpec('bad-name', 'talker')
    with pytest.raises(ValueError, match="NodeSpec.executable must be a non-empty str"):
        NodeSpec('a', '')
    with pytest.raises(ValueError, match='not a path'):
        NodeSpec('a', 'lib/talker')
    with pytest.raises(TypeError, match='parameter values must be bool, int, float, str'):
        NodeSpec('a', 'talker', parameters={'x': {'nested': 1}})
    with pytest.raises(TypeError, match='NodeSpec.required must be a bool'):
        NodeSpec('a', 'talker', required='yes')
    with pytest.raises(TypeError, match='NodeSpec.warm_spare must be a bool'):
        NodeSpec('a', 'talker', warm_spare=1)
    with pytest.raises(ValueError, match='spare_delay must be a finite number >= 0'):
        ProcessGraph([NodeSpec('a', 'x')], spare_delay=float('nan'))
    with pytest.raises(TypeError, match='remaps and env must map non-empty str to str'):
        NodeSpec('a', 'talker', env={'X': 1})
    with pytest.raises(ValueError, match=r"node names must be unique, repeated: \['a'\]"):
        ProcessGraph([NodeSpec('a', 'x'), NodeSpec('a', 'y')])
    with pytest.raises(TypeError, match='specs must be NodeSpec instances, got str'):
        ProcessGraph(['a'])
    with pytest.raises(ValueError, match='timeout must be >= 0, got -1'):
        ProcessGraph([NodeSpec('a', 'x')]).run_until(lambda: True, timeout=-1)


# ---------------------------------------------------------------- parameter text
@settings(max_examples=60, deadline=None)
@given(st.one_of(
    st.booleans(), st.integers(-2**62, 2**62),
    st.floats(allow_nan=False, width=64), st.sampled_from([1e20, -3e-300, 5e-324]),
    st.text(alphabet=st.characters(blacklist_categories=('Cs', 'Cc')), max_size=20),
    st.lists(st.text(alphabet='abc xyz:#\'"-', max_size=5), min_size=1, max_size=4),
    st.lists(st.floats(allow_nan=False, allow_infinity=False), min_size=1, max_size=4)))
def test_format_parameter_round_trips_through_yaml(value):
    parsed = yaml.safe_load(format_parameter(value))
    assert parsed == value
    assert type(parsed) is type(value)


def test_format_parameter_special_cases():
    assert format_parameter(1.0) == '1.0'
    assert format_parameter(1e20) == '1.0e+20'
    assert format_parameter(-2.5e-07) == '-2.5e-07'
    assert yaml.safe_load(format_parameter(1e20)) == 1e20
    assert format_parameter([1, 2.5]) == '[1.0, 2.5]'
    assert format_parameter('true') == "'true'"
    assert format_parameter(float('nan')) == '.nan'
    with pytest.raises(ValueError, match='an empty list parameter has no type'):
        format_parameter([])
    with pytest.raises(TypeError, match='list parameters must hold one type'):
        format_parameter(['a', 1])
    with pytest.raises(ValueError, match='cannot hold line breaks'):
        format_parameter('a\nb')


# ---------------------------------------------------------------- signal handlers
SUPERVISOR = """
import sys
from eye_arm_nodes.supervision.process_graph import NodeSpec, ProcessGraph, install_signal_handlers
graph = ProcessGraph([NodeSpec('t', 'talker', package='fake_nodes'),
                      NodeSpec('s', 'stubborn', package='fake_nodes')], stop_timeout=1.0)
graph.start()
install_signal_handlers(graph, timeout=1.0)
graph.run_until(lambda: sum(l.startswith('ready') for l in graph.output('s')) > 0, 30)
print('PIDS', graph.pid('t'), graph.pid('s'), flush=True)
graph.run_until(lambda: False, timeout=120)
"""


@pytest.mark.parametrize('sig, code', [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_signal_handlers_stop_the_graph_and_exit(prefix, tmp_path, sig, code):
    script = tmp_path / 'supervisor.py'
    script.write_text(SUPERVISOR)
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([str(PACKAGE_ROOT), env.get('PYTHONPATH', '')])
    proc = subprocess.Popen([sys.executable, str(script)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        pids: list[int] = []
        for line in proc.stdout:
            if line.startswith('PIDS '):
                pids = [int(x) for x in line.split()[1:]]
                break
        assert pids, 'the supervisor script did not start its graph'
        assert all(_alive(p) for p in pids)
        proc.send_signal(sig)
        assert proc.wait(timeout=30) == code
        assert _wait(lambda: not any(_alive(p) for p in pids), timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)


def test_rcl_parses_the_arguments_to_the_same_typed_values():
    import rclpy
    from rclpy.context import Context

    params = {'gain': 2.5, 'big': 1e20, 'count': -3, 'label': "it's 1.0", 'word': 'true',
              'flag': False, 'names': ['a', 'b c'], 'weights': [1.0, 2.0], 'ids': [1, 2]}
    spec = NodeSpec('parsed_node', 'talker', parameters=params, remaps={'/in': '/out'})
    context = Context()
    rclpy.init(args=['prog', *spec.arguments()], context=context,
               domain_id=min(os.getpid() % 100 + 131, 232))
    try:
        node = rclpy.create_node('placeholder', context=context,
                                 automatically_declare_parameters_from_overrides=True)
        assert node.get_name() == 'parsed_node'
        got = {name: node.get_parameter(name).value for name in params}
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    assert {k: list(v) if isinstance(v, (list, tuple)) or hasattr(v, 'tolist') else v
            for k, v in got.items()} == params
    assert isinstance(got['big'], float) and isinstance(got['count'], int)
    assert isinstance(got['word'], str) and isinstance(got['label'], str)


FORGETFUL = """
from eye_arm_nodes.supervision.process_graph import NodeSpec, ProcessGraph
graph = ProcessGraph([NodeSpec('t', 'talker', package='fake_nodes')], stop_timeout=2.0)
graph.start()
graph.run_until(lambda: 'hello' in graph.output('t'), 30)
print('PIDS', graph.pid('t'), flush=True)
"""


def test_a_script_that_forgets_stop_leaves_no_child(prefix, tmp_path):
    script = tmp_path / 'forgetful.py'
    script.write_text(FORGETFUL)
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([str(PACKAGE_ROOT), env.get('PYTHONPATH', '')])
    result = subprocess.run([sys.executable, str(script)], env=env, capture_output=True,
                            text=True, timeout=60, check=False)
    assert result.returncode == 0, result.stdout + result.stderr
    (line,) = [x for x in result.stdout.splitlines() if x.startswith('PIDS ')]
    pid = int(line.split()[1])
    assert _wait(lambda: not _alive(pid), timeout=10)
    assert '[t] bye' in result.stdout   # it was stopped with SIGINT, not left behind
