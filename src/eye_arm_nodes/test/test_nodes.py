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
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Header


def test_rtx_driver_moves_to_accepted_commands_and_counts_refusals(graph):
    from eye_arm_nodes.nodes.rtx_driver import RtxDriver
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
    from eye_arm_nodes.nodes.eye_arm_neuron import EyeArmNeuron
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


def test_neuron_loads_a_directory_again_only_when_something_changed(graph, tmp_path):
    """TINMAN asks a slow neuron again, and every ask arrives: a load of the directory loaded
    last answers at once while neither the neuron nor the files changed since; after a new
    example, or a rewrite of the files, it loads again (what the caller asked)."""
    from apprentice_msgs.srv import LoadMemory, SaveMemory

    from eye_arm_nodes.nodes.eye_arm_neuron import EyeArmNeuron
    neuron = graph.add(EyeArmNeuron, '/eye_arm')
    eye = EyeImage(rows=12, cols=16, data=[0.5] * 192)

    def add():
        return graph.call(AddExample, '/eye_arm/add_example',
                          AddExample.Request(example=_example(eye), set='train'))
    add()
    saved = tmp_path / 'memory'
    saved.mkdir()
    assert graph.call(SaveMemory, '/eye_arm/save', SaveMemory.Request(path=str(saved))).success

    def load():
        return graph.call(LoadMemory, '/eye_arm/load', LoadMemory.Request(path=str(saved)))
    first = load()
    assert first.success and first.message.startswith('loaded') and first.n_train == 1
    loaded_memory = neuron.brain.memory
    again = load()
    assert again.success and again.message.startswith('already loaded'), again.message
    assert neuron.brain.memory is loaded_memory and again.n_train == 1
    assert add().n_train == 2                       # the neuron changed: loads again
    third = load()
    assert third.message.startswith('loaded') and third.n_train == 1
    assert load().message.startswith('already loaded')
    os.utime(saved / 'examples.npz', ns=(10**9, 10**9))   # the files changed: loads again
    assert load().message.startswith('loaded')


def _grey_image(level: int, stamp_s: float) -> Image:
    msg = Image(height=192, width=256, encoding='mono8', step=256,
                data=bytes([level]) * (192 * 256))
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(stamp_s), int(stamp_s % 1 * 1e9)
    return msg


def test_neuron_stacks_two_master_views_taken_together(graph):
    """Each eye of the first master camera waits for the second camera's frame nearest in time
    (within view_sync_tolerance); the pair carries the older stamp; a first view with no second
    view in tolerance is given up."""
    from rclpy.parameter import Parameter

    from eye_arm_nodes.nodes.eye_arm_neuron import EyeArmNeuron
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
    assert graph.spin_until(lambda: neuron.pairers['master'].waiting == 1)
    second.publish(_grey_image(0, 100.95))                # 0.95 s later: 100.0 is given up
    assert graph.spin_until(lambda: neuron.pairers['master'].unpaired == 1)
    first.publish(_grey_image(255, 101.0))                # 100.95 is near, a nearer may come
    assert graph.spin_until(lambda: neuron.pairers['master'].waiting == 1)
    second.publish(_grey_image(0, 100.99))                # still earlier than 101.0: waits on
    second.publish(_grey_image(0, 101.08))                # later: 100.99 is the nearest
    assert graph.spin_until(lambda: bool(eyes))
    assert not eyes[1:] and neuron.pairers['master'].unpaired == 1
    eye = eyes[-1]
    assert (eye.rows, eye.cols) == (24, 16)
    data = np.asarray(eye.data).reshape(24, 16)
    np.testing.assert_allclose(data[:12], 0.0, atol=1e-6)      # first camera: white
    np.testing.assert_allclose(data[12:], 1.0, atol=1e-6)      # second camera: black
    assert (eye.header.stamp.sec, round(eye.header.stamp.nanosec, -6)) == (100, 990_000_000)


