"""The eye-arm neuron's online learning over real DDS, in process (issue 18, item 1)."""
from __future__ import annotations

from apprentice_msgs.msg import ArmCommand, EyeImage
from apprentice_msgs.srv import AddExample
import numpy as np
import pytest
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import Image


def _grey_image(level: int) -> Image:
    return Image(height=192, width=256, encoding='mono8', step=256,
                 data=bytes([level]) * (192 * 256))


@pytest.mark.parametrize('online', [True, False])
def test_neuron_learns_online_and_publishes_its_progress_unless_turned_off(graph, online):
    """Each training example is learned at once: learning_progress says so after each one
    (n examples, the kinds, their CV RMSE in SI once there are enough examples) and a
    command comes before any training; with online_learning false, neither."""
    from apprentice_msgs.msg import LearningProgress, TrainingExample
    from rclpy.parameter import Parameter

    from eye_arm_nodes.nodes.eye_arm_neuron import EyeArmNeuron
    from fuzzy_core.eye_arm import cross_validate
    graph.add(EyeArmNeuron, '/eye_arm', parameter_overrides=[
        Parameter('online_learning', value=online), Parameter('online_cv_folds', value=2),
        Parameter('online_refit_kinds', value='rbf'),
        Parameter('online_refit_growth', value=1.0)])
    progress, commands = [], []
    graph.probe.create_subscription(LearningProgress, '/eye_arm/learning_progress',
                                    progress.append, 50)
    graph.probe.create_subscription(ArmCommand, '/eye_arm/master_command', commands.append, 10)
    pub = graph.probe.create_publisher(Image, '/human_overhead/image_raw',
                                       qos_profile_sensor_data)
    rng = np.random.default_rng(3)
    X, Y = rng.uniform(0, 1, (4, 192)), rng.uniform(0.1, 0.9, (4, 2))
    for x, y in zip(X, Y, strict=True):
        example = TrainingExample(eye=EyeImage(rows=12, cols=16, data=x.tolist()),
                                  command=ArmCommand(shoulder=y[0], elbow=y[1]))
        assert graph.call(AddExample, '/eye_arm/add_example',
                          AddExample.Request(example=example, set='train')).success
    assert graph.spin_until(lambda: pub.get_subscription_count() > 0)
    if not online:
        assert not graph.spin_until(lambda: (pub.publish(_grey_image(100)),
                                             bool(progress) or bool(commands))[1], timeout=2.0)
        return
    assert graph.spin_until(lambda: (pub.publish(_grey_image(100)), bool(commands))[1])
    # a message per example, and one per rbf refit that lands (the last: of all four)
    assert graph.spin_until(lambda: progress and progress[-1].n_examples == 4
                            and all(progress[-1].current), timeout=60.0)
    counts = [m.n_examples for m in progress]
    assert counts == sorted(counts) and set(counts) == {1, 2, 3, 4}
    last = progress[-1]
    assert list(last.model_kinds) == ['maxmin_alpha', 'maxmin_alpha_m', 'maxmin_alpha_0',
                                      'maxmin_mbms', 'mbms', 'rbf']
    assert last.serving in last.model_kinds and last.cv_folds == 2
    rows = np.array(last.cv_rmse_si).reshape(len(last.model_kinds), 2)
    for kind, row in zip(last.model_kinds, rows, strict=True):
        np.testing.assert_allclose(row, cross_validate(kind, X, Y, k=2) * np.pi, atol=1e-9)


def test_a_refit_that_lands_after_the_neuron_is_destroyed_is_dropped_quietly(graph, caplog):
    """The refit worker outlives a destroyed node: its landing must not touch the node's
    handles (rclpy raised InvalidHandle in the worker, logged as a failed callback)."""
    import logging

    from apprentice_msgs.msg import TrainingExample
    from rclpy.parameter import Parameter

    from eye_arm_nodes.nodes.eye_arm_neuron import EyeArmNeuron
    neuron = graph.add(EyeArmNeuron, '/eye_arm', parameter_overrides=[
        Parameter('online_learning', value=True), Parameter('online_cv_folds', value=2),
        Parameter('online_refit_kinds', value='classic'),
        Parameter('online_classic_epochs', value=20000),
        Parameter('online_refit_growth', value=1.0)])
    learner = neuron.brain.learner
    rng = np.random.default_rng(4)
    for x, y in zip(rng.uniform(0, 1, (6, 192)), rng.uniform(0.1, 0.9, (6, 2)), strict=True):
        example = TrainingExample(eye=EyeImage(rows=12, cols=16, data=x.tolist()),
                                  command=ArmCommand(shoulder=y[0], elbow=y[1]))
        assert graph.call(AddExample, '/eye_arm/add_example',
                          AddExample.Request(example=example, set='train')).success
    assert learner.refitting('classic')
    caplog.set_level(logging.ERROR, logger='concurrent.futures')
    graph.remove(neuron)
    assert learner.wait_refit('classic', timeout=120.0)
    failed = [r.getMessage() for r in caplog.records if r.name == 'concurrent.futures']
    assert failed == []
