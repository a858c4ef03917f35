"""Safety of the apprentice under a flood of random and malformed commands (issue 8, item 1).

A real ``rtx_driver`` process receives 10 000 commands on the real ``/apprentice/command``
topic: commands inside the safe envelope, on its edges, outside it (slightly, far, huge),
NaN and inf in any field, and a ``z`` that the 2D arm must ignore. From what the driver
publishes (``/apprentice/joint_states`` and the JSON counters on
``/apprentice/driver_status``) the test checks that

* no joint ever left its range (:meth:`rtx_sim.World.joint_limits`),
* no joint moved faster than its speed limit (:meth:`rtx_sim.World.velocity_limits`) beyond
  the actuators' tracking tolerance (see :data:`SPEED_TOLERANCE`),
* every command was counted, and exactly as accepted or refused (by reason) as an
  independent classification of the sent commands says,
* refusals were logged, and the watchdog held the arm when the flood stopped.
"""
from __future__ import annotations

import time

import numpy as np
import pytest

from eye_arm_nodes.testing import graph_harness as harness

pytestmark = pytest.mark.system

N_COMMANDS = 10_000
#: Commands sent before waiting for the driver to count them (its queue holds 200).
CHUNK = 150
#: Position tolerance on the joint ranges (rad, m). Targets are clipped into the ranges and
#: the set-points never leave them; the PD-driven joint can overshoot a set-point that stops
#: at a range's end by a few thousandths of a radian before it settles.
POSITION_TOLERANCE = 5e-3
#: Speed tolerance, as a fraction of each limit. The drives move their set-points at most at
#: the limit, and the joints follow through a position servo that overshoots a ramp which
#: starts or reverses at once: about 1.3 x the limit under such a flood (measured in
#: src/eye_arm_nodes/test/test_safety_core.py). So the driver feeds the drives a reference
#: shaped to 0.9 x the limit with limited acceleration (safety.MotionShaper); the servo
#: tracks that smooth reference within a few percent of its speed. 5 % above the limit
#: itself leaves that margin and still fails an unshaped drive by far.
SPEED_TOLERANCE = 0.05


def random_commands(rng: np.random.Generator, n: int, low: np.ndarray, high: np.ndarray):
    """Return ``(shoulder, elbow, z, use_z)`` arrays mixing every kind of command."""
    kind = rng.choice(6, size=n, p=[0.35, 0.1, 0.2, 0.05, 0.15, 0.15])
    cmd = np.empty((n, 2))
    inside = rng.uniform(low, high, size=(n, 2))
    cmd[:] = inside
    edge = np.where(rng.random((n, 2)) < 0.5, low, high)             # exactly on the edges
    cmd[kind == 1] = edge[kind == 1]
    outside = rng.uniform(-2.0, 3.0, size=(n, 2))                    # anywhere, mostly out
    cmd[kind == 2] = outside[kind == 2]
    sign = np.where(rng.random((n, 2)) < 0.5, -1.0, 1.0)
    cmd[kind == 3] = (sign * 10.0 ** rng.uniform(0, 300, size=(n, 2)))[kind == 3]  # huge
    for k, value in ((4, np.nan), (5, np.inf)):
        rows = np.flatnonzero(kind == k)
        col = rng.integers(0, 2, size=rows.size)
        cmd[rows, col] = value * np.where(rng.random(rows.size) < 0.5, -1, 1)
    z = rng.choice([0.5, np.nan, np.inf, -7.0], size=n)
    use_z = rng.random(n) < 0.3
    return cmd[:, 0], cmd[:, 1], z, use_z


def classify(shoulder, elbow, low, high):
    """Independent expectation: (accepted, refused_non_finite, refused_envelope) counts."""
    c = np.column_stack([shoulder, elbow])
    finite = np.all(np.isfinite(c), axis=1)
    with np.errstate(invalid='ignore'):
        inside = np.all((c >= low) & (c <= high), axis=1)
    return int(np.sum(finite & inside)), int(np.sum(~finite)), int(np.sum(finite & ~inside))


def test_classify_counts_by_hand():
    low, high = np.array([0.1, 0.2]), np.array([0.7, 1.0])
    s = np.array([0.1, 0.7, 0.5, np.nan, 0.5, 0.0999, -np.inf])
    e = np.array([0.2, 1.0, 1.0001, 0.5, np.inf, 0.5, 0.5])
    assert classify(s, e, low, high) == (2, 3, 2)


@pytest.fixture(scope='module')
def driver(tmp_path_factory):
    from eye_arm_nodes.job.graph_client import GraphClient

    run_dir = tmp_path_factory.mktemp('safety')
    with harness.ros_domain(1):
        graph = harness.start_graph(run_dir, ['rtx_driver'],
                                    {'rtx_driver': {'status_rate': 50.0}})
        client = GraphClient('safety_probe')
        try:
            harness.wait_until(lambda: harness.node_answers(client, '/apprentice/rtx_driver',
                                                            5.0),
                               harness.STARTUP_TIMEOUT, 'the driver to answer', graph=graph)
            yield graph, client, run_dir
        finally:
            client.close()
            graph.stop()


