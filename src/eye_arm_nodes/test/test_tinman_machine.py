"""TINMAN's state machine without ROS: every behaviour and phase, with a fake clock.

Time is a number the test passes; services are a set the test fills; the replies are
:class:`Reply` values. Expected values are worked by hand from the rules the thesis and the
node's documentation give (settle time, look from the ready's ``still_since``, the held-out
poses spread by ``linspace``, the closed-loop law ``c + gain (m - o)``).
"""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from eye_arm_nodes.cores.memory import MANIFEST_FILE, MemoryStore
from eye_arm_nodes.cores.scenarios import get_scenario
from eye_arm_nodes.cores.tinman import (
    CHANGEABLE,
    REPEAT_FILE,
    TINMAN_FILE,
    Add,
    Behaviour,
    Call,
    Command,
    Evaluate,
    Eye,
    FollowModeChosen,
    Home,
    LivePhase,
    Load,
    Log,
    MasterCommand,
    MasterMode,
    PublishState,
    RepeatBuffer,
    Reply,
    Save,
    Service,
    SleepPhase,
    TeachPhase,
    TinmanMachine,
    TinmanMemory,
    TinmanSettings,
    Train,
    parameters,
    settings_from,
)
from rtx_sim import commands, poses


def make(store=None, scenario='2d', **settings):
    """A machine with every service up; the returned set says which are up."""
    up = set(Service)
    machine = TinmanMachine(get_scenario(scenario), TinmanSettings(**settings),
                            lambda service: service in up,
                            MemoryStore(store) if store is not None else None)
    return machine, up


def of(kind, actions):
    return [a for a in actions if isinstance(a, kind)]


def texts(actions, warn=None):
    return [a.text for a in of(Log, actions) if warn is None or a.warn == warn]


def test_importing_the_machine_does_not_import_rclpy():
    code = ('import sys, eye_arm_nodes.cores.tinman, eye_arm_nodes.cores.demonstration;'
            'sys.exit(1 if any(m.split(".")[0] == "rclpy" for m in sys.modules) else 0)')
    assert subprocess.run([sys.executable, '-c', code], check=False).returncode == 0


# ------------------------------------------------------------------------------ requests
@pytest.mark.parametrize(('behaviour', 'mode', 'message'), [
    ('dance', '', "unknown behaviour 'dance'; accepted: idle, learn, watch, follow, repeat, "
                  'test, sleep, wake'),
    ('follow', 'sideways', "unknown follow mode 'sideways'; accepted: open_loop, closed_loop"),
    ('test', 'sideways', "unknown test mode 'sideways'; accepted: offline, live"),
    ('sleep', '', 'sleep needs the memory_dir parameter'),
    ('wake', '', 'wake needs the memory_dir parameter'),
    ('repeat', '', 'nothing to repeat: follow something first'),
    ('test', 'live', 'a live test needs a trained model'),
])
def test_requests_that_cannot_be_met_are_refused_and_change_nothing(behaviour, mode, message):
    machine, _ = make()
    answer = machine.request(0.0, behaviour, mode)
    assert not answer.success and answer.message.startswith(message)
    assert answer.previous == 'idle' and machine.behaviour is Behaviour.IDLE
    assert machine.task is None and not of(Call, answer.actions)


def test_a_live_test_needs_the_masters_set_mode_service():
    machine, up = make()
    machine.active_model('classic')
    up.discard(Service.MASTER_MODE)
    answer = machine.request(0.0, 'test', 'live')
    assert not answer.success and '(/master/set_mode) is not available' in answer.message


def test_a_follow_mode_in_a_request_is_chosen_and_said_to_the_parameter():
    machine, _ = make()
    answer = machine.request(1.0, 'learn', 'closed_loop')
    assert answer.success and answer.previous == 'idle'
    assert FollowModeChosen('closed_loop') in answer.actions
    assert PublishState() in answer.actions        # at once, before any command
    assert machine.settings.follow_mode == machine.memory.follow_mode == 'closed_loop'
    with pytest.raises(ValueError, match='unknown follow mode'):
        machine.set_follow_mode('sideways')


def test_the_active_model_of_the_neuron_is_followed_and_published():
    machine, _ = make()
    machine.snapshot()
    actions = machine.active_model('maxmin_alpha')
    assert texts(actions) == ['the neuron\'s active model is now maxmin_alpha']
    assert machine.active_model('maxmin_alpha') == []     # no change: nothing said
    assert PublishState() in machine.tick(0.0)
    assert machine.snapshot().model_kind == 'maxmin_alpha'
    assert machine.tick(0.1) == []                        # published: not again


# ------------------------------------------------------------------------------ learn, watch
def _sent(actions):
    return [a.values for a in of(Command, actions)]


