"""System test of ``ros2 action list / info / type / send_goal`` (tools/ros2cli_lite).

The ROS 2 wheels have no action type (example_interfaces and action_tutorials_interfaces
are not on PyPI), so the test builds one: a throw-away ament_cmake interface package
``lite_test_actions`` with ``Fibonacci.action`` (example_interfaces' definition), built
once with colcon into pytest's cache directory (about a minute; rebuilt only when its
sources change; without the cache provider, into a temporary directory at every run). A
Fibonacci action server of our own (written out below) runs as a real process beside a
node holding an action client; ``ros2`` processes are checked against ros2cli Jazzy's
texts ("Waiting for an action server to become available...", "Sending goal:", "Goal
accepted with ID:", "Feedback:", "Result:", "Goal finished with status: SUCCEEDED",
"Canceling goal...", "Goal canceled.", "Goal was rejected.") and against the Fibonacci
numbers worked out by hand. Every daemon a test starts is stopped.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
import re
import shutil
import signal
import subprocess
import sys
import time

import pytest

# two above the session's domain (tests/conftest.py sets one per run; 76 when run alone)
DOMAIN = (int(os.environ.get('ROS_DOMAIN_ID') or 74) + 2) % 233
ROS2 = shutil.which('ros2', path=str(Path(sys.executable).parent))
if ROS2 is not None and 'ros2cli_lite' not in Path(ROS2).read_text(errors='replace')[:4000]:
    ROS2 = None
pytestmark = [pytest.mark.system,
              pytest.mark.skipif(ROS2 is None, reason='ros2cli_lite is not installed')]

ACTION = """int32 order
---
int32[] sequence
---
int32[] partial_sequence
"""
CMAKE = """cmake_minimum_required(VERSION 3.8)
project(lite_test_actions)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME} "action/Fibonacci.action")
ament_export_dependencies(rosidl_default_runtime)
ament_package()
"""
PACKAGE_XML = """<?xml version="1.0"?>
<package format="3">
  <name>lite_test_actions</name>
  <version>0.0.0</version>
  <description>An action type for the ros2cli_lite tests</description>
  <maintainer email="tests@example.com">tests</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export><build_type>ament_cmake</build_type></export>
