"""Repeat reproduces the follow, and the main job's report scores against the person.

Without ROS: TINMAN's repeat with a fake clock (it first brings the arm to the buffer's first
command, then replays in the buffer's timing), the report's tracking verdicts and replay
alignment, and the person's-posture scoring of :mod:`eye_arm_nodes.report.person`, all
against values worked by hand.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from eye_arm_nodes.cores.scenarios import get_scenario
from eye_arm_nodes.cores.tinman import (
    Behaviour,
    Command,
    Log,
    PublishState,
    RepeatBuffer,
    TinmanMachine,
    TinmanSettings,
)
from eye_arm_nodes.cores.tinman.follow import REPLAYING
from eye_arm_nodes.report import person
from eye_arm_nodes.report.run_report import (
    RunRecord,
    Segment,
    Track,
    load_record,
    person_postures,
    save_record,
    still_verdicts,
    tracking_errors,
)
from rtx_sim import commands

SPANS = np.array([180.0, 180.0])


def make(**settings):
    up = set()
    machine = TinmanMachine(get_scenario('2d'), TinmanSettings(**settings),
                            lambda service: True, None)
    return machine, up


def sent(actions):
    return [a.values.tolist() for a in actions if isinstance(a, Command)]


def texts(actions, warn=None):
    return [a.text for a in actions if isinstance(a, Log) and (warn is None or a.warn == warn)]


def buffer_of(rows):
    buffer = RepeatBuffer()
    for t, c in rows:
        buffer.append(t, np.array(c))
    return buffer


def at_rest(machine, now, cmd):
    """The apprentice's joints at ``cmd``, still."""
    machine.joints(now, commands.to_joint('rtx', np.array(cmd)), np.zeros(2))


# ------------------------------------------------------------------------------ the machine
def test_repeat_first_goes_to_the_first_command_then_replays_from_when_it_rests_there():
    machine, _ = make(command_period=10.0, settle_time=0.2)
    at_rest(machine, 0.0, [0.7, 0.2])            # where the follow ended
    recorded = buffer_of([(10.0, [0.3, 0.5]), (10.5, [0.4, 0.5]), (11.0, [0.5, 0.5])])
    assert machine.request(100.0, 'repeat', recorded=('run.mcap', recorded)).success
    first = machine.tick(100.0)
    assert sent(first) == [[0.3, 0.5]]
    assert 'repeat: moving to the first of 3 commands' in texts(first)
    # travelling, then at the first command but not yet for settle_time: no replay
    machine.joints(100.5, commands.to_joint('rtx', np.array([0.5, 0.4])), np.ones(2))
    assert sent(machine.tick(100.5)) == [] and machine.progress == 0.0
    at_rest(machine, 101.0, [0.3, 0.5])
    assert sent(machine.tick(101.0)) == [] and not machine.status.startswith(REPLAYING)
    started = machine.tick(101.2)                # at rest 0.2 s: the replay begins now
    assert machine.status == f'{REPLAYING} 3 commands (1.0 s)'
    assert any(isinstance(a, PublishState) for a in started)
    assert sent(started) == []                   # the first command is held already
    # each command at its time after the replay's start (101.2), not after the request
    assert sent(machine.tick(101.6)) == []
    assert sent(machine.tick(101.7)) == [[0.4, 0.5]]
    assert sent(machine.tick(102.2)) == [[0.5, 0.5]]
    assert machine.progress == pytest.approx(1.0)
    machine.tick(102.3)
    assert machine.behaviour is Behaviour.IDLE and machine.status == 'repeat done (3 commands)'


def test_a_second_repeat_goes_to_the_start_again():
    machine, _ = make(command_period=10.0, settle_time=0.0)
    recorded = buffer_of([(0.0, [0.3, 0.5]), (1.0, [0.6, 0.5])])
    for start in (10.0, 20.0):
        at_rest(machine, start, [0.6, 0.5])      # the end of the last replay
        machine.request(start, 'repeat', recorded=('run.mcap', recorded))
        assert sent(machine.tick(start)) == [[0.3, 0.5]]
        assert not machine.status.startswith(REPLAYING)
        at_rest(machine, start + 0.5, [0.3, 0.5])
        machine.tick(start + 0.5)
        assert machine.status.startswith(REPLAYING)
        assert sent(machine.tick(start + 1.5)) == [[0.6, 0.5]]
        machine.tick(start + 1.6)
        assert machine.behaviour is Behaviour.IDLE


def test_an_arm_that_never_reaches_the_start_is_replayed_after_phase_timeout():
    machine, _ = make(command_period=10.0, phase_timeout=2.0)
    at_rest(machine, 0.0, [0.7, 0.2])
    machine.request(0.0, 'repeat', recorded=('run.mcap', buffer_of(
        [(0.0, [0.3, 0.5]), (1.0, [0.6, 0.5])])))
    machine.tick(0.0)
    assert texts(machine.tick(2.0), warn=True) == []
    late = machine.tick(2.1)
    assert texts(late, warn=True) == [
        'repeat: the arm did not come to rest at the first command within 2 s; replaying '
        'from where it is']
    assert machine.status.startswith(REPLAYING)
    assert sent(machine.tick(3.1)) == [[0.6, 0.5]]