def test_learn_poses_settles_looks_stores_while_moving_on_and_trains():
    machine, _ = make(n_poses=4, n_test=1, settle_time=0.2, model_kind='classic',
                      train_epochs=500)
    assert machine.request(0.0, 'learn').success
    teaching = poses.teaching_poses('2d', 4, seed=0)
    # one test pose of four: linspace(4/2, 4 - 4/2, 1) = [2]
    assert [which for _, which in machine.task.plan] == ['train', 'train', 'test', 'train']
    t, adds = 0.0, []
    for i, pose in enumerate(teaching):
        sent = _sent(machine.tick(t))
        assert len(sent) == 1 and np.array_equal(sent[0], pose)
        assert machine.progress == i / 4
        q = commands.to_joint('rtx', pose)
        machine.joints(t + 0.05, q + 0.05, np.zeros(2))        # not there yet
        machine.joints(t + 0.10, q, np.array([0.0, 0.5]))      # there, but moving
        machine.joints(t + 0.15, q, np.zeros(2))               # at rest from t + 0.15
        machine.joints(t + 0.30, q, np.zeros(2))               # 0.15 s: not yet settled
        assert machine.task.phase is TeachPhase.MOVE
        machine.joints(t + 0.36, q, np.zeros(2))               # over 0.2 s at rest
        assert machine.task.phase is TeachPhase.LOOK and machine.task.look_from == t + 0.15
        assert not of(Call, machine.eye(t + 0.36, Eye.OWN, t + 0.14, 'moving'))
        assert not of(Call, machine.eye(t + 0.36, Eye.MASTER, t + 0.2, 'master'))
        calls = of(Call, machine.eye(t + 0.37, Eye.OWN, t + 0.16, f'own {i}'))
        assert len(calls) == 1
        add = calls[0].request
        assert isinstance(add, Add) and add.eye == f'own {i}' and add.which is Eye.OWN
        assert np.array_equal(add.pose, pose) and add.set == ('train', 'train', 'test', 'train')[i]
        adds.append(calls[0].call_id)
        assert machine.task.i == i + 1 and machine.task.added == 0   # moved on unanswered
        t += 1.0
    # every pose looked at: the end waits for the acknowledgements
    assert not of(Call, machine.tick(t)) and machine.behaviour is Behaviour.LEARN
    actions = []
    for k, call_id in enumerate(adds):   # each answer advances it at once
        actions += machine.reply(t, call_id, Reply(True, n_train=k + 1 - (k >= 2),
                                                   n_test=int(k >= 2)))
    assert 'learn done: 4 examples stored' in texts(actions) and machine.counts == (3, 1)
    actions = machine.tick(t + 0.1)
    train = of(Call, actions)[0]
    assert train.request == Train(model_kind='classic', epochs=500.0)
    assert machine.status == 'training classic'
    machine.reply(t, train.call_id, Reply(True, 'classic trained', epochs=500,
                                          joints=('shoulder', 'elbow'),
                                          rmse_si=(math.radians(1.0), math.radians(2.5))))
    machine.tick(t + 0.2)
    assert machine.status == 'classic trained; train RMSE shoulder 1.00 deg, elbow 2.50 deg'
    assert (machine.memory.epoch, machine.memory.model_kind) == (500, 'classic')
    assert machine.behaviour is Behaviour.IDLE and machine.task is None


def test_a_refused_example_is_said_and_not_counted():
    machine, _ = make(n_poses=3, n_test=0, settle_time=0.0, auto_train=False)
    machine.request(0.0, 'learn')
    pose = machine.task.plan[0][0]
    machine.tick(0.0)
    machine.joints(0.1, commands.to_joint('rtx', pose), np.zeros(0))   # no speeds: position
    call = of(Call, machine.eye(0.2, Eye.OWN, 0.15, 'eye'))[0]
    actions = machine.reply(0.3, call.call_id, Reply(False, 'eye of the wrong size'))
    assert 'pose 1: example refused: eye of the wrong size' in texts(actions, warn=True)
    assert machine.task.added == 0


def test_watch_takes_the_masters_ready_for_this_pose_and_an_eye_of_it_at_rest():
    machine, _ = make(n_poses=3, n_test=0, settle_time=0.0, auto_train=False,
                      imitation_match_tolerance=0.01)
    machine.request(0.0, 'watch')
    pose = machine.task.plan[0][0]
    machine.tick(1.0)                                       # the move begins at 1.0
    machine.ready(1.5, 0.9, pose, 0.8)                      # a ready from before the move
    machine.joints(2.0, commands.to_joint('rtx', pose), np.zeros(2))
    assert machine.task.phase is TeachPhase.IMITATE
    machine.ready(2.1, 2.05, pose, 0.9)                     # at rest since before the move
    assert machine.task.phase is TeachPhase.LOOK
    assert machine.task.look_from == 1.0                    # max(still_since, moved_at)
    assert not of(Call, machine.eye(2.2, Eye.MASTER, 0.95, 'before the move'))
    assert not of(Call, machine.eye(2.2, Eye.OWN, 1.5, 'the own arm'))
    call = of(Call, machine.eye(2.3, Eye.MASTER, 1.2, 'master at rest'))[0]
    assert call.request.which is Eye.MASTER and call.request.eye == 'master at rest'
    # the second pose: a copy of another posture is refused (said once); a ready without
    # still_since needs an eye stamped after the ready
    pose = machine.task.plan[1][0]
    machine.tick(3.0)
    machine.joints(3.1, commands.to_joint('rtx', pose), np.zeros(2))
    wrong = pose + np.array([0.02, 0.0])
    said = texts(machine.ready(3.2, 3.2, wrong, 3.15), warn=True)
    assert len(said) == 1 and said[0].startswith('pose 2: the master copied')
    assert texts(machine.tick(3.3)) == [] and machine.task.phase is TeachPhase.IMITATE
    machine.ready(3.4, 3.4, pose, 0.0)
    assert machine.task.phase is TeachPhase.LOOK and machine.task.look_from > 3.4
    assert not of(Call, machine.eye(3.5, Eye.MASTER, 3.4, 'at the ready'))
    assert of(Call, machine.eye(3.5, Eye.MASTER, 3.41, 'after the ready'))


