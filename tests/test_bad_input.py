"""Bad input against every node of the running 2D graph (issue 8, item 2).

The whole graph runs as real processes. A probe node sends each node malformed messages
(images of a wrong encoding, size, step or data length, empty images; eyes out of [0, 1],
NaN, of the wrong length; joint states with missing names, NaN or mismatched arrays;
commands with NaN, inf or out of range; trajectories that are empty, unknown or not
increasing) and malformed service requests (unknown behaviours, modes, poses, sets, model
kinds and parameters; NaN options, option lists of different lengths, absurd epochs; saving
to impossible paths; loading missing or corrupt memories). Every case must be answered with
a clear error (a service's ``success`` false and a message that names the problem) or be
dropped with a log line that names the problem; afterwards every node must still be alive
and answering. The number of cases tried is printed.
"""
from __future__ import annotations

import json
import time

import pytest

from eye_arm_nodes.testing import graph_harness as harness

pytestmark = pytest.mark.system

CALL_TIMEOUT = 30.0
#: Warnings of a node's topic callbacks are throttled (2-5 s): a log line shows within this.
LOG_TIMEOUT = 12.0
CASES: dict[str, int] = {}


def count(node: str, n: int = 1) -> None:
    CASES[node] = CASES.get(node, 0) + n


@pytest.fixture(scope='module')
def env(tmp_path_factory):
    from eye_arm_nodes.job.graph_client import GraphClient

    run_dir = tmp_path_factory.mktemp('bad_input')
    memory = run_dir / 'memory'
    with harness.ros_domain(0):
        overrides = {'human_overhead': {'rate': 5.0}, 'apprentice_overhead': {'rate': 5.0},
                     'tinman': {'wake_on_start': False, 'phase_timeout': 5.0}}
        graph = harness.start_graph(run_dir, harness.NODES_2D, overrides, str(memory))
        client = GraphClient('bad_input_probe')
        try:
            for key, fqn in harness.FQN_2D.items():
                harness.wait_until(lambda f=fqn: harness.node_answers(client, f, 5.0),
                                   harness.STARTUP_TIMEOUT, f'{key} to answer', graph=graph)
            yield {'graph': graph, 'client': client, 'run_dir': run_dir, 'memory': memory}
        finally:
            client.close()
            graph.stop()


def expect_log(env, key: str, text: str, timeout: float = LOG_TIMEOUT) -> None:
    """Wait until node ``key`` has logged ``text`` (the drop's log line)."""
    harness.wait_until(lambda: text in harness.log_text(env['run_dir'], key), timeout,
                       f'{key} to log {text!r}', client=env['client'], graph=env['graph'],
                       poll=0.1)


def publish_until_logged(env, pub, msg, key: str, text: str) -> None:
    """Publish ``msg`` until node ``key`` logs ``text`` (nodes throttle repeated warnings)."""
    client = env['client']
    deadline = time.monotonic() + LOG_TIMEOUT
    while text not in harness.log_text(env['run_dir'], key):
        assert time.monotonic() < deadline, f'{key} never logged {text!r}'
        pub.publish(msg)
        client.spin_for(0.25)


def refused(response, *words: str) -> None:
    """A service refused the request with a message that names the problem."""
    assert response is not None
    assert not response.success, response.message
    for word in words:
        assert word in response.message, (word, response.message)


# ---------------------------------------------------------------------------------- neuron
def image(encoding='mono8', width=256, height=192, step=None, data=None):
    from sensor_msgs.msg import Image

    msg = Image()
    msg.encoding, msg.width, msg.height = encoding, width, height
    channels = {'mono8': 1, 'rgb8': 3}.get(encoding, 1)
    msg.step = width * channels if step is None else step
    msg.data = bytes(msg.step * height) if data is None else data
    return msg


@pytest.mark.parametrize('msg_args, logged', [
    ({'encoding': 'yuv422'}, "image encoding 'yuv422' is not accepted"),
    ({'encoding': '32FC1'}, "image encoding '32FC1' is not accepted"),
    ({'width': 128, 'height': 96}, 'image size 128x96 (WxH) is not accepted'),
    ({'width': 0, 'height': 0, 'data': b''}, 'image size 0x0 is not accepted'),
    ({'step': 100}, 'image step 100 is smaller than a row'),
    ({'data': b''}, 'image data has 0 bytes'),
    ({'data': bytes(1000)}, 'image data has 1000 bytes'),
    ({'encoding': 'rgb8', 'data': bytes(256 * 192)}, f'image data has {256 * 192} bytes'),
])
def test_neuron_drops_malformed_images_with_a_log_line(env, msg_args, logged):
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import Image

    client = env['client']
    pub = client.node.create_publisher(Image, '/apprentice_overhead/image_raw',
                                       qos_profile_sensor_data)
    try:
        harness.wait_until(lambda: pub.get_subscription_count() > 0, 30.0,
                           'the neuron to subscribe the own camera', client=client)
        publish_until_logged(env, pub, image(**msg_args), 'eye_arm_neuron', logged)
    finally:
        client.node.destroy_publisher(pub)
    count('eye_arm_neuron')