def test_neuron_stacks_two_views_of_its_own_arm_as_of_the_master(graph):
    """own_second_image_topic pairs the robot's own views as the master's are paired."""
    from rclpy.parameter import Parameter

    from eye_arm_nodes.nodes.eye_arm_neuron import EyeArmNeuron
    neuron = graph.add(EyeArmNeuron, '/eye_arm', parameter_overrides=[
        Parameter('own_second_image_topic', value='/own_second/image_raw'),
        Parameter('view_sync_tolerance', value=0.1)])
    assert set(neuron.pairers) == {'own'}
    eyes = []
    graph.probe.create_subscription(EyeImage, '/eye_arm/own_eye', eyes.append, 10)
    first = graph.probe.create_publisher(Image, '/apprentice_overhead/image_raw',
                                         qos_profile_sensor_data)
    second = graph.probe.create_publisher(Image, '/own_second/image_raw',
                                          qos_profile_sensor_data)
    assert graph.spin_until(lambda: first.get_subscription_count() > 0 and
                            second.get_subscription_count() > 0)
    first.publish(_grey_image(0, 50.0))
    assert graph.spin_until(lambda: neuron.pairers['own'].waiting == 1)
    assert not eyes
    second.publish(_grey_image(255, 50.02))
    assert graph.spin_until(lambda: bool(eyes))
    data = np.asarray(eyes[-1].data).reshape(eyes[-1].rows, eyes[-1].cols)
    assert data.shape == (24, 16)
    np.testing.assert_allclose(data[:12], 1.0, atol=1e-6)      # own first view: black
    np.testing.assert_allclose(data[12:], 0.0, atol=1e-6)      # own second view: white
    assert (eyes[-1].header.stamp.sec, round(eyes[-1].header.stamp.nanosec, -6)) == (50, 0)


def _example(eye):
    from apprentice_msgs.msg import TrainingExample
    return TrainingExample(eye=eye, command=ArmCommand(shoulder=0.4, elbow=0.7), arm='human',
                           camera='human_overhead')


def test_tinman_refuses_unknown_behaviours_and_sleep_without_memory(graph):
    from eye_arm_nodes.nodes.tinman import Tinman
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
    assert tinman.get_parameter('follow_mode').value == 'closed_loop' == \
        tinman.machine.settings.follow_mode


def test_tinman_unanswered_wake_keeps_the_memories_on_disk_and_wakes_again_later(graph,
                                                                                 tmp_path):
    """A wake the neuron does not answer leaves TINMAN newborn: it refuses to sleep (which
    would commit its newborn memories over the learned ones) and wakes again by itself once
    the neuron's load service is there."""
    from apprentice_msgs.srv import LoadMemory
    from rclpy.parameter import Parameter

    from eye_arm_nodes.cores.memory import MemoryStore
    from eye_arm_nodes.cores.tinman import (
        REPEAT_FILE,
        TINMAN_FILE,
        RepeatBuffer,
        TinmanMemory,
    )
    from eye_arm_nodes.nodes.tinman import Tinman
    store = MemoryStore(tmp_path)
    stage = store.begin()
    RepeatBuffer().save(stage / REPEAT_FILE)
    TinmanMemory(age=7).save(stage / TINMAN_FILE)
    learned = store.commit(stage)

    node = graph.add(Tinman, '/tinman', parameter_overrides=[
        Parameter('memory_dir', value=str(tmp_path)), Parameter('service_wait', value=0.3),
        Parameter('phase_timeout', value=0.5), Parameter('wake_on_start', value=True)])
    tinman = node.machine
    tinman.settings.retry_wake_after = 0.3
    # no neuron: the wake gives up, the learned generation stays unloaded
    assert graph.spin_until(lambda: tinman.unloaded == learned.name and
                            tinman.behaviour == 'idle', 10.0)
    assert tinman.memory.age == 0
    response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='sleep'))
    assert not response.success
    assert 'never loaded' in response.message and learned.name in response.message
    assert store.current() == learned                      # nothing was committed over it
    # the neuron appears: TINMAN wakes again by itself, with the learned age
    loads = []

    def on_load(request, reply):
        loads.append(request.path)
        reply.success, reply.n_train, reply.n_test = True, 3, 1
        return reply

    graph.probe.create_service(LoadMemory, '/eye_arm/load', on_load)
    assert graph.spin_until(lambda: tinman.memory.age == 7 and tinman.behaviour == 'idle', 15.0)
    assert loads == [str(learned)] and tinman.unloaded is None
    assert 'awake with memories' in tinman.status
    # and sleeping is allowed again
    response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='sleep'))
    assert response.success, response.message