def _learn_one_pose(machine, t):
    """Drive learn through its present pose: move, settle, look; return the Add call."""
    pose = machine.task.plan[machine.task.i][0]
    machine.tick(t)
    machine.joints(t + 0.1, commands.to_joint('rtx', pose), np.zeros(2))
    calls = of(Call, machine.eye(t + 0.2, Eye.OWN, t + 0.15, f'eye at {t}'))
    assert len(calls) == 1
    return pose, calls[0]


def test_a_learn_interrupted_by_follow_resumes_at_the_pose_it_was_at():
    machine, _ = make(n_poses=4, n_test=0, settle_time=0.0, auto_train=False)
    machine.request(0.0, 'learn')
    plan = [pose.copy() for pose, _ in machine.task.plan]
    first, call = _learn_one_pose(machine, 0.0)
    machine.reply(0.3, call.call_id, Reply(True, n_train=1))
    assert machine.task.i == 1
    answer = machine.request(1.0, 'follow')                 # switch to follow mid-learn
    assert answer.success and any(text.startswith('learn interrupted by follow at pose 2 of 4')
                                  for text in texts(answer.actions))
    machine.master_command(1.1, 1.1, np.array([0.4, 0.6]))
    answer = machine.request(2.0, 'learn')                  # back: it goes on from pose 2
    assert 'learn resumed at pose 2 of 4 (1 examples stored before)' in texts(answer.actions)
    assert machine.task.added == 1 and machine.progress == 0.25
    sent = _sent(machine.tick(2.0))
    assert len(sent) == 1 and np.array_equal(sent[0], plan[1])
    actions = []
    for k in (1, 2, 3):                                      # the rest of the plan, in order
        pose, call = _learn_one_pose(machine, 2.0 + k)
        assert np.array_equal(pose, plan[k])
        actions += machine.reply(2.5 + k, call.call_id, Reply(True, n_train=1 + k))
    actions += machine.tick(6.0)
    assert 'learn done: 4 examples stored' in texts(actions)
    assert machine.behaviour is Behaviour.IDLE


def test_learn_anew_or_with_another_plan_starts_from_the_first_pose():
    machine, _ = make(n_poses=4, n_test=0, settle_time=0.0, auto_train=False)
    machine.request(0.0, 'learn')
    _, call = _learn_one_pose(machine, 0.0)
    machine.request(1.0, 'idle')
    assert machine.request(2.0, 'learn', 'anew').success
    assert machine.task.i == 0 and machine.task.added == 0
    machine.request(3.0, 'idle')                             # interrupted at pose 1 now
    machine.settings.pose_seed = 5                           # another plan: not resumed
    answer = machine.request(4.0, 'learn', 'resume')
    assert not answer.success and 'no interrupted learn of the same plan' in answer.message
    assert machine.request(4.0, 'learn').success and machine.task.i == 0
    refused = machine.request(5.0, 'watch', 'sideways')
    assert not refused.success and 'accepted: resume, anew, open_loop, closed_loop' in \
        refused.message


def test_a_ready_must_name_two_or_three_finite_values():
    machine, _ = make()
    for copied in ([], [0.5], [np.nan, 0.5], [0.1, 0.2, 0.3, 0.4]):
        with pytest.raises(ValueError, match='copied must hold 2 or 3 finite'):
            machine.ready(0.0, 0.0, np.array(copied), 0.0)


def test_a_pose_without_progress_is_skipped_and_unacknowledged_examples_are_given_up():
    machine, _ = make(n_poses=2, n_test=0, settle_time=0.0, phase_timeout=2.0,
                      pose_retries=0, auto_train=False)
    machine.request(0.0, 'learn')
    machine.tick(0.0)
    actions = machine.tick(2.5)                    # the arm never came
    assert 'pose 1: no progress in move for 2 s, skipped, taught again as pose 3' in \
        texts(actions, warn=True)
    pose = machine.task.plan[1][0]
    machine.tick(2.6)
    machine.joints(2.7, commands.to_joint('rtx', pose), np.zeros(2))
    assert of(Call, machine.eye(2.8, Eye.OWN, 2.75, 'eye'))
    machine.tick(4.0)                               # pose 1 again: it does not come either
    assert 'pose 3: no progress in move for 2 s, skipped for good' in \
        texts(machine.tick(4.9), warn=True)
    machine.tick(5.0)
    assert machine.behaviour is Behaviour.LEARN                # waits for the answer
    actions = machine.tick(7.0)
    assert '1 example(s) not acknowledged in 2 s' in texts(actions, warn=True)
    assert 'learn done: 0 examples stored' in texts(actions)
    assert machine.behaviour is Behaviour.IDLE and machine.progress == 1.0


