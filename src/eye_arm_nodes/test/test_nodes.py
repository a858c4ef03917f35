"""In-process node tests: each node with a test node in one executor, over real DDS.

The system tests in the workspace's tests/ start the nodes as separate processes; here the
nodes are composed in one process (importing a node module starts nothing), which makes
their internal counters visible to the assertions.
"""
from __future__ import annotations

import os
import time

from apprentice_msgs.msg import ArmCommand, EyeImage
from apprentice_msgs.srv import AddExample, SetBehaviour
import numpy as np
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import Image, JointState

os.environ.setdefault('MUJOCO_GL', 'egl')
os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 80))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')


@pytest.fixture
def graph():
    """A context, an executor and a probe node; yields a helper to add nodes and spin."""
    context = Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    probe = rclpy.create_node('probe', context=context)
    executor.add_node(probe)
    nodes = []

    class Graph:
        def add(self, node_class, namespace='', **kwargs):
            node = node_class(context=context, namespace=namespace, **kwargs)
            executor.add_node(node)
            nodes.append(node)
            return node

        def spin_until(self, predicate, timeout=15.0):
            end = time.monotonic() + timeout
            while not predicate() and time.monotonic() < end:
                executor.spin_once(timeout_sec=0.02)
            return predicate()

        def call(self, srv_type, name, request):
            client = probe.create_client(srv_type, name)
            assert self.spin_until(client.service_is_ready), f'{name} not available'
            future = client.call_async(request)
            assert self.spin_until(future.done)
            return future.result()

    g = Graph()
    g.probe = probe
    try:
        yield g
    finally:
        for node in nodes:
            executor.remove_node(node)
            node.destroy_node()
        probe.destroy_node()
        rclpy.try_shutdown(context=context)


def test_rtx_driver_moves_to_accepted_commands_and_counts_refusals(graph):
    from eye_arm_nodes.rtx_driver import RtxDriver
    driver = graph.add(RtxDriver, '/apprentice')
    states = []
    graph.probe.create_subscription(JointState, '/apprentice/joint_states', states.append, 10)
    pub = graph.probe.create_publisher(ArmCommand, '/apprentice/command', 10)
    assert graph.spin_until(lambda: bool(states) and pub.get_subscription_count() > 0)
    q_target = np.array([np.pi / 2 - np.pi * 0.3, np.pi - np.pi * 0.6])  # sec. 6.1.3

    def at_target():
        pub.publish(ArmCommand(shoulder=0.3, elbow=0.6))
        q = dict(zip(states[-1].name, states[-1].position, strict=True))
        return np.allclose([q['apprentice_shoulder'], q['apprentice_elbow']], q_target,
                           atol=0.01)

    assert graph.spin_until(at_target, timeout=20.0)
    before = driver.gate.counters.accepted
    for bad in (ArmCommand(shoulder=float('nan'), elbow=0.5),
                ArmCommand(shoulder=0.99, elbow=0.5),      # outside the 2D envelope
                ArmCommand(shoulder=0.3, elbow=-0.2)):
        pub.publish(bad)
    assert graph.spin_until(lambda: driver.gate.counters.refused >= 3)
    assert driver.gate.counters.refused_non_finite == 1
    assert driver.gate.counters.refused_envelope == 2
    assert driver.gate.counters.accepted >= before
    assert np.allclose(driver.world.targets('apprentice')[1:3], q_target, atol=1e-9)


def test_neuron_drops_bad_images_and_refuses_bad_examples(graph):
    from eye_arm_nodes.eye_arm_neuron import EyeArmNeuron
    neuron = graph.add(EyeArmNeuron, '/eye_arm')
    eyes = []
    graph.probe.create_subscription(EyeImage, '/eye_arm/master_eye', eyes.append, 10)
    pub = graph.probe.create_publisher(Image, '/human_overhead/image_raw',
                                       qos_profile_sensor_data)
    assert graph.spin_until(lambda: pub.get_subscription_count() > 0)
    wrong = Image(height=10, width=10, encoding='mono8', step=10, data=bytes(100))
    good = Image(height=192, width=256, encoding='mono8', step=256,
                 data=bytes([200]) * (192 * 256))
    pub.publish(wrong)
    assert graph.spin_until(lambda: neuron.dropped == 1)
    assert graph.spin_until(lambda: (pub.publish(good), bool(eyes))[1])
    assert (eyes[-1].rows, eyes[-1].cols) == (12, 16)
    assert np.allclose(eyes[-1].data, 1.0 - 200 / 255.0, atol=1e-3)  # white 0, black 1

    bad_eye = EyeImage(rows=12, cols=16, data=[2.0] * 192)
    response = graph.call(AddExample, '/eye_arm/add_example',
                          AddExample.Request(example=_example(bad_eye), set='train'))
    assert not response.success and 'eye values must lie in [0, 1]' in response.message
    response = graph.call(AddExample, '/eye_arm/add_example', AddExample.Request(
        example=_example(eyes[-1]), set='validation'))
    assert not response.success and "unknown example set 'validation'" in response.message
    response = graph.call(AddExample, '/eye_arm/add_example', AddExample.Request(
        example=_example(eyes[-1]), set='train'))
    assert response.success and response.n_train == 1


