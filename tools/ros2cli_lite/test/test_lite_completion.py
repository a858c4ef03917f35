"""Tab completion of ``ros2`` through argcomplete's protocol, with real ``ros2`` processes.

As argcomplete's own tests do, the command runs with ``_ARGCOMPLETE=1``, ``COMP_LINE`` and
``COMP_POINT`` set, and the candidates are read from ``_ARGCOMPLETE_STDOUT_FILENAME``
(separated by ``_ARGCOMPLETE_IFS``). The expected candidates are the documented commands,
verbs and options of the parser, packages and interfaces known to be installed with the
ROS 2 wheels, directories made here, and topics, services and nodes of a talker started
here.
"""

from __future__ import annotations

import os
from pathlib import Path
import shutil
import subprocess
import sys
import textwrap
import time

import pytest

pytest.importorskip('argcomplete')

DOMAIN_ID = os.environ.get('ROS_DOMAIN_ID') or str(140 + os.getpid() % 60)


def _ros2() -> str:
    exe = shutil.which('ros2')
    if exe is None or 'ros2cli_lite' not in Path(exe).read_text(errors='replace')[:4000]:
        pytest.skip('ros2cli_lite is not the ros2 on PATH')
    return exe


def complete(line: str, tmp_path: Path, cwd: Path | None = None) -> list[str]:
    """Run ``ros2`` as the bash completion hook does and return the candidates."""
    out = tmp_path / 'completions.txt'
    env = dict(os.environ)
    env.update({'_ARGCOMPLETE': '1', '_ARGCOMPLETE_SHELL': 'bash', 'COMP_LINE': line,
                'COMP_POINT': str(len(line)), '_ARGCOMPLETE_IFS': '\013',
                '_ARGCOMPLETE_STDOUT_FILENAME': str(out), 'ROS_DOMAIN_ID': DOMAIN_ID,
                'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'})
    result = subprocess.run([_ros2()], env=env, cwd=cwd, capture_output=True, text=True,
                            timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    text = out.read_text() if out.exists() else ''
    return [c.strip() for c in text.split('\013') if c.strip()]


def test_completes_commands(tmp_path):
    got = complete('ros2 ', tmp_path)
    for command in ('bag', 'interface', 'launch', 'node', 'param', 'pkg', 'run', 'service',
                    'topic'):
        assert command in got
    assert complete('ros2 to', tmp_path) == ['topic']


def test_completes_verbs_and_options(tmp_path):
    assert set(complete('ros2 bag ', tmp_path)) >= {'info', 'play', 'record'}
    assert complete('ros2 bag re', tmp_path) == ['record']
    assert set(complete('ros2 topic echo --qos-r', tmp_path)) == {'--qos-reliability'}
    assert set(complete('ros2 bag play --r', tmp_path)) == {
        '--rate', '--read-ahead-queue-size', '--regex', '--remap'}
    assert set(complete('ros2 topic pub --qos-profile sensor', tmp_path)) == {'sensor_data'}


def test_completes_packages_and_interfaces(tmp_path):
    assert 'std_msgs' in complete('ros2 pkg prefix std_', tmp_path)
    got = complete('ros2 interface show std_msgs/msg/Str', tmp_path)
    assert got == ['std_msgs/msg/String']
    assert 'geometry_msgs/msg/PoseStamped' in complete(
        'ros2 topic pub /x geometry_msgs/msg/Pose', tmp_path)


def test_completes_bag_directories(tmp_path):
    (tmp_path / 'rosbag2_a').mkdir()
    (tmp_path / 'rosbag2_b').mkdir()
    (tmp_path / 'rosbag2_file.txt').write_text('')
    assert set(complete('ros2 bag info rosbag2_', tmp_path, cwd=tmp_path)) == {
        'rosbag2_a/', 'rosbag2_b/'}


TALKER = textwrap.dedent('''
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from std_msgs.msg import String
    rclpy.init()
    node = rclpy.create_node('completion_talker', namespace='/compl')
    node.create_publisher(String, '/compl/chatter', 10)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
''')


@pytest.mark.system
def test_completes_graph_names(tmp_path):
    script = tmp_path / 'talker.py'
    script.write_text(TALKER)
    env = dict(os.environ, ROS_DOMAIN_ID=DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    talker = subprocess.Popen([sys.executable, str(script)], env=env)
    try:
        # discovery of a new process can take a while on a loaded machine: retry a few times
        for _ in range(10):
            topics = complete('ros2 topic echo /compl/', tmp_path)
            if topics:
                break
            time.sleep(1)
        assert topics == ['/compl/chatter']
        assert complete('ros2 node info /compl/', tmp_path) == ['/compl/completion_talker']
        services = complete('ros2 service type /compl/completion_talker/get_par', tmp_path)
        assert set(services) == {'/compl/completion_talker/get_parameters',
                                 '/compl/completion_talker/get_parameter_types'}
    finally:
        talker.terminate()
        talker.wait(timeout=30)