def test_a_slow_pose_is_waited_for_again_with_its_command_resent_before_it_is_skipped():
    machine, _ = make(n_poses=2, n_test=0, settle_time=0.0, phase_timeout=2.0,
                      pose_retries=2, auto_train=False)
    machine.request(0.0, 'watch')
    first = machine.task.plan[0][0]
    sent = of(Command, machine.tick(0.0))
    assert len(sent) == 1 and np.array_equal(sent[0].values, first)
    actions = machine.tick(2.5)                    # no progress in move: wait again
    assert texts(actions, warn=True) == ['pose 1: no progress in move for 2 s, waiting '
                                         'again (1 of 2)']
    assert [np.array_equal(c.values, first) for c in of(Command, actions)] == [True]
    machine.joints(3.0, commands.to_joint('rtx', first), np.zeros(2))
    machine.tick(3.1)
    assert machine.task.phase is TeachPhase.IMITATE and machine.task.i == 0
    # the master's ready comes late, after a second timeout, and still counts for the pose
    assert 'waiting again (2 of 2)' in texts(machine.tick(5.2), warn=True)[0]
    machine.ready(6.0, 5.9, first, 5.8)
    assert machine.task.phase is TeachPhase.LOOK
    assert of(Call, machine.eye(6.1, Eye.MASTER, 5.95, 'master at rest'))
    assert machine.task.i == 1 and machine.task.waits == 0
    # the second pose never comes: skipped after 1 + 2 timeouts, not before, and taught
    # again after the last pose of the plan
    second = machine.task.plan[1][0]
    assert not any('skipped' in s for s in texts(machine.tick(8.2), warn=True))
    assert not any('skipped' in s for s in texts(machine.tick(10.3), warn=True))
    assert texts(machine.tick(12.4), warn=True) == [
        'pose 2: no progress in move for 2 s, 3 times; skipped, taught again as pose 3']
    assert machine.task.i == 2 and np.array_equal(machine.task.plan[2][0], second)
    machine.tick(12.5)
    assert np.array_equal(machine.current_cmd, second)
    # a pose taught again that does not come either is skipped for good
    for t in (14.6, 16.7):
        machine.tick(t)
    assert texts(machine.tick(18.8), warn=True) == [
        'pose 3: no progress in move for 2 s, 3 times; skipped for good']
    assert machine.behaviour is Behaviour.WATCH and machine.task.i == 3
    assert len(machine.task.plan) == 3


def test_a_missing_service_stops_the_behaviour_without_a_crash():
    machine, up = make(n_poses=2, n_test=0, settle_time=0.0)
    up.discard(Service.ADD)
    machine.request(0.0, 'learn')
    pose = machine.task.plan[0][0]
    machine.tick(0.0)
    machine.joints(0.1, commands.to_joint('rtx', pose), np.zeros(2))
    actions = machine.eye(0.2, Eye.OWN, 0.15, 'eye')
    assert texts(actions, warn=True) == [
        'learn stopped: service /eye_arm/add_example is not available']
    assert machine.behaviour is Behaviour.IDLE and not of(Call, actions)


def test_held_commands_are_repeated_at_the_command_rate():
    machine, _ = make(n_poses=2, n_test=0, command_period=0.1)
    machine.request(0.0, 'learn')
    assert len(_sent(machine.tick(0.0))) == 1
    assert _sent(machine.tick(0.05)) == []
    again = _sent(machine.tick(0.11))
    assert len(again) == 1 and np.array_equal(again[0], machine.task.plan[0][0])


# ------------------------------------------------------------------------------ follow, repeat
def test_follow_open_loop_clips_the_reading_into_the_envelope_and_records_it():
    machine, _ = make(repeat_max=3)
    machine.request(0.0, 'follow')
    env = commands.command_range('2d')
    sent = []
    for k, reading in enumerate(([0.3, 0.5], [0.0, 2.0], [0.4, 0.6], [0.5, 0.7])):
        sent += _sent(machine.master_command(0.1 * k, 0.1 * k, np.array(reading)))
    assert np.allclose(sent[1], [env[0, 0], env[1, 1]])       # (0.05, 1.0): clipped
    assert len(machine.repeat) == 3                           # the newest repeat_max
    assert np.allclose(machine.repeat.arrays()[1][0], sent[1])
    assert machine.status == 'following (open_loop), 3 commands'
    actions = machine.request(1.0, 'idle').actions
    assert 'follow ended: 3 commands to repeat' in texts(actions)


def test_follow_closed_loop_moves_by_the_difference_of_the_two_readings():
    machine, _ = make(follow_mode='closed_loop', follow_gain=0.5)
    machine.request(0.0, 'follow')
    first = _sent(machine.master_command(0.0, 0.0, np.array([0.4, 0.6])))[0]
    assert np.allclose(first, [0.4, 0.6])                     # no own reading yet: open
    machine.own_command(np.array([0.3, 0.7]))
    step = _sent(machine.master_command(0.05, 0.05, np.array([0.5, 0.5])))[0]
    assert np.allclose(step, [0.4 + 0.5 * 0.2, 0.6 + 0.5 * -0.2])
    machine.own_command(None)
    warned = [texts(machine.master_command(t, t, np.array([0.5, 0.5])), warn=True)
              for t in (0.5, 1.5, 2.0, 11.4, 11.6)]
    assert [len(w) for w in warned] == [0, 1, 0, 0, 1]        # after 1 s; once per 10 s
    assert machine.status.startswith('following (open_loop: no own_command)')