def test_neuron_refuses_malformed_service_requests(env, tmp_path):
    from apprentice_msgs.srv import (
        AddExample,
        ClearExamples,
        Evaluate,
        LoadMemory,
        SaveMemory,
        TrainModel,
    )
    import numpy as np

    c = env['client']

    def add(**kw):
        count('eye_arm_neuron')
        return c.call(AddExample, '/eye_arm/add_example', harness.example_request(**kw),
                      CALL_TIMEOUT)

    refused(add(data=[1.5] * 192), 'eye values must lie in [0, 1]')
    refused(add(data=[-0.1] * 192), 'eye values must lie in [0, 1]')
    refused(add(data=[float('nan')] * 192), 'NaN or inf')
    refused(add(data=[float('inf')] * 192), 'NaN or inf')
    refused(add(data=[0.5] * 10), 'eye data has 10 values', '192')
    refused(add(rows=0, cols=16, data=[]), 'rows and cols must be > 0')
    refused(add(shoulder=float('nan')), 'NaN or inf')
    refused(add(elbow=1.5), 'command values must be finite in [0, 1]')
    refused(add(which='validation'), "unknown example set 'validation'", 'train, test')
    ok = add(data=list(np.linspace(1, 0, 192)))
    assert ok.success and ok.n_train == 1, ok.message
    refused(add(rows=6, cols=8, data=[0.5] * 48), 'does not match the stored examples')

    def train(kind, names=(), values=()):
        count('eye_arm_neuron')
        return c.call(TrainModel, '/eye_arm/train', TrainModel.Request(
            model_kind=kind, option_names=list(names), option_values=list(values)),
            CALL_TIMEOUT)

    refused(train('maxmin_alpha'), 'at least 2 training examples')
    assert add(data=list(np.linspace(0, 1, 192)), shoulder=0.5, elbow=0.4).success
    refused(train('perceptron'), "unknown model kind 'perceptron'", 'classic')
    refused(train(''), "unknown model kind ''")
    refused(train('classic', ['epochs'], [float('nan')]), 'must be finite')
    refused(train('classic', ['epochs'], [float('inf')]), 'must be finite')
    refused(train('classic', ['epochs', 'lr'], [10.0]), '2 option names but 1 values')
    refused(train('classic', ['not an identifier'], [1.0]), 'not a valid identifier')
    refused(train('classic', ['epochs'], [1e12]), 'max_epochs')
    refused(train('maxt_frank', ['refine_epochs'], [1e9]), 'max_epochs')
    refused(train('maxmin_alpha', ['learning_rate'], [0.1]), 'learning_rate')
    refused(train('maxmin_alpha', ['s'], [-1.0]), 's must be')

    def evaluate(which):
        count('eye_arm_neuron')
        return c.call(Evaluate, '/eye_arm/evaluate', Evaluate.Request(set=which), CALL_TIMEOUT)

    refused(evaluate('test'), 'no trained model')
    trained = train('maxmin_alpha')   # the neuron still trains after all that
    assert trained.success, trained.message
    refused(evaluate('bogus'), "unknown example set 'bogus'")
    refused(evaluate('test'), 'the test set is empty')
    count('eye_arm_neuron')
    refused(c.call(ClearExamples, '/eye_arm/clear_examples',
                   ClearExamples.Request(set='everything'), CALL_TIMEOUT),
            "unknown example set 'everything'", 'all')

    def save(path):
        count('eye_arm_neuron')
        return c.call(SaveMemory, '/eye_arm/save', SaveMemory.Request(path=path), CALL_TIMEOUT)

    refused(save(''), 'path must name a directory')
    refused(save('/proc/no/such/dir'), 'save failed')
    (tmp_path / 'a_file').write_text('x')
    refused(save(str(tmp_path / 'a_file' / 'sub')), 'save failed')

    def load(path):
        count('eye_arm_neuron')
        return c.call(LoadMemory, '/eye_arm/load', LoadMemory.Request(path=str(path)),
                      CALL_TIMEOUT)

    refused(load(tmp_path / 'missing'), 'load refused', 'not a saved memory')
    for name, content, words in (
            ('list', '[1, 2]', ('must hold a JSON object',)),
            ('garbage', '{"format_version": 1,', ('is not valid JSON',)),
            ('newer', json.dumps({'format_version': 7, 'joints': ['shoulder', 'elbow']}),
             ('format version 7, newer',)),
            ('null_version', json.dumps({'format_version': None}),
             ('malformed format version',)),
            ('joints', json.dumps({'format_version': 1, 'joints': ['z']}), ('holds joints',)),
            ('kinds', json.dumps({'format_version': 1, 'joints': ['shoulder', 'elbow'],
                                  'models': ['nonsense']}), ('models must be a list',)),
            ('no_examples', json.dumps({'format_version': 1, 'joints': ['shoulder', 'elbow'],
                                        'models': []}), ('examples.npz does not exist',))):
        bad = tmp_path / name
        bad.mkdir()
        (bad / 'brain.json').write_text(content)
        refused(load(bad), 'load refused', *words)
    # the examples survived every refused load
    answer = c.call(ClearExamples, '/eye_arm/clear_examples', ClearExamples.Request(set='test'),
                    CALL_TIMEOUT)
    assert answer.success and answer.n_train == 2, answer.message
    ok, reason = c.set_string_parameter('/eye_arm/eye_arm_neuron', 'active_model', 'wizard')
    count('eye_arm_neuron')
    assert not ok and 'wizard' in reason


