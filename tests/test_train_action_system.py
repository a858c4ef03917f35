"""System test of the eye-arm neuron's train action and its 32FC1 eyes (issue 20).

The neuron runs as its own process (``ros2 run eye_arm_nodes eye_arm_neuron``); the test is
a separate rclpy node talking to it over real DDS: it teaches examples with ``add_example``,
trains with an ``rclpy.action.ActionClient`` (feedback, result), cancels a long training
and finds the previous model still active, and sees the eye of an image it publishes as a
sensor_msgs/Image (32FC1).
"""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import time

import numpy as np
import pytest

ROS2 = shutil.which('ros2')
pytestmark = [pytest.mark.system,
              pytest.mark.skipif(ROS2 is None, reason='no ros2 command on PATH')]
N_EXAMPLES = 30


@pytest.fixture
def neuron(tmp_path):
    """The eye-arm neuron as a process in /eye_arm (online learning off)."""
    env = dict(os.environ)
    env.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')
    log = tmp_path / 'neuron.log'
    proc = subprocess.Popen(
        [ROS2, 'run', 'eye_arm_nodes', 'eye_arm_neuron', '--ros-args', '-r', '__ns:=/eye_arm',
         '-p', 'online_learning:=false', '-p', 'max_epochs:=10000000'],
        env=env, stdout=open(log, 'w'), stderr=subprocess.STDOUT, start_new_session=True)
    try:
        yield proc, log
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


@pytest.fixture
def client_node():
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node('train_action_system_test', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)

    def spin_until(predicate, timeout=60.0):
        end = time.monotonic() + timeout
        while not predicate() and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        return predicate()

    node.spin_until = spin_until
    node.action_clients = []
    try:
        yield node
    finally:
        for client in node.action_clients:   # rclpy's destroy_node leaves waitables
            client.destroy()
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def _call(node, client, request, what):
    assert node.spin_until(client.service_is_ready, timeout=90.0), f'{what} not available'
    future = client.call_async(request)
    assert node.spin_until(future.done), f'{what} did not answer'
    return future.result()


def _goal(kind, options, cv_folds=0):
    from apprentice_msgs.action import Train
    return Train.Goal(model_kind=kind, option_names=list(options),
                      option_values=[float(v) for v in options.values()], cv_folds=cv_folds)