def test_tinman_repeats_a_recorded_follow(graph, tmp_path):
    from apprentice_msgs.msg import TinmanState
    from rclpy.serialization import serialize_message

    from eye_arm_nodes.nodes.conversions import array_to_command
    from eye_arm_nodes.nodes.tinman import Tinman
    from eye_arm_nodes.recording.mcap_io import McapRecorderWriter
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
    assert len(tinman.machine.repeat) == 10 and tinman.machine.behaviour == 'repeat'
    assert graph.spin_until(lambda: bool(sent))
    assert (sent[0].shoulder, sent[0].elbow) == pytest.approx((0.3, 0.6))


def test_master_arm_modes(graph):
    from eye_arm_nodes.nodes.master_arm import MasterArm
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

    from eye_arm_nodes.nodes.camera import Camera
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


def test_sim_camera_shows_the_newest_joint_state_after_a_stall(graph):
    """A simulated camera's image shows its arm as the newest joint state says, stamped with
    that state's stamp, also for the first frame after the camera's process stalled (here: the
    executor does not spin) while its frame timer fell due and a new joint state came in."""
    from builtin_interfaces.msg import Time
    from rclpy.parameter import Parameter

    from eye_arm_nodes.cores.scenarios import get_scenario
    from eye_arm_nodes.nodes.camera import Camera
    from rtx_sim import SceneOptions, World
    scenario = get_scenario('2d')
    master = graph.probe.create_publisher(JointState, '/master/joint_states', 10)

    class SimCamera(Camera):
        def __init__(self, **kwargs):
            super().__init__(parameter_overrides=[
                Parameter('camera', value='human_overhead'), Parameter('rate', value=30.0)],
                **kwargs)

    camera = graph.add(SimCamera, '/human_overhead')
    images = []   # the images as the camera publishes them, in order (none in flight)

    class Tap:
        def __init__(self, publisher):
            self.publisher = publisher

        def publish(self, msg):
            images.append(msg)
            self.publisher.publish(msg)

    camera.image_pub = Tap(camera.image_pub)
    names = list(camera._arm_names[scenario.master_arm])
    reference = World(scenario.scene, SceneOptions(width=256, height=192))
    lo, hi = reference.joint_limits(scenario.master_arm).T

    def send(frac, sec):
        q = lo + frac * (hi - lo)
        master.publish(JointState(header=Header(stamp=Time(sec=sec, nanosec=250_000_000)),
                                  name=names, position=q.tolist()))
        reference.set_joint_positions(scenario.master_arm, q)
        return (sec, 250_000_000), reference.render('human_overhead')

    def stamp(msg):
        return (msg.header.stamp.sec, msg.header.stamp.nanosec)

    def pixels(msg):
        return np.frombuffer(bytes(msg.data), np.uint8).reshape(192, 256)

    try:
        assert graph.spin_until(lambda: master.get_subscription_count() > 0 and bool(images))
        first, first_image = send(0.2, 1000)
        assert graph.spin_until(lambda: bool(images) and stamp(images[-1]) == first)
        np.testing.assert_array_equal(pixels(images[-1]), first_image)
        n = len(images)
        # the stall: the frame timer falls due and a new state arrives, nothing runs
        second, second_image = send(0.8, 1001)
        time.sleep(0.5)
        assert graph.spin_until(lambda: len(images) > n)
        assert stamp(images[n]) == second      # not the scene as it was before the stall
        np.testing.assert_array_equal(pixels(images[n]), second_image)
        assert not np.array_equal(first_image, second_image)
    finally:
        reference.close()


