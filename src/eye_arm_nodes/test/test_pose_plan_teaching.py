"""TINMAN teaches with the pose plan of its ``pose_plan`` parameter (issue 18, item 2).

Fake clock, fake replies, no rclpy. The expectations come from outside the machine: the
poses of :func:`rtx_sim.poses.teaching_poses`, the held-out places worked by hand from the
thesis split (``round(linspace(p / 2t, p - p / 2t, t))``), and for the active plan the
choice of :func:`eye_arm_nodes.cores.pose_planning.next_pose` called directly on what was
taught.
"""
from __future__ import annotations

import numpy as np
import pytest

from eye_arm_nodes.cores import pose_planning
from eye_arm_nodes.cores.scenarios import get_scenario
from eye_arm_nodes.cores.tinman import (
    Add,
    Behaviour,
    Call,
    Command,
    Eye,
    Log,
    Reply,
    TinmanMachine,
    TinmanSettings,
    parameters,
)
from rtx_sim import commands, poses


def make(**settings):
    machine = TinmanMachine(get_scenario('2d'), TinmanSettings(**settings), lambda s: True)
    return machine


def of(kind, actions):
    return [a for a in actions if isinstance(a, kind)]


def _teach_pose(machine, t, behaviour='learn'):
    """Take the session's current pose: the arm (and the master) rest in it, an eye is seen.

    Returns the command sent and the Add call.
    """
    sent = [a.values for a in of(Command, machine.tick(t))]
    pose = sent[-1]
    machine.joints(t + 0.1, commands.to_joint('rtx', pose), np.zeros(2))
    which = Eye.OWN
    if behaviour == 'watch':
        machine.ready(t + 0.2, t + 0.2, pose, t + 0.15)
        which = Eye.MASTER
    calls = of(Call, machine.eye(t + 0.3, which, t + 0.25, f'eye {t}'))
    assert len(calls) == 1 and isinstance(calls[0].request, Add)
    return pose, calls[0]


def _expected_pool(n_train, seed, initial=8, pool=400):
    """The active plan's candidates and expected eyes, built here from rtx_sim directly."""
    lim = commands.command_range('2d')
    start = poses.teaching_poses('2d', min(initial, n_train), seed=seed, plan='covering')
    extra = np.random.default_rng(seed).uniform(lim[:, 0], lim[:, 1],
                                                (max(pool, 4 * n_train), 2))
    cand = np.vstack([start, extra])
    f = poses.image_features('2d', cand)
    return cand, (f - f.min()) / (f.max() - f.min()), min(initial, n_train)


def test_the_parameter_is_declared_with_its_choices_and_defaults_to_the_thesis_plan():
    declared = {p.name: p for p in parameters('2d')}['pose_plan']
    assert declared.default == 'thesis' and TinmanSettings().pose_plan == 'thesis'
    assert declared.choices == ('thesis', 'covering', 'active') and not declared.read_only


@pytest.mark.parametrize('plan', ['zigzag', '', 'Thesis'])
def test_an_unknown_plan_is_refused_and_changes_nothing(plan):
    machine = make(pose_plan=plan)
    answer = machine.request(0.0, 'learn')
    assert not answer.success
    assert answer.message == (f'unknown pose_plan {plan!r}; accepted: thesis, covering, '
                              'active')
    assert machine.behaviour is Behaviour.IDLE and machine.task is None


@pytest.mark.parametrize('behaviour', ['learn', 'watch'])
def test_the_thesis_plan_is_the_serpentine_with_its_spread_held_out_poses(behaviour):
    machine = make(n_poses=12, n_test=2, pose_seed=3)
    assert machine.request(0.0, behaviour).success
    expected = poses.teaching_poses('2d', 12, seed=3)
    plan = machine.task.plan
    assert np.array_equal(np.array([p for p, _ in plan]), expected)
    # 2 of 12: round(linspace(12/4, 12 - 12/4, 2)) = [3, 9]
    assert [i for i, (_, w) in enumerate(plan) if w == 'test'] == [3, 9]


@pytest.mark.parametrize('behaviour', ['learn', 'watch'])
def test_the_covering_plan_teaches_its_poses_and_holds_out_the_thesis_test_poses(behaviour):
    machine = make(n_poses=12, n_test=2, pose_seed=3, pose_plan='covering')
    assert machine.request(0.0, behaviour).success
    plan = machine.task.plan
    train = np.array([p for p, w in plan if w == 'train'])
    test = np.array([p for p, w in plan if w == 'test'])
    assert np.array_equal(train, poses.teaching_poses('2d', 10, seed=3, plan='covering'))
    thesis = poses.teaching_poses('2d', 12, seed=3)
    assert np.array_equal(test, thesis[[3, 9]])        # the same test poses as the thesis'
    assert [i for i, (_, w) in enumerate(plan) if w == 'test'] == [3, 9]