def test_train_action_trains_with_feedback_and_a_cancel_keeps_the_model(neuron, client_node):
    from action_msgs.msg import GoalStatus
    from apprentice_msgs.action import Train
    from apprentice_msgs.msg import ArmCommand, EyeImage, TrainingExample
    from apprentice_msgs.srv import AddExample, ClearExamples, Evaluate
    from rclpy.action import ActionClient
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import Image

    proc, log = neuron
    node = client_node
    assert node.spin_until(lambda: 'eye-arm neuron up' in log.read_text()
                           or proc.poll() is not None, timeout=120.0), 'the neuron did not start'
    assert proc.poll() is None, log.read_text()[-3000:]
    # a first round trip, repeated until answered (a request sent before the service's
    # endpoints are matched both ways is lost; clearing the empty memory is harmless)
    clear = node.create_client(ClearExamples, '/eye_arm/clear_examples')
    for _ in range(12):
        assert node.spin_until(clear.service_is_ready, timeout=60.0)
        answer = clear.call_async(ClearExamples.Request(set='all'))
        if node.spin_until(answer.done, timeout=5.0):
            break
    assert answer.done() and answer.result().success, log.read_text()[-3000:]
    add = node.create_client(AddExample, '/eye_arm/add_example')
    rng = np.random.default_rng(11)
    X, Y = rng.uniform(0.0, 1.0, (N_EXAMPLES, 192)), rng.uniform(0.1, 0.9, (N_EXAMPLES, 2))
    for x, y in zip(X, Y, strict=True):
        example = TrainingExample(eye=EyeImage(rows=12, cols=16, data=x.tolist()),
                                  command=ArmCommand(shoulder=y[0], elbow=y[1]))
        answer = _call(node, add, AddExample.Request(example=example, set='train'),
                       'add_example')
        assert answer.success, answer.message
    assert answer.n_train == N_EXAMPLES, log.read_text()[-3000:]

    action = ActionClient(node, Train, '/eye_arm/train')
    node.action_clients.append(action)
    assert node.spin_until(action.server_is_ready, timeout=60.0)
    assert node.spin_until(lambda: node.count_publishers('/eye_arm/train/_action/feedback') > 0)

    def run(goal, feedback, then=None):
        sent = action.send_goal_async(goal, feedback_callback=lambda m: feedback.append(
            m.feedback))
        assert node.spin_until(sent.done)
        handle = sent.result()
        assert handle.accepted
        if then is not None:
            then(handle)
        result = handle.get_result_async()
        assert node.spin_until(result.done, timeout=300.0), log.read_text()[-3000:]
        return result.result()

    # 1. a training with a cross-validation first: feedback, then the result; the
    # feedback topic is watched too (the ActionClient drops feedback taken after the result)
    on_topic = []
    node.create_subscription(Train.Impl.FeedbackMessage, '/eye_arm/train/_action/feedback',
                             lambda m: on_topic.append(m.feedback), 10)
    assert node.spin_until(lambda: node.count_subscribers(
        '/eye_arm/train/_action/feedback') >= 2)
    feedback = []
    answer = run(_goal('classic', {'epochs': 3000, 'seed': 1}, cv_folds=3), feedback)
    assert answer.status == GoalStatus.STATUS_SUCCEEDED, answer.result.message
    trained = answer.result
    assert trained.success and trained.epochs == 3000 and list(trained.joints) == [
        'shoulder', 'elbow']
    assert len(trained.cv_rmse_si) == 2 and len(trained.rmse_si) == 2
    # the final epoch's feedback is always sent (before the result, which may overtake it)
    assert node.spin_until(lambda: any(f.epoch == 3000 and f.phase == 'fitting'
                                       for f in on_topic))
    assert feedback[0].phase == 'cross-validating fold 1/3'
    final = [f for f in on_topic if f.epoch == 3000 and f.phase == 'fitting'][-1]
    fitting = [f for f in feedback if f.phase == 'fitting' and f.epoch < 3000] + [final]
    assert fitting and fitting[-1].epoch == 3000
    np.testing.assert_allclose(fitting[-1].rmse_si, trained.rmse_si, rtol=1e-9)
    evaluate = node.create_client(Evaluate, '/eye_arm/evaluate')
    scored = _call(node, evaluate, Evaluate.Request(set='train'), 'evaluate')
    assert scored.success and scored.message.startswith('classic on 30 train examples')
    np.testing.assert_allclose(scored.rmse_si, trained.rmse_si, rtol=1e-9)

    # 2. a long training cancelled once it reports epochs: CANCELED, classic still active
    feedback = []

    def cancel_when_training(handle):
        assert node.spin_until(lambda: any(f.epoch > 0 for f in feedback), timeout=120.0)
        cancelling = handle.cancel_goal_async()
        assert node.spin_until(cancelling.done)
        assert len(cancelling.result().goals_canceling) == 1

    answer = run(_goal('classic', {'epochs': 10**7, 'seed': 2}), feedback,
                 cancel_when_training)
    assert answer.status == GoalStatus.STATUS_CANCELED
    assert 'the active model is still classic' in answer.result.message
    assert 0 < max(f.epoch for f in feedback) < 10**7
    epochs = [f.epoch for f in feedback]
    assert epochs == sorted(epochs)
    scored = _call(node, evaluate, Evaluate.Request(set='train'), 'evaluate')
    assert scored.message.startswith('classic on 30 train examples')
    np.testing.assert_allclose(scored.rmse_si, trained.rmse_si, rtol=1e-9)

    # 3. the eye of a published image, as a 32FC1 image with the EyeImage's cells
    eyes, images = [], []
    node.create_subscription(EyeImage, '/eye_arm/master_eye', eyes.append, 10)
    node.create_subscription(Image, '/eye_arm/master_eye_image', images.append, 10)
    pub = node.create_publisher(Image, '/human_overhead/image_raw', qos_profile_sensor_data)
    grey = (np.arange(192 * 256) % 251).astype(np.uint8).reshape(192, 256)
    msg = Image(height=192, width=256, encoding='mono8', step=256, data=grey.tobytes())
    msg.header.frame_id = 'test_camera_frame'
    assert node.spin_until(lambda: (pub.publish(msg), bool(eyes) and bool(images))[1])
    image = images[0]
    assert (image.encoding, image.height, image.width) == ('32FC1', 12, 16)
    assert image.header.frame_id == 'test_camera_frame'
    cells = np.frombuffer(bytes(image.data), dtype='>f4' if image.is_bigendian else '<f4')
    np.testing.assert_array_equal(cells, np.asarray(eyes[0].data, dtype=np.float32))
    assert proc.poll() is None, log.read_text()[-3000:]