def test_neuron_checks_eyes_it_is_given_on_topics_too(env):
    """TINMAN stores eyes as they come; the neuron checks them when they become examples."""
    from apprentice_msgs.srv import AddExample

    c = env['client']
    cases = ([float('nan')] * 192, [2.0] * 192, [0.5] * 191, [])
    for data in cases:
        request = harness.example_request(data=data)
        refused(c.call(AddExample, '/eye_arm/add_example', request, CALL_TIMEOUT))
    count('eye_arm_neuron', len(cases))


# ---------------------------------------------------------------------------------- driver
def test_driver_drops_bad_commands_and_refuses_unknown_poses(env):
    from apprentice_msgs.msg import ArmCommand
    from apprentice_msgs.srv import MoveHome

    c = env['client']
    pub = c.node.create_publisher(ArmCommand, '/apprentice/command', 10)
    harness.wait_until(lambda: pub.get_subscription_count() > 0, 30.0,
                       'the driver to subscribe its command', client=c)
    for shoulder, elbow, logged in ((float('nan'), 0.5, 'NaN or inf'),
                                    (0.3, float('-inf'), 'NaN or inf'),
                                    (5.0, 0.5, 'outside the safe envelope: shoulder=5')):
        publish_until_logged(env, pub, ArmCommand(shoulder=shoulder, elbow=elbow),
                             'rtx_driver', logged)
        count('rtx_driver')
    c.node.destroy_publisher(pub)
    for pose in ('kitchen', 'HOME'):
        refused(c.call(MoveHome, '/apprentice/move_home', MoveHome.Request(pose=pose),
                       CALL_TIMEOUT), f'unknown pose {pose!r}', 'home, park')
        count('rtx_driver')


# ---------------------------------------------------------------------------------- joints
def test_every_joint_state_reader_drops_malformed_joint_states(env):
    """rtx_driver publishes them; the cameras, the master and TINMAN read them."""
    from sensor_msgs.msg import JointState

    c = env['client']
    pub = c.node.create_publisher(JointState, '/apprentice/joint_states', 10)
    harness.wait_until(lambda: pub.get_subscription_count() >= 4, 30.0,
                       'the joint-state readers', client=c)
    names = ['apprentice_zed', 'apprentice_shoulder', 'apprentice_elbow', 'apprentice_yaw',
             'apprentice_gripper']
    bad = [JointState(name=names, position=[0.1, 0.2]),                      # short
           JointState(name=names, position=[float('nan')] * 5),              # NaN
           JointState(name=['apprentice_zed'], position=[0.1])]              # names missing
    readers = {'human_overhead': 'dropped apprentice joint state',
               'apprentice_overhead': 'dropped apprentice joint state',
               'master_arm': 'dropped apprentice joint state',
               'tinman': 'dropped joint state'}
    # every reader keeps only the newest joint state (depth 1) and the driver publishes its
    # own at 100 Hz, so a bad one can be replaced before it is taken in: publish them again
    # until each reader has logged a drop
    deadline = time.monotonic() + LOG_TIMEOUT
    while not all(text in harness.log_text(env['run_dir'], key)
                  for key, text in readers.items()):
        assert time.monotonic() < deadline, 'no drop logged by ' + ', '.join(
            key for key, text in readers.items()
            if text not in harness.log_text(env['run_dir'], key))
        for msg in bad:
            pub.publish(msg)
        c.spin_for(0.25)
    assert not env['graph'].dead()
    count('joint_state readers', len(bad) * len(readers))
    c.node.destroy_publisher(pub)