def test_closed_loop_steps_from_the_posture_the_own_image_showed():
    machine, _ = make(follow_mode='closed_loop', follow_gain=0.5)
    machine.request(0.0, 'follow')
    _sent(machine.master_command(0.0, 0.0, np.array([0.4, 0.6])))
    shown = np.array([0.35, 0.65])                 # where the arm was at the own image (t=0.2)
    machine.joints(0.2, commands.to_joint('rtx', shown), np.zeros(2), stamp=0.2)
    machine.joints(0.3, commands.to_joint('rtx', [0.38, 0.62]), np.zeros(2), stamp=0.3)
    machine.own_command(np.array([0.3, 0.7]), stamp=0.21)
    step = _sent(machine.master_command(0.3, 0.3, np.array([0.5, 0.5])))[0]
    # c + g (m - o) with c the posture at 0.2 (nearest the image's stamp), not the last command
    np.testing.assert_allclose(step, shown + 0.5 * (np.array([0.5, 0.5]) - [0.3, 0.7]))


@pytest.mark.parametrize('delay', [1, 4, 8])
def test_closed_loop_follow_settles_on_the_master_whatever_the_own_image_s_delay(delay):
    """A simulated loop: the arm goes half way to each command per frame; the own image and its
    reading arrive ``delay`` frames late; the model reads both arms with the same bias. The
    follow converges to the master's posture without growing oscillation (stepping from the
    last command sent oscillated with 4 frames of delay)."""
    machine, _ = make(follow_mode='closed_loop', follow_gain=0.5)
    machine.request(0.0, 'follow')
    bias = np.array([0.04, -0.03])
    def model(x):
        return x + bias
    target = np.array([0.5, 0.6])
    arm = np.array([0.3, 0.8])
    past = []
    errors = []
    for k in range(80):
        t = 0.05 * k
        past.append((t, arm.copy()))
        machine.joints(t, commands.to_joint('rtx', arm), np.zeros(2), stamp=t)
        if len(past) > delay:
            t_img, seen = past[-1 - delay]
            machine.own_command(model(seen), stamp=t_img)
        cmd = _sent(machine.master_command(t, t, model(target)))[0]
        arm = arm + 0.5 * (cmd - arm)
        errors.append(np.abs(arm - target).max())
    assert errors[-1] < 1e-3                        # settles on the master's posture
    assert max(errors[20:]) <= max(errors[:20])     # and no oscillation grows


def test_readings_are_ignored_unless_following():
    machine, _ = make()
    assert not machine.reads_master
    assert machine.master_command(0.0, 0.0, np.array([0.4, 0.6])) == []
    assert len(machine.repeat) == 0


def test_repeat_replays_the_commands_at_their_times_then_goes_idle():
    machine, _ = make(command_period=1.0)
    recorded = RepeatBuffer()
    for t, c in ((10.0, [0.3, 0.5]), (10.5, [0.4, 0.5]), (11.0, [0.5, 0.5])):
        recorded.append(t, np.array(c))
    answer = machine.request(100.0, 'repeat', recorded=('run.mcap', recorded))
    assert answer.success and 'loaded 3 commands of the follow recorded in run.mcap' in \
        texts(answer.actions)
    got = [_sent(machine.tick(100.0 + dt)) for dt in (0.0, 0.2, 0.5, 0.7, 1.0)]
    assert [len(g) for g in got] == [1, 0, 1, 0, 1]
    assert [g[0][0] for g in got if g] == [0.3, 0.4, 0.5]
    assert machine.progress == pytest.approx(1.0)
    machine.tick(101.1)
    assert machine.status == 'repeat done (3 commands)' and machine.behaviour is Behaviour.IDLE


# ------------------------------------------------------------------------------ tests
def test_offline_test_asks_the_neuron_and_says_its_rmse():
    machine, _ = make()
    machine.request(0.0, 'test')
    call = of(Call, machine.tick(0.0))[0]
    assert call.request == Evaluate(set='test')
    machine.tick(100.0)                                      # a test waits as long as it takes
    assert machine.behaviour is Behaviour.TEST
    machine.reply(100.0, call.call_id, Reply(True, 'classic on 9 test examples',
                                             joints=('shoulder', 'elbow'),
                                             rmse_si=(math.radians(3.0), math.radians(0.5))))
    machine.tick(100.1)
    assert machine.status == ('test (offline): classic on 9 test examples; RMSE shoulder '
                              '3.00 deg, elbow 0.50 deg')
    machine.request(200.0, 'test')
    call = of(Call, machine.tick(200.0))[0]
    machine.reply(200.0, call.call_id, None)
    assert 'test failed: no answer' in texts(machine.tick(200.1), warn=True)


def _live_machine(**settings):
    machine, up = make(n_poses=12, n_test=3, settle_time=0.1, phase_timeout=5.0, **settings)
    machine.active_model('classic')
    assert machine.request(0.0, 'test', 'live').success
    return machine, up


