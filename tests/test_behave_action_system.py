"""System test of TINMAN's Behave action (issue 20): the real 2D graph, the ``ros2`` command.

The graph is brought up as a user would (``ros2 run eye_arm_nodes bringup``); from other
processes ``ros2 action send_goal --feedback /tinman/behave`` runs a watch of 4 poses (the
feedback walks pose 1 to 4 of 4, the result says 4 examples stored and the model trained);
a follow until cancelled, during which a second client's goal is rejected, ended by a
Ctrl-C of send_goal; a watch of 10 poses that a Ctrl-C cancels mid-plan: TINMAN is idle
with the examples stored so far, and a goal of the same watch later resumes where it
stopped and ends with every pose stored.
"""
from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import time

import pytest

from eye_arm_nodes.testing.graph_harness import session_domain

ROS2 = shutil.which('ros2')
pytestmark = [pytest.mark.system, pytest.mark.long(rank=5),
              pytest.mark.skipif(ROS2 is None, reason='no ros2 command on PATH')]
TYPE = 'apprentice_msgs/action/Behave'


@pytest.fixture(scope='module')
def graph(tmp_path_factory):
    """The 2D graph (model maxmin_alpha, one pose held out) in a domain of its own."""
    run_dir = tmp_path_factory.mktemp('behave')
    env = dict(os.environ)
    env.update(ROS_DOMAIN_ID=str(session_domain(4)),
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
        ros2(env, 'daemon', 'stop', timeout=30)   # the one the ros2 commands started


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


class Sender:
    """``ros2 action send_goal --feedback`` in the background, its output in a file."""

    def __init__(self, env, out, goal):
        self.out = out
        with open(out, 'w') as sink:
            self.proc = subprocess.Popen([ROS2, 'action', 'send_goal', '--feedback',
                                          '/tinman/behave', TYPE, goal], env=env,
                                         stdout=sink, stderr=subprocess.STDOUT)

    def wait(self, predicate, what):
        wait_for(lambda: predicate(feedback_of(self.out.read_text()))
                 or self.proc.poll() is not None, what, 90.0)
        assert self.proc.poll() is None, self.out.read_text()[-3000:]

    def interrupt(self) -> str:
        """Ctrl-C; the output once send_goal has ended."""
        self.proc.send_signal(signal.SIGINT)
        self.proc.wait(timeout=30)
        return self.out.read_text()

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def state(env) -> dict:
    out = ros2(env, 'topic', 'echo', '/tinman/state', '--once', timeout=120).stdout
    return dict(re.findall(r'^(\w+): (.*)$', out, re.MULTILINE))


def test_watch_goals_give_pose_k_of_n_and_a_ctrl_c_cancels_keeping_the_examples(graph):
    env, log, proc = graph
    wait_for(lambda: 'first own image received' in log.read_text()
             and 'first master image received' in log.read_text()
             or proc.poll() is not None, 'the graph to see both arms', 150.0)
    assert proc.poll() is None, log.read_text()[-3000:]
    # (send_goal waits for the action server itself)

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

    # 2. a follow until cancelled: a second client's goal meanwhile is rejected, and a
    # Ctrl-C of send_goal cancels it
    follow = Sender(env, log.parent / 'follow.txt', '{behaviour: follow}')
    try:
        follow.wait(lambda fb: any(f.get('phase') == 'follow' for f in fb), 'following')
        second = ros2(env, 'action', 'send_goal', '/tinman/behave', TYPE,
                      '{behaviour: watch, poses: 5}', timeout=60)
        assert 'Goal was rejected.' in second.stdout, second.stdout[-2000:]
        text = follow.interrupt()
    finally:
        follow.kill()
    assert 'Goal canceled.' in text, text[-3000:]
    wait_for(lambda: state(env).get('behaviour') == 'idle', 'TINMAN idle after the follow')

    # 3. a watch of 10 poses, cancelled by Ctrl-C once pose 3 is under way
    watch = Sender(env, log.parent / 'watch.txt', '{behaviour: watch, poses: 10}')
    try:
        watch.wait(lambda fb: any(f.get('pose', 0) >= 3 for f in fb), 'pose 3 of 10')
        text = watch.interrupt()
    finally:
        watch.kill()
    assert 'Canceling goal...' in text and 'Goal canceled.' in text, text[-3000:]
    before = feedback_of(text.split('Canceling goal...')[0])
    assert {f['poses'] for f in before} == {10}
    stored = max(f['examples_added'] for f in before)
    assert wait_for(lambda: "behave goal 'watch' canceled" in log.read_text(),
                    'the cancel in the log', 30.0)
    now = wait_for(lambda: (lambda s: s if s.get('behaviour') == 'idle' else None)(
        state(env)), 'TINMAN idle after the cancel', 30.0)
    held = int(now['n_train']) + int(now['n_test'])
    assert 4 + stored <= held < 4 + 10, now          # the examples so far kept, not all 10

    # 4. the same watch again: it resumes at the pose it was cancelled at and ends with all
    done = ros2(env, 'action', 'send_goal', '/tinman/behave', TYPE, '{behaviour: watch}',
                timeout=150)
    assert 'Goal finished with status: SUCCEEDED' in done.stdout, done.stdout[-3000:]
    assert re.search(r"watch resumed at pose ([3-9]|10) of 10", log.read_text())
    result = result_of(done.stdout)
    assert int(result['poses_done']) == int(result['poses']) >= 10
    # 4 of the first watch and 10 of this one (n_test 1: min(1, 10 - 2) = 1 held out)
    assert (result['n_train'], result['n_test']) == ('12', '2')
    assert state(env)['behaviour'] == 'idle' and proc.poll() is None