# ---------------------------------------------------------------------------------- master
def test_master_refuses_unknown_modes_demos_and_malformed_trajectories(env):
    from apprentice_msgs.msg import ArmCommand
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    c = env['client']
    refused(c.set_master_mode('dance'), "unknown mode 'dance'", 'imitate')
    refused(c.set_master_mode('demonstrate', 'juggle'), 'juggle')
    count('master_arm', 2)
    pub = c.node.create_publisher(JointTrajectory, '/master/trajectory', 10)
    harness.wait_until(lambda: pub.get_subscription_count() > 0, 30.0,
                       'the master to subscribe trajectories', client=c)

    def point(positions, t):
        return JointTrajectoryPoint(positions=positions,
                                    time_from_start=Duration(sec=int(t),
                                                             nanosec=int((t % 1) * 1e9)))

    joints = ['human_shoulder', 'human_elbow']
    trajectories = [
        JointTrajectory(joint_names=joints, points=[]),
        JointTrajectory(joint_names=['robot_knee'], points=[point([0.1], 1.0)]),
        JointTrajectory(joint_names=joints, points=[point([0.1, float('nan')], 1.0),
                                                    point([0.1, 0.2], 2.0)]),
        JointTrajectory(joint_names=joints, points=[point([0.1, 0.2], 2.0),
                                                    point([0.1, 0.2], 1.0)]),
        JointTrajectory(joint_names=joints, points=[point([0.1], 1.0)]),   # short positions
        JointTrajectory(joint_names=joints, points=[point([10.0, 10.0], 1.0)]),  # out of range
    ]
    for msg in trajectories:
        pub.publish(msg)
    expect_log(env, 'master_arm', 'refused trajectory')
    for msg, text in ((trajectories[0], 'and hold points'),
                      (trajectories[2], 'must be finite and times increasing'),
                      (trajectories[-1], 'trajectory positions of human_shoulder leave its')):
        publish_until_logged(env, pub, msg, 'master_arm', text)
    count('master_arm', len(trajectories))
    c.node.destroy_publisher(pub)
    # teleop commands that are not finite or leave [0, 1]
    assert c.set_master_mode('teleop').success
    cmd_pub = c.node.create_publisher(ArmCommand, '/master/command', 10)
    harness.wait_until(lambda: cmd_pub.get_subscription_count() > 0, 30.0,
                       'the master to subscribe teleop commands', client=c)
    for shoulder, elbow in ((float('nan'), 0.5), (0.5, 7.0), (-3.0, 0.5)):
        cmd_pub.publish(ArmCommand(shoulder=shoulder, elbow=elbow))
    expect_log(env, 'master_arm', 'refused teleop command')
    count('master_arm', 3)
    c.node.destroy_publisher(cmd_pub)
    assert c.set_master_mode('imitate').success