def _grey_image(level: int, stamp_s: float) -> Image:
    msg = Image(height=192, width=256, encoding='mono8', step=256,
                data=bytes([level]) * (192 * 256))
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(stamp_s), int(stamp_s % 1 * 1e9)
    return msg


def test_neuron_stacks_two_master_views_taken_together(graph):
    """A second master camera's eye goes under the first one's when their stamps are within
    view_sync_tolerance; the pair carries the older stamp; a lone first view is held back."""
    from rclpy.parameter import Parameter

    from eye_arm_nodes.eye_arm_neuron import EyeArmNeuron
    neuron = graph.add(EyeArmNeuron, '/eye_arm', parameter_overrides=[
        Parameter('master_second_image_topic', value='/second/image_raw'),
        Parameter('view_sync_tolerance', value=0.1)])
    eyes = []
    graph.probe.create_subscription(EyeImage, '/eye_arm/master_eye', eyes.append, 10)
    first = graph.probe.create_publisher(Image, '/human_overhead/image_raw',
                                         qos_profile_sensor_data)
    second = graph.probe.create_publisher(Image, '/second/image_raw', qos_profile_sensor_data)
    assert graph.spin_until(lambda: first.get_subscription_count() > 0 and
                            second.get_subscription_count() > 0)
    first.publish(_grey_image(255, 100.0))               # no second view yet: held back
    assert graph.spin_until(lambda: neuron.unpaired == 1)
    assert graph.spin_until(lambda: (second.publish(_grey_image(0, 100.95)),
                                     neuron._second is not None)[1])
    first.publish(_grey_image(255, 101.3))                # 0.35 s apart: not a pair
    assert graph.spin_until(lambda: neuron.unpaired == 2)
    assert graph.spin_until(lambda: (first.publish(_grey_image(255, 101.0)), bool(eyes))[1])
    eye = eyes[-1]
    assert (eye.rows, eye.cols) == (24, 16)
    data = np.asarray(eye.data).reshape(24, 16)
    np.testing.assert_allclose(data[:12], 0.0, atol=1e-6)      # first camera: white
    np.testing.assert_allclose(data[12:], 1.0, atol=1e-6)      # second camera: black
    assert (eye.header.stamp.sec, round(eye.header.stamp.nanosec, -6)) == (100, 950_000_000)


def _example(eye):
    from apprentice_msgs.msg import TrainingExample
    return TrainingExample(eye=eye, command=ArmCommand(shoulder=0.4, elbow=0.7), arm='human',
                           camera='human_overhead')


def test_tinman_refuses_unknown_behaviours_and_sleep_without_memory(graph):
    from eye_arm_nodes.tinman import Tinman
    tinman = graph.add(Tinman, '/tinman')
    response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='dance'))
    assert not response.success
    assert response.message.startswith("unknown behaviour 'dance'; accepted: idle, learn")
    response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='follow', mode='sideways'))
    assert not response.success and 'open_loop, closed_loop' in response.message
    response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='sleep'))
    assert not response.success and 'memory_dir' in response.message
    response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='repeat'))
    assert not response.success and 'nothing to repeat' in response.message
    response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='repeat', mode='/nowhere/run.mcap'))
    assert not response.success and 'does not exist' in response.message
    response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='follow', mode='closed_loop'))
    assert response.success and response.previous == 'idle'
    # the follow mode a behaviour request chose is what its parameter says
    assert tinman.get_parameter('follow_mode').value == 'closed_loop' == tinman.follow_mode


def test_tinman_repeats_a_recorded_follow(graph, tmp_path):
    from apprentice_msgs.msg import TinmanState
    from rclpy.serialization import serialize_message

    from eye_arm_nodes.conversions import array_to_command
    from eye_arm_nodes.mcap_io import McapRecorderWriter
    from eye_arm_nodes.tinman import Tinman
    path = tmp_path / 'follow.mcap'
    writer = McapRecorderWriter()
    writer.open(str(path))
    writer.add_topic('/apprentice/command', 'apprentice_msgs/msg/ArmCommand')
    writer.add_topic('/tinman/state', 'apprentice_msgs/msg/TinmanState')
    writer.write('/tinman/state', serialize_message(TinmanState(behaviour='follow')), 0, 0)
    for k in range(10):
        msg = array_to_command(ArmCommand, [0.3 + 0.02 * k, 0.6])
        msg.header.stamp.sec = 1 + k
        writer.write('/apprentice/command', serialize_message(msg), int((1 + k) * 1e9),
                     int((1 + k) * 1e9))
    writer.close()
    tinman = graph.add(Tinman, '/tinman')
    sent = []
    graph.probe.create_subscription(ArmCommand, '/apprentice/command', sent.append, 10)
    response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='repeat', mode=str(path)))
    assert response.success, response.message
    assert len(tinman.repeat) == 10 and tinman.behaviour == 'repeat'
    assert graph.spin_until(lambda: bool(sent))
    assert (sent[0].shoulder, sent[0].elbow) == pytest.approx((0.3, 0.6))