def test_live_test_teleoperates_the_master_through_the_held_out_poses_and_scores_it():
    machine, _ = _live_machine()
    held_out = poses.teaching_poses('2d', 12, seed=0)[[2, 6, 10]]   # linspace(2, 10, 3)
    assert np.array_equal(machine.task.plan, held_out)
    call = of(Call, machine.tick(0.0))[0]
    assert call.request == MasterMode('teleop')
    machine.reply(0.1, call.call_id, Reply(True, previous='demonstrate'))
    machine.tick(0.2)
    assert machine.task.phase is LivePhase.POSE and machine.task.master_previous == 'hold'
    hold = np.array([0.005, -0.004])                # rad: the master holds a little off
    misread = np.array([0.02, -0.01])               # normalised: the apprentice misreads
    t = 1.0
    for i, pose in enumerate(held_out):
        sent = of(MasterCommand, machine.tick(t))
        assert len(sent) == 1 and np.array_equal(sent[0].values, pose)
        q = commands.to_joint('human', pose) + hold
        machine.master_joints(q, np.zeros(2))
        machine.tick(t + 0.05)                      # at rest from t + 0.05
        machine.tick(t + 0.10)
        assert machine.task.phase is LivePhase.POSE
        machine.tick(t + 0.16)
        assert machine.task.phase is LivePhase.READ and machine.task.look_from == t + 0.05
        held = commands.to_normalized('human', q)
        machine.master_command(t + 0.17, t - 30.0, held + 0.3)   # an old image: not it
        machine.master_command(t + 0.18, t + 0.06, held + misread)
        machine.master_command(t + 0.19, t + 0.07, held + 0.2)   # not the first
        said = texts(machine.tick(t + 0.2))
        assert said and said[0].startswith(f'live test pose {i + 1}/3: the master holds')
        t += 1.0
    machine.tick(t)
    restore = of(Call, machine.tick(t + 0.1))[0]
    assert restore.request == MasterMode('hold')
    machine.reply(t + 0.2, restore.call_id, Reply(True))
    machine.tick(t + 0.3)
    live = machine.last_live
    assert live['n'] == 3
    assert live['rmse'] == pytest.approx(np.abs(misread) * np.pi)
    assert live['mean'] == pytest.approx(misread * np.pi)
    assert machine.status == ('live test (classic, 3 poses read): RMSE shoulder 3.60 deg, '
                              'elbow 1.80 deg; max shoulder 3.60 deg, elbow 1.80 deg')
    assert machine.behaviour is Behaviour.IDLE and machine.progress == 1.0


def test_live_test_skips_a_pose_the_master_never_rests_in_and_gives_the_master_back():
    machine, _ = _live_machine(live_test_poses=2)
    assert np.array_equal(machine.task.plan, poses.teaching_poses('2d', 2, seed=1))
    call = of(Call, machine.tick(0.0))[0]
    machine.reply(0.1, call.call_id, Reply(True, previous='imitate'))
    machine.tick(0.2)
    machine.master_joints(np.array([3.0, 3.0]), np.zeros(2))      # far from every pose
    actions = machine.tick(5.3)
    assert 'live test pose 1: no rest in it in 5 s, skipped' in texts(actions, warn=True)
    assert machine.task.i == 1 and machine.task.skipped == 1
    # stopped half-way: the master gets its mode back at once
    actions = machine.request(6.0, 'idle').actions
    assert [c.request for c in of(Call, actions)] == [MasterMode('imitate')]


def test_live_test_refused_by_the_master_ends():
    machine, _ = _live_machine()
    call = of(Call, machine.tick(0.0))[0]
    machine.reply(0.1, call.call_id, Reply(False, 'busy'))
    assert 'live test refused by the master: busy' in texts(machine.tick(0.2), warn=True)
    assert machine.behaviour is Behaviour.IDLE


# ------------------------------------------------------------------------------ sleep, wake
def _sleep(machine, now, home=True):
    """Run a sleep to the neuron's save; return the save call."""
    if home:
        call = of(Call, machine.tick(now))[0]
        assert call.request == Home('home')
        machine.reply(now, call.call_id, Reply(True))
        machine.tick(now + 0.1)
    call = of(Call, machine.tick(now + 0.2))[0]
    assert isinstance(call.request, Save)
    return call


def test_sleep_moves_home_has_the_neuron_save_and_commits_a_new_generation(tmp_path):
    machine, _ = make(tmp_path)
    machine.memory.epoch = 42
    machine.repeat.append(1.0, np.array([0.3, 0.5]))
    assert machine.request(0.0, 'sleep').success
    save = _sleep(machine, 0.0)
    staging = save.request.path
    machine.reply(0.3, save.call_id, Reply(True))
    machine.tick(0.4)
    generation = MemoryStore(tmp_path).current()
    assert machine.status == f'asleep: memories saved in {generation.name}, age 1'
    assert machine.behaviour is Behaviour.SLEEP and machine.task.phase is SleepPhase.ASLEEP
    saved = TinmanMemory.load(generation / TINMAN_FILE)
    assert (saved.age, saved.epoch) == (1, 42)
    assert len(RepeatBuffer.load(generation / REPEAT_FILE)) == 1
    assert not (tmp_path / staging).exists()


