"""System test of ``ros2 service echo`` (Jazzy service introspection), real processes.

A SetBool server of our own enables introspection of contents with
``configure_introspection``; ``ros2 service echo`` subscribes to
``<service>/_service_event`` and must print, for one call made with ``ros2 service call``,
ros2cli's two events of the server side (``REQUEST_RECEIVED`` with the request,
``RESPONSE_SENT`` with the response, the same sequence number), each followed by ``---``.
A server without introspection gives ros2cli's warning. Domain: ROS_DOMAIN_ID (74 when
unset), localhost discovery.
"""

from __future__ import annotations

import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time

import pytest
import yaml

DOMAIN = int(os.environ.get('ROS_DOMAIN_ID') or 74)
ROS2 = shutil.which('ros2', path=str(Path(sys.executable).parent))
pytestmark = [pytest.mark.system,
              pytest.mark.skipif(ROS2 is None, reason='ros2cli_lite is not installed')]

SERVER = '''
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.qos import qos_profile_system_default
from rclpy.service_introspection import ServiceIntrospectionState
from std_srvs.srv import SetBool


def answer(request, response):
    response.success = request.data
    response.message = f'got {request.data}'
    return response


rclpy.init()
node = rclpy.create_node('echo_fixture')
seen = node.create_service(SetBool, '/echo_fixture/seen', answer)
seen.configure_introspection(node.get_clock(), qos_profile_system_default,
                             ServiceIntrospectionState.CONTENTS)
node.create_service(SetBool, '/echo_fixture/unseen', answer)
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


def ros2(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([ROS2, *args], env=_env(), capture_output=True, text=True,
                          timeout=timeout, check=False)


def wait_until(probe, what: str, timeout: float = 40.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        result = probe()
        if result:
            return result
        time.sleep(0.2)
    pytest.fail(f'timed out after {timeout} s waiting for {what}')


def interrupt(proc: subprocess.Popen, timeout: float) -> None:
    """Ctrl-C ``proc`` and wait for it; SIGKILL it if it has not ended after ``timeout`` s."""
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=10)


@pytest.fixture(scope='module')
def server():
    proc = subprocess.Popen([sys.executable, '-c', SERVER], env=_env(), text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    assert proc.stdout.readline().strip() == 'ready'
    yield proc
    # a Ctrl-C, as a user stops it (the script catches KeyboardInterrupt; a SIGTERM can land
    # inside rclpy's executor and end it with an RCLError instead); killed if it hangs, since
    # the fixture's exit is not what these tests are about
    interrupt(proc, 15)
    ros2('daemon', 'stop')


def test_echo_prints_the_server_side_events_of_a_call(server, tmp_path):
    out = tmp_path / 'echo.txt'
    with open(out, 'w') as sink:
        echo = subprocess.Popen([ROS2, 'service', 'echo', '/echo_fixture/seen'], env=_env(),
                                stdout=sink, stderr=subprocess.STDOUT, text=True)
    try:
        # the echo's subscription is on the graph: the call's events will reach it
        wait_until(lambda: 'Subscription count: 1' in ros2(
            'topic', 'info', '/echo_fixture/seen/_service_event').stdout,
            "the echo's subscription")
        call = ros2('service', 'call', '/echo_fixture/seen', 'std_srvs/srv/SetBool',
                    '{data: true}')
        assert call.returncode == 0, call.stderr
        wait_until(lambda: out.read_text().count('---\n') >= 2, 'two events')
    finally:
        interrupt(echo, 30)
    assert echo.returncode == 2
    documents = out.read_text().split('---\n')
    events = [yaml.safe_load(d) for d in documents[:2]]
    assert [e['info']['event_type'] for e in events] == ['REQUEST_RECEIVED', 'RESPONSE_SENT']
    assert events[0]['request'] == [{'data': True}] and events[0]['response'] == []
    assert events[1]['request'] == [] and \
        events[1]['response'] == [{'success': True, 'message': 'got True'}]
    assert events[0]['info']['sequence_number'] == events[1]['info']['sequence_number'] == 1
    assert len(events[0]['info']['client_gid']) == 16


def test_echo_of_a_service_without_introspection_warns(server):
    result = ros2('service', 'echo', '/echo_fixture/unseen', 'std_srvs/srv/SetBool',
                  '--timeout', '3')
    assert result.returncode == 0
    assert result.stdout == ("No publishers on topic '/echo_fixture/unseen/_service_event'; "
                             'is service introspection on the client or server enabled?\n')


def test_echo_of_an_unknown_service_without_type_is_an_error(server):
    result = ros2('service', 'echo', '/echo_fixture/nothing')
    assert result.returncode == 1
    assert result.stderr.startswith('Could not load the type for the passed service')
    bad = ros2('service', 'echo', '/echo_fixture/seen', 'std_srvs/srv/Nope')
    assert bad.returncode == 1
    assert bad.stderr.startswith("The service type 'std_srvs/srv/Nope' is invalid")