def test_changeable_parameters_take_effect_and_fixed_ones_are_refused(graph):
    """``ros2 param set`` of a changeable parameter changes what the node does; a value fixed
    at start-up (the safe envelope, the person's rules) is refused, not silently ignored."""
    from rclpy.parameter import Parameter

    from eye_arm_nodes.nodes.master_arm import MasterArm
    from eye_arm_nodes.nodes.rtx_driver import RtxDriver
    from eye_arm_nodes.nodes.tinman import Tinman
    tinman = graph.add(Tinman, '/tinman')
    driver = graph.add(RtxDriver, '/apprentice')
    master = graph.add(MasterArm, '/master')
    results = tinman.set_parameters([Parameter('settle_time', value=0.3),
                                     Parameter('settle_tolerance', value=0.02),
                                     Parameter('follow_mode', value='closed_loop'),
                                     Parameter('n_poses', value=12)])
    assert all(r.successful for r in results)
    settings = tinman.machine.settings
    assert (settings.settle_time, settings.settle_tolerance, settings.n_poses) == (0.3, 0.02, 12)
    assert settings.follow_mode == tinman.machine.memory.follow_mode == 'closed_loop'
    assert not tinman.set_parameters([Parameter('follow_mode', value='sideways')])[0].successful
    assert settings.follow_mode == 'closed_loop'
    assert not tinman.set_parameters([Parameter('memory_dir', value='/tmp/x')])[0].successful
    assert driver.set_parameters([Parameter('watchdog_timeout', value=2.0)])[0].successful
    assert driver.watchdog.timeout == 2.0
    refused = driver.set_parameters([Parameter('envelope_low', value=[0.0, 0.0])])[0]
    assert not refused.successful and 'read-only' in refused.reason
    assert not master.set_parameters([Parameter('settle_time', value=1.0)])[0].successful
    assert master.protocol.config.settle_time == 0.15


def test_tinman_watch_looks_at_the_master_at_rest_and_moves_on_while_the_example_is_stored(
        graph):
    """Watch, with the probe as robot, master and eye, and a slow neuron in its own thread.

    The look takes an eye stamped at or after the ready's ``still_since`` (and never one of
    the master before the move or before it was still); a ready without ``still_since``
    needs an eye after the ready. The next pose is commanded while the neuron still holds
    the previous example; the watch ends only when every example is acknowledged.
    """
    import threading

    from apprentice_msgs.msg import ImitationDone
    from builtin_interfaces.msg import Time as TimeMsg
    from rclpy.callback_groups import ReentrantCallbackGroup
    from rclpy.executors import MultiThreadedExecutor
    from rclpy.parameter import Parameter

    from eye_arm_nodes.cores.tinman import TeachPhase
    from eye_arm_nodes.nodes.conversions import array_to_eye, seconds_to_stamp, stamp_to_seconds
    from eye_arm_nodes.nodes.tinman import Tinman
    from rtx_sim import commands

    # the slow neuron: answers add_example only when the test lets it
    context = Context()
    rclpy.init(context=context)
    neuron = rclpy.create_node('fake_neuron', context=context)
    received, release = [], threading.Semaphore(0)

    def on_add(request, response):
        received.append(request.example.header.stamp)
        release.acquire(timeout=20.0)
        response.success, response.n_train = True, len(received)
        return response

    # each request waits in a thread of its own, so that later ones arrive meanwhile
    neuron.create_service(AddExample, '/eye_arm/add_example', on_add,
                          callback_group=ReentrantCallbackGroup())
    neuron_exec = MultiThreadedExecutor(num_threads=4, context=context)
    neuron_exec.add_node(neuron)
    thread = threading.Thread(target=neuron_exec.spin, daemon=True)
    thread.start()
    try:
        node = graph.add(Tinman, '/tinman', parameter_overrides=[
            Parameter('n_poses', value=3), Parameter('n_test', value=0),
            Parameter('auto_train', value=False), Parameter('settle_time', value=0.0),
            Parameter('phase_timeout', value=30.0)])
        tinman = node.machine
        sent = []
        graph.probe.create_subscription(ArmCommand, '/apprentice/command',
                                        lambda m: sent.append((m.shoulder, m.elbow)), 10)
        joints = graph.probe.create_publisher(JointState, '/apprentice/joint_states', 10)
        done = graph.probe.create_publisher(ImitationDone, '/master/imitation_done', 10)
        eyes = graph.probe.create_publisher(EyeImage, '/eye_arm/master_eye', 10)

        def robot_at_last_command():   # the robot is where it was last told to be
            if sent:
                q = commands.to_joint('rtx', np.array(sent[-1]))
                joints.publish(JointState(
                    name=['apprentice_zed', 'apprentice_shoulder', 'apprentice_elbow'],
                    position=[0.0, *q], velocity=[0.0, 0.0, 0.0]))

        graph.probe.create_timer(0.02, robot_at_last_command)
        now = lambda: graph.probe.get_clock().now().nanoseconds * 1e-9  # noqa: E731

        def eye(stamp):
            eyes.publish(array_to_eye(EyeImage, np.full((2, 2), 0.5), seconds_to_stamp(
                TimeMsg, stamp), 'human_overhead'))

        def ready(pose, still_since):
            msg = ImitationDone(count=1, copied=list(pose))
            msg.header.stamp = seconds_to_stamp(TimeMsg, now())
            msg.still_since = seconds_to_stamp(TimeMsg, still_since)
            done.publish(msg)
            return stamp_to_seconds(msg.header.stamp)

        def wait(seconds):
            graph.spin_until(lambda: False, timeout=seconds)

        assert graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='watch')).success
        plan = [pose for pose, _ in tinman.task.plan]
        looked = []
        for i, pose in enumerate(plan):
            assert graph.spin_until(lambda p=pose: bool(sent) and np.allclose(sent[-1], p))
            assert graph.spin_until(lambda: tinman.task.phase is TeachPhase.IMITATE)
            moved_at = tinman.task.moved_at
            eye(moved_at - 0.05)                  # the master before this move
            wait(0.1)
            still = now()
            wait(0.1)
            if i < 2:
                t_ready = ready(pose, still)      # at rest since `still`
                wait(0.2)
                assert tinman.task.phase is TeachPhase.LOOK and len(received) == i
                eye(still - 0.02)                 # just before it was still: not the copy
                wait(0.2)
                assert tinman.task.phase is TeachPhase.LOOK and len(received) == i
                looked.append(still + 0.01)       # in the copy, before the ready
            else:                                 # a master that does not say since when
                t_ready = ready(pose, 0.0)
                eye(t_ready - 0.01)               # before the ready: not taken
                wait(0.2)
                assert tinman.task.phase is TeachPhase.LOOK and len(received) == i
                looked.append(t_ready + 0.01)
            eye(looked[-1])
            assert graph.spin_until(lambda n=i + 1: len(received) == n)
            assert stamp_to_seconds(received[-1]) == pytest.approx(looked[-1], abs=1e-6)
            if i + 1 < len(plan):                 # the next pose before the neuron answered
                assert graph.spin_until(lambda p=plan[i + 1]: np.allclose(sent[-1], p))
                assert tinman.task.added == 0 and tinman.behaviour == 'watch'
        wait(0.3)
        assert tinman.behaviour == 'watch'        # waits for the acknowledgements
        for _ in plan:
            release.release()
        assert graph.spin_until(lambda: tinman.behaviour == 'idle')
        assert 'watch done: 3 examples stored' in tinman.status
    finally:
        for _ in range(3):
            release.release()
        neuron_exec.shutdown()
        neuron.destroy_node()
        rclpy.try_shutdown(context=context)