def test_sleep_that_the_neuron_cannot_save_leaves_the_memories_unchanged(tmp_path):
    machine, _ = make(tmp_path, phase_timeout=1.0)
    machine.memory_request(0.0, 'sleep')                  # the service: no move home
    save = _sleep(machine, 0.0, home=False)
    machine.reply(0.3, save.call_id, Reply(False, 'disk full'))
    assert 'sleep: the neuron could not save: disk full; memories unchanged' in \
        texts(machine.tick(0.4), warn=True)
    assert MemoryStore(tmp_path).current() is None and not list(tmp_path.iterdir())
    machine.request(1.0, 'sleep')
    home = of(Call, machine.tick(1.0))[0]
    assert 'sleep: no answer to move_home in 1 s; memories unchanged' in \
        texts(machine.tick(2.5), warn=True)
    machine.reply(2.6, home.call_id, Reply(True))        # too late: ignored
    assert machine.behaviour is Behaviour.IDLE and machine.task is None


def _generation(root, age, follow_mode='open_loop'):
    store = MemoryStore(root)
    stage = store.begin()
    TinmanMemory(age=age, follow_mode=follow_mode).save(stage / TINMAN_FILE)
    RepeatBuffer().save(stage / REPEAT_FILE)
    return store.commit(stage)


def test_wake_loads_the_newest_generation_the_neuron_accepts(tmp_path):
    older = _generation(tmp_path, 3)
    newest = _generation(tmp_path, 5, follow_mode='closed_loop')
    machine, _ = make(tmp_path)
    assert texts(machine.start(0.0, wake=True)) == ['waking up']
    call = of(Call, machine.tick(0.0))[0]
    assert call.request == Load(path=str(newest))
    machine.reply(0.1, call.call_id, Reply(False, 'model file damaged'))
    assert f'wake refused {newest.name} by the neuron: model file damaged' in \
        texts(machine.tick(0.2), warn=True)
    call = of(Call, machine.tick(0.3))[0]
    assert call.request == Load(path=str(older))
    machine.reply(0.4, call.call_id, Reply(True, n_train=8, n_test=2))
    machine.tick(0.5)
    assert machine.status == (f'awake with memories of {older.name}: age 3, 8+2 examples, 0 '
                              'commands to repeat')
    assert machine.memory.age == 3 and machine.counts == (8, 2)
    assert machine.behaviour is Behaviour.IDLE


def test_wake_without_memories_starts_newborn(tmp_path):
    machine, _ = make(tmp_path)
    assert machine.start(0.0, wake=True) == []             # nothing on disk: no wake
    machine.request(0.0, 'wake')
    assert 'wake: no memories yet; starting newborn (age 0)' in texts(machine.tick(0.1))
    assert machine.behaviour is Behaviour.IDLE and machine.memory.age == 0


def test_an_unanswered_wake_refuses_sleep_until_woken_and_wakes_again(tmp_path):
    learned = _generation(tmp_path, 7)
    machine, up = make(tmp_path, service_wait=2.0, phase_timeout=1.0, retry_wake_after=3.0)
    up.discard(Service.LOAD)
    machine.start(0.0, wake=True)
    machine.tick(0.0)
    assert machine.status == 'waking up: waiting for the neuron'
    actions = machine.tick(2.0)                 # waited service_wait: calls, and fails
    assert 'wake stopped: service /eye_arm/load is not available' in texts(actions, warn=True)
    assert machine.unloaded == learned.name and machine.behaviour is Behaviour.IDLE
    answer = machine.request(2.5, 'sleep')
    assert not answer.success and 'never loaded' in answer.message
    assert learned.name in answer.message
    assert texts(machine.tick(10.0)) == []      # the load service is still not there
    up.add(Service.LOAD)
    actions = machine.tick(10.1)
    assert f'the neuron\'s load service is there: waking again for {learned.name}' in \
        texts(actions)
    call = of(Call, machine.tick(10.2))[0]
    machine.reply(10.3, call.call_id, Reply(True, n_train=3, n_test=1))
    machine.tick(10.4)
    assert machine.memory.age == 7 and machine.unloaded is None
    assert machine.request(11.0, 'sleep').success


def test_a_wake_the_neuron_does_not_answer_asks_again_then_gives_up(tmp_path):
    """Each ask waits twice as long as the one before; past service_wait TINMAN gives up."""
    learned = _generation(tmp_path, 2)
    machine, _ = make(tmp_path, service_wait=5.0, phase_timeout=1.0)
    machine.request(0.0, 'wake')
    first = of(Call, machine.tick(0.0))[0]
    actions = machine.tick(1.5)
    assert 'wake: no answer to the neuron\'s load in 1 s; asking again' in \
        texts(actions, warn=True)
    second = of(Call, actions)[0]
    assert second.request == first.request and second.call_id != first.call_id
    assert of(Call, machine.tick(3.4)) == []              # 1.9 s: waits 2 s this time
    actions = machine.tick(3.6)
    assert 'wake: no answer to the neuron\'s load in 2 s; asking again' in \
        texts(actions, warn=True)
    assert len(of(Call, actions)) == 1
    assert texts(machine.tick(7.5), warn=True) == []      # 3.9 s of the 4 s
    actions = machine.tick(7.7)                           # past service_wait: give up
    assert 'wake: no answer to the neuron\'s load in 4 s; memories unchanged' in \
        texts(actions, warn=True)
    assert of(Call, actions) == []
    assert machine.unloaded == learned.name and machine.memory.age == 0
    machine.request(8.0, 'learn')                         # taught since: sleeping is allowed
    assert machine.request(8.1, 'sleep').success


