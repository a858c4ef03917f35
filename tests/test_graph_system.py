"""System tests of the apprentice graph: real processes, real DDS, the `ros2` command.

1. A user brings the graph up (``ros2 run eye_arm_nodes bringup``) and drives it from other
   shells with ``ros2 topic echo``, ``ros2 service call`` and ``ros2 param``.
2. The main job runs a short scenario end to end (watch, train, follow a demonstration,
   repeat, sleep) and its report shows the apprentice following the master.

The 3D main job is in ``test_graph_3d_system.py`` (a module of its own, so that a second
pytest worker can run it beside these).
"""
from __future__ import annotations

import json
import os
from pathlib import Path
import shutil
import signal
import subprocess
import time

import pytest

from eye_arm_nodes.testing.graph_harness import process_env as env_for
from eye_arm_nodes.testing.graph_harness import session_domain

ROOT = Path(__file__).resolve().parents[1]
ROS2 = shutil.which('ros2')
pytestmark = [pytest.mark.system, pytest.mark.long(rank=2),
              pytest.mark.skipif(ROS2 is None, reason='no ros2 command on PATH')]


def ros2(*args, env, timeout=120.0, check=True):
    """Run ``ros2 *args``; with ``check=False`` a command that does not finish in ``timeout``
    seconds counts as one that failed (empty output), so that a poll asks again.

    The timeouts are generous: on a machine whose two cores are busy (two busy loops and the
    3D main job on the other pytest worker) one `ros2 topic echo --once` of a camera took
    more than 30 s; the test is about what the commands show, not how soon.
    """
    try:
        result = subprocess.run([ROS2, *args], env=env, capture_output=True, text=True,
                                timeout=timeout, check=False)
    except subprocess.TimeoutExpired:
        if check:
            raise AssertionError(
                f'ros2 {" ".join(args)} did not finish in {timeout:.0f} s') from None
        return subprocess.CompletedProcess([ROS2, *args], -1, '', 'timed out')
    if check and result.returncode != 0:
        raise AssertionError(f'ros2 {" ".join(args)} failed ({result.returncode}):\n'
                             f'{result.stdout[-2000:]}\n{result.stderr[-2000:]}')
    return result


def wait_output(predicate, what, timeout=120.0, interval=0.5):
    end = time.monotonic() + timeout
    last = None
    while time.monotonic() < end:
        last = predicate()
        if last:
            return last
        time.sleep(interval)
    raise AssertionError(f'timed out waiting for {what}')


@pytest.fixture
def bringup(tmp_path_factory):
    """The 2D graph brought up as a user would, with a short teaching plan.

    Function scope: the graph is stopped as soon as its one test ends, so that it does not
    run (and take a core) beside the main-job tests of this module.
    """
    run_dir = tmp_path_factory.mktemp('bringup')
    env = env_for(session_domain(16))
    proc = subprocess.Popen(
        [ROS2, 'run', 'eye_arm_nodes', 'bringup', '--scenario', '2d',
         '--memory-dir', str(run_dir / 'memory'), '--run-dir', str(run_dir),
         '--set', 'tinman.n_poses=14', '--set', 'tinman.n_test=2',
         '--set', 'tinman.model_kind=maxmin_alpha'],
        env=env, stdout=open(run_dir / 'bringup.log', 'w'), stderr=subprocess.STDOUT,
        start_new_session=True)
    try:
        yield env, run_dir, proc
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def tinman_state(env) -> str:
    return ros2('topic', 'echo', '/tinman/state', '--once', env=env, timeout=60,
                check=False).stdout