def test_neuron_sees_while_it_trains_and_answers_services_after_the_training(graph):
    """A training runs beside the images: eyes keep coming while it runs; a service called
    meanwhile answers after it, with the trained model."""
    from apprentice_msgs.msg import TrainingExample
    from apprentice_msgs.srv import Evaluate, TrainModel

    from eye_arm_nodes.nodes.eye_arm_neuron import EyeArmNeuron
    neuron = graph.add(EyeArmNeuron, '/eye_arm')
    eyes, answers = [], []
    graph.probe.create_subscription(EyeImage, '/eye_arm/master_eye', eyes.append, 10)
    pub = graph.probe.create_publisher(Image, '/human_overhead/image_raw',
                                       qos_profile_sensor_data)
    rng = np.random.default_rng(0)
    for i in range(12):
        eye = EyeImage(rows=12, cols=16, data=rng.uniform(0, 1, 192).tolist())
        example = TrainingExample(eye=eye, command=ArmCommand(shoulder=0.2 + 0.05 * i,
                                                              elbow=0.6))
        response = graph.call(AddExample, '/eye_arm/add_example', AddExample.Request(
            example=example, set='train' if i < 9 else 'test'))
        assert response.success
    train = graph.probe.create_client(TrainModel, '/eye_arm/train')
    evaluate = graph.probe.create_client(Evaluate, '/eye_arm/evaluate')
    assert graph.spin_until(lambda: train.service_is_ready() and evaluate.service_is_ready()
                            and pub.get_subscription_count() > 0)
    assert graph.spin_until(lambda: (pub.publish(_grey_image(100, 0.5)), bool(eyes))[1])
    training = train.call_async(TrainModel.Request(
        model_kind='classic', option_names=['epochs'], option_values=[40000.0]))
    training.add_done_callback(lambda _f: answers.append('train'))
    assert graph.spin_until(lambda: neuron._training is not None)
    evaluation = evaluate.call_async(Evaluate.Request(set='test'))
    evaluation.add_done_callback(lambda _f: answers.append('evaluate'))
    seen = len(eyes)
    assert graph.spin_until(lambda: (pub.publish(_grey_image(100, 1.0)), len(eyes) >= seen + 3)[1]
                            or training.done(), timeout=60.0)
    assert not training.done(), 'the training ended before three images were seen'
    assert graph.spin_until(lambda: len(answers) == 2, timeout=120.0)
    assert answers == ['train', 'evaluate']
    assert training.result().success and training.result().epochs == 40000
    assert evaluation.result().success and 'classic on 3 test examples' in \
        evaluation.result().message


