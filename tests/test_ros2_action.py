"""System test of ``ros2 action list / info / type / send_goal`` (tools/ros2cli_lite).

The ROS 2 wheels carry no action type, so the test uses the workspace's own,
``apprentice_msgs/action/Train`` (built by the set-up): a Train action server of the test's
own (written out below; it counts the epochs a goal asks for, rejects a goal without a model
kind) runs as a real process beside a node holding an action client; ``ros2`` processes are
checked against ros2cli Jazzy's texts ("Waiting for an action server to become
available...", "Sending goal:", "Goal accepted with ID:", "Feedback:", "Result:", "Goal
finished with status: SUCCEEDED", "Canceling goal...", "Goal canceled.", "Goal was
rejected.") and its layout (the message's YAML after the heading, its first line indented),
worked out by hand for the goal, each epoch's feedback and the result. Every daemon a test
starts is stopped.
"""

from __future__ import annotations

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

SERVER = '''
import time
import rclpy
from rclpy.action import ActionClient, ActionServer, CancelResponse, GoalResponse
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from apprentice_msgs.action import Train


def execute(goal_handle):
    goal = goal_handle.request
    epochs = int(dict(zip(goal.option_names, goal.option_values)).get('epochs', 3))
    feedback = Train.Feedback(phase='fitting', epochs=epochs)
    for k in range(1, epochs + 1):
        if goal_handle.is_cancel_requested:
            goal_handle.canceled()
            print('canceled', bytes(goal_handle.goal_id.uuid).hex(), flush=True)
            return Train.Result(message='cancelled')
        feedback.epoch = k
        goal_handle.publish_feedback(feedback)
        time.sleep(0.1)
    goal_handle.succeed()
    return Train.Result(success=True, message=f'trained {goal.model_kind}', epochs=epochs)


rclpy.init()
server_node = rclpy.create_node('train_server', namespace='/lite')
ActionServer(server_node, Train, 'train', execute_callback=execute,
             goal_callback=lambda goal: (GoalResponse.ACCEPT if goal.model_kind
                                         else GoalResponse.REJECT),
             cancel_callback=lambda goal_handle: CancelResponse.ACCEPT)
client_node = rclpy.create_node('train_watcher')
client = ActionClient(client_node, Train, '/lite/train')
executor = MultiThreadedExecutor()
executor.add_node(server_node)
executor.add_node(client_node)
print('ready', flush=True)
try:
    executor.spin()
except (KeyboardInterrupt, ExternalShutdownException):
    pass
'''


@pytest.fixture(scope='module')
def env() -> dict[str, str]:
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(DOMAIN), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    env.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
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


TYPE = 'apprentice_msgs/action/Train'
ACTION_FILE = (Path(__file__).resolve().parents[1] / 'src' / 'apprentice_msgs' / 'action'
               / 'Train.action')


def feedback_lines(epoch: int, epochs: int) -> list[str]:
    """ros2cli's text of one Train feedback (the test server's: phase fitting, no RMSE)."""
    return ['Feedback:', '    phase: fitting', f'epoch: {epoch}', f'epochs: {epochs}',
            'joints: []', 'rmse_si: []', 'elapsed:', '  sec: 0', '  nanosec: 0', '']


def result_lines(kind: str, epochs: int) -> list[str]:
    """ros2cli's text of the test server's Train result."""
    return ['Result:', '    success: true', f'message: trained {kind}', f'epochs: {epochs}',
            'duration:', '  sec: 0', '  nanosec: 0', 'joints: []', 'rmse: []', 'rmse_si: []',
            'cv_rmse: []', 'cv_rmse_si: []', '']


@pytest.mark.parametrize('daemon', ['--no-daemon', 'daemon'])
def test_list_type_and_info(env, server, daemon):
    extra = ['--no-daemon'] if daemon == '--no-daemon' else []
    listed = wait_until(lambda: (r := ros2(env, 'action', 'list', *extra)).stdout ==
                        '/lite/train\n' and r, 'the action in the list')
    assert listed.returncode == 0
    assert ros2(env, 'action', 'list', '-t', *extra).stdout == f'/lite/train [{TYPE}]\n'
    assert ros2(env, 'action', 'list', '-c', *extra).stdout == '1\n'
    typed = ros2(env, 'action', 'type', '/lite/train', *extra)
    assert (typed.returncode, typed.stdout) == (0, f'{TYPE}\n')
    missing = ros2(env, 'action', 'type', '/lite/nothing', *extra)
    assert (missing.returncode, missing.stdout) == (1, '')
    info = ros2(env, 'action', 'info', '/lite/train', *extra)
    assert info.stdout == ('Action: /lite/train\nAction clients: 1\n    /train_watcher\n'
                           'Action servers: 1\n    /lite/train_server\n')
    info_t = ros2(env, 'action', 'info', '/lite/train', '-t', *extra)
    assert info_t.stdout.splitlines()[2] == f'    /train_watcher [{TYPE}]'
    assert ros2(env, 'action', 'info', '/lite/train', '-c', *extra).stdout == \
        'Action: /lite/train\nAction clients: 1\nAction servers: 1\n'
    node = ros2(env, 'node', 'info', '/lite/train_server', *extra).stdout
    assert f'  Action Servers:\n    /lite/train: {TYPE}\n' in node


