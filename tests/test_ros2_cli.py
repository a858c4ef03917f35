"""System test of the ``ros2`` command the workspace ships (``tools/ros2cli_lite``).

Everything goes through ``ros2`` processes started with ``subprocess``: a throw-away ament
prefix made at test time holds a small node of our own (``tests/fixtures/ros2cli``), which
``ros2 run`` starts once per module with ``-p``, ``-r`` and ``--params-file``; then the
``topic``, ``service``, ``param``, ``node``, ``pkg`` and ``interface`` verbs are exercised
against it, and bad inputs are checked for their one-line messages and exit codes.

A second, hidden node (``_hidden_fixture``, written out at test time) checks how hidden
nodes, topics and services are treated. Expectations come from ros2cli Jazzy's documented
behaviour (its verbs' help and tests): signal exit codes 2 / 15, silent ``type`` misses,
"Unknown package" / "Package not found", exit 0 after a refused ``param set`` or an echo
``--timeout`` without message, the ``default`` QoS profile of ``pub``.

The same cases run against a real ros2cli where one is installed (``/opt/ros/<distro>``
sourced or sourceable, or a ``ros2`` on PATH that is not ros2cli_lite and can import
``ros2cli``); elsewhere that parametrisation is skipped with the reason. Cases that check a
ros2cli_lite extension or message are skipped for the real ros2cli.

Discovery is waited for by polling with generous timeouts; nothing asserts on durations.
The child processes use their own ``ROS_DOMAIN_ID`` (from the pid) and localhost discovery.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
import glob
import json
import os
from pathlib import Path
import queue
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

import pytest
import yaml

pytestmark = pytest.mark.system

FIXTURES = Path(__file__).resolve().parent / 'fixtures' / 'ros2cli'
PACKAGE = 'ros2cli_fixture'
# offset 15 of the session's domains (tests/conftest.py); 89 when run alone
DOMAIN_ID = str(int(os.environ.get('ROS_DOMAIN_ID') or 74) + 15)
CALL_TIMEOUT = 60.0
DISCOVERY_TIMEOUT = 40.0


@dataclass
class Ros2:
    """One ``ros2`` implementation under test and how to run it."""

    name: str
    executable: str
    env: dict[str, str]
    python: str
    lite: bool
    prefix: Path | None = None
    procs: list[subprocess.Popen] = field(default_factory=list)

    def child_env(self) -> dict[str, str]:
        env = dict(self.env)
        env['ROS_DOMAIN_ID'] = DOMAIN_ID
        env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        env.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
        env['PYTHONUNBUFFERED'] = '1'
        if self.prefix is not None:
            parts = [str(self.prefix)] + [
                p for p in env.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
            env['AMENT_PREFIX_PATH'] = os.pathsep.join(parts)
        return env

    def run(self, *args: str, timeout: float = CALL_TIMEOUT) -> subprocess.CompletedProcess:
        """Run ``ros2 <args>`` to completion and return its result (text output)."""
        return subprocess.run([self.executable, *args], env=self.child_env(),
                              capture_output=True, text=True, timeout=timeout, check=False)

    def start(self, *args: str, stdout=subprocess.PIPE) -> subprocess.Popen:
        """Start ``ros2 <args>`` in the background, in its own process group."""
        proc = subprocess.Popen([self.executable, *args], env=self.child_env(), text=True,
                                stdout=stdout, stderr=subprocess.STDOUT,
                                start_new_session=True)
        self.procs.append(proc)
        return proc


def interrupt(proc: subprocess.Popen, sig: int = signal.SIGINT) -> None:
    """Send ``sig`` to the process group of ``proc``, as Ctrl-C in a terminal does."""
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        pass


def stop(proc: subprocess.Popen) -> None:
    """Interrupt a background process group; kill it if it does not end."""
    if proc.poll() is None:
        interrupt(proc)
        try:
            proc.wait(timeout=20)
            return
        except subprocess.TimeoutExpired:
            pass
    interrupt(proc, signal.SIGKILL)
    proc.wait(timeout=10)


def _is_lite_script(path: str) -> bool:
    try:
        head = Path(path).read_text(errors='replace')[:4000]
    except OSError:
        return False
    return 'ros2cli_lite' in head


def _lite() -> Ros2 | str:
    exe = Path(sys.executable).parent / 'ros2'
    if not exe.exists() or not _is_lite_script(str(exe)):
        return ('ros2cli_lite is not installed next to this Python: pip install --no-deps '
                '--no-build-isolation -e tools/ros2cli_lite')
    return Ros2('ros2cli_lite', str(exe), dict(os.environ), sys.executable, lite=True)


def _sourced_env(setup: str) -> dict[str, str] | None:
    try:
        out = subprocess.run(['bash', '-c', f'source "{setup}" >/dev/null 2>&1 && env -0'],
                             capture_output=True, timeout=60, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    pairs = (item.split(b'=', 1) for item in out.split(b'\0') if b'=' in item)
    return {k.decode(): v.decode(errors='replace') for k, v in pairs}


def _real() -> Ros2 | str:
    candidates: list[tuple[str, dict[str, str]]] = []
    on_path = shutil.which('ros2')
    if on_path and not _is_lite_script(on_path):
        candidates.append((on_path, dict(os.environ)))
    for setup in sorted(glob.glob('/opt/ros/*/setup.bash')):
        exe = str(Path(setup).parent / 'bin' / 'ros2')
        if Path(exe).exists():
            env = _sourced_env(setup)
            if env is not None:
                candidates.append((exe, env))
    for exe, env in candidates:
        python = shutil.which('python3', path=env.get('PATH')) or 'python3'
        probe = subprocess.run([python, '-c', 'import ros2cli, rclpy'], env=env,
                               capture_output=True, timeout=60, check=False)
        if probe.returncode == 0:
            return Ros2('ros2cli', exe, env, python, lite=False)
    return 'no real ros2cli found (no /opt/ros/*/bin/ros2, no importable ros2cli on PATH)'


@pytest.fixture(scope='module', params=['ros2cli_lite', 'ros2cli'])
def ros2(request, tmp_path_factory) -> Ros2:
    """The implementation under test, with the throw-away ament prefix installed."""
    impl = _lite() if request.param == 'ros2cli_lite' else _real()
    if isinstance(impl, str):
        pytest.skip(impl)
    prefix = tmp_path_factory.mktemp(f'prefix_{impl.name}')
    index = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages'
    index.mkdir(parents=True)
    (index / PACKAGE).write_text('')
    (prefix / 'share' / PACKAGE).mkdir(parents=True)
    lib = prefix / 'lib' / PACKAGE
    lib.mkdir(parents=True)
    for name in ('fixture_talker', 'fixture_exit'):
        script = lib / name
        script.write_text(f'#!{impl.python}\n' + (FIXTURES / f'{name}.py').read_text())
        script.chmod(0o755)
    impl.prefix = prefix
    yield impl
    for proc in impl.procs:
        stop(proc)
    impl.run('daemon', 'stop')     # both spawn one on the first graph verb


def wait_until(probe: Callable[[], object], what: str,
               timeout: float = DISCOVERY_TIMEOUT) -> object:
    """Poll ``probe`` until it returns something truthy; fail with ``what`` on timeout."""
    end = time.monotonic() + timeout
    last = None
    while time.monotonic() < end:
        last = probe()
        if last:
            return last
        time.sleep(0.2)
    pytest.fail(f'timed out after {timeout} s waiting for {what}')


def assert_clean_error(result: subprocess.CompletedProcess, *fragments: str) -> None:
    """The command failed with the fragments in its output and without a traceback."""
    text = result.stdout + result.stderr
    assert result.returncode != 0, text
    assert 'Traceback' not in text, text
    for fragment in fragments:
        assert fragment in text, (fragment, text)


@pytest.fixture(scope='module')
def talker(ros2: Ros2, tmp_path_factory) -> subprocess.Popen:
    """The fixture node, started once per module with ``ros2 run`` and ROS arguments."""
    log = tmp_path_factory.mktemp('talker') / 'talker.log'
    with open(log, 'w') as out:
        proc = ros2.start('run', PACKAGE, 'fixture_talker', '--ros-args',
                          '-p', 'greeting:=howdy', '-p', 'rate_hz:=20.0',
                          '-r', 'chatter:=talk',
                          '--params-file', str(FIXTURES / 'params.yaml'), stdout=out)
    wait_until(lambda: proc.poll() is not None or '/fixture_talker' in
               ros2.run('node', 'list').stdout.split(), 'the fixture node in `node list`')
    assert proc.poll() is None, log.read_text()
    yield proc
    stop(proc)


# ----------------------------------------------------------------------------- run

def test_run_remaps_topic_and_sets_parameters(ros2, talker):
    topics = wait_until(lambda: (r := ros2.run('topic', 'list')).returncode == 0
                        and '/talk' in r.stdout.split() and r.stdout, 'the remapped /talk')
    assert '/chatter' not in topics.split()
    assert ros2.run('param', 'get', '/fixture_talker', 'greeting').stdout.strip() == \
        'String value is: howdy'
    assert ros2.run('param', 'get', '/fixture_talker', 'rate_hz').stdout.strip() == \
        'Double value is: 20.0'
    assert ros2.run('param', 'get', '/fixture_talker', 'label').stdout.strip() == \
        'String value is: from_file'


def test_run_passes_arguments_and_exit_code(ros2):
    result = ros2.run('run', PACKAGE, 'fixture_exit', '7', 'a b', '--ros-args', '-p', 'x:=1')
    assert result.returncode == 7, result.stderr
    # (ros2cli adds a line about the failure exit code after the node's own output)
    assert json.loads(result.stdout.splitlines()[0]) == {
        'argv': ['7', 'a b', '--ros-args', '-p', 'x:=1'], 'prefix': None}


def test_run_prefix_option(ros2):
    result = ros2.run('run', '--prefix', 'env FIXTURE_PREFIX_SEEN=1', PACKAGE, 'fixture_exit',
                      '0')
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.splitlines()[0]) == {'argv': ['0'], 'prefix': '1'}


def test_run_signal_reaches_the_node(ros2, tmp_path):
    log = tmp_path / 'sig.log'
    with open(log, 'w') as out:
        proc = ros2.start('run', PACKAGE, 'fixture_talker', '--ros-args',
                          '-r', '__node:=signal_talker', '-r', 'chatter:=signal_chatter',
                          stdout=out)
    wait_until(lambda: proc.poll() is not None or '/signal_talker' in
               ros2.run('node', 'list').stdout.split(), 'the second node in `node list`')
    assert proc.poll() is None, log.read_text()
    if ros2.lite:
        # `ros2 run` has become the node: SIGTERM to that one pid reaches the node itself.
        proc.send_signal(signal.SIGTERM)
    else:
        interrupt(proc)  # ros2cli runs the node as a child: Ctrl-C reaches the whole group
    assert proc.wait(timeout=30) == 0
    assert 'fixture_talker: shutdown' in log.read_text()
    wait_until(lambda: '/signal_talker' not in ros2.run('node', 'list').stdout.split(),
               'the stopped node to leave the graph')


# ----------------------------------------------------------------------------- topic

def test_topic_list_with_types(ros2, talker):
    wanted = {'/talk [std_msgs/msg/String]', '/numbers [std_msgs/msg/Float64MultiArray]',
              '/fixture_in [std_msgs/msg/String]'}
    wait_until(lambda: (r := ros2.run('topic', 'list', '-t')).returncode == 0
               and wanted <= set(r.stdout.splitlines()), 'the node topics in `topic list -t`')


def test_topic_type_and_info(ros2, talker):
    assert ros2.run('topic', 'type', '/talk').stdout.strip() == 'std_msgs/msg/String'
    info = ros2.run('topic', 'info', '/talk')
    assert info.returncode == 0, info.stderr
    assert info.stdout.splitlines()[:2] == ['Type: std_msgs/msg/String', 'Publisher count: 1']
    verbose = ros2.run('topic', 'info', '-v', '/talk').stdout
    assert 'Node name: fixture_talker' in verbose
    assert 'Endpoint type: PUBLISHER' in verbose


def test_topic_echo_once(ros2, talker):
    for args in (('/talk',), ('/talk', 'std_msgs/msg/String'), ('/talk', 'std_msgs/String')):
        result = ros2.run('topic', 'echo', *args, '--once')
        assert result.returncode == 0, result.stderr
        assert re.fullmatch(r'data: howdy \d+\n---\n', result.stdout), result.stdout


def test_topic_echo_field(ros2, talker):
    result = ros2.run('topic', 'echo', '/talk', 'std_msgs/msg/String', '--once',
                      '--field', 'data')
    assert result.returncode == 0, result.stderr
    assert re.fullmatch(r'howdy \d+\n---\n', result.stdout), result.stdout


def test_topic_echo_truncates_long_arrays(ros2, talker):
    cut = ros2.run('topic', 'echo', '/numbers', '--once', '--truncate-length', '3')
    assert cut.returncode == 0, cut.stderr
    doc = yaml.safe_load(cut.stdout.split('---')[0])
    assert doc['data'] == [0.0, 1.0, 2.0, '...']
    default = yaml.safe_load(ros2.run('topic', 'echo', '/numbers', '--once').stdout
                             .split('---')[0])
    assert default['data'] == [float(i) for i in range(128)] + ['...']
    noarr = yaml.safe_load(ros2.run('topic', 'echo', '/numbers', '--once', '--no-arr').stdout
                           .split('---')[0])
    assert noarr['data'] == '<sequence type: double, length: 200>'


def test_topic_pub_reaches_the_node(ros2, talker):
    result = ros2.run('topic', 'pub', '--once', '/fixture_in', 'std_msgs/msg/String',
                      '{data: from_cli}')
    assert result.returncode == 0, result.stdout + result.stderr
    assert "publishing #1: std_msgs.msg.String(data='from_cli')" in result.stdout
    call = ros2.run('service', 'call', '/fixture_talker/last_received',
                    'std_srvs/srv/Trigger')
    assert "message='from_cli'" in call.stdout, call.stdout + call.stderr


def test_topic_pub_times(ros2, talker):
    result = ros2.run('topic', 'pub', '-t', '3', '-r', '20', '/fixture_in', 'std_msgs/String',
                      'data: three')
    assert result.returncode == 0, result.stdout + result.stderr
    assert re.findall(r'publishing #(\d+)', result.stdout) == ['1', '2', '3']


def read_lines_until(proc: subprocess.Popen, done: Callable[[list[str]], bool],
                     timeout: float = DISCOVERY_TIMEOUT) -> list[str]:
    """Collect the output lines of a running process until ``done(lines)`` or timeout."""
    found: queue.Queue = queue.Queue()
    reader = threading.Thread(target=lambda: [found.put(line) for line in proc.stdout],
                              daemon=True)
    reader.start()
    lines: list[str] = []
    end = time.monotonic() + timeout
    while not done(lines) and (left := end - time.monotonic()) > 0:
        try:
            lines.append(found.get(timeout=min(left, 0.5)).rstrip('\n'))
        except queue.Empty:
            if proc.poll() is not None and found.empty():
                break
    return lines


def test_topic_hz_prints_consistent_statistics(ros2, talker):
    proc = ros2.start('topic', 'hz', '/talk')
    try:
        lines = read_lines_until(proc, lambda lines: bool(lines) and lines[-1].startswith(
            '\tmin:') and any(x.startswith('average rate:') for x in lines))
    finally:
        stop(proc)
    lines = [x for x in lines if x.startswith(('average rate:', '\tmin:'))]
    assert len(lines) >= 2, lines
    rate = float(re.fullmatch(r'average rate: (\d+\.\d{3})', lines[-2]).group(1))
    stats = re.fullmatch(r'\tmin: (\d+\.\d{3})s max: (\d+\.\d{3})s std dev: (\d+\.\d{5})s '
                         r'window: (\d+)', lines[-1])
    assert stats, lines[-1]
    low, high, std = (float(v) for v in stats.groups()[:3])
    assert int(stats.group(4)) >= 1
    # The mean interval (1 / rate) lies between the shortest and longest interval.
    assert low - 1e-3 <= 1.0 / rate <= high + 1e-3
    # A population standard deviation is at most half the range of the values.
    assert std <= (high - low) / 2 + 1e-3


# ----------------------------------------------------------------------------- service

def test_service_list_type_and_call(ros2, talker):
    wanted = {'/fixture_talker/set_flag [std_srvs/srv/SetBool]',
              '/fixture_talker/last_received [std_srvs/srv/Trigger]',
              '/fixture_talker/get_parameters [rcl_interfaces/srv/GetParameters]'}
    wait_until(lambda: (r := ros2.run('service', 'list', '-t')).returncode == 0
               and wanted <= set(r.stdout.splitlines()), 'the node services in `service list`')
    assert ros2.run('service', 'type', '/fixture_talker/set_flag').stdout.strip() == \
        'std_srvs/srv/SetBool'
    call = ros2.run('service', 'call', '/fixture_talker/set_flag', 'std_srvs/srv/SetBool',
                    '{data: true}')
    assert call.returncode == 0, call.stderr
    assert 'requester: making request: std_srvs.srv.SetBool_Request(data=True)' in call.stdout
    assert ("response:\nstd_srvs.srv.SetBool_Response(success=True, message='flag is True')"
            in call.stdout)


# ----------------------------------------------------------------------------- param

def test_param_list_set_get_dump(ros2, talker):
    listed = ros2.run('param', 'list', '/fixture_talker')
    assert listed.returncode == 0, listed.stderr
    for name in ('count_start', 'enabled', 'greeting', 'label', 'rate_hz', 'use_sim_time'):
        assert f'  {name}' in listed.stdout.splitlines()
    result = ros2.run('param', 'set', '/fixture_talker', 'count_start', '42')
    assert result.stdout.strip() == 'Set parameter successful', result.stderr
    assert ros2.run('param', 'get', '/fixture_talker', 'count_start').stdout.strip() == \
        'Integer value is: 42'
    assert ros2.run('param', 'get', '/fixture_talker', 'enabled').stdout.strip() == \
        'Boolean value is: True'
    dump = yaml.safe_load(ros2.run('param', 'dump', '/fixture_talker').stdout)
    params = dump['/fixture_talker']['ros__parameters']
    assert params['count_start'] == 42
    assert params['greeting'] == 'howdy'
    assert params['rate_hz'] == 20.0


def test_param_describe_shows_type_description_and_range(ros2, talker):
    result = ros2.run('param', 'describe', '/fixture_talker', 'rate_hz', 'greeting')
    assert result.returncode == 0, result.stderr
    lines = [line.rstrip() for line in result.stdout.splitlines()]
    start = lines.index('Parameter name: rate_hz')
    assert lines[start + 1:start + 6] == [
        '  Type: double', '  Description: Publishing rate of chatter in Hz', '  Constraints:',
        '    Min value: 1.0', '    Max value: 100.0']
    assert lines[lines.index('Parameter name: greeting') + 1] == '  Type: string'
    if ros2.lite:
        missing = ros2.run('param', 'describe', '/fixture_talker', 'nothing_here')
        assert missing.returncode != 0 and 'nothing_here' in missing.stderr


def test_param_set_out_of_range_is_refused(ros2, talker):
    result = ros2.run('param', 'set', '/fixture_talker', 'rate_hz', '500.0')
    assert 'Setting parameter failed' in result.stderr, result.stdout + result.stderr
    # ros2cli reports the refusal but the command itself succeeded: exit code 0
    assert result.returncode == 0, result.stderr
    assert result.stdout == ''
    assert ros2.run('param', 'get', '/fixture_talker', 'rate_hz').stdout.strip() == \
        'Double value is: 20.0'


# ----------------------------------------------------------------------------- node

def test_node_list_and_info(ros2, talker):
    wait_until(lambda: '/fixture_talker' in ros2.run('node', 'list').stdout.splitlines(),
               '/fixture_talker in `node list`')
    info = ros2.run('node', 'info', '/fixture_talker')
    assert info.returncode == 0, info.stderr
    lines = info.stdout.splitlines()
    assert lines[0] == '/fixture_talker'
    for expected in ('  Subscribers:', '    /fixture_in: std_msgs/msg/String', '  Publishers:',
                     '    /talk: std_msgs/msg/String', '  Service Servers:',
                     '    /fixture_talker/set_flag: std_srvs/srv/SetBool', '  Service Clients:',
                     '  Action Servers:', '  Action Clients:'):
        assert expected in lines, (expected, info.stdout)


# ----------------------------------------------------------------------------- pkg

def test_pkg_list_executables_prefix(ros2):
    assert PACKAGE in ros2.run('pkg', 'list').stdout.splitlines()
    assert ros2.run('pkg', 'executables', PACKAGE).stdout.splitlines() == [
        f'{PACKAGE} fixture_exit', f'{PACKAGE} fixture_talker']
    full = ros2.run('pkg', 'executables', PACKAGE, '--full-path').stdout.splitlines()
    assert full == [str(ros2.prefix / 'lib' / PACKAGE / n)
                    for n in ('fixture_exit', 'fixture_talker')]
    assert ros2.run('pkg', 'prefix', PACKAGE).stdout.strip() == str(ros2.prefix)


# ----------------------------------------------------------------------------- interface

def test_interface_list_and_show(ros2):
    listed = ros2.run('interface', 'list').stdout.splitlines()
    assert 'Messages:' in listed and 'Services:' in listed
    assert '    std_msgs/msg/String' in listed
    assert '    std_srvs/srv/SetBool' in listed
    show = ros2.run('interface', 'show', 'std_srvs/srv/SetBool').stdout.splitlines()
    assert [line.split('#')[0].strip() for line in show if line.split('#')[0].strip()] == [
        'bool data', '---', 'bool success', 'string message']
    pose = ros2.run('interface', 'show', 'geometry_msgs/msg/Pose', '--no-comments').stdout
    assert pose.splitlines() == [
        'Point position', '\tfloat64 x', '\tfloat64 y', '\tfloat64 z',
        'Quaternion orientation', '\tfloat64 x 0', '\tfloat64 y 0', '\tfloat64 z 0',
        '\tfloat64 w 1']


# ----------------------------------------------------------------------------- bad input

def test_error_unknown_package(ros2):
    assert_clean_error(ros2.run('run', 'no_such_pkg', 'talker'),
                       "Package 'no_such_pkg' not found")


def test_error_unknown_executable(ros2):
    assert_clean_error(ros2.run('run', PACKAGE, 'no_such_exe'), 'No executable found')


def test_error_unknown_type(ros2):
    assert_clean_error(ros2.run('topic', 'pub', '--once', '/x', 'no_such_msgs/msg/Foo', '{}'),
                       'The passed message type is invalid')
    assert_clean_error(ros2.run('topic', 'echo', '/x', 'std_msgs/msg/NoSuchType'),
                       'The passed message type is invalid')


def test_error_unknown_topic_echo(ros2):
    if not ros2.lite:
        pytest.skip('ros2cli waits without a bound for an unknown topic with a given type')
    assert_clean_error(ros2.run('topic', 'echo', '/no_such_topic', '--timeout', '2'),
                       'WARNING: topic [/no_such_topic] does not appear to be published yet',
                       'Could not determine the type for the passed topic')


def test_error_unknown_topic_info(ros2):
    assert_clean_error(ros2.run('topic', 'info', '/no_such_topic'),
                       "Unknown topic '/no_such_topic'")


def test_error_bad_yaml(ros2):
    if not ros2.lite:
        pytest.skip('the message is a ros2cli_lite one')
    assert_clean_error(ros2.run('topic', 'pub', '--once', '/x', 'std_msgs/msg/String',
                                '{data: [unclosed'),
                       'The passed value is not valid YAML')
    assert_clean_error(ros2.run('service', 'call', '/x', 'std_srvs/srv/SetBool', 'just text'),
                       'The passed value needs to be a dictionary in YAML format')


def test_error_unknown_field(ros2):
    result = ros2.run('topic', 'pub', '--once', '/x', 'std_msgs/msg/String', '{dta: hello}')
    assert_clean_error(result, 'Failed to populate field', 'dta')
    if ros2.lite:
        assert "unknown field 'dta' of std_msgs/msg/String; valid fields: data" in result.stderr
        nested = ros2.run('topic', 'pub', '--once', '/x', 'geometry_msgs/msg/Pose',
                          '{position: {x: 1.0, w: 2.0}}')
        assert_clean_error(nested, "unknown field 'w' in field 'position' of "
                                   'geometry_msgs/msg/Point; valid fields: x, y, z')


def test_error_service_call_timeout(ros2):
    if not ros2.lite:
        pytest.skip('ros2cli waits for the service without a bound')
    assert_clean_error(ros2.run('service', 'call', '/no_such_service', 'std_srvs/srv/Trigger',
                                '--timeout', '2'),
                       "Service '/no_such_service' did not become available within 2 s")


def test_error_param_on_unknown_node(ros2):
    assert_clean_error(ros2.run('param', 'get', '/no_such_node', 'greeting'), 'Node not found')
    assert_clean_error(ros2.run('param', 'set', '/no_such_node', 'greeting', 'x'),
                       'Node not found')


def test_error_unknown_node_info(ros2):
    assert_clean_error(ros2.run('node', 'info', '/no_such_node'),
                       "Unable to find node '/no_such_node'")


def test_help(ros2):
    result = ros2.run('--help')
    assert result.returncode == 0
    for command in ('run', 'pkg', 'topic', 'service', 'node', 'interface', 'param'):
        assert command in result.stdout
    topic_help = ros2.run('topic', 'echo', '--help')
    assert topic_help.returncode == 0 and '--once' in topic_help.stdout


# ----------------------------------------------------------------------------- ros2cli parity

HIDDEN_NODE = '''
import time

from geometry_msgs.msg import PointStamped
import rclpy
from rclpy.executors import ExternalShutdownException
from std_msgs.msg import String
from std_srvs.srv import Trigger

STAMP_AGE_NS = 2_000_000_000  # /stamped messages carry a stamp 2 s in the past


def main():
    rclpy.init()
    node = rclpy.create_node('_hidden_fixture')
    hidden = node.create_publisher(String, '/_hidden_chatter', 10)
    visible = node.create_publisher(String, '/from_hidden', 10)
    stamped = node.create_publisher(PointStamped, '/stamped', 10)

    def tick():
        hidden.publish(String(data='psst'))
        visible.publish(String(data='hello'))
        msg = PointStamped()
        ns = time.time_ns() - STAMP_AGE_NS
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 1_000_000_000)
        stamped.publish(msg)

    def answer(request, response):
        response.success = True
        return response

    node.create_timer(0.1, tick)
    node.create_service(Trigger, '/_hidden_service', answer)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


main()
'''


@pytest.fixture(scope='module')
def hidden_node(ros2: Ros2, tmp_path_factory) -> subprocess.Popen:
    """A hidden node: a hidden topic, visible ones (``/stamped`` 2 s old), a hidden service."""
    folder = tmp_path_factory.mktemp('hidden')
    script = folder / 'hidden_fixture.py'
    script.write_text(HIDDEN_NODE)
    with open(folder / 'hidden.log', 'w') as out:
        proc = subprocess.Popen([ros2.python, str(script)], env=ros2.child_env(), text=True,
                                stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
    ros2.procs.append(proc)
    wait_until(lambda: proc.poll() is not None or '/_hidden_fixture' in
               ros2.run('node', 'list', '-a').stdout.split(), 'the hidden node in `node list -a`')
    assert proc.poll() is None, (folder / 'hidden.log').read_text()
    yield proc
    stop(proc)


def run_with_input(ros2: Ros2, text: str, *args: str) -> subprocess.CompletedProcess:
    """Run ``ros2 <args>`` with ``text`` on its standard input."""
    return subprocess.run([ros2.executable, *args], env=ros2.child_env(), input=text,
                          capture_output=True, text=True, timeout=CALL_TIMEOUT, check=False)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_signal_exit_code_is_the_signal_number(ros2, talker, sig):
    proc = ros2.start('topic', 'echo', '/talk')
    try:
        lines = read_lines_until(proc, lambda lines: '---' in lines)
        assert '---' in lines, lines
        interrupt(proc, sig)
        # ros2cli returns signal.SIGINT (2) on Ctrl-C and signal.SIGTERM (15) on SIGTERM
        assert proc.wait(timeout=30) == int(sig)
    finally:
        stop(proc)


def test_hidden_topic_type_needs_the_flag(ros2, hidden_node):
    wait_until(lambda: ros2.run('topic', '--include-hidden-topics', 'type',
                                '/_hidden_chatter').stdout.strip() == 'std_msgs/msg/String',
               'the hidden topic with --include-hidden-topics')
    hidden = ros2.run('topic', 'type', '/_hidden_chatter')
    assert (hidden.returncode, hidden.stdout) == (1, ''), hidden.stderr
    missing = ros2.run('topic', 'type', '/no_such_topic')
    assert (missing.returncode, missing.stdout) == (1, ''), missing.stderr
    assert 'Traceback' not in missing.stderr
    found = ros2.run('topic', 'find', 'std_msgs/msg/String', '--include-hidden-topics')
    assert '/_hidden_chatter' in found.stdout.splitlines(), found.stdout
    assert '/_hidden_chatter' not in ros2.run('topic', 'find',
                                              'std_msgs/msg/String').stdout.splitlines()


def test_hidden_node_info_needs_include_hidden(ros2, hidden_node):
    assert '/_hidden_fixture' not in ros2.run('node', 'list').stdout.splitlines()
    assert_clean_error(ros2.run('node', 'info', '/_hidden_fixture'),
                       "Unable to find node '/_hidden_fixture'")
    info = ros2.run('node', 'info', '/_hidden_fixture', '--include-hidden')
    assert info.returncode == 0, info.stderr
    lines = info.stdout.splitlines()
    assert lines[0] == '/_hidden_fixture'
    assert '    /_hidden_chatter: std_msgs/msg/String' in lines
    assert '    /from_hidden: std_msgs/msg/String' in lines
    assert '    /_hidden_service: std_srvs/srv/Trigger' in lines


def test_hidden_services_flag_after_the_verb(ros2, talker, hidden_node):
    wait_until(lambda: '/_hidden_service' in ros2.run(
        'service', 'list', '--include-hidden-services').stdout.splitlines(),
        'the hidden service in `service list --include-hidden-services`')
    assert '/_hidden_service' not in ros2.run('service', 'list').stdout.splitlines()
    if ros2.lite:
        # (ros2cli's `list` resets the command-level flag with its own default)
        assert '/_hidden_service' in ros2.run(
            'service', '--include-hidden-services', 'list').stdout.splitlines()
    found = ros2.run('service', 'find', 'std_srvs/srv/Trigger', '--include-hidden-services')
    assert {'/_hidden_service', '/fixture_talker/last_received'} <= set(
        found.stdout.splitlines()), found.stdout
    plain = ros2.run('service', 'find', 'std_srvs/srv/Trigger').stdout.splitlines()
    assert '/_hidden_service' not in plain and '/fixture_talker/last_received' in plain
    hidden = ros2.run('service', 'type', '/_hidden_service')
    assert (hidden.returncode, hidden.stdout) == (1, '')
    assert ros2.run('service', '--include-hidden-services', 'type',
                    '/_hidden_service').stdout.strip() == 'std_srvs/srv/Trigger'


def test_service_find_unknown_type_and_type_of_missing_service(ros2, talker):
    for type_name in ('no_such_pkg/srv/Nothing', 'nonsense'):
        found = ros2.run('service', 'find', type_name)
        assert (found.returncode, found.stdout) == (0, ''), found.stderr
        assert 'Traceback' not in found.stderr
    missing = ros2.run('service', 'type', '/no_such_service')
    assert (missing.returncode, missing.stdout) == (1, '')
    assert 'Unknown' not in missing.stderr and 'Traceback' not in missing.stderr


def test_service_info(ros2, talker):
    info = ros2.run('service', 'info', '/fixture_talker/set_flag')
    assert info.returncode == 0, info.stderr
    # the fixture serves it and nobody calls it
    assert info.stdout.splitlines() == [
        'Type: std_srvs/srv/SetBool', 'Clients count: 0', 'Services count: 1']
    assert_clean_error(ros2.run('service', 'info', '/no_such_service'),
                       "Unknown service '/no_such_service'")


def test_unknown_package_messages(ros2):
    for args in (('interface', 'package', 'no_such_pkg'),
                 ('interface', 'show', 'no_such_pkg/msg/Foo'),
                 ('interface', 'proto', 'no_such_pkg/msg/Foo')):
        assert_clean_error(ros2.run(*args), "Unknown package 'no_such_pkg'")
    for args in (('pkg', 'prefix', 'no_such_pkg'), ('pkg', 'prefix', 'no_such_pkg', '--share'),
                 ('pkg', 'xml', 'no_such_pkg')):
        result = ros2.run(*args)
        assert_clean_error(result, 'Package not found')
        assert result.stderr.strip().splitlines()[-1] == 'Package not found'
    assert_clean_error(ros2.run('pkg', 'executables', 'no_such_pkg'),
                       "Package 'no_such_pkg' not found")


def test_echo_timeout_without_message_exits_0(ros2, talker):
    # /fixture_in has the fixture's subscription and no publisher: nothing ever arrives
    result = ros2.run('topic', 'echo', '/fixture_in', 'std_msgs/msg/String', '--timeout', '2')
    assert (result.returncode, result.stdout) == (0, ''), result.stderr


def test_pub_qos_profile_default(ros2, talker):
    result = ros2.run('topic', 'pub', '--once', '--qos-profile', 'default', '/fixture_in',
                      'std_msgs/msg/String', '{data: with_default_qos}')
    assert result.returncode == 0, result.stdout + result.stderr
    call = ros2.run('service', 'call', '/fixture_talker/last_received',
                    'std_srvs/srv/Trigger')
    assert "message='with_default_qos'" in call.stdout, call.stdout + call.stderr
    assert_clean_error(ros2.run('topic', 'pub', '--qos-profile', 'no_such_profile', '/x',
                                'std_msgs/msg/String'), 'invalid choice')


def test_echo_field_of_an_array_prints_the_array(ros2, talker):
    result = ros2.run('topic', 'echo', '/numbers', '--once', '--field', 'data')
    assert result.returncode == 0, result.stderr
    # ros2cli prints the field's Python value: an array('d') of all 200 values
    expected = "array('d', [" + ', '.join(f'{float(i)}' for i in range(200)) + '])'
    assert result.stdout == expected + '\n---\n'


def test_interface_proto(ros2):
    assert ros2.run('interface', 'proto', 'std_msgs/msg/String').stdout == '"data: \'\'\n"\n'
    assert ros2.run('interface', 'proto', 'geometry_msgs/msg/Point',
                    '--no-quotes').stdout == 'x: 0.0\ny: 0.0\nz: 0.0\n\n'
    # a service's prototype is its request
    assert ros2.run('interface', 'proto', 'std_srvs/srv/SetBool').stdout == '"data: false\n"\n'


def test_pkg_xml(ros2):
    result = ros2.run('pkg', 'xml', 'std_msgs')
    assert result.returncode == 0, result.stderr
    import xml.etree.ElementTree as ET
    root = ET.fromstring(result.stdout)
    assert root.tag == 'package' and root.find('name').text == 'std_msgs'
    assert ros2.run('pkg', 'xml', 'std_msgs', '-t', 'name').stdout == 'std_msgs\n'
    assert_clean_error(ros2.run('pkg', 'xml', 'std_msgs', '-t', 'no_such_tag'),
                       'XML tag not found')
    # the throw-away package has no manifest
    assert_clean_error(ros2.run('pkg', 'xml', PACKAGE), 'Package XML manifest not found')


def test_echo_filter_and_raw(ros2, talker):
    result = ros2.run('topic', 'echo', '/talk', '--once', '--filter', "m.data.endswith('5')")
    assert result.returncode == 0, result.stderr
    assert re.fullmatch(r'data: howdy \d*5\n---\n', result.stdout), result.stdout
    field = ros2.run('topic', 'echo', '/talk', '--once', '--field', 'data',
                     '--filter', "m.endswith('7')")
    assert re.fullmatch(r'howdy \d*7\n---\n', field.stdout), field.stdout + field.stderr
    info = ros2.run('topic', 'echo', '/talk', '--once', '--include-message-info')
    assert info.returncode == 0, info.stderr
    head, body = info.stdout.split('---\n')[:2]
    assert set(yaml.safe_load(head)) == {'source_timestamp', 'received_timestamp',
                                         'publication_sequence_number',
                                         'reception_sequence_number'}
    assert re.fullmatch(r'data: howdy \d+\n', body), info.stdout
    raw = ros2.run('topic', 'echo', '/talk', '--once', '--raw')
    assert raw.returncode == 0, raw.stderr
    # the serialised message, printed as Python bytes: the CDR header, then the string
    assert re.fullmatch(r"b'\\x00\\x01\\x00\\x00.*howdy \d+\\x00.*'\n---\n", raw.stdout), \
        raw.stdout


def test_hz_filter(ros2, talker):
    proc = ros2.start('topic', 'hz', '/talk', '--filter', "'howdy' in m.data")
    try:
        lines = read_lines_until(proc, lambda lines: any(
            x.startswith('average rate:') for x in lines))
    finally:
        stop(proc)
    assert any(x.startswith('average rate:') for x in lines), lines
    proc = ros2.start('topic', 'hz', '/talk', '--filter', "m.data == 'never sent'")
    try:
        # a filter that keeps nothing: no rate however long it runs
        lines = read_lines_until(proc, lambda lines: False, timeout=6)
    finally:
        stop(proc)
    assert not any(x.startswith('average rate:') for x in lines), lines


def test_pub_and_call_read_stdin(ros2, talker):
    pub = run_with_input(ros2, 'data: from_stdin\n', 'topic', 'pub', '--once', '--stdin',
                         '/fixture_in', 'std_msgs/msg/String')
    assert pub.returncode == 0, pub.stdout + pub.stderr
    call = ros2.run('service', 'call', '/fixture_talker/last_received',
                    'std_srvs/srv/Trigger')
    assert "message='from_stdin'" in call.stdout, call.stdout + call.stderr
    flag = run_with_input(ros2, '{data: true}', 'service', 'call', '--stdin',
                          '/fixture_talker/set_flag', 'std_srvs/srv/SetBool')
    assert flag.returncode == 0, flag.stderr
    assert "message='flag is True'" in flag.stdout, flag.stdout
    assert_clean_error(ros2.run('topic', 'pub', '--stdin', '/x', 'std_msgs/msg/String',
                                '{data: both}'), 'not allowed with')


def test_param_load(ros2, talker, tmp_path):
    params = tmp_path / 'load.yaml'
    params.write_text(yaml.safe_dump({
        '/**': {'ros__parameters': {'count_start': 7}},
        '/fixture_talker': {'ros__parameters': {'label': 'loaded', 'rate_hz': 500.0}}}))
    result = ros2.run('param', 'load', '/fixture_talker', str(params))
    # every parameter is set on its own; a refused one is reported, the command succeeds
    assert result.returncode == 0, result.stderr
    out = result.stdout.splitlines()
    assert 'Set parameter count_start successful' in out
    assert 'Set parameter label successful' in out
    assert 'Set parameter rate_hz failed' in result.stderr
    assert ros2.run('param', 'get', '/fixture_talker', 'label').stdout.strip() == \
        'String value is: loaded'
    assert ros2.run('param', 'get', '/fixture_talker', 'count_start').stdout.strip() == \
        'Integer value is: 7'
    assert ros2.run('param', 'get', '/fixture_talker', 'rate_hz').stdout.strip() == \
        'Double value is: 20.0'
    wildcard_only = tmp_path / 'wildcard.yaml'
    wildcard_only.write_text(yaml.safe_dump({'/**': {'ros__parameters': {'label': 'x'}}}))
    assert_clean_error(ros2.run('param', 'load', '/fixture_talker', str(wildcard_only),
                                '--no-use-wildcard'),
                       'Param file does not contain selected parameters')
    assert_clean_error(ros2.run('param', 'load', '/no_such_node', str(params)),
                       'Node not found')


def test_topic_bw(ros2, talker):
    proc = ros2.start('topic', 'bw', '/talk')
    try:
        lines = read_lines_until(proc, lambda lines: any(
            x.startswith('\tMessage size mean:') for x in lines))
    finally:
        stop(proc)
    assert lines[0] == 'Subscribed to [/talk]', lines
    stats = next(x for x in lines if x.startswith('\tMessage size mean:'))
    head = lines[lines.index(stats) - 1]
    assert re.fullmatch(r'\d+ B/s from \d+ messages', head), head
    sizes = re.fullmatch(r'\tMessage size mean: (\d+) B min: (\d+) B max: (\d+) B', stats)
    assert sizes, stats
    mean, low, high = (int(v) for v in sizes.groups())
    # CDR of std_msgs/String 'howdy <n>': 4-byte header, 4-byte length, the text and its NUL
    smallest = 4 + 4 + len('howdy 0') + 1
    assert smallest <= low <= mean <= high <= smallest + 6


def test_interface_show_reads_stdin(ros2):
    shown = run_with_input(ros2, 'std_msgs/msg/String\n', 'interface', 'show', '-',
                           '--no-comments')
    assert (shown.returncode, shown.stdout) == (0, 'string data\n'), shown.stderr
    empty = run_with_input(ros2, '\n', 'interface', 'show', '-')
    assert empty.returncode == 2 and 'the passed value is empty' in empty.stderr


def test_topic_delay(ros2, hidden_node, talker):
    proc = ros2.start('topic', 'delay', '/stamped')
    try:
        lines = read_lines_until(proc, lambda lines: any(
            x.startswith('\tmin:') for x in lines))
    finally:
        stop(proc)
    stats = next((x for x in lines if x.startswith('\tmin:')), None)
    assert stats is not None, lines
    mean = float(re.fullmatch(r'average delay: (\d+\.\d{3})',
                              lines[lines.index(stats) - 1]).group(1))
    parts = re.fullmatch(r'\tmin: (\d+\.\d{3})s max: (\d+\.\d{3})s std dev: '
                         r'(\d+\.\d{5})s window: (\d+)', stats)
    assert parts, stats
    low, high, std = (float(v) for v in parts.groups()[:3])
    # every message is received after it was sent, and it was stamped 2 s before that
    assert low >= 2.0 - 1e-3
    assert low - 1e-3 <= mean <= high + 1e-3 and std <= (high - low) / 2 + 1e-3
    assert int(parts.group(4)) >= 1
    # std_msgs/String has no header
    assert_clean_error(ros2.run('topic', 'delay', '/talk'), 'msg does not have header')
