"""System test of ``ros2 daemon`` and of the graph verbs through it (tools/ros2cli_lite).

Real processes: a small rclpy node of our own (written out below) with a publisher, a
subscription and a service, the ``ros2`` command, and its daemon. Expectations come from
ros2cli Jazzy: the daemon verbs' texts ("The daemon has been started", "... is already
running", "... is running", "... is not running", "... has been stopped"), a graph verb
spawning the daemon on first use unless ``--no-daemon``, the daemon's port 11511 +
ROS_DOMAIN_ID, and output that does not depend on whether the daemon answered.

That a verb really asks the daemon (and only the daemon of its own domain, with its own
discovery settings) is checked with a stand-in daemon: an XML-RPC server of this test on the
daemon's port that describes a graph no DDS participant has. Every daemon a test starts is
stopped by it. Nothing asserts on durations (bench/bench_graph_verbs.py measures speed).
"""

from __future__ import annotations

import os
from pathlib import Path
import shutil
import subprocess
import sys
import threading
import time
from xmlrpc.server import SimpleXMLRPCRequestHandler, SimpleXMLRPCServer

import pytest

# the session's domain (tests/conftest.py sets one per run; 74 when run alone), and the next
DOMAIN = int(os.environ.get('ROS_DOMAIN_ID') or 74)
OTHER_DOMAIN = (DOMAIN + 1) % 233
ROS2 = shutil.which('ros2', path=str(Path(sys.executable).parent))
if ROS2 is not None and 'ros2cli_lite' not in Path(ROS2).read_text(errors='replace')[:4000]:
    ROS2 = None
pytestmark = [pytest.mark.system,
              pytest.mark.skipif(ROS2 is None, reason='ros2cli_lite is not installed')]

NODE = '''
import rclpy
from rclpy.executors import ExternalShutdownException
from std_msgs.msg import String
from std_srvs.srv import SetBool
rclpy.init()
node = rclpy.create_node('graph_fixture', namespace='/lite')
pub = node.create_publisher(String, 'chatter', 10)
node.create_subscription(String, 'in', lambda msg: None, 10)
node.create_service(SetBool, 'set', lambda request, response: response)
node.create_timer(0.5, lambda: pub.publish(String(data='x')))
print('ready', flush=True)
try:
    rclpy.spin(node)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
'''


def env_for(domain: int = DOMAIN, **extra: str) -> dict[str, str]:
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    env.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
    env.update(extra)
    return env