def test_info_of_an_unknown_and_of_an_invalid_action(env, server):
    unknown = ros2(env, 'action', 'info', '/lite/nothing')
    assert unknown.stdout == 'Action: /lite/nothing\nAction clients: 0\nAction servers: 0\n'
    bad = ros2(env, 'action', 'info', '/lite/2fast')
    assert bad.returncode == 1
    assert bad.stderr.strip() == \
        "Invalid action name '/lite/2fast': a token must not start with a digit"


def test_send_goal_with_feedback(env, server):
    result = ros2(env, 'action', 'send_goal', '/lite/train', TYPE,
                  '{model_kind: classic, option_names: [epochs], option_values: [3]}',
                  '--feedback')
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[:9] == ['Waiting for an action server to become available...',
                         'Sending goal:', '     model_kind: classic', 'option_names:',
                         '- epochs', 'option_values:', '- 3.0', 'cv_folds: 0', '']
    assert re.fullmatch(r'Goal accepted with ID: [0-9a-f]{32}', lines[9])
    # a feedback per epoch (1, 2, 3 of 3), then the result
    expected = ['']
    for epoch in (1, 2, 3):
        expected += feedback_lines(epoch, 3)
    expected += [*result_lines('classic', 3), 'Goal finished with status: SUCCEEDED']
    assert lines[10:] == expected


def test_send_goal_without_feedback_and_from_stdin(env, server):
    result = subprocess.run([ROS2, 'action', 'send_goal', '/lite/train',
                             'apprentice_msgs/Train', '--stdin'],
                            input='model_kind: rbf\noption_names: [epochs]\n'
                                  'option_values: [2.0]\n',
                            env=env, capture_output=True, text=True, timeout=90, check=False)
    assert result.returncode == 0, result.stderr
    assert 'Feedback:' not in result.stdout
    assert result.stdout.endswith('\n'.join(result_lines('rbf', 2)) +
                                  '\nGoal finished with status: SUCCEEDED\n')


def test_rejected_goal(env, server):
    result = ros2(env, 'action', 'send_goal', '/lite/train', TYPE, '{model_kind: ""}')
    assert result.returncode == 0
    assert result.stdout.splitlines()[-1] == 'Goal was rejected.'


def test_ctrl_c_cancels_the_goal(env, server, tmp_path):
    out = tmp_path / 'send_goal.txt'
    with open(out, 'w') as sink:
        proc = subprocess.Popen([ROS2, 'action', 'send_goal', '-f', '/lite/train', TYPE,
                                 '{model_kind: classic, option_names: [epochs], '
                                 'option_values: [400]}'],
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
    # as ros2cli: 'Canceling goal...', then (its feedback callback still runs while it waits
    # for the cancel's answer) maybe a feedback that was on its way, then 'Goal canceled.'
    lines = text.splitlines()
    assert lines[-1] == 'Goal canceled.', text
    assert 'Canceling goal...' in lines[:-1], text
    after = lines[lines.index('Canceling goal...') + 1:-1]
    assert all(line == 'Feedback:' or line.startswith(' ') or ':' in line or line == ''
               for line in after), text
    assert 'Result:' not in text
    wait_until(lambda: f'canceled {accepted.group(1)}' in server.read_text(),
               'the server to cancel the goal')


def test_bad_inputs(env, server):
    bad_type = ros2(env, 'action', 'send_goal', '/lite/train', 'apprentice_msgs/action/Nope')
    assert bad_type.returncode == 1
    assert bad_type.stderr.startswith('The passed action type is invalid: ')
    assert 'Traceback' not in bad_type.stderr
    bad_field = ros2(env, 'action', 'send_goal', '/lite/train', TYPE, '{model_knd: rbf}')
    assert bad_field.returncode == 1
    assert bad_field.stderr.startswith('Failed to populate message fields: ')
    assert 'model_kind' in bad_field.stderr            # the valid field is named


def test_interface_show_of_the_action(env):
    shown = ros2(env, 'interface', 'show', TYPE)
    # the file, each nested builtin_interfaces/Duration expanded below its field (a tab)
    expected = []
    for line in ACTION_FILE.read_text().splitlines():
        expected.append(line)
        if line.startswith('builtin_interfaces/Duration '):
            expected += ['\tint32 sec', '\tuint32 nanosec']
    assert (shown.returncode, shown.stdout) == (0, '\n'.join(expected) + '\n')
