"""The graph split across two network namespaces (issue 8, item 5).

Two network namespaces are made on this machine and joined by a veth pair with addresses of
their own (10.213.N.1/24 and 10.213.N.2/24, made here and removed afterwards). The robot's
side (rtx_driver, master_arm and both cameras) runs in one, the brain's side (eye_arm_neuron,
TINMAN) and the scenario's client in the other. DDS discovery is set up for it as a user of
two hosts would: ``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` and ``ROS_STATIC_PEERS`` naming the
other host, with UDPv4 as the only transport (``FASTDDS_BUILTIN_TRANSPORTS``), so that no
shared memory short-cuts the network. The short scenario (watch 12 poses, train the fuzzy
model, evaluate on the 3 held-out poses) must give the same result as the same parts
started on one host with localhost discovery.

What must be the same is what the graph learned from: the examples the neuron stored
(saved by the client at the end). Both runs watch the same seeded poses and the simulated
person makes the same seeded imitation errors, so the commands must be equal, and the eyes
differ only in when each image was taken after the person came to rest (within 0.02 rad/s
for 0.15 s: 3 mrad, 1.5 mm at the hand, under a pixel of about 2 mm). An edge of the arm that
moves by less than a pixel changes at most one row or column of a cell's 16 x 16 pixels, so
each eye cell may differ by up to 1/16 (:data:`EYE_TOLERANCE`). The models' errors are
printed, not compared: on 3 held-out poses a MAX-MIN model's error jumps with such
differences (one run: elbow test RMSE 0.163 split, 0.151 on one host, from equal counts).

Needs root (``ip netns add``); skipped with the reason where that is refused.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys

import numpy as np
import pytest

from eye_arm_nodes.testing import graph_harness as harness

pytestmark = [pytest.mark.system, pytest.mark.long(rank=5)]

PART = Path(__file__).resolve().parent / 'fixtures' / 'faults' / 'graph_part.py'
ROBOT = ['rtx_driver', 'master_arm', 'human_overhead', 'apprentice_overhead']
BRAIN = ['eye_arm_neuron', 'tinman']
EYE_TOLERANCE = 1.0 / 16.0
TAG = f'{os.getpid() % 10000}'
NETS = (f'appr{TAG}a', f'appr{TAG}b')
SUBNET = f'10.213.{os.getpid() % 250}'
ADDRS = (f'{SUBNET}.1', f'{SUBNET}.2')


def ip(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(['ip', *args], capture_output=True, text=True, timeout=30)


@pytest.fixture(scope='module')
def namespaces():
    if shutil.which('ip') is None:
        pytest.skip('the ip command (iproute2) is not installed')
    made = ip('netns', 'add', NETS[0])
    if made.returncode != 0:
        pytest.skip(f'ip netns add was refused ({made.stderr.strip()}); needs root')
    try:
        steps = [('netns', 'add', NETS[1]),
                 ('link', 'add', f'v{TAG}a', 'netns', NETS[0], 'type', 'veth', 'peer',
                  'name', f'v{TAG}b', 'netns', NETS[1])]
        for ns, dev, addr in ((NETS[0], f'v{TAG}a', ADDRS[0]), (NETS[1], f'v{TAG}b', ADDRS[1])):
            steps += [('-n', ns, 'addr', 'add', f'{addr}/24', 'dev', dev),
                      ('-n', ns, 'link', 'set', dev, 'up', 'multicast', 'on'),
                      ('-n', ns, 'link', 'set', 'lo', 'up'),
                      ('-n', ns, 'route', 'add', '224.0.0.0/4', 'dev', dev)]
        for step in steps:
            result = ip(*step)
            if result.returncode != 0:
                pytest.skip(f'ip {" ".join(step)} failed: {result.stderr.strip()}')
        ping = subprocess.run(['ip', 'netns', 'exec', NETS[0], 'ping', '-c', '1', '-W', '2',
                               ADDRS[1]], capture_output=True, text=True, timeout=30)
        if ping.returncode != 0 and shutil.which('ping'):
            pytest.fail(f'the namespaces do not reach each other: {ping.stdout}{ping.stderr}')
        yield NETS
    finally:
        for ns in NETS:
            ip('netns', 'del', ns)


def run_scenario(run_dir: Path, env: dict, prefixes: tuple[list[str], list[str]]) -> dict:
    """Start the robot's and the brain's parts, run the client beside the brain."""
    run_dir.mkdir(parents=True, exist_ok=True)
    parts = []
    try:
        for name, (prefix, keys) in {'robot': (prefixes[0], ROBOT),
                                     'brain': (prefixes[1], BRAIN)}.items():
            parts.append(subprocess.Popen(
                [*prefix, sys.executable, str(PART), 'nodes', str(run_dir / name), *keys],
                env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                start_new_session=True))
        client = subprocess.run([*prefixes[1], sys.executable, str(PART), 'client',
                                 str(run_dir)], env=env, capture_output=True, text=True,
                                timeout=600)
        lines = [ln for ln in client.stdout.splitlines() if ln.startswith('{')]
        assert client.returncode == 0 and lines, client.stdout[-3000:] + client.stderr[-3000:]
        return json.loads(lines[-1])
    finally:
        for proc in parts:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGTERM)
        for proc in parts:
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=10)


def test_the_split_graph_gives_the_one_host_result(namespaces, tmp_path):
    base = dict(os.environ, PYTHONUNBUFFERED='1', MUJOCO_GL=os.environ.get('MUJOCO_GL', 'egl'))
    with harness.ros_domain(5) as domain:
        local_env = dict(base, ROS_DOMAIN_ID=domain, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        local = run_scenario(tmp_path / 'one_host', local_env, ([], []))
        split_env = dict(base, ROS_DOMAIN_ID=domain, ROS_AUTOMATIC_DISCOVERY_RANGE='SUBNET',
                         ROS_STATIC_PEERS=';'.join(ADDRS), FASTDDS_BUILTIN_TRANSPORTS='UDPv4')
        split = run_scenario(tmp_path / 'two_hosts', split_env,
                             (['ip', 'netns', 'exec', namespaces[0]],
                              ['ip', 'netns', 'exec', namespaces[1]]))
    print(f'\n[distribution] one host: {local["n_train"]}+{local["n_test"]} examples, test '
          f'RMSE {[round(v, 4) for v in local["test_rmse"]]}; two namespaces '
          f'({ADDRS[0]} <-> {ADDRS[1]}): {split["n_train"]}+{split["n_test"]}, test RMSE '
          f'{[round(v, 4) for v in split["test_rmse"]]} (normalised units)')
    assert (split['n_train'], split['n_test']) == (local['n_train'], local['n_test'])
    from eye_arm_nodes.cores.memory import ExampleMemory
    memories = [ExampleMemory.load(Path(run['saved']) / 'examples.npz') for run in (split, local)]
    for which in ('train', 'test'):
        (eyes_split, commands_split), (eyes_local, commands_local) = (
            m.arrays(which) for m in memories)
        np.testing.assert_array_equal(commands_split, commands_local)
        difference = np.abs(eyes_split - eyes_local).max(initial=0.0)
        print(f'[distribution] {which}: {len(eyes_split)} examples, commands equal, largest '
              f'eye difference {difference:.4f} (at most {EYE_TOLERANCE:.4f})')
        assert difference <= EYE_TOLERANCE, (which, difference)
