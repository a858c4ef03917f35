"""System test of the wheel-mode launch runner: the 2D launch file as a user runs it.

The runner starts the package's ``apprentice_2d.launch.xml`` as real processes; the nodes
appear on the graph (``ros2 node list``) with the parameters the launch arguments chose
(``ros2 param get``), and a Ctrl-C (SIGINT to the runner's process group, as a terminal
sends it) stops every process, with exit status 0 as ``ros2 launch`` gives.
"""
from __future__ import annotations

import os
from pathlib import Path
import re
import shutil
import signal
import subprocess
import sys
import time

import pytest

from eye_arm_nodes.testing.graph_harness import process_env as env_for
from eye_arm_nodes.testing.graph_harness import session_domain

ROS2 = shutil.which('ros2')
pytestmark = [pytest.mark.system,
              pytest.mark.skipif(ROS2 is None, reason='no ros2 command on PATH')]

NODES = ('/apprentice/rtx_driver', '/master/master_arm', '/human_overhead/human_overhead',
         '/apprentice_overhead/apprentice_overhead', '/eye_arm/eye_arm_neuron',
         '/tinman/tinman')


def ros2(*args, env, timeout=60.0):
    return subprocess.run([ROS2, *args], env=env, capture_output=True, text=True,
                          timeout=timeout, check=False)


def wait_for(predicate, what, timeout=120.0, interval=0.5):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        result = predicate()
        if result:
            return result
        time.sleep(interval)
    raise AssertionError(f'timed out waiting for {what}')


def alive(pid: int) -> bool:
    try:
        state = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != 'Z'


def test_2d_launch_file_runs_and_stops_cleanly_on_sigint(tmp_path):
    env = env_for(session_domain(19))
    run_dir = tmp_path / 'run'
    log_path = tmp_path / 'launch.log'
    with open(log_path, 'w') as log:
        proc = subprocess.Popen(
            [sys.executable, '-m', 'eye_arm_nodes.supervision.launch_files', 'eye_arm_nodes',
             'apprentice_2d.launch.xml', f'memory_dir:={tmp_path / "memory"}',
             'follow_mode:=closed_loop', '--run-dir', str(run_dir)],
            env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        listed = wait_for(lambda: (lambda out: out if all(n in out for n in NODES) else None)(
            ros2('node', 'list', env=env).stdout), 'the six nodes of the 2D graph')
        assert proc.poll() is None, log_path.read_text()[-3000:]
        assert '/recorder' not in listed    # record defaults to false
        # the launch arguments reached the nodes' parameters
        mode = ros2('param', 'get', '/tinman/tinman', 'follow_mode', env=env)
        assert 'closed_loop' in mode.stdout, mode.stdout + mode.stderr
        memory = ros2('param', 'get', '/tinman/tinman', 'memory_dir', env=env)
        assert str(tmp_path / 'memory') in memory.stdout, memory.stdout + memory.stderr
        text = log_path.read_text()
        pids = {name: int(pid) for name, pid in re.findall(r'started (\w+) \(pid (\d+)', text)}
        assert sorted(pids) == sorted(n.rsplit('/', 1)[1] for n in NODES), text[-3000:]
        assert all(alive(pid) for pid in pids.values())
        os.killpg(proc.pid, signal.SIGINT)      # Ctrl-C in the launching terminal
        assert proc.wait(timeout=60) == 0, log_path.read_text()[-3000:]
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    text = log_path.read_text()
    assert 'user interrupted with ctrl-c (SIGINT)' in text
    assert [name for name, pid in pids.items() if alive(pid)] == []
    assert 'SIGKILL' not in text                # every node stopped on SIGINT or SIGTERM
    assert (run_dir / 'logs' / 'tinman.log').is_file()


def test_ros2_launch_verb_runs_the_workspace_runner_and_reports_bad_files(tmp_path):
    """``ros2 launch`` as a user types it: --show-args lists the file's arguments with their
    defaults (the real ros2 launch's layout), an unknown file is an error naming it."""
    env = env_for(session_domain(20))
    shown = ros2('launch', 'eye_arm_nodes', 'apprentice_2d.launch.xml', '--show-args', env=env)
    assert shown.returncode == 0, shown.stderr
    assert shown.stdout.startswith("Arguments (pass arguments as '<name>:=<value>'):")
    for name in ('memory_dir', 'follow_mode', 'respawn', 'record'):
        assert f"    '{name}':" in shown.stdout
    assert "(default: 'open_loop')" in shown.stdout
    missing = ros2('launch', 'eye_arm_nodes', 'no_such.launch.xml', env=env)
    assert missing.returncode == 1
    assert "'no_such.launch.xml' was not found" in missing.stdout + missing.stderr
    bad = tmp_path / 'bad.launch.xml'
    bad.write_text('<launch>\n  <node pkg="eye_arm_nodes" exec="tinman" name="t"/>\n'
                   '  <timer period="1.0"/>\n</launch>\n')
    refused = ros2('launch', str(bad), env=env)
    assert refused.returncode == 1
    text = refused.stdout + refused.stderr
    assert 'timer' in text and f'{bad}:3' in text, text
