"""System test of TINMAN's Behave action (issue 20): the real 2D graph, the ``ros2`` command.

The graph is brought up as a user would (``ros2 run eye_arm_nodes bringup``); from other
processes ``ros2 action send_goal --feedback /tinman/behave`` runs a watch of 4 poses (the
feedback walks pose 1 to 4 of 4, the result says 4 examples stored and the model trained),
then a watch of 8 poses that a second client's goal cannot interrupt (rejected) and that a
Ctrl-C of send_goal cancels mid-plan: TINMAN is idle with the examples stored so far, and a
goal of the same watch later resumes where it stopped and ends with every pose stored.
"""
from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import time

import pytest

ROS2 = shutil.which('ros2')
pytestmark = [pytest.mark.system,
              pytest.mark.skipif(ROS2 is None, reason='no ros2 command on PATH')]
TYPE = 'apprentice_msgs/action/Behave'


@pytest.fixture(scope='module')
def graph(tmp_path_factory):
    """The 2D graph (model maxmin_alpha, one pose held out) in a domain of its own."""
    run_dir = tmp_path_factory.mktemp('behave')
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(int(os.environ['ROS_DOMAIN_ID']) + 4),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')
    log = run_dir / 'bringup.log'
    proc = subprocess.Popen(
        [ROS2, 'run', 'eye_arm_nodes', 'bringup', '--scenario', '2d',
         '--memory-dir', str(run_dir / 'memory'), '--run-dir', str(run_dir),
         '--set', 'tinman.n_test=1', '--set', 'tinman.model_kind=maxmin_alpha'],
        env=env, stdout=open(log, 'w'), stderr=subprocess.STDOUT, start_new_session=True)
    try:
        yield env, log, proc
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def wait_for(predicate, what, timeout=120.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(0.3)
    raise AssertionError(f'timed out waiting for {what}')


def ros2(env, *args, timeout=120.0):
    return subprocess.run([ROS2, *args], env=env, capture_output=True, text=True,
                          timeout=timeout, check=False)


def feedback_of(text: str) -> list[dict]:
    """The feedback blocks that send_goal printed: phase, pose, poses, examples_added."""
    blocks = []
    for block in text.split('Feedback:')[1:]:
        block = block.split('Result:')[0]
        fields = dict(re.findall(r'^\s*(phase|pose|poses|examples_added): (\S+)$', block,
                                 re.MULTILINE))
        blocks.append({k: v if k == 'phase' else int(v) for k, v in fields.items()})
    return blocks


def result_of(text: str) -> dict:
    """The scalar fields of the result that send_goal printed."""
    assert 'Result:' in text, text[-3000:]
    return dict(re.findall(r'^\s*(\w+): (.+)$', text.split('Result:')[1], re.MULTILINE))


def state(env) -> dict:
    out = ros2(env, 'topic', 'echo', '/tinman/state', '--once', timeout=30).stdout
    return dict(re.findall(r'^(\w+): (.*)$', out, re.MULTILINE))


def test_watch_goals_give_pose_k_of_n_and_a_ctrl_c_cancels_keeping_the_examples(graph):
    env, log, proc = graph
    wait_for(lambda: 'first own image received' in log.read_text()
             and 'first master image received' in log.read_text()
             or proc.poll() is not None, 'the graph to see both arms', 150.0)
    assert proc.poll() is None, log.read_text()[-3000:]
    wait_for(lambda: 'Action servers: 1' in ros2(env, 'action', 'info', '/tinman/behave',
                                                 timeout=60).stdout, 'the behave action')

    # 1. a watch of 4 poses: pose 1..4 of 4 in the feedback; 3 train and 1 test examples
    done = ros2(env, 'action', 'send_goal', '--feedback', '/tinman/behave', TYPE,
                '{behaviour: watch, poses: 4}', timeout=150)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    feedback = feedback_of(done.stdout)
    assert {f['poses'] for f in feedback} == {4}
    poses = [f['pose'] for f in feedback]
    assert poses == sorted(poses) and set(poses) == {1, 2, 3, 4}
    assert feedback[0]['phase'] == 'move'
    result = result_of(done.stdout)
    assert 'Goal finished with status: SUCCEEDED' in done.stdout
    assert (result['success'], result['poses_done'], result['poses']) == ('true', '4', '4')
    assert (result['examples_added'], result['n_train'], result['n_test']) == ('4', '3', '1')
    assert (result['model_kind'], result['epochs']) == ('maxmin_alpha', '1')

    # 2. a watch of 8 poses, cancelled by Ctrl-C once pose 3 is under way; a second
    # client's goal meanwhile is rejected
    out = log.parent / 'send_goal.txt'
    with open(out, 'w') as sink:
        sender = subprocess.Popen([ROS2, 'action', 'send_goal', '--feedback', '/tinman/behave',
                                   TYPE, '{behaviour: watch, poses: 8}'], env=env,
                                  stdout=sink, stderr=subprocess.STDOUT)
    try:
        wait_for(lambda: any(f.get('pose', 0) >= 3 for f in feedback_of(out.read_text())),
                 'pose 3 of the watch of 8', 90.0)
        second = ros2(env, 'action', 'send_goal', '/tinman/behave', TYPE,
                      '{behaviour: follow}', timeout=60)
        assert 'Goal was rejected.' in second.stdout, second.stdout[-2000:]
        sender.send_signal(signal.SIGINT)
        sender.wait(timeout=30)
    finally:
        if sender.poll() is None:
            sender.kill()
            sender.wait()
    text = out.read_text()
    assert 'Canceling goal...' in text and 'Goal canceled.' in text, text[-3000:]
    before = feedback_of(text.split('Canceling goal...')[0])
    assert {f['poses'] for f in before} == {8}
    stored = max(f['examples_added'] for f in before)
    assert wait_for(lambda: "behave goal 'watch' canceled" in log.read_text(),
                    'the cancel in the log', 30.0)
    now = wait_for(lambda: (lambda s: s if s.get('behaviour') == 'idle' else None)(
        state(env)), 'TINMAN idle after the cancel', 30.0)
    held = int(now['n_train']) + int(now['n_test'])
    assert 4 + stored <= held < 4 + 8, now           # the examples so far kept, not all 8

    # 3. the same watch again: it resumes at the pose it was cancelled at and ends with all
    done = ros2(env, 'action', 'send_goal', '/tinman/behave', TYPE, '{behaviour: watch}',
                timeout=150)
    assert 'Goal finished with status: SUCCEEDED' in done.stdout, done.stdout[-3000:]
    assert re.search(r"watch resumed at pose [3-8] of 8", log.read_text())
    result = result_of(done.stdout)
    assert int(result['poses_done']) == int(result['poses']) >= 8
    # 4 of the first watch and 8 of this one (n_test 1: min(1, 8 - 2) = 1 held out)
    assert (result['n_train'], result['n_test']) == ('10', '2')
    assert state(env)['behaviour'] == 'idle' and proc.poll() is None
