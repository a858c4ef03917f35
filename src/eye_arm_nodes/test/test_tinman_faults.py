"""Faults across the main job, ROS-free parts: the neuron's example journal, TINMAN's place on
disk, the examples sent again, and the fault schedule."""
from __future__ import annotations

import numpy as np

from eye_arm_nodes.cores.example_journal import ExampleJournal
from eye_arm_nodes.cores.memory import MemoryStore
from eye_arm_nodes.cores.scenarios import get_scenario
from eye_arm_nodes.cores.tinman import Eye, TinmanMachine
from eye_arm_nodes.cores.tinman.events import Add, Call, Service
from eye_arm_nodes.cores.tinman.progress_file import PROGRESS_FILE
from eye_arm_nodes.cores.tinman.settings import TinmanSettings
from eye_arm_nodes.job.faults import FAULT_KINDS, fault_schedule
from rtx_sim import commands


def make(store, **settings):
    return TinmanMachine(get_scenario('2d'), TinmanSettings(**settings),
                         lambda service: True, MemoryStore(store))


def adds(actions):
    return [a for a in actions if isinstance(a, Call) and isinstance(a.request, Add)]


def look(machine, now):
    """Bring the arm to the present pose and give the eye: the Add calls made."""
    pose = machine.task.plan[machine.task.i][0]
    machine.tick(now)
    machine.joints(now + 0.1, commands.to_joint('rtx', pose), np.zeros(2))
    return adds(machine.eye(now + 0.2, Eye.OWN, now + 0.15, f'eye {machine.task.i}'))


def test_the_journal_replays_examples_once_and_skips_a_torn_line(tmp_path):
    journal = ExampleJournal(tmp_path / 'j.jsonl')
    journal.add('train', np.full((2, 3), 0.5), [0.1, 0.2], 'master/cam')
    journal.add('train', np.full((2, 3), 0.6), [0.1, 0.2])      # the same example again
    journal.add('test', np.zeros((2, 3)), [0.3, 0.4])
    with open(journal.path, 'ab') as f:
        f.write(b'{"add": "train", "eye": [0.1, ')              # a kill mid-line
    journal = ExampleJournal(journal.path)                      # the neuron started again
    examples, problems = journal.replay()
    assert [(w, c) for w, _e, c, _s in examples] == [('train', [0.1, 0.2]), ('test', [0.3, 0.4])]
    assert examples[0][1].shape == (2, 3) and examples[0][3] == 'master/cam'
    assert len(problems) == 1 and 'line 4 skipped' in problems[0]
    journal.clear('all')
    assert journal.replay()[0] == []


def test_a_killed_tinman_resumes_the_session_at_its_place_read_from_disk(tmp_path):
    machine = make(tmp_path, n_poses=6, n_test=0, settle_time=0.0, auto_train=False)
    assert machine.request(0.0, 'learn').success
    first = look(machine, 0.0)
    assert len(first) == 1
    machine.reply(0.5, first[0].call_id, type('R', (), {'success': True, 'n_train': 1,
                                                        'n_test': 0, 'message': ''})())
    assert len(look(machine, 1.0)) == 1          # pose 2 sent, never acknowledged
    machine.tick(1.5)
    assert (tmp_path / PROGRESS_FILE).is_file()
    plan = [p for p, _w in machine.task.plan]
    # killed: a new TINMAN with the same memory directory, asked the same again
    again = make(tmp_path, n_poses=6, n_test=0, settle_time=0.0, auto_train=False)
    answer = again.request(10.0, 'learn')
    assert answer.success and again.task.i == 2 and again.task.added == 1
    # pose 2's example was not acknowledged: taught again at the end
    assert len(again.task.plan) == 7 and np.array_equal(again.task.plan[6][0], plan[1])
    # first a detour by the pose before, so that a master has a move to copy
    assert np.array_equal(again.task.detour, plan[1])
    again.tick(10.0)
    assert np.array_equal(again.current_cmd, plan[1])
    again.joints(10.1, commands.to_joint('rtx', plan[1]), np.zeros(2))
    again.tick(10.2)
    assert again.task.detour is None and np.array_equal(again.current_cmd, plan[2])
    # the same request with another plan starts anew
    other = make(tmp_path, n_poses=7, n_test=0, settle_time=0.0, auto_train=False)
    assert other.request(20.0, 'learn').success and other.task.i == 0


def test_an_unacknowledged_example_is_sent_again_when_restarts_are_survived(tmp_path):
    machine = make(tmp_path, n_poses=3, n_test=0, settle_time=0.0, auto_train=False,
                   phase_timeout=2.0, survive_restarts=True)
    machine.request(0.0, 'learn')
    sent = look(machine, 0.0)
    actions = machine.tick(3.0)
    again = adds(actions)
    assert len(again) == 1 and again[0].call_id != sent[0].call_id
    assert np.array_equal(again[0].request.pose, sent[0].request.pose)
    assert again[0].request.eye == sent[0].request.eye
    assert any('sent again' in a.text for a in actions if hasattr(a, 'text'))
    assert Service.ADD is again[0].request.SERVICE


def test_the_fault_schedule_is_the_seed_s_and_covers_every_kind():
    cams = ['human_overhead', 'apprentice_overhead']
    schedule = fault_schedule(7, (10.0, 20.0), cams, 2000.0)
    assert schedule == fault_schedule(7, (10.0, 20.0), cams, 2000.0)
    gaps = np.diff([0.0] + [t for t, _ in schedule])
    assert gaps.min() >= 10.0 and gaps.max() <= 20.0
    nodes = {n for _, n in schedule}
    assert nodes == {k for k in FAULT_KINDS if k != 'camera'} | set(cams)