def test_master_arm_modes(graph):
    from eye_arm_nodes.master_arm import MasterArm
    master = graph.add(MasterArm, '/master')
    response = graph.call(SetBehaviour, '/master/set_mode', SetBehaviour.Request(behaviour='fly'))
    assert not response.success and 'imitate, demonstrate, teleop, hold' in response.message
    response = graph.call(SetBehaviour, '/master/set_mode',
                          SetBehaviour.Request(behaviour='demonstrate', mode='juggle'))
    assert not response.success and 'juggle' in response.message
    response = graph.call(SetBehaviour, '/master/set_mode',
                          SetBehaviour.Request(behaviour='demonstrate', mode='wave'))
    assert response.success and master.mode == 'demonstrate'


def test_camera_node_real_backend_publishes_a_video_file(graph, tmp_path):
    """The OpenCV backend (a webcam or, here, a video file) feeds image_raw like the sim."""
    import cv2
    from rclpy.parameter import Parameter

    from eye_arm_nodes.camera import Camera
    path = tmp_path / 'person.avi'
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*'MJPG'), 10, (640, 480))
    if not writer.isOpened():
        pytest.skip('this OpenCV build writes no MJPG video')
    for k in range(3):
        frame = np.full((480, 640, 3), 220, np.uint8)
        cv2.line(frame, (320, 240), (320 + 100 * k, 400), (10, 10, 10), 30)
        writer.write(frame)
    writer.release()
    images = []
    graph.probe.create_subscription(Image, '/webcam/image_raw', images.append,
                                    qos_profile_sensor_data)

    class VideoCamera(Camera):
        def __init__(self, **kwargs):
            super().__init__(parameter_overrides=[
                Parameter('backend', value='opencv'), Parameter('device', value=str(path)),
                Parameter('camera', value='webcam'), Parameter('rate', value=30.0)], **kwargs)

    camera = graph.add(VideoCamera, '/webcam')
    assert graph.spin_until(lambda: len(images) >= 4)
    msg = images[-1]
    assert (msg.width, msg.height, msg.encoding, msg.step) == (256, 192, 'mono8', 256)
    assert camera.frames >= 4
    grey = np.frombuffer(bytes(msg.data), np.uint8)
    assert grey.min() < 80 < 200 < grey.max()   # the dark arm on the light background


def test_changeable_parameters_take_effect_and_fixed_ones_are_refused(graph):
    """``ros2 param set`` of a changeable parameter changes what the node does; a value fixed
    at start-up (the safe envelope, the person's rules) is refused, not silently ignored."""
    from rclpy.parameter import Parameter

    from eye_arm_nodes.master_arm import MasterArm
    from eye_arm_nodes.rtx_driver import RtxDriver
    from eye_arm_nodes.tinman import Tinman
    tinman = graph.add(Tinman, '/tinman')
    driver = graph.add(RtxDriver, '/apprentice')
    master = graph.add(MasterArm, '/master')
    results = tinman.set_parameters([Parameter('settle_time', value=0.3),
                                     Parameter('settle_tolerance', value=0.02),
                                     Parameter('follow_mode', value='closed_loop'),
                                     Parameter('n_poses', value=12)])
    assert all(r.successful for r in results)
    assert (tinman.settle_time, tinman.pos_tol, tinman.n_poses) == (0.3, 0.02, 12)
    assert tinman.follow_mode == tinman.memory.follow_mode == 'closed_loop'
    assert not tinman.set_parameters([Parameter('follow_mode', value='sideways')])[0].successful
    assert tinman.follow_mode == 'closed_loop'
    assert not tinman.set_parameters([Parameter('memory_dir', value='/tmp/x')])[0].successful
    assert driver.set_parameters([Parameter('watchdog_timeout', value=2.0)])[0].successful
    assert driver.watchdog.timeout == 2.0
    refused = driver.set_parameters([Parameter('envelope_low', value=[0.0, 0.0])])[0]
    assert not refused.successful and 'read-only' in refused.reason
    assert not master.set_parameters([Parameter('settle_time', value=1.0)])[0].successful
    assert master.protocol.config.settle_time == 0.15