</package>
"""
SERVER = '''
import sys
import time
import rclpy
from rclpy.action import ActionClient, ActionServer, CancelResponse, GoalResponse
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from lite_test_actions.action import Fibonacci


def execute(goal_handle):
    feedback = Fibonacci.Feedback(partial_sequence=[0, 1])
    for i in range(1, goal_handle.request.order):
        if goal_handle.is_cancel_requested:
            goal_handle.canceled()
            print('canceled', bytes(goal_handle.goal_id.uuid).hex(), flush=True)
            return Fibonacci.Result()
        seq = feedback.partial_sequence
        feedback.partial_sequence = [*seq, seq[i] + seq[i - 1]]
        goal_handle.publish_feedback(feedback)
        time.sleep(0.1)
    goal_handle.succeed()
    return Fibonacci.Result(sequence=feedback.partial_sequence)


rclpy.init()
server_node = rclpy.create_node('fib_server', namespace='/lite')
ActionServer(server_node, Fibonacci, 'fibonacci', execute_callback=execute,
             goal_callback=lambda goal: (GoalResponse.ACCEPT if goal.order >= 0
                                         else GoalResponse.REJECT),
             cancel_callback=lambda goal_handle: CancelResponse.ACCEPT)
client_node = rclpy.create_node('fib_watcher')
client = ActionClient(client_node, Fibonacci, '/lite/fibonacci')
executor = MultiThreadedExecutor()
executor.add_node(server_node)
executor.add_node(client_node)
print('ready', flush=True)
try:
    executor.spin()
except (KeyboardInterrupt, ExternalShutdownException):
    pass
'''


@pytest.fixture(scope='session')
def action_prefix(request, tmp_path_factory) -> Path:
    """The install prefix of ``lite_test_actions``, built with colcon on first use."""
    colcon = shutil.which('colcon')
    if colcon is None:
        pytest.skip('colcon is not on PATH (enter the workspace environment first)')
    digest = hashlib.sha256((ACTION + CMAKE + PACKAGE_XML).encode()).hexdigest()[:12]
    cache = getattr(request.config, 'cache', None)      # None with -p no:cacheprovider
    root = (Path(cache.mkdir(f'ros2cli_lite_actions_{digest}')) if cache is not None
            else tmp_path_factory.mktemp('ros2cli_lite_actions'))
    prefix = root / 'install' / 'lite_test_actions'
    if not (root / 'built').exists():
        pkg = root / 'src' / 'lite_test_actions'
        (pkg / 'action').mkdir(parents=True, exist_ok=True)
        (pkg / 'action' / 'Fibonacci.action').write_text(ACTION)
        (pkg / 'CMakeLists.txt').write_text(CMAKE)
        (pkg / 'package.xml').write_text(PACKAGE_XML)
        build = subprocess.run(
            [colcon, 'build', '--base-paths', 'src', '--cmake-args', '-DBUILD_TESTING=OFF',
             '-DPython3_FIND_VIRTUALENV=FIRST'], cwd=root, capture_output=True, text=True,
            timeout=900, check=False)
        assert build.returncode == 0, build.stdout + build.stderr
        (root / 'built').write_text('')
    return prefix


def env_for(prefix: Path) -> dict[str, str]:
    env = dict(os.environ)
    site = next((prefix / 'lib').glob('python3*/site-packages'))

    def prepend(key: str, value: Path) -> None:
        env[key] = os.pathsep.join([str(value), *[p for p in env.get(key, '').split(
            os.pathsep) if p]])
    prepend('AMENT_PREFIX_PATH', prefix)
    prepend('PYTHONPATH', site)
    prepend('LD_LIBRARY_PATH', prefix / 'lib')
    env.update(ROS_DOMAIN_ID=str(DOMAIN), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    env.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
    return env


@pytest.fixture(scope='module')
def env(action_prefix) -> dict[str, str]:
    env = env_for(action_prefix)
    yield env
    subprocess.run([ROS2, 'daemon', 'stop'], env=env, capture_output=True, timeout=60,
                   check=False)


@pytest.fixture(scope='module')
def server(env, tmp_path_factory):
    log = tmp_path_factory.mktemp('server') / 'server.log'
    with open(log, 'w') as out:
        proc = subprocess.Popen([sys.executable, '-c', SERVER], env=env, text=True,
                                stdout=out, stderr=subprocess.STDOUT)
    wait_until(lambda: 'ready' in log.read_text() or proc.poll() is not None, 'the server')
    assert proc.poll() is None, log.read_text()
    yield log
    proc.terminate()
    try:
        proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=5)


def ros2(env: dict[str, str], *args: str, timeout: float = 90) -> subprocess.CompletedProcess:
    return subprocess.run([ROS2, *args], env=env, capture_output=True, text=True,
                          timeout=timeout, check=False)


def wait_until(probe, what: str, timeout: float = 40.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        result = probe()
        if result:
            return result
        time.sleep(0.2)
    pytest.fail(f'timed out after {timeout} s waiting for {what}')


def fibonacci_lines(values: list[int]) -> list[str]:
    return [f'- {v}' for v in values]


@pytest.mark.parametrize('daemon', ['--no-daemon', 'daemon'])
def test_list_type_and_info(env, server, daemon):
    extra = ['--no-daemon'] if daemon == '--no-daemon' else []
    listed = wait_until(lambda: (r := ros2(env, 'action', 'list', *extra)).stdout ==
                        '/lite/fibonacci\n' and r, 'the action in the list')
    assert listed.returncode == 0
    assert ros2(env, 'action', 'list', '-t', *extra).stdout == \
        '/lite/fibonacci [lite_test_actions/action/Fibonacci]\n'
    assert ros2(env, 'action', 'list', '-c', *extra).stdout == '1\n'
    typed = ros2(env, 'action', 'type', '/lite/fibonacci', *extra)
    assert (typed.returncode, typed.stdout) == (0, 'lite_test_actions/action/Fibonacci\n')
    missing = ros2(env, 'action', 'type', '/lite/nothing', *extra)
    assert (missing.returncode, missing.stdout) == (1, '')
    info = ros2(env, 'action', 'info', '/lite/fibonacci', *extra)
    assert info.stdout == ('Action: /lite/fibonacci\nAction clients: 1\n    /fib_watcher\n'
                           'Action servers: 1\n    /lite/fib_server\n')
    info_t = ros2(env, 'action', 'info', '/lite/fibonacci', '-t', *extra)
    assert info_t.stdout.splitlines()[2] == \
        '    /fib_watcher [lite_test_actions/action/Fibonacci]'
    assert ros2(env, 'action', 'info', '/lite/fibonacci', '-c', *extra).stdout == \
        'Action: /lite/fibonacci\nAction clients: 1\nAction servers: 1\n'
    node = ros2(env, 'node', 'info', '/lite/fib_server', *extra).stdout
    assert '  Action Servers:\n    /lite/fibonacci: lite_test_actions/action/Fibonacci\n' in node


def test_info_of_an_unknown_and_of_an_invalid_action(env, server):
    unknown = ros2(env, 'action', 'info', '/lite/nothing')
    assert unknown.stdout == 'Action: /lite/nothing\nAction clients: 0\nAction servers: 0\n'
    bad = ros2(env, 'action', 'info', '/lite/2fast')
    assert bad.returncode == 1
    assert bad.stderr.strip() == \
        "Invalid action name '/lite/2fast': a token must not start with a digit"


def test_send_goal_with_feedback(env, server):
    result = ros2(env, 'action', 'send_goal', '/lite/fibonacci',
                  'lite_test_actions/action/Fibonacci', '{order: 4}', '--feedback')
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[:4] == ['Waiting for an action server to become available...',
                         'Sending goal:', '     order: 4', '']
    assert re.fullmatch(r'Goal accepted with ID: [0-9a-f]{32}', lines[4])
    # feedback after each new number: 0 1 1, 0 1 1 2, 0 1 1 2 3; then the result
    expected = ['']
    for seq in ([0, 1, 1], [0, 1, 1, 2], [0, 1, 1, 2, 3]):
        expected += ['Feedback:', '    partial_sequence:', *fibonacci_lines(seq), '']
    expected += ['Result:', '    sequence:', *fibonacci_lines([0, 1, 1, 2, 3]), '',
                 'Goal finished with status: SUCCEEDED']
    assert lines[5:] == expected


def test_send_goal_without_feedback_and_from_stdin(env, server):
    result = subprocess.run([ROS2, 'action', 'send_goal', '/lite/fibonacci',
                             'lite_test_actions/Fibonacci', '--stdin'], input='order: 6\n',
                            env=env, capture_output=True, text=True, timeout=90, check=False)
    assert result.returncode == 0, result.stderr
    assert 'Feedback:' not in result.stdout
    assert result.stdout.endswith('Result:\n    sequence:\n' +
                                  '\n'.join(fibonacci_lines([0, 1, 1, 2, 3, 5, 8])) +
                                  '\n\nGoal finished with status: SUCCEEDED\n')


def test_rejected_goal(env, server):
    result = ros2(env, 'action', 'send_goal', '/lite/fibonacci',
                  'lite_test_actions/action/Fibonacci', '{order: -1}')
    assert result.returncode == 0
    assert result.stdout.splitlines()[-1] == 'Goal was rejected.'


def test_ctrl_c_cancels_the_goal(env, server, tmp_path):
    out = tmp_path / 'send_goal.txt'
    with open(out, 'w') as sink:
        proc = subprocess.Popen([ROS2, 'action', 'send_goal', '-f', '/lite/fibonacci',
                                 'lite_test_actions/action/Fibonacci', '{order: 40}'],
                                env=env, text=True, stdout=sink, stderr=subprocess.STDOUT)
    try:
        wait_until(lambda: 'Feedback:' in out.read_text() or proc.poll() is not None,
                   'the first feedback', 60.0)
        seen = out.read_text()
        accepted = re.search(r'^Goal accepted with ID: ([0-9a-f]{32})$', seen, re.MULTILINE)
        assert proc.poll() is None and accepted, seen
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
    assert proc.returncode == 2                       # as ros2cli: the signal number
    text = out.read_text()
    assert text.splitlines()[-2:] == ['Canceling goal...', 'Goal canceled.']
    assert 'Result:' not in text
    wait_until(lambda: f'canceled {accepted.group(1)}' in server.read_text(),
               'the server to cancel the goal')


def test_bad_inputs(env, server):
    bad_type = ros2(env, 'action', 'send_goal', '/lite/fibonacci', 'lite_test_actions/action/Nope')
    assert bad_type.returncode == 1
    assert bad_type.stderr.startswith('The passed action type is invalid: ')
    assert 'Traceback' not in bad_type.stderr
    bad_field = ros2(env, 'action', 'send_goal', '/lite/fibonacci',
                     'lite_test_actions/action/Fibonacci', '{ordre: 3}')
    assert bad_field.returncode == 1
    assert bad_field.stderr.startswith('Failed to populate message fields: ')
    assert 'order' in bad_field.stderr                # the valid field is named


def test_interface_show_of_the_action(env):
    shown = ros2(env, 'interface', 'show', 'lite_test_actions/action/Fibonacci')
    assert (shown.returncode, shown.stdout) == (0, ACTION)
