"""Tests of the apprentice's safety core (eye_arm_nodes.cores.safety), without ROS.

The gate is compared with a naive per-command classification over many random commands;
the watchdog with hand-worked timelines; the motion shaper is property-tested (speed and
acceleration bounds, ranges, arrival) and, in the simulated drives, shown to keep the joints
themselves under their speed limits where raw set-point ramps do not.
"""
from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from eye_arm_nodes.cores.safety import CommandGate, MotionShaper, Watchdog

ENVELOPE = np.array([[0.05, 0.70], [0.25, 1.0]])


def naive_check(cmd, envelope):
    """One command at a time, in plain Python."""
    if len(cmd) != len(envelope):
        return 'shape'
    if not all(math.isfinite(v) for v in cmd):
        return 'non_finite'
    for v, (lo, hi) in zip(cmd, envelope, strict=True):
        if v < lo or v > hi:
            return 'envelope'
    return 'accepted'


def test_gate_agrees_with_a_naive_check_on_10000_random_commands():
    rng = np.random.default_rng(1)
    gate = CommandGate(ENVELOPE)
    tally = {'accepted': 0, 'non_finite': 0, 'envelope': 0, 'shape': 0}
    specials = [math.nan, math.inf, -math.inf, 0.05, 0.70, 0.25, 1.0, 1e308, -1e308]
    for _ in range(10000):
        n = rng.choice([1, 2, 2, 2, 3])
        cmd = [float(v) for v in rng.uniform(-1, 2, size=n)]
        if rng.random() < 0.3:
            cmd[rng.integers(n)] = float(rng.choice(specials))
        ok, reason = gate.check(cmd)
        expected = naive_check(cmd, ENVELOPE)
        tally[expected] += 1
        assert ok == (expected == 'accepted'), (cmd, reason)
        assert (reason == '') == ok
    c = gate.counters
    assert (c.accepted, c.refused_non_finite, c.refused_envelope, c.refused_shape) == (
        tally['accepted'], tally['non_finite'], tally['envelope'], tally['shape'])
    assert c.refused == 10000 - c.accepted
    assert min(tally.values()) > 300


def test_gate_messages_name_the_problem():
    gate = CommandGate(ENVELOPE)
    ok, reason = gate.check([0.8, 0.5])
    assert not ok and reason == ('command outside the safe envelope: '
                                 'shoulder=0.8 not in [0.05, 0.7]')
    assert gate.check([0.8, 0.1]) == (False, 'command outside the safe envelope: '
                                      'shoulder=0.8 not in [0.05, 0.7], '
                                      'elbow=0.1 not in [0.25, 1]')
    assert gate.check([0.5]) == (False, 'command has 1 values; this arm takes 2')
    assert gate.check([math.nan, 0.5])[1] == 'command holds NaN or inf: [nan, 0.5]'
    with pytest.raises(ValueError, match=r'envelope must have shape \(k, 2\), got \(2,\)'):
        CommandGate(np.array([0.1, 0.2]))
    with pytest.raises(ValueError, match='envelope rows must be'):
        CommandGate(np.array([[0.5, 0.1]]))


def test_watchdog_expires_once_per_silence():
    dog = Watchdog(0.5)
    assert not dog.check(10.0)          # never kicked: nothing to expire
    dog.kick(1.0)
    assert not dog.check(1.5)           # exactly the timeout is not longer than it
    assert dog.check(1.51)
    assert not dog.check(5.0)           # once per silence
    dog.kick(6.0)
    assert dog.check(6.6) and dog.expirations == 2
    with pytest.raises(ValueError, match='watchdog timeout must be > 0 s, got 0'):
        Watchdog(0)


# ------------------------------------------------------------------------- motion shaper
def make_shaper(**kw):
    return MotionShaper(np.array([0.6, 3.5]), np.array([[-1.5, 1.5], [-3.0, 2.6]]), **kw)


@settings(max_examples=60, deadline=None)
@given(goals=st.lists(st.tuples(st.floats(-5, 5), st.floats(-5, 5), st.integers(1, 40)),
                      min_size=1, max_size=12),
       fraction=st.floats(0.1, 1.0),
       accel_time=st.one_of(st.just(0.0), st.floats(0.001, 0.5)))
