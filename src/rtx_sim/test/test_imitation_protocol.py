"""ImitationProtocol: "the human imitates the robot" as a state machine, on a fake clock.

Times are multiples of DT = 1/32 s and the timing parameters multiples of DT too, so that
every comparison of times is exact and the tick of each event can be worked out by hand.
The master is a fake arm that moves towards its targets at a set speed and reports the
velocity of its last move; the robot's joint states are written out in each test.
"""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from rtx_sim import HumanImitator, ImitationConfig, ImitationProtocol
from rtx_sim.imitation import HUMAN_LIMITS

DT = 1.0 / 32.0
APPRENTICE = ('apprentice_zed', 'apprentice_shoulder', 'apprentice_elbow', 'apprentice_yaw',
              'apprentice_gripper')
HUMAN = ('human_shoulder', 'human_elbow', 'human_wrist')
RTX = ('master_zed', 'master_shoulder', 'master_elbow', 'master_yaw', 'master_gripper')
RTX_LIMITS = np.array([[0.0, 0.925], [-0.5 * math.pi, 0.5 * math.pi], [-math.pi, 2.6354471],
                       [-1.9198622, 1.9198622], [0.0, 0.09]])
#: settle_time = reaction_time = 4 ticks, so a robot at rest since tick k is copied at k + 8
TIMING = {'settle_time': 4 * DT, 'reaction_time': 4 * DT}


def robot(shoulder: float, elbow: float, zed: float = 0.85) -> np.ndarray:
    """The apprentice's joint positions (zed, shoulder, elbow, yaw, gripper)."""
    return np.array([zed, shoulder, elbow, 0.0, 0.0])


def thesis_command(shoulder: float, elbow: float) -> list[float]:
    """Sec. 6.1.3 by hand: 0 = arm to the front, 0.5 = to the side; elbow 1 = extended."""
    return [(math.pi / 2 - shoulder) / math.pi, (math.pi - elbow) / math.pi]


def person_copy(q: np.ndarray, e: np.ndarray) -> list[float]:
    """The person's joints for robot joints ``q`` and error ``e`` (deg, deg, wrist rad): the
    same link directions as the robot (one frame for both arms), off by the error."""
    return [q[1] - math.radians(e[0]), q[2] - math.radians(e[1]), e[2]]


class FakeMaster:
    """An arm that moves towards its targets at ``vmax`` (inf: in one tick), and may be held
    back by ``reach`` (a narrower range it cannot leave, like an arm at its end stops)."""

    def __init__(self, q0, vmax: float = np.inf, reach: np.ndarray | None = None) -> None:
        self.q = np.array(q0, dtype=float)
        self.targets = self.q.copy()
        self.velocity = np.zeros_like(self.q)
        self.vmax, self.reach = vmax, reach

    def advance(self) -> None:
        new = self.q + np.clip(self.targets - self.q, -self.vmax * DT, self.vmax * DT)
        if self.reach is not None:
            new = np.clip(new, self.reach[:, 0], self.reach[:, 1])
        self.velocity = (new - self.q) / DT
        self.q = new


class Run:
    """Tick k at time k * DT: the robot is seen, the protocol steps, the master moves."""

    def __init__(self, protocol: ImitationProtocol, master: FakeMaster) -> None:
        self.protocol, self.master = protocol, master
        self.k = 0
        self.targets: list[tuple[int, np.ndarray]] = []
        self.readies: list[tuple[int, int, list[float]]] = []
        #: each ready's still_since, in ticks
        self.still: list[float] = []

    def tick(self, q: np.ndarray | None, speed: float = 0.0) -> None:
        t = self.k * DT
        if q is not None:
            self.protocol.observe_apprentice(t, q, speed)
        result = self.protocol.step(t, self.master.q, self.master.velocity,
                                    self.master.targets)
        assert result.targets is None or result.ready is None
        if result.targets is not None:
            self.master.targets = result.targets.copy()
            self.targets.append((self.k, result.targets.copy()))
        if result.ready is not None:
            self.readies.append((self.k, result.ready.count, result.ready.copied.tolist()))
            self.still.append(result.ready.still_since / DT)
        self.master.advance()
        self.k += 1

    def move(self, start: np.ndarray, goal: np.ndarray, ticks: int) -> None:
        """The robot moves in a straight line, reaching ``goal`` at the last of ``ticks``."""
        speed = float(np.abs(goal - start).max()) / (ticks * DT)
        for i in range(1, ticks + 1):
            self.tick(start + (goal - start) * i / ticks, speed)

    def rest(self, q: np.ndarray, ticks: int) -> None:
        for _ in range(ticks):
            self.tick(q, 0.0)


