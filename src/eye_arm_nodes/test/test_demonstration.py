"""The master's demonstration playback without ROS: sampling, end, checks of a trajectory."""
from __future__ import annotations

import numpy as np
import pytest

from eye_arm_nodes.cores.demonstration import (
    APPROACH,
    END_HOLD,
    LEAD_IN,
    Demonstration,
    named_demonstration,
    received_demonstration,
    with_lead_in,
)

JOINTS = ['human_shoulder', 'human_elbow', 'human_wrist']
LIMITS = np.array([[-0.7, 2.2], [0.0, 2.5], [-0.6, 0.3]])
HERE = np.array([0.1, 0.2, 0.05])


def test_playback_holds_each_sample_until_the_next_and_ends_after_the_hold():
    demo = Demonstration(np.array([2.0, 2.5, 4.0]), np.array([[1.0], [2.0], [3.0]]), 'steps',
                         False, start=100.0)
    assert demo.duration == 2.0 and demo.times.tolist() == [0.0, 0.5, 2.0]
    at = {t: float(demo.target(t)[0]) for t in (99.0, 100.0, 100.49, 100.5, 101.9, 102.0, 150.0)}
    assert at == {99.0: 1.0, 100.0: 1.0, 100.49: 1.0, 100.5: 2.0, 101.9: 2.0, 102.0: 3.0,
                  150.0: 3.0}
    assert not demo.done(102.0 + END_HOLD) and demo.done(102.0 + END_HOLD + 1e-6)
    assert demo.status(101.0) == {'name': 'steps', 'duration': 2.0, 'elapsed': 1.0,
                                  'lead_in': 0.0}


@pytest.mark.parametrize(('times', 'values'), [
    ([], np.zeros((0, 2))), ([0.0, 1.0], [[0.1, 0.2]]), ([1.0, 1.0], [[0.1], [0.2]]),
    ([0.0, 1.0], [[0.1], [np.nan]]), ([0.0, np.inf], [[0.1], [0.2]]),
])
def test_a_demonstration_needs_matching_finite_samples_at_increasing_times(times, values):
    with pytest.raises(ValueError, match='demonstration'):
        Demonstration(np.array(times, dtype=float), np.array(values, dtype=float), 'x',
                      False, 0.0)


def test_a_named_demonstration_is_ten_seconds_of_commands_at_the_rate():
    demo = named_demonstration('wave', '2d', rate=50.0, start=3.0)
    assert demo.name == 'wave' and not demo.joint_space and demo.start == 3.0
    assert demo.values.shape == (501, 2) and demo.duration == pytest.approx(10.0)
    assert np.allclose(np.diff(demo.times), 0.02)
    assert np.all((demo.values >= 0.0) & (demo.values <= 1.0))
    assert named_demonstration('circle', '3d', rate=10.0, start=0.0).values.shape[1] == 3
    with pytest.raises(ValueError, match='juggle'):
        named_demonstration('juggle', '2d', rate=50.0, start=0.0)


def test_a_received_trajectory_moves_the_joints_it_names_and_keeps_the_others():
    demo = received_demonstration(['human_elbow', 'robot_knee', 'human_shoulder'],
                                  [1.0, 1.5], [[0.5, 9.0, -0.2], [0.6, 9.0, -0.3]],
                                  JOINTS, LIMITS, HERE, start=7.0)
    assert demo.joint_space and demo.name == 'trajectory' and demo.start == 7.0
    assert demo.times.tolist() == [0.0, 0.5]
    assert demo.values.tolist() == [[-0.2, 0.5, 0.05], [-0.3, 0.6, 0.05]]


@pytest.mark.parametrize(('names', 'times', 'points', 'message'), [
    (JOINTS[:2], [], [], 'and hold points'),
    (['robot_knee'], [1.0], [[0.1]], 'must name some of'),
    (JOINTS[:2], [1.0, 2.0], [[0.1, np.nan], [0.1, 0.2]], 'must be finite and times increasing'),
    (JOINTS[:2], [2.0, 1.0], [[0.1, 0.2], [0.1, 0.2]], 'must be finite and times increasing'),
    (JOINTS[:2], [1.0], [[0.1]], 'trajectory point 0 has 1 positions for 2 joint names'),
    (JOINTS[:2], [1.0], [[0.0, 2.6]], r'positions of human_elbow leave its range \[0, 2.5\]'),
    (JOINTS[:2], [1.0], [[10.0, 10.0]], 'positions of human_shoulder leave its range'),
])
def test_a_received_trajectory_that_cannot_be_played_is_refused(names, times, points, message):
    with pytest.raises(ValueError, match=message):
        received_demonstration(names, times, points, JOINTS, LIMITS, HERE, start=0.0)


def test_the_docstring_examples_run():
    import doctest

    from eye_arm_nodes.cores import demonstration
    result = doctest.testmod(demonstration)
    assert result.failed == 0 and result.attempted > 0


def test_a_lead_in_brings_the_arm_smoothly_from_where_it_is_to_the_task_s_start():
    task = named_demonstration('wave', '3d', rate=50.0, start=7.0)
    origin = np.array([0.9, 0.95, 0.1])
    led = with_lead_in(task, origin, rate=50.0)
    assert led.lead_in == LEAD_IN and led.start == 7.0
    assert led.duration == pytest.approx(task.duration + LEAD_IN)
    np.testing.assert_allclose(led.target(7.0), origin)                 # starts where it is
    np.testing.assert_allclose(led.target(7.0 + APPROACH), task.values[0])
    np.testing.assert_allclose(led.target(7.0 + LEAD_IN - 0.01), task.values[0])   # held
    for t in (0.0, 1.0, 5.0, 9.98):       # then the task, LEAD_IN later than on its own
        np.testing.assert_allclose(led.target(7.0 + LEAD_IN + t), task.target(7.0 + t))
    # minimum jerk: monotone from origin to start, no step larger than the mid-way one
    path = np.array([led.target(7.01 + t) for t in np.arange(0.0, APPROACH, 0.02)])
    steps = np.diff(path, axis=0)
    direction = np.sign(task.values[0] - origin)
    assert np.all(steps * direction >= -1e-12)
    assert np.all(np.abs(steps) <= np.abs(steps[len(steps) // 2]) + 1e-12)
    assert led.status(8.0)['lead_in'] == LEAD_IN


def test_a_lead_in_is_refused_twice_and_for_a_wrong_origin():
    task = named_demonstration('wave', '2d', rate=50.0, start=0.0)
    with pytest.raises(ValueError, match='origin must be 2 finite values'):
        with_lead_in(task, np.array([0.1, 0.2, 0.3]), rate=50.0)
    with pytest.raises(ValueError, match='origin must be 2 finite values'):
        with_lead_in(task, np.array([0.1, np.nan]), rate=50.0)
    with pytest.raises(ValueError, match='lead-in already'):
        with_lead_in(with_lead_in(task, np.array([0.1, 0.2]), 50.0), np.array([0.1, 0.2]), 50.0)
