"""The eye-arm neuron's train action (feedback, cancel) and its 32FC1 eye images (issue 20).

In process, over real DDS (the ``graph`` fixture); the brain's cancel hook without ROS.
"""
from __future__ import annotations

from apprentice_msgs.msg import ArmCommand, EyeImage, TrainingExample
import numpy as np
import pytest

from eye_arm_nodes.cores.brain import EyeArmBrain, TrainingCancelled

N_EXAMPLES = 24


def _examples(n=N_EXAMPLES, seed=5):
    rng = np.random.default_rng(seed)
    return rng.uniform(0.0, 1.0, (n, 192)), rng.uniform(0.1, 0.9, (n, 2))


def _neuron(graph, **parameters):
    from rclpy.parameter import Parameter

    from eye_arm_nodes.nodes.eye_arm_neuron import EyeArmNeuron
    overrides = [Parameter('online_learning', value=False)] + [
        Parameter(k, value=v) for k, v in parameters.items()]
    return graph.add(EyeArmNeuron, '/eye_arm', parameter_overrides=overrides)


def _teach(graph, X, Y):
    from apprentice_msgs.srv import AddExample
    for x, y in zip(X, Y, strict=True):
        example = TrainingExample(eye=EyeImage(rows=12, cols=16, data=x.tolist()),
                                  command=ArmCommand(shoulder=y[0], elbow=y[1]))
        assert graph.call(AddExample, '/eye_arm/add_example',
                          AddExample.Request(example=example, set='train')).success


@pytest.fixture
def graph(graph):
    """The package's ``graph``, whose action clients are destroyed after the test."""
    graph.action_clients = []
    yield graph
    for client in graph.action_clients:   # rclpy's destroy_node leaves waitables
        client.destroy()


def _client(graph):
    from apprentice_msgs.action import Train
    from rclpy.action import ActionClient
    client = ActionClient(graph.probe, Train, '/eye_arm/train')
    graph.action_clients.append(client)
    assert graph.spin_until(client.server_is_ready, timeout=60.0), \
        '/eye_arm/train action not available'
    # the feedback topic is discovered too, so that the first feedback is not missed
    assert graph.spin_until(lambda: graph.probe.count_publishers(
        '/eye_arm/train/_action/feedback') > 0, timeout=60.0)
    return client


def _goal(kind, options=None, cv_folds=0):
    from apprentice_msgs.action import Train
    options = options or {}
    return Train.Goal(model_kind=kind, option_names=list(options),
                      option_values=[float(v) for v in options.values()], cv_folds=cv_folds)


def _send(graph, client, goal, feedback=None):
    """Send a goal; its (accepted) goal handle, or None when rejected."""
    future = client.send_goal_async(
        goal, feedback_callback=None if feedback is None else
        (lambda msg: feedback.append(msg.feedback)))
    assert graph.spin_until(future.done)
    handle = future.result()
    return handle if handle.accepted else None


def _result(graph, handle, timeout=120.0):
    future = handle.get_result_async()
    assert graph.spin_until(future.done, timeout=timeout)
    return future.result()


def _service_train(graph, kind, options=None, cv_folds=0):
    from apprentice_msgs.srv import TrainModel
    options = options or {}
    return graph.call(TrainModel, '/eye_arm/train', TrainModel.Request(
        model_kind=kind, option_names=list(options),
        option_values=[float(v) for v in options.values()], cv_folds=cv_folds))