@pytest.mark.parametrize('behaviour', ['learn', 'watch'])
def test_the_active_plan_teaches_the_pose_pose_planning_chooses_and_stores_every_pose(
        behaviour):
    n_poses, n_test, seed = 16, 2, 1
    machine = make(n_poses=n_poses, n_test=n_test, pose_seed=seed, pose_plan='active',
                   settle_time=0.0, auto_train=False)
    assert machine.request(0.0, behaviour).success
    cand, eyes, initial = _expected_pool(n_poses - n_test, seed)
    thesis = poses.teaching_poses('2d', n_poses, seed=seed)
    # 2 of 16: round(linspace(4, 12, 2)) = [4, 12]
    places = [4, 12]
    taken, seen, calls, sets = np.zeros(len(cand), bool), [], [], []
    for i in range(n_poses):
        step = int(taken.sum())
        if i in places:
            expected = thesis[i]
        elif step < initial:
            expected = cand[step]                    # the covering start, corners first
        else:
            k = pose_planning.next_pose(eyes[seen], cand[seen], eyes, taken, rule='combined',
                                        model='rbf', members=8, seed=seed + step, width=1.0)
            expected = cand[k]
        pose, call = _teach_pose(machine, 10.0 * i, behaviour)
        assert np.array_equal(pose, expected), f'pose {i + 1}'
        assert np.array_equal(call.request.pose, expected)
        sets.append(call.request.set)
        calls.append(call)
        if i not in places:
            k = int(np.flatnonzero(np.all(cand == expected, axis=1))[0])
            taken[k] = True
            seen.append(k)
    assert sets == ['test' if i in places else 'train' for i in range(n_poses)]
    assert step >= initial + 1                       # pose_planning chose some poses
    # every pose is stored: the neuron acknowledges each, the session ends with all of them
    t, texts = 10.0 * n_poses, []
    for j, call in enumerate(calls):
        n_te = sum(s == 'test' for s in sets[:j + 1])
        actions = machine.reply(t, call.call_id, Reply(True, n_train=j + 1 - n_te, n_test=n_te))
        texts += [a.text for a in of(Log, actions)]
    texts += [a.text for a in of(Log, machine.tick(t + 0.1))]
    assert f'{behaviour} done: {n_poses} examples stored' in texts
    assert machine.counts == (n_poses - n_test, n_test)
    assert machine.behaviour is Behaviour.IDLE


def test_an_active_pose_skipped_is_not_seen_and_not_chosen_again():
    n_poses, seed = 12, 0
    machine = make(n_poses=n_poses, n_test=0, pose_seed=seed, pose_plan='active',
                   settle_time=0.0, auto_train=False, phase_timeout=2.0, pose_retries=0)
    assert machine.request(0.0, 'learn').success
    cand, eyes, initial = _expected_pool(n_poses, seed)
    for i in range(initial):                         # the covering start, all taught
        pose, _ = _teach_pose(machine, 1.0 * i)        # within phase_timeout
        assert np.array_equal(pose, cand[i])
    seen = list(range(initial))
    taken = np.zeros(len(cand), bool)
    taken[seen] = True
    t = 1.0 * initial
    first = [a.values for a in of(Command, machine.tick(t))][-1]    # never reached
    k = pose_planning.next_pose(eyes[seen], cand[seen], eyes, taken, model='rbf', members=8,
                                seed=seed + initial, width=1.0)
    assert np.array_equal(first, cand[k])
    machine.tick(t + 2.5)                            # skipped
    assert machine.task.i == initial + 1
    taken[k] = True                                  # chosen, not seen
    k2 = pose_planning.next_pose(eyes[seen], cand[seen], eyes, taken, model='rbf', members=8,
                                 seed=seed + initial + 1, width=1.0)
    pose, _ = _teach_pose(machine, t + 3.0)
    assert k2 != k and np.array_equal(pose, cand[k2])


def test_the_plan_is_read_when_a_session_starts():
    machine = make(n_poses=6, n_test=1, pose_plan='covering')
    assert machine.request(0.0, 'learn').success
    first = [p for p, w in machine.task.plan if w == 'train']
    machine.settings.pose_plan = 'thesis'            # a parameter set while it teaches
    assert [p for p, w in machine.task.plan if w == 'train'] == first
    assert machine.request(1.0, 'learn').success
    assert np.array_equal(np.array([p for p, _ in machine.task.plan]),
                          poses.teaching_poses('2d', 6, seed=0))

