"""Soak: follow for a long time (issue 8, item 6).

The whole 2D graph runs as processes; TINMAN learns from a few watched poses and follows the
master, which demonstrates again and again. Over the soak, per window of
:data:`WINDOW` seconds, the test records each node's resident memory (``VmRSS``), the
commands TINMAN sent and the master readings the neuron made. It checks what a leak or a
hang would break, whatever the speed of the machine:

* no node's resident memory grew by 5 % or more from the first window to the last (the
  first minute of a Python process includes its warm-up: imports finish, caches fill; the
  baseline is taken after :data:`WARMUP` seconds of following);
* the loop never stalls: every window has apprentice commands, TINMAN is still following
  at the end and no node died;
* nothing piles up: TINMAN's repeat buffer stays at most ``repeat_max`` long (and a queue
  that grew in a node would show in its resident memory).

The loop rate and the image-to-command latency per window are printed, not asserted: on two
shared cores they follow whatever else runs. Speed is measured in ``bench/bench_graph.py``.

The normal suite soaks for 30 s; ``--run-slow`` for 10 minutes.
"""
from __future__ import annotations

from pathlib import Path
import time

import numpy as np
import pytest

from eye_arm_nodes.testing import graph_harness as harness

pytestmark = [pytest.mark.system, pytest.mark.long(rank=4)]

WINDOW = 5.0
WARMUP = 5.0
REPEAT_MAX = 300


def rss_kib(pid: int) -> int:
    """Resident memory of a process (KiB) from /proc."""
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1])
    raise ValueError(f'no VmRSS for pid {pid}')


@pytest.fixture(scope='module')
def soak_graph(tmp_path_factory):
    from eye_arm_nodes.job.graph_client import GraphClient
    run_dir = tmp_path_factory.mktemp('soak')
    memory = run_dir / 'memory'
    with harness.ros_domain(4):
        overrides = {'tinman': {**harness.QUICK_OVERRIDES['tinman'],
                                'repeat_max': REPEAT_MAX}}
        graph = harness.start_graph(run_dir, harness.NODES_2D, overrides, str(memory))
        client = GraphClient('soak_probe')
        try:
            for key, fqn in harness.FQN_2D.items():
                harness.wait_until(lambda f=fqn: harness.node_answers(client, f, 5.0),
                                   harness.STARTUP_TIMEOUT, f'{key} to answer', graph=graph)
            harness.learn_and_sleep(client, graph)
            yield {'graph': graph, 'client': client, 'run_dir': run_dir}
        finally:
            client.close()
            graph.stop()


def soak(env, seconds: float) -> None:
    from apprentice_msgs.msg import ArmCommand

    from eye_arm_nodes.nodes.conversions import stamp_to_seconds
    graph, c = env['graph'], env['client']
    images: list[float] = []
    sub = c.node.create_subscription(
        ArmCommand, '/eye_arm/master_command',
        lambda m: images.append(stamp_to_seconds(m.header.stamp)), 100)
    cmds = harness.TopicLog(c, ArmCommand, '/apprentice/command', qos=100, keep=5000)
    harness.start_following(c, graph)

    def keep_demonstrating():
        if c.master_status.get('mode') == 'hold':
            c.set_master_mode('demonstrate', 'wave')

    c.spin_for(WARMUP)
    windows = []
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        t0, n0 = time.monotonic(), len(cmds.messages)
        stamps_before = len(images)
        while time.monotonic() < t0 + WINDOW:
            c.spin_for(0.2)
            keep_demonstrating()
        span = time.monotonic() - t0
        new = [m for m, t in zip(cmds.messages, cmds.times, strict=True) if t > t0]
        image_times = np.array(sorted(images[max(stamps_before - 50, 0):]))
        lat = []
        for m in new:
            t_cmd = stamp_to_seconds(m.header.stamp)
            k = int(np.searchsorted(image_times, t_cmd, side='right')) - 1
            if k >= 0:
                lat.append(t_cmd - image_times[k])
        del images[:max(len(images) - 200, 0)]
        rss = {key: rss_kib(graph.pid(key)) for key in harness.NODES_2D}
        windows.append({'rate': len(new) / span, 'latency': float(np.median(lat)) if lat
                        else float('nan'), 'rss': rss, 'n_repeat': c.state.n_repeat,
                        'count': len(cmds.messages) - n0})
    c.node.destroy_subscription(sub)
    c.node.destroy_subscription(cmds.sub)
    assert graph.dead() == []
    assert c.state.behaviour == 'follow'

    rates = np.array([w['rate'] for w in windows])
    lats = np.array([w['latency'] for w in windows])
    growth = {key: windows[-1]['rss'][key] / windows[0]['rss'][key] - 1.0
              for key in harness.NODES_2D}
    print(f'\n[soak] {seconds:.0f} s of following in {len(windows)} windows of {WINDOW:.0f} s: '
          f'rate {rates.min():.1f}..{rates.max():.1f} Hz (median {np.median(rates):.1f}); '
          f'median latency first {lats[0] * 1e3:.1f} ms, last {lats[-1] * 1e3:.1f} ms; '
          f'RSS growth ' + ', '.join(f'{k} {v * 100:+.2f} %' for k, v in growth.items())
          + f'; repeat buffer {windows[-1]["n_repeat"]} (max {REPEAT_MAX})')
    assert len(windows) >= 3
    assert all(v < 0.05 for v in growth.values()), growth
    assert all(w['count'] > 0 for w in windows), [w['count'] for w in windows]
    assert all(w['n_repeat'] <= REPEAT_MAX for w in windows)


def test_soak_short(soak_graph):
    soak(soak_graph, 30.0)


@pytest.mark.slow
def test_soak_ten_minutes(soak_graph):
    soak(soak_graph, 600.0)
