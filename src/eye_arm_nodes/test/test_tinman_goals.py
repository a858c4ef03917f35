"""TINMAN's behaviours run as goals (the Behave action's machine side), without ROS.

A fake clock and fake replies as in test_tinman_machine; the expectations come from the
rules of :mod:`eye_arm_nodes.cores.tinman.goals` and the action file: pose k of N in the
feedback, a result with the examples and the training's figures, one goal at a time, a
cancel that goes idle and keeps a watch to be resumed, a follow that ends at its duration.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from eye_arm_nodes.cores.scenarios import get_scenario
from eye_arm_nodes.cores.tinman import (
    ABORTED,
    CANCELED,
    SUCCEEDED,
    Behaviour,
    Call,
    Command,
    Eye,
    Reply,
    Service,
    SettingChosen,
    TinmanMachine,
    TinmanSettings,
    Train,
)
from rtx_sim import commands


def make(**settings):
    settings.setdefault('settle_time', 0.0)
    return TinmanMachine(get_scenario('2d'), TinmanSettings(**settings),
                         lambda service: True)


def of(kind, actions):
    return [a for a in actions if isinstance(a, kind)]


def watch_pose(machine, t):
    """Drive watch through its present pose (move, the master's ready, the look).

    Returns the pose and the Add call, unanswered.
    """
    pose = machine.task.plan[machine.task.i][0]
    machine.tick(t)
    machine.joints(t + 0.1, commands.to_joint('rtx', pose), np.zeros(2))
    machine.ready(t + 0.15, t + 0.15, pose, t + 0.12)
    calls = of(Call, machine.eye(t + 0.2, Eye.MASTER, t + 0.18, f'eye at {t}'))
    assert len(calls) == 1
    return pose, calls[0]


def test_a_watch_goal_of_three_poses_reports_pose_k_of_n_then_its_figures():
    machine = make(model_kind='maxmin_alpha', n_test=9)
    answer = machine.begin_goal(0.0, 'watch', poses=3)
    assert answer.success and machine.behaviour is Behaviour.WATCH
    # the goal's poses set n_poses, and the node's parameter is told
    assert of(SettingChosen, answer.actions) == [SettingChosen('n_poses', 3)]
    assert machine.settings.n_poses == 3 and len(machine.task.plan) == 3
    # n_test = min(9, 3 - 2) = 1, at linspace(1.5, 1.5, 1) = 1.5, rounded (half to even) to 2
    assert [which for _, which in machine.task.plan] == ['train', 'train', 'test']
    feedback = machine.goal_feedback(0.0)
    assert (feedback.phase, feedback.pose, feedback.poses) == ('move', 1, 3)
    pose = machine.task.plan[0][0]
    machine.tick(0.0)
    machine.joints(0.1, commands.to_joint('rtx', pose), np.zeros(2))
    assert machine.goal_feedback(0.1).phase == 'imitate'
    machine.ready(0.15, 0.15, pose, 0.12)
    assert machine.goal_feedback(0.15).phase == 'look'
    call = of(Call, machine.eye(0.2, Eye.MASTER, 0.18, 'eye 0'))[0]
    feedback = machine.goal_feedback(0.2)
    assert (feedback.phase, feedback.pose, feedback.examples_added) == ('move', 2, 0)
    machine.reply(0.3, call.call_id, Reply(True, n_train=1))
    assert machine.goal_feedback(1.0).examples_added == 1
    calls = [watch_pose(machine, t)[1] for t in (1.0, 2.0)]
    assert machine.goal_feedback(3.0).phase == 'store'       # the last ones unacknowledged
    machine.reply(3.0, calls[0].call_id, Reply(True, n_train=2, n_test=0))
    machine.reply(3.0, calls[1].call_id, Reply(True, n_train=2, n_test=1))
    train = of(Call, machine.tick(3.1))[0]
    assert train.request == Train(model_kind='maxmin_alpha')
    feedback = machine.goal_feedback(3.2)
    assert (feedback.phase, feedback.examples_added, feedback.n_train, feedback.n_test) == \
        ('train', 3, 2, 1)
    assert machine.take_goal_result() is None                 # still running
    machine.reply(4.0, train.call_id, Reply(True, 'maxmin_alpha trained', epochs=1,
                                            joints=('shoulder', 'elbow'),
                                            rmse_si=(math.radians(2.0), math.radians(3.0))))
    machine.tick(4.5)
    result = machine.take_goal_result()
    assert result.outcome == SUCCEEDED and result.success
    assert (result.behaviour, result.poses_done, result.poses, result.examples_added) == \
        ('watch', 3, 3, 3)
    assert (result.n_train, result.n_test, result.model_kind, result.epochs) == \
        (2, 1, 'maxmin_alpha', 1)
    assert result.joints == ('shoulder', 'elbow')
    np.testing.assert_allclose(result.rmse_si, [math.radians(2.0), math.radians(3.0)])
    assert result.elapsed == pytest.approx(4.5)
    assert machine.behaviour is Behaviour.IDLE and not machine.goal_running
    assert machine.take_goal_result() is None                 # taken once


def test_a_cancelled_watch_goes_idle_keeps_its_examples_and_resumes_at_its_pose():
    machine = make(n_test=0, auto_train=False)
    assert machine.begin_goal(0.0, 'watch', poses=4).success
    plan = [pose.copy() for pose, _ in machine.task.plan]
    _, first = watch_pose(machine, 0.0)
    machine.reply(0.5, first.call_id, Reply(True, n_train=1))
    _, second = watch_pose(machine, 1.0)                       # looked at, not acknowledged
    assert machine.goal_feedback(1.5).pose == 3
    actions = machine.cancel_goal(2.0)
    assert machine.behaviour is Behaviour.IDLE and not of(Command, actions)  # holds still
    result = machine.take_goal_result()
    assert result.outcome == CANCELED and not result.success
    assert (result.poses_done, result.poses, result.examples_added) == (2, 4, 1)
    assert 'watch at pose 3 of 4' in result.message and 'cancelled' in result.message
    # the example in flight when it was cancelled is counted when the neuron acknowledges it
    machine.reply(2.5, second.call_id, Reply(True, n_train=2))
    assert machine.snapshot().n_train == 2
    # set_behaviour's watch resumes at the pose it was at, the stored examples kept
    answer = machine.request(3.0, 'watch')
    assert answer.success and machine.task.i == 2
    sent = [a.values for a in of(Command, machine.tick(3.0))]
    assert len(sent) == 1 and np.array_equal(sent[0], plan[2])


def test_one_goal_at_a_time_and_a_set_behaviour_meanwhile_aborts_it():
    machine = make(n_test=0, auto_train=False)
    assert machine.begin_goal(0.0, 'watch', poses=5).success
    refused = machine.begin_goal(0.5, 'follow')
    assert not refused.success and 'a watch goal runs: cancel it first' in refused.message
    assert machine.behaviour is Behaviour.WATCH
    watch_pose(machine, 1.0)
    assert machine.request(2.0, 'follow', 'closed_loop').success    # the service's switch
    result = machine.take_goal_result()
    assert result.outcome == ABORTED
    assert result.message == ('watch at pose 2 of 5 (resumes there with watch of the same '
                              'plan) interrupted by follow')
    assert machine.behaviour is Behaviour.FOLLOW
    assert machine.begin_goal(3.0, 'watch').success and machine.task.i == 1   # resumed


def test_a_follow_goal_ends_at_its_duration_with_the_commands_recorded():
    machine = make()
    assert machine.begin_goal(10.0, 'follow', 'open_loop', duration=2.0).success
    for k in range(5):
        machine.master_command(10.0 + 0.3 * k, 10.0 + 0.3 * k, np.array([0.4, 0.5 + 0.01 * k]))
    feedback = machine.goal_feedback(11.0)
    assert (feedback.phase, feedback.n_repeat) == ('follow', 5)
    assert feedback.progress == pytest.approx(0.5)
    machine.tick(11.9)
    assert machine.behaviour is Behaviour.FOLLOW and machine.take_goal_result() is None
    machine.tick(12.0)
    result = machine.take_goal_result()
    assert result.outcome == SUCCEEDED and result.n_repeat == 5
    assert result.message == 'followed the master for 2 s: 5 commands to repeat'
    assert machine.behaviour is Behaviour.IDLE and len(machine.repeat) == 5
    # a follow without a duration runs until cancelled; what it followed is kept
    assert machine.begin_goal(20.0, 'follow').success
    machine.master_command(20.1, 20.1, np.array([0.3, 0.6]))
    machine.tick(100.0)
    assert machine.behaviour is Behaviour.FOLLOW
    machine.cancel_goal(100.0)
    result = machine.take_goal_result()
    assert result.outcome == CANCELED and result.n_repeat == 1 and len(machine.repeat) == 1


@pytest.mark.parametrize(('behaviour', 'kwargs', 'message'), [
    ('idle', {}, "behaviour 'idle' is not run as a goal; accepted: learn, watch, follow, "
                 'repeat, test'),
    ('sleep', {}, "behaviour 'sleep' is not run as a goal"),
    ('watch', {'poses': 2}, 'a watch goal needs 3 to 10000 poses'),
    ('learn', {'poses': 10001}, 'a learn goal needs 3 to 10000 poses'),
    ('follow', {'duration': -1.0}, 'the duration must be zero or positive'),
    ('repeat', {}, 'nothing to repeat: follow something first'),
    ('learn', {'poses': 5, 'mode': 'sideways'}, "unknown learn mode 'sideways'"),
])
def test_goals_that_cannot_be_met_are_refused_and_change_nothing(behaviour, kwargs, message):
    machine = make()
    answer = machine.begin_goal(0.0, behaviour, **kwargs)
    assert not answer.success and message in answer.message
    assert machine.behaviour is Behaviour.IDLE and not machine.goal_running
    assert machine.settings.n_poses == 97 and not of(SettingChosen, answer.actions)


def test_a_failed_training_aborts_the_learn_goal():
    machine = make(n_test=0, model_kind='classic', train_epochs=10)
    assert machine.begin_goal(0.0, 'learn', poses=3).success
    for k in range(3):
        pose = machine.task.plan[k][0]
        machine.tick(float(k))
        machine.joints(k + 0.1, commands.to_joint('rtx', pose), np.zeros(2))
        call = of(Call, machine.eye(k + 0.2, Eye.OWN, k + 0.15, 'own'))[0]
        machine.reply(k + 0.3, call.call_id, Reply(True, n_train=k + 1))
    train = [c for c in of(Call, machine.tick(3.0)) if c.request.SERVICE is Service.TRAIN]
    machine.reply(3.5, train[0].call_id, Reply(False, 'too few examples'))
    machine.tick(3.6)
    result = machine.take_goal_result()
    assert result.outcome == ABORTED and result.message == 'training failed: too few examples'
    assert (result.examples_added, result.model_kind, result.rmse_si) == (3, '', ())


def test_an_offline_test_goal_returns_the_held_out_rmse():
    machine = make()
    assert machine.begin_goal(0.0, 'test').success
    call = of(Call, machine.tick(0.1))[0]
    assert machine.goal_feedback(0.2).phase == 'evaluate'
    machine.active_model('rbf')
    machine.reply(0.5, call.call_id, Reply(True, 'rbf on 9 test examples',
                                           joints=('shoulder', 'elbow'), rmse_si=(0.1, 0.2)))
    machine.tick(0.6)
    result = machine.take_goal_result()
    assert result.outcome == SUCCEEDED and result.model_kind == 'rbf'
    assert result.rmse_si == (0.1, 0.2)


def test_a_watch_resumed_where_it_was_cancelled_takes_the_masters_ready_given_meanwhile():
    machine = make(n_test=0, auto_train=False)
    assert machine.begin_goal(0.0, 'watch', poses=3).success
    _, call = watch_pose(machine, 0.0)
    machine.reply(0.5, call.call_id, Reply(True, n_train=1))
    pose = machine.task.plan[1][0]
    machine.tick(1.0)                                   # the move to pose 2 is commanded
    machine.cancel_goal(1.1)
    assert machine.take_goal_result().outcome == CANCELED
    # idle: the arm goes on to the pose it was sent to, and the master copies it
    machine.joints(1.5, commands.to_joint('rtx', pose), np.zeros(2))
    machine.ready(2.0, 2.0, pose, 1.8)
    assert machine.begin_goal(5.0, 'watch').success and machine.task.i == 1
    sent = [a.values for a in of(Command, machine.tick(5.0))]   # held there, not moved
    assert all(np.array_equal(v, pose) for v in sent) and machine.task.moved_at is None
    machine.joints(5.1, commands.to_joint('rtx', pose), np.zeros(2))
    assert machine.goal_feedback(5.1).phase == 'imitate'
    # no new ready comes (the arm did not move); the one of 2.0 names the pose
    machine.tick(5.15)
    assert machine.goal_feedback(5.15).phase == 'look'
    assert len(of(Call, machine.eye(5.3, Eye.MASTER, 5.2, 'master at rest'))) == 1
    # a ready naming another posture would not do
    other = make(n_test=0, auto_train=False)
    assert other.begin_goal(0.0, 'watch', poses=3).success
    watch_pose(other, 0.0)
    pose = other.task.plan[1][0]
    other.tick(1.0)
    other.cancel_goal(1.1)
    other.take_goal_result()
    other.joints(1.5, commands.to_joint('rtx', pose), np.zeros(2))
    other.ready(2.0, 2.0, pose + 0.05, 1.8)
    assert other.begin_goal(5.0, 'watch').success
    other.tick(5.0)
    other.joints(5.1, commands.to_joint('rtx', pose), np.zeros(2))
    other.tick(5.15)
    assert other.goal_feedback(5.15).phase == 'imitate'


def test_a_cancel_during_the_training_after_the_poses_goes_idle_and_says_so():
    machine = make(n_test=0, model_kind='maxmin_alpha')
    assert machine.begin_goal(0.0, 'learn', poses=3).success
    for k in range(3):
        pose = machine.task.plan[k][0]
        machine.tick(float(k))
        machine.joints(k + 0.1, commands.to_joint('rtx', pose), np.zeros(2))
        call = of(Call, machine.eye(k + 0.2, Eye.OWN, k + 0.15, 'own'))[0]
        machine.reply(k + 0.3, call.call_id, Reply(True, n_train=k + 1))
    train = [c for c in of(Call, machine.tick(3.0)) if c.request.SERVICE is Service.TRAIN]
    assert machine.goal_feedback(3.1).phase == 'train'
    machine.cancel_goal(3.2)
    result = machine.take_goal_result()
    assert result.outcome == CANCELED and (result.poses_done, result.examples_added) == (3, 3)
    assert result.message.startswith('learn during the training of maxmin_alpha after its 3 '
                                     'poses (the neuron finishes that training) cancelled')
    # the training's answer, once it comes, changes nothing: TINMAN stays idle
    machine.reply(4.0, train[0].call_id, Reply(True, epochs=1))
    machine.tick(4.1)
    assert machine.behaviour is Behaviour.IDLE and machine.memory.epoch == 0


def _live_pose(machine, t, pose, misread):
    """The master takes ``pose`` and rests; the apprentice reads it ``misread`` off."""
    machine.tick(t)
    q = commands.to_joint('human', pose)
    machine.master_joints(q, np.zeros(2))
    machine.tick(t + 0.05)
    machine.tick(t + 0.16)
    assert machine.goal_feedback(t + 0.16).phase == 'read'
    machine.master_command(t + 0.17, t + 0.06, commands.to_normalized('human', q) + misread)
    machine.tick(t + 0.2)


def test_a_live_test_goal_reports_its_poses_and_a_cancel_gives_the_master_back():
    from eye_arm_nodes.cores.tinman import MasterMode
    machine = make(n_poses=12, n_test=3, settle_time=0.1, phase_timeout=5.0)
    machine.active_model('classic')
    assert machine.begin_goal(0.0, 'test', 'live').success
    assert machine.goal_feedback(0.0).phase == 'master_mode'
    call = of(Call, machine.tick(0.0))[0]
    machine.reply(0.1, call.call_id, Reply(True, previous='imitate'))
    machine.tick(0.2)
    feedback = machine.goal_feedback(0.2)
    assert (feedback.phase, feedback.pose, feedback.poses) == ('pose', 1, 3)
    misread = np.array([0.01, -0.02])
    plan = machine.task.plan.copy()
    for k in range(3):
        _live_pose(machine, 1.0 + k, plan[k], misread)
    machine.tick(4.0)
    restore = of(Call, machine.tick(4.1))[0]
    assert restore.request == MasterMode('imitate')
    machine.reply(4.2, restore.call_id, Reply(True))
    machine.tick(4.3)
    result = machine.take_goal_result()
    assert result.outcome == SUCCEEDED and (result.poses_done, result.poses) == (3, 3)
    assert result.model_kind == 'classic' and result.joints == ('shoulder', 'elbow')
    np.testing.assert_allclose(result.rmse_si, np.abs(misread) * np.pi, rtol=1e-9)
    # cancelled after one pose: the master gets its mode back at once, TINMAN is idle
    assert machine.begin_goal(10.0, 'test', 'live').success
    call = of(Call, machine.tick(10.0))[0]
    machine.reply(10.1, call.call_id, Reply(True, previous='teleop'))
    machine.tick(10.2)
    _live_pose(machine, 11.0, plan[0], misread)
    actions = machine.cancel_goal(12.0)
    assert [c.request for c in of(Call, actions)] == [MasterMode('teleop')]
    result = machine.take_goal_result()
    assert result.outcome == CANCELED and (result.poses_done, result.poses) == (1, 3)
    assert machine.behaviour is Behaviour.IDLE
