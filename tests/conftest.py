"""Shared fixtures for the workspace system tests.

ROS domains
-----------
Every test session has 25 ROS domains of its own, ``ROS_DOMAIN_ID`` to ``ROS_DOMAIN_ID + 24``
(:func:`eye_arm_nodes.testing.graph_harness.session_domain`), and localhost-only discovery,
so that sessions running at the same time and other graphs on the machine do not hear each
other. The session's id is ``ROS_DOMAIN_ID`` when it is set (``scripts/test.sh`` gives 25),
else one of 25, 50, ..., 150 from the process id. Under pytest-xdist (``-n``) worker ``gwK``
takes the session id plus 25 (K + 1): ``scripts/test.sh`` runs two workers on 50-74 and
75-99 beside the package tests on 200-224. The offsets, one per user, so that no two tests
of a session share a domain:

== =====================================================================================
0  the session's own: in-process nodes (``ros_node``), test_ros2_bag, test_ros2_daemon,
   test_fault_job, ros2cli_lite's service echo and completion tests
1  test_ros2_daemon's second domain
2  test_ros2_action
3  ros2cli_lite's doctor test
4  test_behave_action_system
5  + slot: ``graph_harness.ros_domain(slot)``, slots 0-9 (bad input 0, safety 1,
   memories 2, restarts 3, soak 4, distribution 5, lossy network 6)
15 test_ros2_cli
16 test_graph_system: bringup; 17: the 2D main job; 18: the 3D main job
19 test_launch_system: the launch file; 20: the launch verb
21 test_setup's profile probe
22 ros2cli_lite's session tests; 23: their lookup test
24 test_security
== =====================================================================================
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Domains of one session (see the module docstring).
SESSION_DOMAINS = 25

os.environ.setdefault('ROS_DOMAIN_ID', str(SESSION_DOMAINS * (1 + os.getpid() % 6)))
_WORKER = os.environ.get('PYTEST_XDIST_WORKER', '')
if _WORKER.startswith('gw') and _WORKER[2:].isdigit():
    # the controller set the session's id before it started the workers; each worker
    # takes the block above it (the controller itself starts no ROS process)
    _base = int(os.environ.get('APPRENTICE_TEST_SESSION_DOMAIN') or os.environ['ROS_DOMAIN_ID'])
    os.environ['APPRENTICE_TEST_SESSION_DOMAIN'] = str(_base)
    os.environ['ROS_DOMAIN_ID'] = str(_base + SESSION_DOMAINS * (1 + int(_WORKER[2:])))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
os.environ.setdefault('MUJOCO_GL', 'egl')


def pytest_addoption(parser):
    parser.addoption('--run-slow', action='store_true', default=False,
                     help='also run the long tests (soak, many kills) marked slow')


def _rank(item) -> int:
    """Where a test runs in the session: modules marked ``long(rank=k)`` first, by rank."""
    mark = item.get_closest_marker('long')
    return 100 if mark is None else int(mark.kwargs.get('rank', 50))


def pytest_collection_modifyitems(config, items):
    # the long modules first (a stable sort keeps the order within a module and a rank), so
    # that with pytest-xdist's --dist loadfile the two workers are handed them first and the
    # short ones fill in behind them
    items.sort(key=_rank)
    if config.getoption('--run-slow'):
        return
    skip_slow = pytest.mark.skip(reason='long test: run with --run-slow')
    for item in items:
        if 'slow' in item.keywords:
            item.add_marker(skip_slow)


@pytest.fixture
def ros_node(request):
    """An initialised rclpy context and a node, shut down after the test."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node('test_' + request.node.name.split('[')[0][:40], context=context)
    try:
        yield node
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