def _active_model_event(kind: str):
    """A parameter event of the neuron saying its active model is ``kind``."""
    from rcl_interfaces.msg import Parameter as ParameterMsg
    from rcl_interfaces.msg import ParameterEvent, ParameterType, ParameterValue
    return ParameterEvent(node='/eye_arm/eye_arm_neuron', changed_parameters=[ParameterMsg(
        name='active_model', value=ParameterValue(type=ParameterType.PARAMETER_STRING,
                                                  string_value=kind))])


def test_tinman_live_test_has_the_master_take_the_held_out_poses_and_scores_the_readings(
        graph):
    """The live test (the listing's human test): the master, switched to teleop, is sent the
    held-out poses of the teaching plan one by one; once it is at rest in each, the first
    reading of an image taken then is compared with the posture it actually holds (not the
    pose it was sent), per joint; the master gets its mode back at the end."""
    from apprentice_msgs.msg import TinmanState
    from builtin_interfaces.msg import Time as TimeMsg
    from rcl_interfaces.msg import ParameterEvent
    from rclpy.parameter import Parameter
    from rclpy.qos import qos_profile_parameter_events

    from eye_arm_nodes.nodes.conversions import (
        array_to_command,
        command_to_array,
        seconds_to_stamp,
    )
    from eye_arm_nodes.nodes.tinman import Tinman
    from rtx_sim import commands, poses

    tinman = graph.add(Tinman, '/tinman', parameter_overrides=[
        Parameter('n_poses', value=12), Parameter('n_test', value=3),
        Parameter('settle_time', value=0.0), Parameter('phase_timeout', value=20.0)]).machine
    probe = graph.probe
    modes, sent, states = ['imitate'], [], []

    def on_set_mode(request, response):
        response.previous, response.success = modes[-1], True
        modes.append(request.behaviour)
        return response

    probe.create_service(SetBehaviour, '/master/set_mode', on_set_mode)
    probe.create_subscription(ArmCommand, '/master/command',
                              lambda m: sent.append(command_to_array(m, use_z=False)), 10)
    probe.create_subscription(TinmanState, '/tinman/state', states.append, 10)
    master = probe.create_publisher(JointState, '/master/joint_states', 10)
    readings = probe.create_publisher(ArmCommand, '/eye_arm/master_command', 10)
    events = probe.create_publisher(ParameterEvent, '/parameter_events',
                                    qos_profile_parameter_events)
    hold_error = np.array([0.005, -0.004])    # rad: the master holds the pose a little off
    read_error = np.array([0.02, -0.01])      # normalised: what the apprentice misreads
    now = lambda: probe.get_clock().now().nanoseconds * 1e-9  # noqa: E731

    def tick():
        if not sent:
            return
        q = commands.to_joint('human', sent[-1]) + hold_error
        master.publish(JointState(name=['human_shoulder', 'human_elbow'], position=list(q),
                                  velocity=[0.0, 0.0]))
        held = commands.to_normalized('human', q)
        readings.publish(array_to_command(ArmCommand, held + read_error,
                                          seconds_to_stamp(TimeMsg, now())))
        # a late reading of an image taken long before: never the one that counts
        readings.publish(array_to_command(ArmCommand, held + 0.3,
                                          seconds_to_stamp(TimeMsg, now() - 60.0)))

    probe.create_timer(0.02, tick)
    response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='test', mode='sideways'))
    assert not response.success and 'accepted: offline, live' in response.message
    response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='test', mode='live'))
    assert not response.success and 'needs a trained model' in response.message

    # the neuron says (on /parameter_events) that classic is its active model
    assert graph.spin_until(lambda: (events.publish(_active_model_event('classic')),
                                     tinman.memory.model_kind == 'classic')[1])
    assert graph.spin_until(lambda: bool(states) and states[-1].model_kind == 'classic')
    response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='test', mode='live'))
    assert response.success, response.message
    assert graph.spin_until(lambda: tinman.behaviour == 'idle', timeout=60.0)

    teaching = poses.teaching_poses('2d', 12, seed=0)
    held_out = teaching[[2, 6, 10]]   # linspace(12/6, 12 - 12/6, 3) = 2, 6, 10
    taken = [pose for k, pose in enumerate(sent) if k == 0 or not np.array_equal(pose,
                                                                                  sent[k - 1])]
    assert np.allclose(taken, held_out)
    assert modes == ['imitate', 'teleop', 'imitate']
    live = tinman.last_live
    assert live['n'] == 3
    assert live['rmse'] == pytest.approx(np.abs(read_error) * np.pi, abs=1e-9)
    assert live['max'] == pytest.approx(np.abs(read_error) * np.pi, abs=1e-9)
    assert live['mean'] == pytest.approx(read_error * np.pi, abs=1e-9)
    assert 'live test (classic, 3 poses read): RMSE shoulder 3.60 deg, elbow 1.80 deg' in \
        tinman.status
    assert graph.spin_until(lambda: states[-1].behaviour == 'idle' and
                            states[-1].status == tinman.status)


