"""Restarts during follow (issue 8, item 4).

The whole 2D graph runs as processes, with respawn and warm spares on (``bringup
--respawn``); TINMAN learns from a few watched poses, sleeps (saves) and follows the master's
demonstration. Then the rtx_driver, the master's camera and the neuron are each killed with
SIGKILL twice:

- *cold*: the graph kills it and starts a new process (``restart(..., use_spare=False)``),
  which imports rclpy, numpy and MuJoCo first;
- *respawn*: the test kills it from outside, as a crash would; the graph's supervisor sees it
  die and starts its warm spare, which has done those imports already.

Either way the new process must rejoin and following resume. The time from the kill to the
first command (or, for the driver, the first accepted command) of the restarted chain is
measured and printed against the 2 s goal.

The assertion on that time is a functional deadline, not a speed test: a start on 2 CPU cores
shared with other jobs varies several-fold with their load, so the deadline is 5 x the 2 s
goal; the printed figures say whether the goal is met. Finally a restarted TINMAN must wake
with its memories (its age and examples).

Two things make the restart quick and clean, and are checked here: the restarted process
takes a fresh DDS participant index (the graph holds the dead one's ports for a while, see
``eye_arm_nodes.supervision.dds_ports``), and the shared-memory segment the killed process left in
/dev/shm is removed by the graph (``eye_arm_nodes.supervision.fastdds_shm``).
"""
from __future__ import annotations

import os
from pathlib import Path
import signal
import time

import pytest

from eye_arm_nodes.supervision.process_graph import RESPAWN_MIN_UPTIME  # noqa: E402
from eye_arm_nodes.testing import graph_harness as harness

pytestmark = [pytest.mark.system, pytest.mark.long(rank=4)]

GOAL = 2.0
DEADLINE = 5 * GOAL
RESULTS: dict[str, float] = {}
UP: dict[str, float | None] = {}
#: the Fast DDS data segments (/dev/shm) of the processes the tests killed
KILLED_SEGMENTS: list[Path] = []


def own_shm_segments(pid: int) -> list[Path]:
    """The shared-memory data segments a process owns: those whose lock file it holds open."""
    fd_dir = Path(f'/proc/{pid}/fd')
    found = []
    for fd in fd_dir.iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        name = Path(target).name
        if target.startswith('/dev/shm/fast') and name.endswith('_el') and 'port' not in name:
            found.append(Path(target[:-len('_el')]))
    return found


@pytest.fixture(scope='module')
def following(tmp_path_factory):
    from apprentice_msgs.msg import ArmCommand

    from eye_arm_nodes.job.graph_client import GraphClient
    run_dir = tmp_path_factory.mktemp('restarts')
    memory = run_dir / 'memory'
    with harness.ros_domain(3):
        overrides = {**harness.QUICK_OVERRIDES,
                     'rtx_driver': {'status_rate': 20.0},
                     'eye_arm_neuron': {'memory_dir': str(memory)}}
        graph = harness.start_graph(run_dir, harness.NODES_2D, overrides, str(memory),
                                    respawn=True)
        client = GraphClient('restarts_probe')
        try:
            for key, fqn in harness.FQN_2D.items():
                harness.wait_until(lambda f=fqn: harness.node_answers(client, f, 5.0),
                                   harness.STARTUP_TIMEOUT, f'{key} to answer', graph=graph)
            harness.learn_and_sleep(client, graph)
            harness.start_following(client, graph)
            commands = harness.TopicLog(client, ArmCommand, '/apprentice/command')
            harness.wait_until(lambda: len(commands.messages) > 20, 60.0,
                               'TINMAN to follow', client=client, graph=graph)
            yield {'graph': graph, 'client': client, 'run_dir': run_dir, 'memory': memory,
                   'commands': commands, 'started': {}}
        finally:
            client.close()
            graph.stop()


def _wall_now() -> float:
    return time.time()