# ---------------------------------------------------------------------------------- tinman
def test_tinman_refuses_unknown_behaviours_modes_and_paths(env):
    from apprentice_msgs.msg import ArmCommand
    from apprentice_msgs.srv import LoadMemory, SaveMemory

    c = env['client']
    refused(c.set_behaviour('dance'), "unknown behaviour 'dance'", 'follow')
    refused(c.set_behaviour('follow', 'telepathic'), "unknown follow mode 'telepathic'",
            'closed_loop')
    refused(c.set_behaviour('repeat'), 'nothing to repeat')
    refused(c.call(SaveMemory, '/tinman/save_memory', SaveMemory.Request(path='/elsewhere'),
                   CALL_TIMEOUT), 'memories live in memory_dir')
    refused(c.call(LoadMemory, '/tinman/load_memory', LoadMemory.Request(path='/elsewhere'),
                   CALL_TIMEOUT), 'memories live in memory_dir')
    count('tinman', 5)
    for name, value in (('model_kind', 'perceptron'), ('follow_mode', 'sideways')):
        ok, reason = c.set_string_parameter('/tinman/tinman', name, value)
        assert not ok and value in reason, reason
        count('tinman')
    # bad master commands while following: dropped (NaN) or kept inside the envelope
    assert c.set_behaviour('follow').success
    sent = harness.TopicLog(c, ArmCommand, '/apprentice/command')
    pub = c.node.create_publisher(ArmCommand, '/eye_arm/master_command', 10)
    harness.wait_until(lambda: pub.get_subscription_count() > 0, 30.0,
                       'TINMAN to subscribe master commands', client=c)
    t0 = time.monotonic()
    for shoulder, elbow in ((float('nan'), 0.5), (0.5, float('inf')), (9.0, -4.0)):
        pub.publish(ArmCommand(shoulder=shoulder, elbow=elbow))
    expect_log(env, 'tinman', 'dropped master command')
    harness.wait_until(lambda: sent.count_since(t0) >= 1, 10.0, 'the clipped command', client=c)
    from rtx_sim import commands
    env_low, env_high = commands.command_range('2d').T
    for msg in [m for m, t in zip(sent.messages, sent.times, strict=True) if t > t0]:
        assert env_low[0] <= msg.shoulder <= env_high[0]
        assert env_low[1] <= msg.elbow <= env_high[1]
    count('tinman', 3)
    c.node.destroy_publisher(pub)
    c.node.destroy_subscription(sent.sub)
    assert c.set_behaviour('idle').success
    # a ready from the master must name a finite 2D or 3D posture
    from apprentice_msgs.msg import ImitationDone
    done_pub = c.node.create_publisher(ImitationDone, '/master/imitation_done', 10)
    harness.wait_until(lambda: done_pub.get_subscription_count() > 0, 30.0,
                       'TINMAN to subscribe imitation_done', client=c)
    bad_ready = ([], [0.5], [float('nan'), 0.5], [0.1, 0.2, 0.3, 0.4])
    for copied in bad_ready:
        done_pub.publish(ImitationDone(count=1, copied=copied))
    expect_log(env, 'tinman', 'dropped imitation_done: copied must hold 2 or 3 finite')
    count('tinman', len(bad_ready))
    c.node.destroy_publisher(done_pub)


def test_tinman_refuses_corrupt_memories_and_keeps_its_own(env):
    """A CURRENT pointer that names nothing, then one naming a corrupt generation."""
    memory = env['memory']
    c = env['client']
    memory.mkdir(exist_ok=True)
    (memory / 'CURRENT').write_text('gen-000042\n')
    assert c.set_behaviour('wake').success
    expect_log(env, 'tinman', 'names gen-000042, which does not exist')
    expect_log(env, 'tinman', 'wake refused: no generation on disk')
    gen = memory / 'gen-000001'
    gen.mkdir()
    (gen / 'tinman.json').write_text('{"age": "old", "format_version": 1}')
    (memory / 'CURRENT').write_text('gen-000001\n')
    assert c.set_behaviour('wake').success
    expect_log(env, 'tinman', "age must be an int in [0, 2**32), got 'old'")
    expect_log(env, 'tinman', 'wake refused: no generation loads completely')
    c.wait_behaviour('idle', 30.0)
    assert c.state.age == 0
    count('tinman', 2)


# ---------------------------------------------------------------------------------- all
def test_every_node_is_alive_and_answering_afterwards(env):
    graph, c = env['graph'], env['client']
    from sensor_msgs.msg import Image

    assert graph.dead() == [], {k: graph.output(k)[-10:] for k in graph.dead()}
    for key, fqn in harness.FQN_2D.items():
        assert harness.node_answers(c, fqn), f'{key} does not answer'
    images = {cam: harness.TopicLog(c, Image, f'/{cam}/image_raw', qos=_sensor_qos())
              for cam in ('human_overhead', 'apprentice_overhead')}
    t0 = time.monotonic()
    harness.wait_until(lambda: all(log.count_since(t0) >= 2 for log in images.values()), 30.0,
                       'both cameras to keep publishing', client=c)
    assert c.set_behaviour('idle').success
    total = sum(CASES.values())
    print(f'\n[bad input] {total} cases tried: ' + ', '.join(
        f'{k} {v}' for k, v in sorted(CASES.items())) + '; every node alive and answering')
    assert total >= 60


def _sensor_qos():
    from rclpy.qos import qos_profile_sensor_data
    return qos_profile_sensor_data
