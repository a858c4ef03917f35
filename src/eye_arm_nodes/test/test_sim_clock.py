"""The simulated clock: stepping a world by a clock, pacing ``/clock`` by the graph, the node.

The pacer is checked against a discrete-event model of the graph it paces (a physics node
publishing joint states on a timer, a camera rendering the newest of them on a slower timer,
each with a processing delay in wall time), against the laws it must keep (never ahead of a
source by more than its lead, never faster than its real-time factor, never stuck on a
message that waits for the clock) and, for the node, over real DDS.
"""
from __future__ import annotations

import math
import time

import pytest

from eye_arm_nodes.cores.sim_clock import ClockPacer, ClockStepper


class _World:
    control_period = 0.01

    def __init__(self):
        self.t = 0.0
        self.calls = 0

    def step(self, seconds):
        self.t += seconds
        self.calls += 1


def test_stepper_follows_its_clock_to_within_one_period():
    clock = [5.0]
    world = _World()
    stepper = ClockStepper(world, now=lambda: clock[0])
    increments = [0.003, 0.017, 0.0, 0.011, 0.029, 0.004, 0.05, 0.001] * 20
    for dt in increments:
        clock[0] += dt
        stepper()
    elapsed = sum(increments)
    assert elapsed - world.control_period < world.t <= elapsed + 1e-9
    # whole control periods only
    assert math.isclose(world.t / world.control_period, round(world.t / world.control_period))


def test_stepper_catches_up_at_most_max_periods_and_counts_the_rest():
    clock = [0.0]
    world = _World()
    stepper = ClockStepper(world, max_periods=10, now=lambda: clock[0])
    clock[0] += 0.5                         # a stall of 50 periods
    assert stepper() == 10
    assert world.t == pytest.approx(0.1)
    assert stepper.skipped == pytest.approx(0.4)


def test_stepper_restarts_its_count_when_the_clock_goes_back():
    clock = [100.0]
    world = _World()
    stepper = ClockStepper(world, now=lambda: clock[0])
    clock[0] = 3.0                          # a simulated clock started again
    assert stepper() == 0 and world.t == 0.0
    clock[0] += 0.02
    assert stepper() == 2


def _simulate(pacer, until, js_delay=0.002, cam_delay=0.004, js_period=0.01,
              cam_period=1 / 30, stop_js_at=None, max_wall=60.0):
    """Run a discrete-event model of a graph on ``pacer``'s clock; return what happened.

    A physics node ticks every ``js_period`` of the clock it has received and publishes a
    joint state stamped with it after ``js_delay`` wall seconds; a camera ticks every
    ``cam_period`` and publishes, after ``cam_delay``, an image stamped with the newest joint
    state it has (as the graph's cameras do). Both receive each clock message at once.
    """
    wall = 0.0
    js_next = pacer.time + js_period
    cam_next = pacer.time + cam_period
    js_newest = None         # stamp of the newest joint state the camera has
    pending = []             # (wall due, topic, stamp)
    leads = []               # clock minus the newest joint-state stamp, at each step
    newest_js = None
    frames = 0
    while pacer.time < until and wall < max_wall:
        for item in sorted(p for p in pending if p[0] <= wall):
            pending.remove(item)
            _, topic, stamp = item
            if topic == 'js':
                pacer.observe('/js', wall, stamp, source=True)
                js_newest = newest_js = stamp
            else:
                pacer.observe('/cam', wall, stamp)
                frames += 1
        wait = pacer.wait(wall)
        if wait > 0.0:
            wall += max(min(wait, 0.001), 1e-4)
            continue
        now = pacer.advance(wall)
        if newest_js is not None:
            leads.append(now - newest_js)
        stopped = stop_js_at is not None and now >= stop_js_at
        if now + 1e-9 >= js_next:        # a timer fires once however late it is
            if not stopped:
                pending.append((wall + js_delay, 'js', now))
            js_next += js_period * max(1, math.floor((now - js_next) / js_period + 1e-9) + 1)
        if now + 1e-9 >= cam_next:
            if js_newest is not None:
                pending.append((wall + cam_delay, 'cam', js_newest))
            cam_next += cam_period * max(1, math.floor((now - cam_next) / cam_period + 1e-9) + 1)
        wall += 1e-5                      # publishing the clock takes a little time
    return {'wall': wall, 'leads': leads, 'frames': frames, 'stalled': set(pacer.stalls)}


def test_the_clock_runs_ahead_of_no_source_by_more_than_its_lead():
    pacer = ClockPacer(start=0.0, wall_start=0.0, step=0.01, max_lead=0.02,
                       stall_timeout=3.0, topics=['/js', '/cam'])
    run = _simulate(pacer, until=5.0)
    assert pacer.time >= 5.0 and not run['stalled']
    # lead + the source's period + the step it may take past it
    assert max(run['leads']) <= 0.02 + 0.01 + 0.01 + 1e-9
    # it ran faster than real time (the nodes take a few ms per 10 ms and 33 ms of clock)
    assert pacer.time / run['wall'] > 1.0
    # every camera period produced a frame: about 30 per simulated second
    assert run['frames'] >= 0.9 * 30 * 5.0


def test_derived_topics_need_the_larger_lead_or_the_clock_waits_for_itself():
    """The same graph, with the camera's images taken as stamped by their publisher's clock:
    they lag it by the joint state's age, and the clock stalls on them (the reason for
    ``derived_lead``)."""
    pacer = ClockPacer(start=0.0, wall_start=0.0, step=0.01, max_lead=0.0,
                       stall_timeout=0.5, topics=['/js', '/cam'])
    original = pacer.observe
    pacer.observe = lambda topic, wall, stamp, source=False: original(topic, wall, stamp, True)
    run = _simulate(pacer, until=2.0, max_wall=5.0)
    assert '/cam' in run['stalled']