def test_neuron_active_model_says_unknown_or_untrained_and_follows_trainings(graph):
    """``active_model``: an unknown kind is refused as unknown (with the known kinds), a known
    but untrained one as untrained (with how to train it); a training makes its kind the
    active model and the parameter says so; every change is logged."""
    from rcl_interfaces.msg import ParameterEvent
    from rclpy.parameter import Parameter

    from eye_arm_nodes.nodes.eye_arm_neuron import EyeArmNeuron
    neuron = graph.add(EyeArmNeuron, '/eye_arm')
    events = []
    graph.probe.create_subscription(ParameterEvent, '/parameter_events', events.append, 10)

    def set_active(kind):
        return neuron.set_parameters([Parameter('active_model', value=kind)])[0]

    refused = set_active('klassic')
    assert not refused.successful
    assert refused.reason.startswith("unknown model kind 'klassic'; known kinds: ")
    assert 'classic' in refused.reason and 'maxmin_mbms' in refused.reason
    refused = set_active('classic')
    assert not refused.successful
    assert refused.reason.startswith("model 'classic' is not trained; trained: none yet")
    assert '/eye_arm/train' in refused.reason
    rng = np.random.default_rng(0)
    for i in range(6):
        neuron.brain.add_example('train', rng.uniform(0, 1, (12, 16)), [0.1 + 0.1 * i, 0.5])
    from apprentice_msgs.srv import TrainModel
    trained = graph.call(TrainModel, '/eye_arm/train', TrainModel.Request(
        model_kind='maxmin_alpha'))
    assert trained.success and trained.message.startswith('trained maxmin_alpha: 1 epoch in ')
    assert neuron.get_parameter('active_model').value == 'maxmin_alpha' == neuron.brain.active
    assert graph.spin_until(lambda: any(
        e.node == '/eye_arm/eye_arm_neuron' and any(
            p.name == 'active_model' and p.value.string_value == 'maxmin_alpha'
            for p in e.changed_parameters) for e in events))
    refused = set_active('classic')
    assert not refused.successful and 'trained: maxmin_alpha.' in refused.reason
    refused = set_active('')
    assert not refused.successful and 'cannot be emptied' in refused.reason
    assert neuron.brain.active == 'maxmin_alpha'