def test_user_drives_the_graph_with_the_ros2_command(bringup):
    env, run_dir, proc = bringup
    # every node of the graph is up, as separate processes
    names = wait_output(lambda: (lambda out: out if all(
        n in out for n in ('/apprentice/rtx_driver', '/master/master_arm', '/tinman/tinman',
                           '/eye_arm/eye_arm_neuron', '/human_overhead/human_overhead',
                           '/apprentice_overhead/apprentice_overhead')) else None)(
        ros2('node', 'list', env=env, check=False).stdout), 'the six nodes')
    assert proc.poll() is None, names

    echo = ros2('topic', 'echo', '/apprentice/joint_states', '--once', env=env)
    assert 'apprentice_shoulder' in echo.stdout and 'position:' in echo.stdout

    image = ros2('topic', 'echo', '/human_overhead/image_raw', '--once', '--qos-profile',
                 'sensor_data', '--field', 'encoding', env=env)
    assert 'mono8' in image.stdout

    # an unknown behaviour is refused with the accepted ones named
    refused = ros2('service', 'call', '/tinman/set_behaviour',
                   'apprentice_msgs/srv/SetBehaviour', '{behaviour: dance}', env=env)
    assert 'success=False' in refused.stdout or 'success: false' in refused.stdout
    assert 'accepted: idle, learn, watch' in refused.stdout

    # watch: the simulated person imitates the apprentice over 14 poses, then it trains
    started = ros2('service', 'call', '/tinman/set_behaviour',
                   'apprentice_msgs/srv/SetBehaviour', '{behaviour: watch}', env=env)
    assert 'success=True' in started.stdout or 'success: true' in started.stdout
    # the end of the watch and its training: idle again, with the 12 + 2 examples stored
    # (before the watch TINMAN is idle with none; on a loaded machine one `ros2 topic echo`
    # can take longer than a pose, so the test does not insist on seeing the watch itself)
    def watched_and_trained():
        state = tinman_state(env)
        return state if ('behaviour: idle' in state and 'model_kind: maxmin_alpha' in state
                         and 'n_train: 12' in state) else None
    state = wait_output(watched_and_trained, 'watching and training to end', timeout=240)
    assert 'n_test: 2' in state, state

    got = ros2('param', 'get', '/eye_arm/eye_arm_neuron', 'active_model', env=env)
    assert 'maxmin_alpha' in got.stdout

    # follow the master while it demonstrates, then stop; sleep saves a memory generation
    ros2('service', 'call', '/tinman/set_behaviour', 'apprentice_msgs/srv/SetBehaviour',
         '{behaviour: follow, mode: closed_loop}', env=env)
    ros2('service', 'call', '/master/set_mode', 'apprentice_msgs/srv/SetBehaviour',
         '{behaviour: demonstrate, mode: reach}', env=env)
    wait_output(lambda: (lambda s: 'n_repeat: 0' not in s and 'behaviour: follow' in s)(
        tinman_state(env)), 'follow to record commands', 180)
    ros2('service', 'call', '/tinman/set_behaviour', 'apprentice_msgs/srv/SetBehaviour',
         '{behaviour: sleep}', env=env)
    wait_output(lambda: 'asleep: memories saved' in tinman_state(env), 'sleep', 180)
    assert (run_dir / 'memory' / 'CURRENT').read_text().strip() == 'gen-000001'
    assert proc.poll() is None


def test_short_scenario_end_to_end(tmp_path):
    """The main job with the thesis' 97 poses, the classic neuron and the RBF network,
    followed with the one of lower cross-validated error and repeated.

    The bound on the follow error is relative to the size of the demonstrated movement: an
    apprentice that stood still would make an error equal to the movement's RMS about its
    mean ("still", in the report's tracking table). The test teaches all 97 poses (88
    training examples). An earlier version followed with the classic neuron alone: at 88
    examples its held-out elbow error is about 25 deg (the main job's report prints it), and
    its follow of the elbow beat the bound only on a lucky draw; the weak elbow belongs to
    the learning issue. The bounds, 0.6 of "still" on the elbow and 8 deg on the shoulder,
    leave room for the person's imitation error while failing an apprentice that does not
    follow.
    """
    env = env_for(session_domain(17))
    out = tmp_path / 'run'
    result = subprocess.run(
        [ROS2, 'run', 'eye_arm_nodes', 'apprentice_scenario', '--models', 'rbf,classic',
         '--out', str(out), '--quiet-nodes'],
        env=env, capture_output=True, text=True, timeout=900, check=False)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert f'report: {out}' in result.stdout and 'follow errors per joint' in result.stdout
    figures = json.loads((out / 'figures.json').read_text())
    follow = figures['tracking']['follow']
    shoulder, elbow = follow['rmse_aligned']
    assert elbow < 0.6 * follow['rmse_still'][1], follow
    assert shoulder < 8.0, follow
    assert follow['duration'] > 5.0
    for png in ('weights.png', 'outputs.png', 'tracking.png'):
        assert (out / png).stat().st_size > 1000
    # the recording is a rosbag2 bag (rosbags reads it) with the topics of the follow, the
    # cameras' images and the eyes, each with its publishers' QoS
    from rosbags.highlevel import AnyReader
    from rosbags.interfaces import QosReliability
    from rosbags.typesys import Stores, get_typestore
    bag = out / 'follow'
    assert sorted(p.name for p in bag.iterdir()) == ['follow_0.mcap', 'metadata.yaml']
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        connections = {c.topic: c for c in reader.connections}
    assert {'/apprentice/joint_states', '/master/joint_states', '/apprentice/command',
            '/human_overhead/image_raw', '/apprentice_overhead/image_raw',
            '/eye_arm/master_eye', '/eye_arm/own_eye'} <= set(connections)
    assert sum(c.msgcount for c in connections.values()) > 100
    assert connections['/human_overhead/image_raw'].msgtype == 'sensor_msgs/msg/Image'
    assert [q.reliability for q in connections['/human_overhead/image_raw'].ext
            .offered_qos_profiles] == [QosReliability.BEST_EFFORT]   # sensor-data QoS
    assert (out / 'memory' / 'CURRENT').is_file()