def person(**config) -> ImitationProtocol:
    config = {**TIMING, **config}
    return ImitationProtocol(ImitationConfig(**config), APPRENTICE, HUMAN, HUMAN_LIMITS)


def second_rtx(**config) -> ImitationProtocol:
    config = {**TIMING, **config}
    return ImitationProtocol(ImitationConfig(master_kind='rtx', **config), APPRENTICE, RTX,
                             RTX_LIMITS)


# ------------------------------------------------------------------------- when to imitate
def test_nothing_happens_until_the_robot_moves_to_a_new_posture():
    run = Run(person(error_std_deg=0.0), FakeMaster([0.0, 0.5, 0.0]))
    for _ in range(10):
        run.tick(None)                    # the robot not seen yet
    run.rest(robot(0.2, 1.0), 64)         # seen, at rest in its start posture: 2 s
    assert run.targets == [] and run.readies == []
    assert run.protocol.count == 0 and not run.protocol.pending


def test_one_ready_per_posture_naming_it_at_the_hand_worked_tick():
    """No tracking, a master that jumps to its targets in one tick.

    The robot moves on ticks 0-9 and is at rest from tick 10, so it is copied at tick 18;
    the master jumps on tick 18 (its velocity is seen on tick 19), is at rest in posture
    from tick 20 and says ready after settle_time, at tick 24.
    """
    run = Run(person(error_std_deg=0.0, wrist_std_deg=0.0, track_while_moving=False),
              FakeMaster([0.0, 0.5, 0.0]))
    a, b = robot(0.0, 0.5 * math.pi), robot(0.25 * math.pi, math.pi / 3)
    run.move(robot(0.2, 1.0), a, 10)
    run.rest(a, 100)
    assert [k for k, _ in run.targets] == [18]
    assert [(k, n) for k, n, _ in run.readies] == [(24, 1)]
    assert run.still == pytest.approx([20])          # at rest in the copy since tick 20
    assert run.readies[0][2] == pytest.approx([0.5, 0.5], abs=1e-12)
    start = run.k
    run.move(a, b, 10)
    run.rest(b, 100)
    assert [k - start for k, _ in run.targets[1:]] == [18]
    assert [(k - start, n) for k, n, _ in run.readies[1:]] == [(24, 2)]
    assert run.still[1] - start == pytest.approx(20)
    assert run.readies[1][2] == pytest.approx([0.25, 2.0 / 3.0], abs=1e-12)
    assert run.protocol.count == 2 and not run.protocol.pending


def test_tracking_master_already_in_posture_says_ready_one_tick_after_the_copy():
    """Tracking: the last tracked target (tick 9) is the copy, so the master is at rest in it
    from tick 11 (its jump of tick 9 is seen on tick 10); copy at 18, ready at 19."""
    run = Run(person(error_std_deg=0.0), FakeMaster([0.0, 0.5, 0.0]))
    run.move(robot(0.2, 1.0), robot(0.6, 1.6), 10)
    run.rest(robot(0.6, 1.6), 40)
    assert [k for k, _ in run.targets] == list(range(10)) + [18]
    assert [(k, n) for k, n, _ in run.readies] == [(19, 1)]
    assert run.still == pytest.approx([11])          # in the copy since before the copy


def test_a_robot_that_only_creeps_is_not_imitated_again():
    run = Run(person(error_std_deg=0.0), FakeMaster([0.0, 0.5, 0.0]))
    a = robot(0.6, 1.6)
    run.move(robot(0.2, 1.0), a, 10)
    run.rest(a, 40)
    assert len(run.readies) == 1
    crept = a + np.array([0.0, 0.008, -0.008, 0.0, 0.0])   # within settle_tolerance (0.01)
    run.move(a, crept, 4)                                   # fast enough to count as moving
    run.rest(crept, 60)
    assert len(run.readies) == 1
    further = a + np.array([0.0, 0.05, 0.0, 0.0, 0.0])
    run.move(crept, further, 4)
    run.rest(further, 60)
    assert [n for _, n, _ in run.readies] == [1, 2]
    assert run.readies[1][2] == pytest.approx(thesis_command(0.65, 1.6), abs=1e-12)