def test_a_slow_neuron_asked_again_wakes_on_its_first_answer_to_any_ask(tmp_path):
    """A busy neuron answers every ask in turn: the first answer, to the first ask, wakes;
    the later answers change nothing (an ask answered only by its own reply would wait
    for ever while each ask queues behind the last)."""
    _generation(tmp_path, 2)
    machine, _ = make(tmp_path, service_wait=5.0, phase_timeout=1.0)
    machine.request(0.0, 'wake')
    first = of(Call, machine.tick(0.0))[0]
    second = of(Call, machine.tick(1.5))[0]
    machine.reply(1.6, first.call_id, Reply(True, n_train=3, n_test=1))
    actions = machine.tick(1.7)
    assert 'awake with memories of gen-000001: age 2, 3+1 examples, 0 commands to repeat' in \
        texts(actions)
    assert machine.memory.age == 2 and machine.behaviour is Behaviour.IDLE
    assert machine.unloaded is None and machine.counts == (3, 1)
    machine.reply(2.0, second.call_id, Reply(True, n_train=9, n_test=9))   # the second's
    assert texts(machine.tick(2.1)) == [] and machine.counts == (3, 1)


def test_a_generation_whose_own_files_are_refused_is_skipped_before_asking_the_neuron(tmp_path):
    good = _generation(tmp_path, 4)
    bad = _generation(tmp_path, 6)
    for gen in (good, bad):   # a store written before manifests: TINMAN's own checks refuse
        (gen / MANIFEST_FILE).unlink()
    (bad / TINMAN_FILE).write_text('{"age": "old", "format_version": 1}')
    machine, _ = make(tmp_path)
    machine.request(0.0, 'wake')
    actions = machine.tick(0.0)
    assert any(t.startswith(f'wake refused {bad.name}:') and 'age must be an int' in t
               for t in texts(actions, warn=True))
    assert not of(Call, actions)
    call = of(Call, machine.tick(0.1))[0]
    assert call.request == Load(path=str(good))


def test_the_state_says_the_behaviour_and_counts():
    machine, _ = make(scenario='3d', n_poses=5, n_test=1)
    snap = machine.snapshot()
    assert (snap.behaviour, snap.scenario, snap.age, snap.progress) == ('idle', '3d', 0, 0.0)
    machine.request(0.0, 'learn')
    assert PublishState() in machine.tick(0.0)
    assert machine.snapshot().behaviour == 'learn'
    assert len(_sent(machine.tick(0.2))) == 1 and len(machine.task.plan[0][0]) == 3


@pytest.mark.parametrize('module', ['machine', 'settings', 'plans', 'memories', 'events'])
def test_the_docstring_examples_run(module):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(f'eye_arm_nodes.cores.tinman.{module}'))
    assert result.failed == 0 and result.attempted > 0


def test_a_reply_reads_the_fields_a_response_has_and_keeps_defaults_for_the_others():
    from types import SimpleNamespace
    assert Reply.of(None) is None
    # an Evaluate response: joints and errors, no counts; a set_mode response: previous
    evaluate = Reply.of(SimpleNamespace(success=1, message='ok', joints=['shoulder'],
                                        rmse_si=[0.25]))
    assert evaluate == Reply(True, 'ok', joints=('shoulder',), rmse_si=(0.25,))
    assert Reply.of(SimpleNamespace(success=False, previous='teleop')) == \
        Reply(False, previous='teleop')


# ------------------------------------------------------------------------------ settings
def test_the_default_parameters_give_the_default_settings():
    # command_rate 10 Hz is a held command repeated every 0.1 s, the settings' default
    values = {p.name: p.default for p in parameters('2d')}
    assert settings_from(values) == TinmanSettings()
    assert settings_from({**values, 'command_rate': 4.0}).command_period == 0.25
    assert [p.default for p in parameters('3d') if p.name == 'n_poses'] == [175]


def test_settings_need_every_parameter_and_no_other():
    values = {p.name: p.default for p in parameters('2d')}
    del values['n_test']
    with pytest.raises(ValueError, match=r"missing \['n_test'\], unknown \['speed'\]"):
        settings_from({**values, 'speed': 1.0})


def test_every_changeable_parameter_sets_a_setting_of_its_name():
    fields = set(TinmanSettings.__dataclass_fields__)
    writable = {p.name for p in parameters('2d') if not p.read_only}
    # follow_mode changes through set_follow_mode (it is remembered too), not setattr
    assert set(CHANGEABLE) == writable - {'follow_mode'}
    assert set(CHANGEABLE) <= fields
    assert {p.name for p in parameters('2d') if p.choices} == {'model_kind', 'follow_mode',
                                                               'pose_plan'}