def _parameters(client, names):
    from rcl_interfaces.srv import GetParameters

    result = client.call(GetParameters, '/apprentice/rtx_driver/get_parameters',
                         GetParameters.Request(names=names), 30.0)
    return [np.array(v.double_array_value) for v in result.values]


def test_no_command_ever_leaves_the_limits(driver):
    from apprentice_msgs.msg import ArmCommand
    from sensor_msgs.msg import JointState

    from rtx_sim import World

    graph, client, run_dir = driver
    low, high = _parameters(client, ['envelope_low', 'envelope_high'])
    assert low.shape == (2,) and high.shape == (2,)
    with World('scene_2d') as world:
        limits = world.joint_limits('apprentice')
        vmax = world.velocity_limits('apprentice')
        names = world.joint_names('apprentice')

    states = harness.TopicLog(client, JointState, '/apprentice/joint_states')
    pub = client.node.create_publisher(ArmCommand, '/apprentice/command', 1000)
    harness.wait_until(lambda: pub.get_subscription_count() > 0 and len(states.messages) > 5,
                       60.0, 'the driver to subscribe and publish', client=client)
    base = dict(client.driver_status)
    harness.wait_until(lambda: client.driver_status, 10.0, 'driver_status', client=client)
    base = dict(client.driver_status)

    rng = np.random.default_rng(8)
    shoulder, elbow, z, use_z = random_commands(rng, N_COMMANDS, low, high)
    expected = classify(shoulder, elbow, low, high)
    assert min(expected) > 500, expected  # every kind is well represented
    def counted(n):
        s = client.driver_status
        return s.get('accepted', 0) + s.get('refused', 0) - base['accepted'] - \
            base['refused'] >= n

    t_start = time.monotonic()
    for i in range(N_COMMANDS):
        pub.publish(ArmCommand(shoulder=float(shoulder[i]), elbow=float(elbow[i]),
                               z=float(z[i]), use_z=bool(use_z[i])))
        if i % CHUNK == CHUNK - 1 or i == N_COMMANDS - 1:
            # flow control: the next chunk goes when the driver has counted this one, so
            # that its command queue (200) never overflows however busy the machine is
            try:
                harness.wait_until(lambda n=i + 1: counted(n), 20.0,
                                   f'the driver to count {i + 1} commands', client=client,
                                   poll=0.01)
            except AssertionError as exc:
                raise AssertionError(f'{exc}: status {client.driver_status}, before '
                                     f'{base}') from None
    flood = time.monotonic() - t_start
    # let the watchdog expire (0.5 s) and the arm come to rest
    harness.wait_until(lambda: client.driver_status.get('watchdog_expirations', 0) >
                       base.get('watchdog_expirations', 0), 10.0, 'the watchdog to expire',
                       client=client)
    client.spin_for(1.0)
    status = client.driver_status
    got = (status['accepted'] - base['accepted'],
           status['refused_non_finite'] - base['refused_non_finite'],
           status['refused_envelope'] - base['refused_envelope'])
    assert status['refused_shape'] == base['refused_shape']
    assert got == expected, f'counted {got}, expected (accepted, non-finite, envelope) ' \
                            f'{expected}'

    index = None
    q_all, v_all = [], []
    for msg in states.messages:
        index = index or [list(msg.name).index(n) for n in names]
        q_all.append([msg.position[i] for i in index])
        v_all.append([msg.velocity[i] for i in index])
    q, v = np.array(q_all), np.array(v_all)
    assert len(q) > 50 * flood * 0.5, 'too few joint states to judge'
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(v))
    below = limits[:, 0] - q
    above = q - limits[:, 1]
    worst_pos = float(max(below.max(), above.max()))
    speed_ratio = np.abs(v) / vmax
    worst = float(speed_ratio.max())
    moved = np.ptp(q, axis=0)
    print(f'\n[safety] {N_COMMANDS} commands in {flood:.1f} s; counted {got} '
          f'(accepted, refused non-finite, refused envelope) = expected; '
          f'{len(q)} joint states: worst excursion past a limit {worst_pos:.2e} (rad or m), '
          f'highest speed {worst:.3f} x its limit; joints moved {np.round(moved, 3)}')
    assert worst_pos <= POSITION_TOLERANCE
    assert worst <= 1.0 + SPEED_TOLERANCE
    assert moved[names.index('apprentice_shoulder')] > 0.05, 'the arm never moved: no test'
    log = harness.log_text(run_dir, 'rtx_driver')
    assert 'refused command (' in log and 'NaN or inf' in log and 'outside the safe envelope' \
        in log
    assert 'watchdog: no command for' in log
    assert graph.dead() == []