def test_robot_moving_on_before_the_ready_is_tracked_and_the_abandoned_posture_is_not_named():
    slow = FakeMaster([0.0, 0.5, 0.0], vmax=0.25)          # needs seconds to get there
    run = Run(person(error_std_deg=4.0, seed=5), slow)
    e1 = HumanImitator(error_std_deg=4.0, seed=5).draw_error()
    a, b = robot(0.6, 1.6), robot(-0.2, 0.9)
    run.move(robot(0.2, 1.0), a, 10)
    run.rest(a, 9)                                          # copied at tick 18
    assert run.protocol.pending and run.readies == []
    n_before = len(run.targets)
    run.move(a, b, 10)
    assert not run.protocol.pending
    # first moving tick: the protocol drops the copy; then it tracks the robot again
    tracked = run.targets[n_before:]
    assert len(tracked) == 9
    # the misjudgement is still the first move's: a new one is drawn only after a ready
    np.testing.assert_allclose(tracked[-1][1], person_copy(b, e1), atol=1e-12)
    run.rest(b, 400)
    np.testing.assert_allclose(run.targets[-1][1], person_copy(b, e1), atol=1e-12)
    assert [(n, c) for _, n, c in run.readies] == [(1, pytest.approx(thesis_command(-0.2, 0.9),
                                                                     abs=1e-12))]
    # a master arriving after the copy says ready settle_time (4 ticks) after it came to rest
    assert run.still == pytest.approx([run.readies[0][0] - 4])


def test_master_stuck_at_rest_off_its_posture_says_ready_after_settle_time_plus_margin():
    """The master cannot reach the copy (held 0.1 rad short of the shoulder target). The
    copy is at tick 18 and the master moves on it; tick 19 sees that move's velocity and the
    master moves no more, which tick 20 sees: at rest from tick 20, so ready at
    20 + (settle_time + 0.5 s) / DT = 20 + 20 = 40."""
    reach = HUMAN_LIMITS.copy()
    reach[0, 1] = 0.5
    run = Run(person(error_std_deg=0.0, wrist_std_deg=0.0, track_while_moving=False),
              FakeMaster([0.0, 0.5, 0.0], reach=reach))
    a = robot(0.6, 1.6)
    run.move(robot(0.2, 1.0), a, 10)
    run.rest(a, 80)
    assert [k for k, _ in run.targets] == [18]
    assert [(k, n) for k, n, _ in run.readies] == [(40, 1)]
    assert run.still == pytest.approx([20])          # at rest (off the copy) since tick 20
    assert run.readies[0][2] == pytest.approx(thesis_command(0.6, 1.6), abs=1e-12)


def test_the_stuck_wait_counts_from_the_copy_when_the_master_rested_before():
    """A master that cannot move at all rests from tick 0; the wait runs from the copy at
    tick 18: ready at 18 + 20 = 38."""
    frozen = FakeMaster([0.0, 0.5, 0.0], vmax=0.0)
    run = Run(person(error_std_deg=0.0, track_while_moving=False), frozen)
    run.move(robot(0.2, 1.0), robot(0.6, 1.6), 10)
    run.rest(robot(0.6, 1.6), 80)
    assert [(k, n) for k, n, _ in run.readies] == [(38, 1)]
    assert run.still == pytest.approx([18])          # at rest since 0, counted from the copy


