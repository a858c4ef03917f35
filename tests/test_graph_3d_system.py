"""System test of the 3D main job: real processes, real DDS, two cameras on each arm.

The main job (``ros2 run eye_arm_nodes apprentice_scenario --scenario 3d``) teaches the robot
from its own arm and from the master, trains, follows in closed loop and repeats; the test
reads its memory and report.
"""
from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest

from eye_arm_nodes.testing.graph_harness import process_env as env_for
from eye_arm_nodes.testing.graph_harness import session_domain

ROS2 = shutil.which('ros2')
pytestmark = [pytest.mark.system, pytest.mark.long(rank=1),
              pytest.mark.skipif(ROS2 is None, reason='no ros2 command on PATH')]


def test_3d_scenario_sees_the_master_with_two_cameras(tmp_path):
    """3D, beyond the thesis' one camera: the master is seen by master_oblique and master_side,
    the apprentice by the same two views of its own arm; the robot first teaches itself on 90
    poses of its own arm, then the master copies 70 (60 for training, 10 held out), the neuron
    learns from both views stacked (2 x 12 x 16 cells) and the apprentice follows in closed
    loop (its own views' reading against the master's).

    The RBF network and the classic neuron are trained and the one of lower cross-validated
    error follows the master's wave. From the master's examples alone the 3D models need the
    thesis' 175 (sec. 6.7; a version of this test with 42 passed only when a lucky draw
    followed); the self-taught examples are as good as the master's here (experiment 9:
    350 of them alone give 2.5 / 4.5 deg and 6.9 mm held out), and cost no person's time.

    The follow is judged from the end of the master's lead-in (it first brings its arm from the
    last teaching pose to the wave's start; a jump there made most of the error and, with the
    lag the load of the moment gives, most of its spread from run to run). The bound is
    relative to the size of the demonstrated movement ("still": the RMS of the master's
    movement about its mean, the error of an apprentice that does not move), over the three
    joints together in normalised command units (shoulder and elbow over 180 deg, z over
    the column's stroke): the aligned error must stay below 0.6 of "still", which an
    apprentice that does not follow fails. Per joint it is not a fair test in 3D: how far the
    wave moves each joint depends on where the master starts it (one run moved the shoulder
    by 3.3 deg RMS, less than the 3D models' held-out error of about 7 deg), and the elbow
    follows in some runs only (the learning issue of 3D with both views); per-joint figures
    are in the report.
    """
    env = env_for(session_domain(18))
    out = tmp_path / 'run3d'
    result = subprocess.run(
        [ROS2, 'run', 'eye_arm_nodes', 'apprentice_scenario', '--scenario', '3d',
         '--models', 'rbf,classic', '--poses', '70', '--test-poses', '10',
         '--self-taught', '90', '--follow-mode', 'closed_loop',
         '--out', str(out), '--quiet-nodes'],
        env=env, capture_output=True, text=True, timeout=1200, check=False)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert 'master_side' in result.stdout     # the graph started the second camera
    from eye_arm_nodes.cores.brain import EyeArmBrain
    from eye_arm_nodes.report.run_report import load_record
    brain = EyeArmBrain(('shoulder', 'elbow', 'z'))
    brain.load(load_record(out).memory_gen)
    X, _ = brain.memory.arrays('train')
    # 60 of the master's and 90 of the robot's own arm, seen by its own two cameras
    assert X.shape == (60 + 90, 2 * 12 * 16)
    assert json.loads((out / 'run.json').read_text())['self_taught'] == 90
    X_test, _ = brain.memory.arrays('test')
    assert X_test.shape == (10, 2 * 12 * 16)
    follow = json.loads((out / 'figures.json').read_text())['tracking']['follow']
    from rtx_sim.commands import joint_span
    spans = np.array([joint_span(j) for j in ('shoulder', 'elbow', 'z')])   # deg, deg, mm
    aligned = np.linalg.norm(np.asarray(follow['rmse_aligned']) / spans)
    still = np.linalg.norm(np.asarray(follow['rmse_still']) / spans)
    report = (out / 'report.md').read_text()
    assert aligned < 0.6 * still, (follow, report[:4000])
    assert 'no master_command' not in (out / 'logs' / 'eye_arm_neuron.log').read_text()
    # closed loop in 3D: the model read the apprentice's own two views (no open-loop fallback)
    assert 'without an own_command' not in (out / 'logs' / 'tinman.log').read_text()