def test_a_silent_source_holds_the_clock_until_it_stalls_then_real_time():
    pacer = ClockPacer(start=0.0, wall_start=0.0, step=0.01, max_lead=0.02,
                       stall_timeout=0.5, topics=['/js', '/cam'])
    run = _simulate(pacer, until=3.0, stop_js_at=1.0, max_wall=10.0)
    assert '/js' in run['stalled']
    # held at the last stamp + lead + period for the stall timeout, then one step per
    # 0.01 s of wall (real time): the clock cannot have run faster than that since
    held_until = 1.0 + 0.02 + 0.01 + 0.01
    assert run['wall'] >= 0.5 + (3.0 - held_until) * 0.999


def test_the_real_time_factor_caps_the_clock():
    pacer = ClockPacer(start=0.0, wall_start=0.0, step=0.01, real_time_factor=2.0)
    wall = 0.0
    while pacer.time < 4.0:
        wait = pacer.wait(wall)
        if wait > 0:
            wall += wait
            continue
        pacer.advance(wall)
        assert pacer.time <= 2.0 * wall + 0.01 + 1e-9
    assert pacer.real_time_factor_since(wall) == pytest.approx(2.0, rel=0.01)


def test_messages_from_before_the_clock_started_do_not_pace_it():
    pacer = ClockPacer(start=1000.0, wall_start=0.0, step=0.01, max_lead=0.0,
                       topics=['/js'])
    pacer.observe('/js', 0.0, 0.0, source=True)     # stamped before the first /clock
    assert pacer.unpaced() == ['/js'] and pacer.blocking(0.0) == []


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match='step'):
        ClockPacer(start=0.0, wall_start=0.0, step=0.0)
    with pytest.raises(ValueError, match='real_time_factor'):
        ClockPacer(start=0.0, wall_start=0.0, real_time_factor=-1.0)


def test_the_node_publishes_a_clock_held_back_by_a_silent_source(graph):
    """Over DDS: /clock advances while a paced joint-state topic keeps up with it and stops
    within its lead of that topic's last stamp when the topic falls silent."""
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    from eye_arm_nodes.nodes.sim_clock import SimClock

    clock = graph.add(SimClock, parameter_overrides=[
        Parameter('pace_topics', Parameter.Type.STRING_ARRAY, ['/arm/joint_states']),
        Parameter('stamped_topics', Parameter.Type.STRING_ARRAY, ['/arm/joint_states']),
        Parameter('max_lead', Parameter.Type.DOUBLE, 0.02),
        Parameter('stall_timeout', Parameter.Type.DOUBLE, 60.0)])
    times = []
    graph.probe.create_subscription(Clock, '/clock', lambda m: times.append(
        m.clock.sec + 1e-9 * m.clock.nanosec), 100)
    pub = graph.probe.create_publisher(JointState, '/arm/joint_states', 10)
    publishing = [True]
    stamps = []

    def tick():
        if publishing[0] and times:
            msg = JointState()
            ns = round(times[-1] * 1e9)
            msg.header.stamp.sec, msg.header.stamp.nanosec = ns // 10**9, ns % 10**9
            pub.publish(msg)
            stamps.append(times[-1])
    graph.probe.create_timer(0.005, tick)
    assert graph.spin_until(lambda: len(times) > 200, timeout=30.0)
    assert all(b >= a for a, b in zip(times, times[1:], strict=False))   # never backwards
    publishing[0] = False
    graph.spin_until(lambda: False, timeout=1.0)
    topic = '/arm/joint_states'
    # held: at most the lead and the topic's period past its last stamp, and the step taken
    assert times[-1] - stamps[-1] <= 0.02 + clock.pacer.period(topic) + 0.01 + 1e-6
    assert clock.pacer.blocking(time.monotonic()) == [topic]


def test_the_report_gives_each_steps_simulated_time_and_real_time_factor(tmp_path):
    from eye_arm_nodes.report.run_report import (
        RunRecord,
        load_record,
        real_time_factors,
        save_record,
        timings_table,
    )
    record = RunRecord('2d', tmp_path, tmp_path / 'memory' / 'gen-000001', None,
                       timings={'start-up': 2.0, 'watch': 10.0, 'follow': 15.0,
                                'total': 30.0},
                       clock='sim', sim_timings={'watch': 50.0, 'follow': 15.0})
    factors = real_time_factors(record)
    assert factors == pytest.approx({'watch': 5.0, 'follow': 1.0, 'total': 65.0 / 25.0})
    lines = timings_table(record)
    assert '| watch | 10.0 | 50.0 | 5.00 |' in lines
    assert '| start-up | 2.0 | | |' in lines          # before the clock: wall time only
    assert '| total | 30.0 | 65.0 | 2.17 |' in lines
    assert any('a real-time factor of 2.60' in line for line in lines)
    save_record(record)                              # and back from run.json
    again = load_record(tmp_path)
    assert (again.clock, again.sim_timings) == ('sim', record.sim_timings)
    wall = RunRecord('2d', tmp_path, tmp_path, None, timings={'watch': 57.0})
    assert 'The graph ran in real time (the wall clock).' in timings_table(wall)
    assert real_time_factors(wall) == {}