def ros2(*args: str, env: dict[str, str] | None = None,
         timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([ROS2, *args], env=env or env_for(), capture_output=True,
                          text=True, timeout=timeout, check=False)


def wait_until(probe, what: str, timeout: float = 40.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        result = probe()
        if result:
            return result
        time.sleep(0.2)
    pytest.fail(f'timed out after {timeout} s waiting for {what}')


def stop_daemon(env: dict[str, str]) -> None:
    ros2('daemon', 'stop', env=env)


@pytest.fixture
def no_daemon():
    """No daemon on our domains before and after the test."""
    for domain in (DOMAIN, OTHER_DOMAIN):
        stop_daemon(env_for(domain))
    yield
    for domain in (DOMAIN, OTHER_DOMAIN):
        stop_daemon(env_for(domain))
        assert ros2('daemon', 'status', env=env_for(domain)).stdout.strip() == \
            'The daemon is not running'


@pytest.fixture(scope='module')
def graph_node():
    proc = subprocess.Popen([sys.executable, '-c', NODE], env=env_for(), text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    assert proc.stdout.readline().strip() == 'ready'
    yield proc
    proc.terminate()
    try:
        proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=5)


def test_start_status_stop_texts(no_daemon):
    assert ros2('daemon', 'status').stdout == 'The daemon is not running\n'
    started = ros2('daemon', 'start')
    assert (started.returncode, started.stdout) == (0, 'The daemon has been started\n')
    again = ros2('daemon', 'start')
    assert (again.returncode, again.stdout) == (0, 'The daemon is already running\n')
    assert ros2('daemon', 'status').stdout == 'The daemon is running\n'
    # the daemon of DOMAIN is not the daemon of OTHER_DOMAIN
    assert ros2('daemon', 'status', env=env_for(OTHER_DOMAIN)).stdout == \
        'The daemon is not running\n'
    stopped = ros2('daemon', 'stop')
    assert (stopped.returncode, stopped.stdout) == (0, 'The daemon has been stopped\n')
    assert ros2('daemon', 'stop').stdout == 'The daemon is not running\n'
    assert ros2('daemon', 'status').stdout == 'The daemon is not running\n'


def test_bad_domain_id_is_a_clear_error(no_daemon):
    result = ros2('daemon', 'status', env=env_for(DOMAIN, ROS_DOMAIN_ID='seventy'))
    assert result.returncode == 1
    assert 'ROS_DOMAIN_ID must be an integer from 0 to 232' in result.stderr
    assert 'Traceback' not in result.stderr


def test_first_graph_verb_spawns_the_daemon_unless_no_daemon(no_daemon, graph_node):
    listed = ros2('topic', 'list', '--no-daemon')
    assert '/lite/chatter' in listed.stdout.splitlines()
    assert ros2('daemon', 'status').stdout == 'The daemon is not running\n'
    listed = ros2('node', 'list')
    assert '/lite/graph_fixture' in listed.stdout.splitlines()
    wait_until(lambda: ros2('daemon', 'status').stdout == 'The daemon is running\n',
               'the daemon spawned by the first graph verb')


# Each case: arguments; what the output must hold, worked out from the fixture node.
CASES = [
    (['topic', 'list'], ['/lite/chatter', '/lite/in', '/parameter_events', '/rosout']),
    (['topic', 'list', '-t'], ['/lite/chatter [std_msgs/msg/String]',
                               '/lite/in [std_msgs/msg/String]']),
    (['topic', 'list', '-c'], None),
    (['topic', 'type', '/lite/chatter'], ['std_msgs/msg/String']),
    (['topic', 'info', '/lite/chatter'], ['Type: std_msgs/msg/String', 'Publisher count: 1',
                                          'Subscription count: 0']),
    (['topic', 'info', '-v', '/lite/in'], ['Node name: graph_fixture',
                                           'Node namespace: /lite',
                                           'Endpoint type: SUBSCRIPTION',
                                           '  Reliability: RELIABLE']),
    (['service', 'list', '-t'], ['/lite/set [std_srvs/srv/SetBool]']),
    (['service', 'type', '/lite/set'], ['std_srvs/srv/SetBool']),
    (['node', 'list'], ['/lite/graph_fixture']),
    (['node', 'info', '/lite/graph_fixture'], ['/lite/graph_fixture', '  Subscribers:',
                                               '    /lite/in: std_msgs/msg/String',
                                               '    /lite/set: std_srvs/srv/SetBool',
                                               '  Action Servers:']),
]


@pytest.mark.parametrize(('args', 'expected'), CASES, ids=[' '.join(c[0]) for c in CASES])
def test_output_is_the_same_through_the_daemon(no_daemon, graph_node, args, expected):
    direct = wait_until(lambda: (r := ros2(*args, '--no-daemon')).returncode == 0 and (
        expected is None or all(e in r.stdout.splitlines() for e in expected)) and r,
        f'ros2 {" ".join(args)} --no-daemon')
    assert ros2('daemon', 'start').stdout == 'The daemon has been started\n'
    # at once after the start: the verb waits for the young daemon's discovery
    through = ros2(*args)
    assert ros2('daemon', 'status').stdout == 'The daemon is running\n'
    assert (through.returncode, through.stdout, through.stderr) == \
        (0, direct.stdout, direct.stderr)
    warm = ros2(*args)
    assert (warm.returncode, warm.stdout) == (0, direct.stdout)


def test_missing_names_through_the_daemon(no_daemon, graph_node):
    assert ros2('daemon', 'start').returncode == 0
    missing = ros2('topic', 'type', '/lite/nothing')
    assert (missing.returncode, missing.stdout) == (1, '')
    info = ros2('topic', 'info', '/lite/nothing')
    assert info.returncode == 1 and info.stderr.strip() == "Unknown topic '/lite/nothing'"
    node = ros2('node', 'info', '/lite/nobody')
    assert node.returncode == 1 and node.stderr.strip() == "Unable to find node '/lite/nobody'"


class _Handler(SimpleXMLRPCRequestHandler):
    rpc_paths = ('/ros2cli/',)

    def log_message(self, *args) -> None:
        pass


@pytest.fixture
def stand_in_daemon(request):
    """An XML-RPC server on a domain's daemon port describing a graph DDS cannot show.

    Parametrised indirectly with ``(domain, settings_override)``.
    """
    domain, override = request.param
    env = env_for(domain)
    keys = ('ROS_DOMAIN_ID', 'RMW_IMPLEMENTATION', 'ROS_AUTOMATIC_DISCOVERY_RANGE',
            'ROS_STATIC_PEERS', 'ROS_LOCALHOST_ONLY', 'ROS_DISCOVERY_SERVER',
            'ROS_SUPER_CLIENT', 'FASTRTPS_DEFAULT_PROFILES_FILE',
            'FASTDDS_DEFAULT_PROFILES_FILE', 'CYCLONEDDS_URI', 'ROS_SECURITY_ENABLE',
            'ROS_SECURITY_STRATEGY', 'ROS_SECURITY_KEYSTORE', 'ROS_SECURITY_ENCLAVE_OVERRIDE')
    settings = {k: env.get(k, '') for k in keys}
    settings.update(override)
    stop_daemon(env)
    server = SimpleXMLRPCServer(('127.0.0.1', 11511 + domain), requestHandler=_Handler,
                                logRequests=False, allow_none=True)
    graph = [['/only/in/the/stand_in', ['std_msgs/msg/Empty']]]
    server.register_function(lambda: {'age': 100.0, 'quiet': 100.0, 'has_nodes': True,
                                      'settings': settings, 'pid': 0}, 'ros2cli_lite.status')
    server.register_function(lambda: graph, 'get_topic_names_and_types')
    server.register_function(lambda: [], 'get_service_names_and_types')
    server.register_function(lambda: [['stand_in', '/']], 'get_node_names_and_namespaces')
    server.register_function(lambda: 'stand_in', 'get_name')
    server.register_function(lambda: '/', 'get_namespace')
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield domain
    server.shutdown()
    server.server_close()


@pytest.mark.parametrize('stand_in_daemon', [(DOMAIN, {})], indirect=True)
def test_a_running_daemon_is_asked(stand_in_daemon):
    listed = ros2('topic', 'list', '-t')
    assert listed.stdout == '/only/in/the/stand_in [std_msgs/msg/Empty]\n'
    assert ros2('node', 'list').stdout == '/stand_in\n'
    direct = ros2('topic', 'list', '--no-daemon', '--spin-time', '0.2')
    assert '/only/in/the/stand_in' not in direct.stdout


@pytest.mark.parametrize('stand_in_daemon', [(OTHER_DOMAIN, {})], indirect=True)
def test_the_daemon_of_another_domain_is_never_asked(no_daemon, stand_in_daemon):
    listed = ros2('topic', 'list', '--spin-time', '0.2')     # on DOMAIN
    assert listed.returncode == 0
    assert '/only/in/the/stand_in' not in listed.stdout
    assert '/only/in/the/stand_in' in ros2('topic', 'list', env=env_for(OTHER_DOMAIN)).stdout


@pytest.mark.parametrize('stand_in_daemon',
                         [(DOMAIN, {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'})], indirect=True)
def test_a_daemon_of_other_discovery_settings_is_not_asked(stand_in_daemon):
    listed = ros2('topic', 'list', '--spin-time', '0.2')
    assert listed.returncode == 0
    assert '/only/in/the/stand_in' not in listed.stdout


def test_a_daemon_spawned_on_first_use_stops_when_its_graph_is_empty(no_daemon, monkeypatch):
    """With no other node in the graph, such a daemon stops after its empty timeout."""
    from ros2cli_lite import daemon
    for key, value in env_for(OTHER_DOMAIN).items():
        monkeypatch.setenv(key, value)
    assert daemon.spawn(wait=20.0, empty_timeout=5.0) is True
    assert daemon.is_running()           # it answered: spawn waited for it
    wait_until(lambda: not daemon.is_running(), 'the empty-graph daemon to stop', 60.0)
    assert ros2('daemon', 'status', env=env_for(OTHER_DOMAIN)).stdout == \
        'The daemon is not running\n'


@pytest.mark.parametrize('stand_in_daemon', [(DOMAIN, {})], indirect=True)
def test_tab_completion_asks_a_running_daemon(stand_in_daemon, tmp_path):
    pytest.importorskip('argcomplete')
    out = tmp_path / 'completions.txt'
    line = 'ros2 topic echo /only/'
    env = env_for(DOMAIN, _ARGCOMPLETE='1', _ARGCOMPLETE_SHELL='bash', COMP_LINE=line,
                  COMP_POINT=str(len(line)), _ARGCOMPLETE_IFS='\013',
                  _ARGCOMPLETE_STDOUT_FILENAME=str(out))
    result = subprocess.run([ROS2], env=env, capture_output=True, text=True, timeout=60,
                            check=False)
    assert result.returncode == 0, result.stderr
    assert [c.strip() for c in out.read_text().split('\013') if c.strip()] == \
        ['/only/in/the/stand_in']


def test_a_daemon_gone_before_the_command_asks_it_is_replaced_by_discovery(
        no_daemon, graph_node, monkeypatch):
    """The status said running, then the daemon stopped: the session discovers itself."""
    from ros2cli_lite import daemon
    for key, value in env_for().items():
        monkeypatch.setenv(key, value)
    session = daemon.DaemonSession()          # nothing answers on the port
    with session:
        assert session.direct is True
        found = session.find_topic_types('/lite/chatter')
    assert found == ['std_msgs/msg/String']