def restart_and_time(env, key: str, how: str) -> float:
    """Kill ``key`` and have it started again; seconds until following has resumed.

    ``how`` is ``cold`` (the graph kills it and starts a new process) or ``respawn`` (killed
    from outside; the supervisor starts its warm spare).
    """
    from apprentice_msgs.msg import ArmCommand

    from eye_arm_nodes.nodes.conversions import stamp_to_seconds
    c, graph = env['client'], env['graph']
    # the neuron's commands carry the time of the image they came from
    fresh: list[float] = []
    sub = c.node.create_subscription(
        ArmCommand, '/eye_arm/master_command',
        lambda m: fresh.append(stamp_to_seconds(m.header.stamp)), 50)
    spare = None
    if how == 'respawn':
        harness.wait_until(lambda: graph.spare_pid(key) is not None, 60.0,
                           f'the warm spare of {key}', client=c, graph=graph)
        spare = graph.spare_pid(key)
        # a node that dies sooner than this after its start is not respawned (it could not
        # start): let the one started by the cold restart run that long
        c.spin_for(max(0.0, RESPAWN_MIN_UPTIME + 0.5 -
                       (time.monotonic() - env['started'].get(key, 0.0))))
    c.spin_for(0.5)
    old_pid = graph.pid(key)
    old_ports = graph.ports(key)
    segments = own_shm_segments(old_pid)
    assert segments and all(s.exists() for s in segments)
    KILLED_SEGMENTS.extend(segments)
    t_kill_wall, t_kill = _wall_now(), time.monotonic()
    if how == 'cold':
        graph.restart(key, use_spare=False)
        pid = graph.pid(key)
    else:
        os.killpg(graph.pid(key), signal.SIGKILL)
        pid = spare    # what the supervisor starts
    # until the supervisor has respawned it the killed node counts as dead: no graph check
    watch = graph if how == 'cold' else None
    if key == 'rtx_driver':
        # the new driver's counters start from 0: resumed when it accepts commands again
        c.driver_status = {}
        # a status in flight from the killed driver must not count
        harness.wait_until(lambda: c.driver_status.get('accepted', 0) > 0 and
                           c.driver_status.get('pid') == pid, 60.0,
                           'the new driver to accept commands', client=c, graph=watch,
                           poll=0.01)
    else:
        # resumed when an image taken after the kill has become an apprentice command
        def resumed():
            after = [t for t in fresh if t > t_kill_wall]
            return bool(after) and env['commands'].count_since(t_kill) > 0 and \
                env['commands'].times[-1] > t_kill
        harness.wait_until(lambda: any(t > t_kill_wall for t in fresh), 60.0,
                           f'a command from an image after the {key} restart', client=c,
                           graph=watch, poll=0.01)
        harness.wait_until(resumed, 10.0, 'TINMAN to send it on', client=c, graph=watch,
                           poll=0.01)
    elapsed = time.monotonic() - t_kill
    env['started'][key] = t_kill
    c.node.destroy_subscription(sub)
    assert graph.pid(key) == pid and graph.dead() == []
    # a fresh participant index: none of the killed process's DDS ports
    assert old_ports, f'the graph read no DDS ports of {key} before the kill'
    harness.wait_until(lambda: bool(graph.ports(key)), 30.0, f'the ports of the new {key}',
                       client=c, graph=graph)
    assert not graph.ports(key) & old_ports, (sorted(old_ports), sorted(graph.ports(key)))
    RESULTS[f'{key} {how}'] = elapsed
    UP[f'{key} {how}'] = up_after(env['run_dir'], key, t_kill_wall)
    return elapsed


def up_after(run_dir, key: str, t_kill_wall: float) -> float | None:
    """Seconds from the kill to the restarted process's first log line (its start-up)."""
    import re

    text = harness.log_text(run_dir, key)
    last = text.rsplit('--- started pid', 1)[-1]
    match = re.search(r'\[(?:INFO|WARN)\] \[(\d+\.\d+)\]', last)
    return float(match.group(1)) - t_kill_wall if match else None


@pytest.mark.parametrize('how', ['cold', 'respawn'])
@pytest.mark.parametrize('key', ['rtx_driver', 'human_overhead', 'eye_arm_neuron'])
def test_following_resumes_after_a_restart(following, key, how):
    elapsed = restart_and_time(following, key, how)
    what = ('killed and started cold' if how == 'cold' else
            'killed from outside and respawned from its warm spare')
    up = UP[f'{key} {how}']
    print(f'\n[restarts] {key}: {what}, following resumed after {elapsed:.2f} s '
          f'(goal {GOAL:.0f} s: {"met" if elapsed <= GOAL else "NOT met"}); its process '
          f'logged its first line after {float("nan") if up is None else up:.2f} s')
    assert elapsed <= DEADLINE
    assert following['client'].state.behaviour == 'follow'


def test_a_restarted_tinman_wakes_with_its_memories(following):
    c, graph = following['client'], following['graph']
    age = c.state.age
    n_train, n_test = c.state.n_train, c.state.n_test
    assert age >= 1 and n_train > 0
    graph.restart('tinman')
    c.state = None
    harness.wait_until(lambda: c.state is not None and 'awake with memories' in c.state.status,
                       60.0, 'the restarted TINMAN to wake', client=c, graph=graph)
    assert (c.state.age, c.state.n_train, c.state.n_test) == (age, n_train, n_test)
    assert c.state.model_kind == 'maxmin_mbms'
    # and it can follow again at once
    harness.start_following(c, graph)
    t0 = time.monotonic()
    harness.wait_until(lambda: following['commands'].count_since(t0) > 5, 30.0,
                       'the woken TINMAN to follow', client=c, graph=graph)
    print('\n[restarts] summary: ' + ', '.join(f'{k} {v:.2f} s' for k, v in RESULTS.items())
          + f'; tinman woke with age {age}, {n_train}+{n_test} examples')


def test_the_killed_processes_left_no_shared_memory(following):
    assert len(KILLED_SEGMENTS) >= 6
    harness.wait_until(lambda: not any(s.exists() for s in KILLED_SEGMENTS), 30.0,
                       'the graph to remove the killed processes\' shared-memory segments',
                       client=following['client'], graph=following['graph'])
    print(f'\n[restarts] the {len(KILLED_SEGMENTS)} shared-memory segments of the killed '
          'processes are gone from /dev/shm')