# ------------------------------------------------------------------------- the errors
@pytest.mark.parametrize('track', [True, False])
def test_one_error_draw_per_move_in_the_order_of_the_moves(track):
    run = Run(person(error_std_deg=4.0, seed=7, track_while_moving=track),
              FakeMaster([0.0, 0.5, 0.0]))
    reference = HumanImitator(error_std_deg=4.0, seed=7)
    e1, e2 = reference.draw_error(), reference.draw_error()
    postures = [robot(0.2, 1.0), robot(0.6, 1.6), robot(0.3, 1.2)]

    run.move(postures[0], postures[1], 10)
    run.rest(postures[1], 40)
    first = len(run.targets)
    run.move(postures[1], postures[2], 10)
    run.rest(postures[2], 40)
    assert [n for _, n, _ in run.readies] == [1, 2]
    moves = [(run.targets[:first], postures[0], postures[1], e1),
             (run.targets[first:], postures[1], postures[2], e2)]
    for targets, start, goal, e in moves:
        assert [k - targets[0][0] for k, _ in targets] == (
            list(range(10)) + [18] if track else [0])
        if track:   # every tracked posture carries the move's one error
            for i, (_, target) in enumerate(targets[:10], start=1):
                q = start + (goal - start) * i / 10
                np.testing.assert_allclose(target, person_copy(q, e), atol=1e-12)
        np.testing.assert_allclose(targets[-1][1], person_copy(goal, e), atol=1e-12)
    # what the person did wrong, per final posture: the two draws, nothing for tracking
    np.testing.assert_allclose(run.protocol.imitator.errors_deg, [e1[:2], e2[:2]],
                               atol=1e-9)


def test_rtx_master_copies_z_too_and_exactly_without_error():
    master = FakeMaster([0.5, 0.0, 0.5, 0.3, 0.04])
    run = Run(second_rtx(error_std_deg=0.0), master)
    goal = robot(0.4, 1.3, zed=0.55)
    run.move(robot(0.0, 0.5, zed=0.7), goal, 10)
    run.rest(goal, 40)
    final = run.targets[-1][1]
    np.testing.assert_allclose(final[:3], goal[:3], atol=1e-12)   # zed, shoulder, elbow
    assert final[3:].tolist() == [0.3, 0.04]                      # yaw, gripper kept
    assert [n for _, n, _ in run.readies] == [1]
    expected = thesis_command(0.4, 1.3) + [(0.55 - 0.25) / 0.6]   # z over the 3D stroke
    assert run.readies[0][2] == pytest.approx(expected, abs=1e-12)


def test_rtx_master_copy_error_is_one_normal_draw_per_move_on_the_commands():
    master = FakeMaster([0.5, 0.0, 0.5, 0.3, 0.04])
    run = Run(second_rtx(error_std_deg=6.0, seed=3, track_while_moving=False), master)
    e = np.random.default_rng(3).normal(0.0, 6.0 / 180.0, (2, 3))
    goals = [robot(0.4, 1.3, zed=0.55), robot(-0.3, 1.0, zed=0.4)]
    start = robot(0.0, 0.5, zed=0.7)
    for goal in goals:
        run.move(start, goal, 10)
        run.rest(goal, 40)
        start = goal
    assert [n for _, n, _ in run.readies] == [1, 2]
    for (_, target), goal, err in zip(run.targets, goals, e, strict=True):
        c = np.clip(thesis_command(goal[1], goal[2]) + [(goal[0] - 0.25) / 0.6] + err, 0, 1)
        np.testing.assert_allclose(target, [0.25 + 0.6 * c[2], math.pi / 2 - math.pi * c[0],
                                            math.pi - math.pi * c[1], 0.3, 0.04], atol=1e-12)
    assert run.protocol.imitator.errors_deg.shape == (0, 2)   # the person's: not used


def test_person_without_error_copies_the_link_directions_exactly():
    run = Run(person(error_std_deg=0.0, wrist_std_deg=0.0), FakeMaster([0.0, 0.5, 0.0]))
    run.move(robot(0.2, 1.0), robot(1.1, 0.4), 10)
    run.rest(robot(1.1, 0.4), 40)
    np.testing.assert_allclose(run.targets[-1][1], [1.1, 0.4, 0.0], atol=1e-12)
    np.testing.assert_allclose(run.protocol.copied, thesis_command(1.1, 0.4), atol=1e-12)