@pytest.mark.parametrize('cv_folds', [0, 3])
def test_action_feedback_climbs_and_the_result_is_the_services(graph, cv_folds):
    """Feedback comes with increasing epochs of the fit that runs, the last at the final
    epoch with the result's RMSE; the result equals the service's for the same examples,
    options and seed."""
    from action_msgs.msg import GoalStatus
    neuron = _neuron(graph)
    X, Y = _examples()
    _teach(graph, X, Y)
    client = _client(graph)
    options = {'epochs': 4000, 'seed': 3}
    feedback, on_topic = [], []
    # the feedback topic itself: the ActionClient drops feedback taken after the result
    from apprentice_msgs.action import Train
    graph.probe.create_subscription(Train.Impl.FeedbackMessage,
                                    '/eye_arm/train/_action/feedback', on_topic.append, 10)
    assert graph.spin_until(lambda: graph.probe.count_subscribers(
        '/eye_arm/train/_action/feedback') >= 2)
    handle = _send(graph, client, _goal('classic', options, cv_folds), feedback)
    assert handle is not None
    answer = _result(graph, handle)
    assert answer.status == GoalStatus.STATUS_SUCCEEDED
    result = answer.result
    assert result.success and result.message.startswith('trained classic: 4000 epochs')
    assert neuron.get_parameter('active_model').value == 'classic'
    # the final epoch's feedback is always sent (before the result, which may overtake it)
    assert graph.spin_until(lambda: any(m.feedback.epoch == 4000 for m in on_topic))
    assert all(bytes(m.goal_id.uuid) == bytes(handle.goal_id.uuid) for m in on_topic)
    final = [m.feedback for m in on_topic if m.feedback.epoch == 4000][-1]
    fitting = [f for f in feedback if f.phase == 'fitting' and f.epoch < 4000] + [final]
    epochs = [f.epoch for f in fitting]
    assert epochs == sorted(set(epochs)) and epochs[-1] == 4000
    assert {f.epochs for f in fitting} == {4000}
    assert list(fitting[-1].joints) == ['shoulder', 'elbow']
    np.testing.assert_allclose(fitting[-1].rmse_si, result.rmse_si, rtol=1e-9)
    elapsed = [f.elapsed.sec + 1e-9 * f.elapsed.nanosec for f in feedback]
    assert elapsed == sorted(elapsed)
    if cv_folds:
        assert feedback[0].phase == 'cross-validating fold 1/3'
        phases = [f.phase for f in feedback]
        assert set(phases) <= {'cross-validating fold 1/3', 'cross-validating fold 2/3',
                               'cross-validating fold 3/3', 'fitting'}
        assert phases == sorted(phases, key=lambda p: (p == 'fitting', p))
    else:
        assert {f.phase for f in feedback} == {'fitting'}
    service = _service_train(graph, 'classic', options, cv_folds)
    assert service.success
    assert result.epochs == service.epochs == 4000
    assert list(result.joints) == list(service.joints) == ['shoulder', 'elbow']
    assert list(result.rmse) == list(service.rmse)
    assert list(result.rmse_si) == list(service.rmse_si)
    assert list(result.cv_rmse) == list(service.cv_rmse)
    assert list(result.cv_rmse_si) == list(service.cv_rmse_si)
    assert len(result.cv_rmse) == (2 if cv_folds else 0)
    # an independent fit of the same examples gives the same training error
    from fuzzy_core.eye_arm import make_model
    summary = make_model('classic', **options).fit(X.astype(np.float32).astype(float), Y)
    np.testing.assert_allclose(result.rmse, summary.train_rmse, rtol=1e-6)
    assert result.duration.sec + result.duration.nanosec * 1e-9 > 0.0


def test_cancel_leaves_the_previous_model_and_a_second_goal_is_rejected_meanwhile(graph):
    """A long classic training is cancelled between epochs: CANCELED, the previous model
    stays active and the examples untouched; while it ran a second goal was rejected and a
    service training waited for it, then ran."""
    from action_msgs.msg import GoalStatus
    neuron = _neuron(graph, max_epochs=10**7)
    X, Y = _examples()
    _teach(graph, X, Y)
    assert _service_train(graph, 'maxmin_alpha').success
    before = neuron.brain.predict(X[0]).copy()
    eyes = neuron.brain.memory.arrays('train')[0].copy()
    client = _client(graph)
    feedback = []
    handle = _send(graph, client, _goal('classic', {'epochs': 10**7}), feedback)
    assert handle is not None
    assert graph.spin_until(lambda: any(f.epoch > 0 for f in feedback), timeout=60.0)

    assert _send(graph, client, _goal('maxmin_mbms')) is None   # one training at a time
    cancel = handle.cancel_goal_async()
    assert graph.spin_until(cancel.done)
    assert len(cancel.result().goals_canceling) == 1
    answer = _result(graph, handle)
    assert answer.status == GoalStatus.STATUS_CANCELED
    assert not answer.result.success
    assert 'cancelled (fitting, epoch' in answer.result.message
    assert 'the active model is still maxmin_alpha' in answer.result.message
    assert answer.result.epochs == 0 and list(answer.result.rmse) == []
    assert 0 < feedback[-1].epoch < 10**7
    assert neuron.get_parameter('active_model').value == 'maxmin_alpha'
    assert sorted(neuron.brain.models) == ['maxmin_alpha']
    np.testing.assert_array_equal(neuron.brain.predict(X[0]), before)
    np.testing.assert_array_equal(neuron.brain.memory.arrays('train')[0], eyes)
    assert neuron.brain.memory.count('train') == N_EXAMPLES

    # a service training asked while a goal trains waits for it, then runs
    feedback.clear()
    handle = _send(graph, client, _goal('classic', {'epochs': 10**7}), feedback)
    assert handle is not None
    assert graph.spin_until(lambda: any(f.epoch > 0 for f in feedback), timeout=60.0)
    from apprentice_msgs.srv import TrainModel
    waiting = graph.probe.create_client(TrainModel, '/eye_arm/train').call_async(
        TrainModel.Request(model_kind='maxmin_alpha_m'))
    assert not graph.spin_until(waiting.done, timeout=1.0)
    handle.cancel_goal_async()
    assert _result(graph, handle).status == GoalStatus.STATUS_CANCELED
    assert graph.spin_until(waiting.done, timeout=60.0)
    assert waiting.result().success, waiting.result().message
    assert neuron.get_parameter('active_model').value == 'maxmin_alpha_m'
    # the slot is free again: a new goal is accepted and trains
    handle = _send(graph, client, _goal('maxmin_mbms'))
    assert handle is not None
    assert _result(graph, handle).result.success
    assert neuron.get_parameter('active_model').value == 'maxmin_mbms'


