"""Faults across the whole main job (issue 22, item 4): ``apprentice_scenario --faults``.

A reduced run (30 poses, 4 held out, the RBF model) with a node killed every 5-10 s of wall
time: the seed is the first whose schedule (:func:`eye_arm_nodes.job.faults.fault_schedule`,
the injector's own) kills the neuron and TINMAN first, both within 12 s, so that those two
faults happen during the watch. The job must complete, store every example asked, and
its report must list each fault. The resume times are printed (``[faults]`` lines with
``-s``), not asserted: they depend on the machine's load.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess

import pytest

from eye_arm_nodes.job.faults import fault_schedule

ROS2 = shutil.which('ros2')
pytestmark = [pytest.mark.system, pytest.mark.long(rank=3),
              pytest.mark.skipif(ROS2 is None, reason='no ros2 command on PATH')]
CAMERAS = ['human_overhead', 'apprentice_overhead']
INTERVAL = (5.0, 10.0)
POSES, TEST_POSES = 30, 4


def seed_killing_first(nodes: set[str], within: float) -> int:
    """The first seed whose first ``len(nodes)`` faults kill ``nodes``, all within ``within`` s.

    Within the watch's first seconds (it takes about 15 s of this run): both kills fall in
    the watch, so that its example journal and TINMAN's place on disk are put to use.
    """
    for seed in range(5000):
        first = fault_schedule(seed, INTERVAL, CAMERAS, within)[:len(nodes)]
        if {n for _t, n in first} == nodes:
            return seed
    raise AssertionError(f'no seed below 5000 kills {nodes} first within {within} s')


def test_the_main_job_survives_a_node_killed_every_few_seconds(tmp_path):
    seed = seed_killing_first({'eye_arm_neuron', 'tinman'}, within=12.0)
    env = dict(os.environ)
    env.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1',
               MUJOCO_GL=env.get('MUJOCO_GL', 'egl'))
    out = tmp_path / 'run'
    result = subprocess.run(
        [ROS2, 'run', 'eye_arm_nodes', 'apprentice_scenario', '--poses', str(POSES),
         '--test-poses', str(TEST_POSES), '--models', 'rbf', '--faults',
         '--fault-interval', ','.join(f'{v:g}' for v in INTERVAL), '--fault-seed', str(seed),
         '--no-record', '--quiet-nodes', '--out', str(out)],
        env=env, capture_output=True, text=True, timeout=420, check=False)
    text = result.stdout[-6000:] + result.stderr[-3000:]
    assert result.returncode == 0, text
    assert f'= {POSES} of {POSES} poses asked' in result.stdout, text
    figures = json.loads((out / 'figures.json').read_text())
    assert figures['n_train'] + figures['n_test'] == POSES
    assert figures['n_test'] == TEST_POSES
    faults = figures['faults']['faults']
    assert figures['faults']['poses_asked'] == POSES
    schedule = [n for _t, n in fault_schedule(seed, INTERVAL, CAMERAS, 3600.0)]
    assert len(faults) >= 2, text
    assert [f['node'] for f in faults] == schedule[:len(faults)]
    assert {'eye_arm_neuron', 'tinman'} <= {f['node'] for f in faults}
    report = (out / 'report.md').read_text()
    assert '## Faults' in report
    for k, f in enumerate(faults, 1):
        assert f'| {k} | {f["t"]:.1f} | {f["node"]} |' in report
        assert f['respawned'] is not None
        print(f'[faults] seed {seed} fault {k}: {f["node"]} at {f["t"]:.1f} s during '
              f'{f["phase"]}: respawned {f["respawned"]:.1f} s, resumed '
              + (f'{f["resumed"]:.1f} s' if f['resumed'] is not None else '-')
              + ', TINMAN moved '
              + (f'{f["moved"]:.1f} s' if f['moved'] is not None else '-'))
    print(f'[faults] {len(faults)} faults; {figures["n_train"]} + {figures["n_test"]} '
          f'examples of {POSES} poses')
