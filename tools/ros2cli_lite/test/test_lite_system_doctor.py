"""System test of ``ros2 doctor`` (and ``wtf``), real processes (domain ROS_DOMAIN_ID + 1).

A node of our own publishes a topic nobody subscribes to and subscribes to one nobody
publishes: ros2doctor's topic check warns about both (a warning fails a check only with
``--include-warnings``). A second process adds a best-effort publisher and a reliable
subscription on one topic, which rclpy's QoS check calls incompatible: an error of the
``middleware`` check, which then fails without ``-iw``. Expectations are ros2doctor Jazzy's
texts: ``All <n> checks passed``, ``<n>/<m> check(s) failed``, ``Failed modules: ...``, the
report titles and its ``name    : value`` lines.
"""

from __future__ import annotations

import os
from pathlib import Path
import re
import shutil
import subprocess
import sys
import time

import pytest

# three above the session's domain (the daemon test's second domain is one above it)
DOMAIN = (int(os.environ.get('ROS_DOMAIN_ID') or 74) + 3) % 233
ROS2 = shutil.which('ros2', path=str(Path(sys.executable).parent))
pytestmark = [pytest.mark.system,
              pytest.mark.skipif(ROS2 is None, reason='ros2cli_lite is not installed')]

LONELY = '''
import rclpy
from rclpy.executors import ExternalShutdownException
from std_msgs.msg import String
rclpy.init()
node = rclpy.create_node('doctor_fixture')
node.create_publisher(String, '/doc/only_pub', 10)
node.create_subscription(String, '/doc/only_sub', lambda msg: None, 10)
print('ready', flush=True)
try:
    rclpy.spin(node)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
'''
MISMATCH = '''
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
rclpy.init()
node = rclpy.create_node('qos_fixture')
node.create_publisher(String, '/doc/qos', QoSProfile(
    depth=5, reliability=ReliabilityPolicy.BEST_EFFORT))
node.create_subscription(String, '/doc/qos', lambda msg: None, QoSProfile(
    depth=5, reliability=ReliabilityPolicy.RELIABLE))
print('ready', flush=True)
try:
    rclpy.spin(node)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
'''


def _env() -> dict[str, str]:
    env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    env.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
    return env


def ros2(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([ROS2, *args], env=_env(), capture_output=True, text=True,
                          timeout=120, check=False)


def _start(code: str) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, '-c', code], env=_env(), text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    assert proc.stdout.readline().strip() == 'ready'
    return proc


def _stop(proc: subprocess.Popen) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=15)
    except subprocess.TimeoutExpired:   # a loaded machine: never leave the fixture behind
        proc.kill()
        proc.wait(timeout=15)


def _discovered(topic: str, publishers: int, subscriptions: int) -> None:
    """Wait until the graph (the daemon's, as the doctor's) shows a topic's endpoints."""
    want = (f'Publisher count: {publishers}', f'Subscription count: {subscriptions}')
    end = time.monotonic() + 60.0
    while time.monotonic() < end:
        info = ros2('topic', 'info', topic).stdout
        if all(line in info for line in want):
            return
        time.sleep(0.3)
    pytest.fail(f'{topic} was not discovered with {want} in 60 s')


def _forgotten(topic: str) -> None:
    """Wait until the graph (the daemon's, as the doctor's) no longer lists a topic."""
    end = time.monotonic() + 60.0
    while time.monotonic() < end:
        if topic not in ros2('topic', 'list').stdout.split():
            return
        time.sleep(0.3)
    pytest.fail(f'{topic} was still in the graph 60 s after its node stopped')


@pytest.fixture(scope='module')
def lonely():
    proc = _start(LONELY)
    yield proc
    _stop(proc)
    ros2('daemon', 'stop')


def _summary(stdout: str) -> tuple[int, int, list[str]]:
    """(failed, total, failed modules) of the summary ros2doctor prints."""
    passed = re.fullmatch(r'\nAll (\d+) checks passed\n\n', stdout)
    if passed:
        return 0, int(passed.group(1)), []
    failed = re.fullmatch(r'\n(\d+)/(\d+) check\(s\) failed\n\nFailed modules: (.*)\n',
                          stdout, re.DOTALL)
    assert failed, stdout
    return int(failed.group(1)), int(failed.group(2)), failed.group(3).split()


def test_topic_warnings_do_not_fail_a_check_unless_asked(lonely):
    _discovered('/doc/only_pub', 1, 0)
    _discovered('/doc/only_sub', 0, 1)
    result = ros2('doctor')
    assert result.returncode == 0
    assert _summary(result.stdout) == (0, 5, [])
    assert 'UserWarning: Publisher without subscriber detected on /doc/only_pub.' in \
        result.stderr
    assert 'UserWarning: Subscriber without publisher detected on /doc/only_sub.' in \
        result.stderr
    strict = ros2('doctor', '--include-warnings')
    failed, total, modules = _summary(strict.stdout)
    assert total == 5 and 'topic' in modules and failed == len(modules)
    assert _summary(ros2('doctor', '--exclude-packages').stdout) == (0, 4, [])
    assert ros2('wtf').stdout == result.stdout


def test_an_incompatible_qos_pair_fails_the_middleware_check(lonely):
    mismatch = _start(MISMATCH)
    try:
        _discovered('/doc/qos', 1, 1)
        result = ros2('doctor')
        report = ros2('doctor', '--report-failed')
    finally:
        _stop(mismatch)
        # the next tests see the lonely node alone: in one run the report that followed
        # still listed this pair (the daemon had not yet heard that its node left)
        _forgotten('/doc/qos')
    assert _summary(result.stdout) == (1, 5, ['middleware'])
    assert "QoS compatibility error found on topic '/doc/qos': " in result.stderr
    # --report-failed: the summary, then the reports of the middleware category only
    titles = re.findall(r'^   ([A-Z0-9 ]+)$', report.stdout, re.MULTILINE)
    assert titles == ['RMW MIDDLEWARE', 'QOS COMPATIBILITY LIST']
    lines = report.stdout.splitlines()
    assert 'middleware name    : rmw_fastrtps_cpp' in lines
    pair = lines.index('topic [type]            : /doc/qos [std_msgs/msg/String]')
    assert lines[pair + 1:pair + 3] == ['publisher node          : qos_fixture',
                                        'subscriber node         : qos_fixture']
    assert lines[pair + 3].startswith('compatibility status    : ERROR: ')


def test_report_lists_every_section(lonely):
    result = ros2('doctor', '--report')
    assert result.returncode == 0
    titles = re.findall(r'^   ([A-Z0-9 ]+)$', result.stdout, re.MULTILINE)
    assert titles == ['PLATFORM INFORMATION', 'ROS 2 INFORMATION', 'NETWORK CONFIGURATION',
                      'RMW MIDDLEWARE', 'TOPIC LIST', 'QOS COMPATIBILITY LIST',
                      'PACKAGE VERSIONS']
    lines = result.stdout.splitlines()
    assert 'distribution name      : jazzy' in lines
    assert 'device       : lo' in lines
    topics = lines.index('topic               : /doc/only_pub')
    assert lines[topics + 1:topics + 3] == ['publisher count     : 1',
                                            'subscriber count    : 0']
    assert any(re.fullmatch(r'rclpy +: latest=N/A, local=\d+\.\d+\.\d+(, wheel=\S+)?', line)
               for line in lines)
    assert 'compatibility status    : No publisher/subscriber pairs found' in lines
    without = ros2('doctor', '--report', '-ep').stdout
    assert 'PACKAGE VERSIONS' not in without and 'TOPIC LIST' in without