@pytest.mark.parametrize(('goal', 'says'), [
    (('klassic', {}, 0), "unknown model kind 'klassic'; accepted: classic, maxmin_alpha"),
    (('classic', {'epochs': 10**6}), 'epochs must be <= max_epochs (100000), got 1000000'),
    (('rbf', {}, 99), f'cv_folds must be 0 or in [2, {N_EXAMPLES}]'),
    (('rbf', {'widht': 2.0}, 0), "unknown option(s) ['widht'] for kind 'rbf'"),
])
def test_bad_goals_are_aborted_saying_what_is_wrong(graph, goal, says):
    from action_msgs.msg import GoalStatus
    neuron = _neuron(graph)
    _teach(graph, *_examples())
    client = _client(graph)
    handle = _send(graph, client, _goal(*goal))
    assert handle is not None
    answer = _result(graph, handle)
    assert answer.status == GoalStatus.STATUS_ABORTED
    assert not answer.result.success
    assert says in answer.result.message
    assert neuron.brain.models == {} and neuron.get_parameter('active_model').value == ''
    # and the next goal trains
    handle = _send(graph, client, _goal('maxmin_alpha'))
    assert _result(graph, handle).result.success


def test_the_eye_is_also_a_32fc1_image_with_the_eye_image_cells(graph):
    """master_eye_image carries the cells of master_eye (float32, rows x cols), the
    camera's frame_id and the EyeImage's stamp."""
    from rclpy.qos import qos_profile_sensor_data
    from sensor_msgs.msg import Image
    _neuron(graph)
    eyes, images = [], []
    graph.probe.create_subscription(EyeImage, '/eye_arm/master_eye', eyes.append, 10)
    graph.probe.create_subscription(Image, '/eye_arm/master_eye_image', images.append, 10)
    pub = graph.probe.create_publisher(Image, '/human_overhead/image_raw',
                                       qos_profile_sensor_data)
    grey = (np.add.outer(np.arange(192), np.arange(256)) % 256).astype(np.uint8)
    msg = Image(height=192, width=256, encoding='mono8', step=256, data=grey.tobytes())
    msg.header.frame_id = 'human_overhead_optical_frame'
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 345
    assert graph.spin_until(lambda: pub.get_subscription_count() > 0)
    assert graph.spin_until(lambda: (pub.publish(msg), bool(eyes) and bool(images))[1])
    eye, image = eyes[0], images[0]
    assert (image.header.stamp.sec, image.header.stamp.nanosec) == (12, 345)
    assert (eye.header.stamp.sec, eye.header.stamp.nanosec) == (12, 345)
    assert image.header.frame_id == 'human_overhead_optical_frame'
    assert (image.encoding, image.height, image.width, image.step) == ('32FC1', 12, 16, 64)
    cells = np.frombuffer(bytes(image.data), dtype='>f4' if image.is_bigendian else '<f4')
    np.testing.assert_array_equal(cells, np.asarray(eye.data, dtype=np.float32))
    # the cells are 16 x 16 block means of the grey image, 1 = black
    expected = 1.0 - grey.reshape(12, 16, 16, 16).mean(axis=(1, 3)) / 255.0
    np.testing.assert_allclose(cells.reshape(12, 16), expected, atol=1e-6)
    assert len(set(cells.tolist())) > 10


def test_brain_training_cancelled_between_folds_leaves_the_brain_as_it_was():
    """The brain's hook without ROS: a one-pass kind stops between its CV folds, and the
    previous model, the active one and the examples stay."""
    X, Y = _examples()
    brain = EyeArmBrain(('shoulder', 'elbow'))
    for x, y in zip(X, Y, strict=True):
        brain.add_example('train', x.reshape(12, 16), y)
    brain.train('maxmin_alpha')
    before = brain.predict(X[3]).copy()
    phases = []

    def progress(p):
        phases.append(p.phase)
        if p.phase == 'cross-validating fold 3/4':
            raise TrainingCancelled('stop')

    with pytest.raises(TrainingCancelled):
        brain.train('rbf', cv_folds=4, progress=progress)
    assert phases == ['cross-validating fold 1/4'] * 2 + ['cross-validating fold 2/4'] * 2 + \
        ['cross-validating fold 3/4']
    assert brain.active == 'maxmin_alpha' and sorted(brain.models) == ['maxmin_alpha']
    np.testing.assert_array_equal(brain.predict(X[3]), before)
    assert brain.memory.count('train') == N_EXAMPLES and brain.epochs_total == 1
    # without cancel, with the hook, the result is the plain training's
    seen = []
    hooked = brain.train('rbf', cv_folds=4, progress=seen.append)
    plain = EyeArmBrain(('shoulder', 'elbow'))
    for x, y in zip(X, Y, strict=True):
        plain.add_example('train', x.reshape(12, 16), y)
    unhooked = plain.train('rbf', cv_folds=4)
    np.testing.assert_array_equal(hooked.rmse, unhooked.rmse)
    np.testing.assert_array_equal(hooked.cv_rmse, unhooked.cv_rmse)
    assert seen[-1].phase == 'fitting' and (seen[-1].epoch, seen[-1].epochs) == (1, 1)