def test_shaper_respects_speed_acceleration_and_ranges(goals, fraction, accel_time):
    shaper = make_shaper(speed_fraction=fraction, accel_time=accel_time)
    shaper.reset(np.array([0.0, 0.0]))
    dt = 0.01
    v_max = fraction * shaper.vmax
    prev_q, prev_v = shaper.position.copy(), np.zeros(2)
    for g0, g1, periods in goals:
        shaper.set_goal(np.array([g0, g1]))
        for _ in range(periods):
            q = shaper.step(dt)
            v = (q - prev_q) / dt
            assert np.all(np.abs(v) <= v_max * (1 + 1e-9) + 1e-12)
            assert np.all(q >= shaper.limits[:, 0]) and np.all(q <= shaper.limits[:, 1])
            if accel_time > 0:
                # the bounds of the Notes of MotionShaper: a dt in free motion, 3 a dt on the
                # step onto the goal, the speed bound alone at a stop at the end of a range
                end = (q == shaper.limits[:, 0]) | (q == shaper.limits[:, 1])
                arrived = (q == shaper.goal) & ~end
                free = ~arrived & ~end
                dv = np.abs(v - prev_v)
                bound = v_max / accel_time * dt
                assert np.all(dv[free] <= bound[free] * (1 + 1e-9) + 1e-12)
                assert np.all(dv[arrived] <= 3 * bound[arrived] * (1 + 1e-9) + 1e-12)
                v = np.where(arrived | end, 0.0, v)   # at rest after arriving or stopping
            prev_q, prev_v = q, v


def test_shaper_arrives_and_rests_at_the_goal_in_the_time_a_trapezoid_takes():
    shaper = make_shaper(speed_fraction=0.5, accel_time=0.2)
    shaper.reset(np.array([0.0, 0.0]))
    shaper.set_goal(np.array([1.0, 2.5]))   # 2.5 within the elbow's range
    dt, t = 0.01, 0.0
    while not np.array_equal(shaper.position, shaper.goal):
        shaper.step(dt)
        t += dt
        assert t < 20
    # hand-worked trapezoid for the shoulder: v = 0.3 rad/s, a = 1.5 rad/s^2:
    # ramps take 0.2 s each (0.03 rad each), cruise 0.94 rad at 0.3 rad/s = 3.133 s;
    # 3.533 s in all (the elbow, 2.5 rad at 1.75 rad/s, needs 1.63 s); +- two periods
    assert 3.533 - 0.02 <= t <= 3.533 + 0.02
    assert np.array_equal(shaper.velocity, [0.0, 0.0])
    shaper.step(dt)
    assert np.array_equal(shaper.position, [1.0, 2.5])   # stays


def test_shaper_clips_goals_and_refuses_bad_values():
    shaper = make_shaper()
    shaper.set_goal(np.array([9.0, -9.0]))
    assert shaper.goal.tolist() == [1.5, -3.0]
    with pytest.raises(ValueError, match=r'goal must be 2 finite values, got \[nan, 0.0\]'):
        shaper.set_goal(np.array([math.nan, 0.0]))
    with pytest.raises(ValueError, match='dt must be > 0 s, got 0'):
        shaper.step(0)
    with pytest.raises(ValueError, match='vmax must hold finite speeds > 0'):
        MotionShaper(np.array([0.0]), np.array([[0.0, 1.0]]))
    with pytest.raises(ValueError, match=r'speed_fraction must be in \(0, 1\], got 1.5'):
        make_shaper(speed_fraction=1.5)
    with pytest.raises(ValueError, match=r'accel_time must be 0 or in \[0.001, inf\) s'):
        make_shaper(accel_time=1e-9)
    with pytest.raises(ValueError, match='limits must have shape'):
        MotionShaper(np.array([1.0, 1.0]), np.array([[0.0, 1.0]]))


def _flood(world, shaper, commands, periods_each):
    """Max |joint speed| / limit of the apprentice under a command sequence."""
    vmax = world.velocity_limits('apprentice')
    world.reset()
    if shaper is not None:
        shaper.reset(world.joint_positions('apprentice'))
    worst = np.zeros(len(vmax))
    for cmd in commands:
        world.set_command('apprentice', cmd)
        if shaper is not None:
            shaper.set_goal(world.targets('apprentice'))
        for _ in range(periods_each):
            if shaper is not None:
                world.set_targets('apprentice', shaper.step(world.control_period))
            world.step()
            worst = np.maximum(worst, np.abs(world.joint_velocities('apprentice')) / vmax)
    return worst


def test_shaped_drives_stay_under_their_speed_limits_where_raw_ramps_do_not():
    world_mod = pytest.importorskip('rtx_sim')
    rng = np.random.default_rng(3)
    commands = rng.uniform(ENVELOPE[:, 0], ENVELOPE[:, 1], size=(150, 2))
    with world_mod.World('scene_2d') as world:
        shaper = MotionShaper(world.velocity_limits('apprentice'),
                              world.joint_limits('apprentice'))
        raw = _flood(world, None, commands, 5)
        shaped = _flood(world, shaper, commands, 5)
    assert raw.max() > 1.1          # the servo overshoots raw set-point ramps
    assert shaped.max() <= 1.0      # the shaped reference keeps the joints under the limits