# ------------------------------------------------------------------------------ the report
def test_tracking_says_whether_a_segment_beats_standing_still():
    t = np.arange(0.0, 10.0, 0.01)
    # the shoulder moves (a sine of amplitude 0.1), the elbow holds (still RMSE 0)
    master = Track(t, np.column_stack([0.5 + 0.1 * np.sin(t), np.full(len(t), 0.5)]))
    # the apprentice copies the shoulder exactly and holds the elbow 0.01 away
    apprentice = Track(t, np.column_stack([master.cmd[:, 0], np.full(len(t), 0.51)]))
    err = tracking_errors(master, apprentice, Segment('follow', 1.0, 9.0))
    assert err['rmse_aligned'][0] == pytest.approx(0.0, abs=1e-12)
    assert err['rmse_aligned'][1] == pytest.approx(0.01, rel=1e-9)
    assert err['rmse_still'][1] == pytest.approx(0.0, abs=1e-12)
    assert err['better_than_still'] == [True, False]
    err = {k: (np.array(v) * 180).tolist() if k.startswith('rmse') else v
           for k, v in err.items()}
    lines = still_verdicts({'follow': err}, ('shoulder', 'elbow'))
    assert len(lines) == 2 and lines[0].startswith(
        '**follow, elbow: not better than standing still** (aligned RMSE 1.80 deg')


def test_a_repeat_that_reproduces_the_follow_scores_as_the_follow_against_the_shift():
    """Reproduction error 0 for a repeat equal to the follow moved by the replay shift."""
    t = np.arange(0.0, 40.0, 0.01)

    def wave(tt):
        return np.column_stack([0.5 + 0.1 * np.sin(tt - 5.0) * (tt > 5.0) * (tt < 15.0),
                                0.5 + 0.0 * tt])
    shift = 20.3
    follow = wave(t)
    repeat = wave(t - shift)
    apprentice = Track(t, np.where((t > 20.0)[:, None], repeat, follow))
    moved = Track(t + shift, follow)
    err = tracking_errors(moved, apprentice, Segment('repeat', 25.0, 35.0))
    assert err['rmse'][0] == pytest.approx(0.0, abs=1e-9) and err['lag'] == 0.0


def test_the_record_keeps_the_readies(tmp_path):
    readies = [{'stamp': 1.5, 'copied': [0.3, 0.6], 'names': ['human_shoulder'],
                'positions': [0.1], 'offset': 0.0}]
    record = RunRecord('2d', tmp_path, tmp_path / 'memory' / 'gen-000001', None,
                       [Segment('follow', 1.0, 2.0)], readies=readies)
    save_record(record)
    assert load_record(tmp_path).readies == readies


# ------------------------------------------------------------------------------ the person
def human_q(c_s, c_e):
    """The person's joints for thesis commands (c_s = (pi/2 - s)/pi, c_e = (pi - e)/pi)."""
    return [math.pi / 2 - math.pi * c_s, math.pi - math.pi * c_e]


def test_the_persons_posture_is_matched_to_each_example_by_what_was_copied():
    readies = [  # two readies for the first pose (a retry): the later one counts
        {'copied': [0.30, 0.60], 'names': ['human_elbow', 'human_shoulder', 'human_wrist'],
         'positions': human_q(0.32, 0.58)[::-1] + [0.0]},
        {'copied': [0.70, 0.20], 'names': ['human_shoulder', 'human_elbow'],
         'positions': human_q(0.69, 0.25)},
        {'copied': [0.30, 0.60], 'names': ['human_shoulder', 'human_elbow'],
         'positions': human_q(0.31, 0.61)}]
    targets = np.array([[0.30, 0.605], [0.70, 0.20], [0.50, 0.50]])
    got = person_postures(readies, '2d', targets)
    assert got[0] == pytest.approx([0.31, 0.61])
    assert got[1] == pytest.approx([0.69, 0.25])
    assert np.isnan(got[2]).all()                 # no ready copied it
    floor = person.scored(targets, got, SPANS)    # imitation floor on the two known poses
    assert floor['n'] == 2
    assert floor['rmse'][0] == pytest.approx(180 * math.sqrt((0.01 ** 2 + 0.01 ** 2) / 2))
    assert floor['rmse'][1] == pytest.approx(180 * math.sqrt((0.005 ** 2 + 0.05 ** 2) / 2))
    assert floor['max_error'] == pytest.approx([1.8, 9.0])


def test_a_joint_state_without_the_masters_joints_is_refused():
    with pytest.raises(ValueError, match=r"lacks \['human_elbow'\]"):
        person.master_posture(['human_shoulder'], [0.0], 'human', 'human', 2)


def test_the_worst_pose_is_the_largest_error_over_both_joints_of_known_poses():
    pred = np.array([[0.5, 0.5], [0.5, 0.5], [0.5, 0.5], [0.0, 0.0]])
    ref = np.array([[0.55, 0.5],      # 9 deg
                    [0.46, 0.46],     # 7.2 deg each: 10.2 deg
                    [0.5, 0.44],      # 10.8 deg
                    [np.nan, np.nan]])
    assert person.worst_pose(pred, ref, SPANS) == 2
    assert person.worst_pose(pred[:2], ref[:2], SPANS) == 1
    assert person.worst_pose(pred[3:], ref[3:], SPANS) == -1


def test_the_posture_log_takes_the_joint_state_nearest_the_ready_in_either_order():
    log = person.PostureLog(keep=3)
    for k in range(5):                             # 0.0 .. 0.4 s; only 3 kept
        log.joints(0.1 * k, ['s'], [float(k)])
    log.ready(0.26, [0.5])                         # nearest kept state: 0.3 s
    log.ready(0.9, [0.6])                          # after the newest: waits
    assert [r['positions'] for r in log.records] == [[3.0]]
    log.joints(0.95, ['s'], [9.0])
    assert [r['positions'] for r in log.records] == [[3.0], [9.0]]
    assert log.records[1]['offset'] == pytest.approx(0.05)
    log.ready(2.0, [0.7])
    assert len(log.finish()) == 3 and log.records[2]['positions'] == [9.0]
    with pytest.raises(ValueError, match='keep must be >= 1'):
        person.PostureLog(keep=0)