# ------------------------------------------------------------------------- bad inputs
@pytest.mark.parametrize('call, message', [
    (lambda p: p.observe_apprentice(0.0, [0.1, 0.2], 0.0), r'q must have shape \(5,\)'),
    (lambda p: p.observe_apprentice(0.0, [0.1, np.nan, 0, 0, 0], 0.0), 'q must be finite'),
    (lambda p: p.observe_apprentice(0.0, robot(0, 1), -0.1), 'speed must be a finite number'),
    (lambda p: p.observe_apprentice(0.0, robot(0, 1), np.nan), 'speed must be a finite'),
    (lambda p: p.observe_apprentice(np.inf, robot(0, 1), 0.0), 't must be a finite number'),
    (lambda p: p.step(0.0, np.zeros(2), np.zeros(3), np.zeros(3)),
     r"master_q must have shape \(3,\) for joints \['human_shoulder'"),
    (lambda p: p.step(0.0, np.zeros(3), np.zeros((3, 1)), np.zeros(3)),
     r'master_velocity must have shape \(3,\)'),
    (lambda p: p.step(0.0, np.zeros(3), np.zeros(3), [0.0, np.inf, 0.0]),
     'master_targets must be finite'),
])
def test_bad_inputs_are_refused_and_change_nothing(call, message):
    protocol = person()
    protocol.observe_apprentice(0.0, robot(0.2, 1.0), 0.5)
    with pytest.raises(ValueError, match=message):
        call(protocol)
    # the refused input left no trace: the robot is still moving, as last seen
    result = protocol.step(0.0, np.zeros(3), np.zeros(3), np.zeros(3))
    assert result.targets is not None


@pytest.mark.parametrize('config, error, message', [
    ({'master_kind': 'robot'}, ValueError, "master_kind must be one of \\('human', 'rtx'\\)"),
    ({'settle_speed': 0.0}, ValueError, 'settle_speed must be a finite number > 0'),
    ({'settle_time': -1.0}, ValueError, 'settle_time must be a finite number >= 0'),
    ({'reaction_time': math.nan}, ValueError, 'reaction_time must be a finite number'),
    ({'error_std_deg': '4'}, TypeError, 'error_std_deg must be a real number'),
    ({'track_while_moving': 1}, TypeError, 'track_while_moving must be a bool'),
    ({'seed': -1}, ValueError, 'seed must be >= 0'),
    ({'seed': 1.5}, TypeError, 'seed must be an int'),
])
def test_bad_configurations_are_refused(config, error, message):
    with pytest.raises(error, match=message):
        ImitationConfig(**config)


@pytest.mark.parametrize('args, message', [
    ((APPRENTICE, ('human_elbow', 'human_shoulder', 'human_wrist'), HUMAN_LIMITS),
     r'human master must be \(<arm>_shoulder, <arm>_elbow, <arm>_wrist\) in that order'),
    ((('apprentice_shoulder', 'apprentice_yaw'), HUMAN, HUMAN_LIMITS),
     'apprentice_joints must hold exactly one joint named <arm>_elbow'),
    ((APPRENTICE, HUMAN, HUMAN_LIMITS[:2]), r'master_limits must have shape \(3, 2\)'),
    ((APPRENTICE, HUMAN, HUMAN_LIMITS[:, ::-1]), 'lower <= upper'),
    ((APPRENTICE, ('h_shoulder', 'h_shoulder', 'h_wrist'), HUMAN_LIMITS), 'distinct'),
])
def test_bad_joints_and_limits_are_refused(args, message):
    with pytest.raises(ValueError, match=message):
        ImitationProtocol(ImitationConfig(), *args)


def test_a_second_rtx_needs_the_robots_zed():
    with pytest.raises(ValueError, match='exactly one joint named <arm>_zed'):
        ImitationProtocol(ImitationConfig(master_kind='rtx'), APPRENTICE[1:], RTX, RTX_LIMITS)
    with pytest.raises(TypeError, match='config must be an ImitationConfig'):
        ImitationProtocol({'master_kind': 'rtx'}, APPRENTICE, RTX, RTX_LIMITS)


def test_the_protocol_loads_neither_mujoco_nor_rclpy():
    code = ('import sys, rtx_sim; from rtx_sim import ImitationProtocol; '
            "print(sorted(m for m in ('mujoco', 'rclpy', 'rtx_sim.render', 'rtx_sim.scene', "
            "'rtx_sim.world') if m in sys.modules))")
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True, timeout=60)
    assert out.stdout.strip() == '[]'
