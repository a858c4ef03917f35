"""Fixtures of the package's in-process node tests.

``graph``: a context, a single-threaded executor and a probe node, over real DDS on a
domain of the test process' own (localhost only); it yields a helper that adds nodes, spins
until a condition holds and calls services. rclpy is imported only when a test asks for it,
so the ROS-free tests of this folder never load it.
"""
from __future__ import annotations

import os
import time

import pytest

os.environ.setdefault('MUJOCO_GL', 'egl')
os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 80))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')


@pytest.fixture
def graph():
    """A context, an executor and a probe node; yields a helper to add nodes and spin."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    context = Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    probe = rclpy.create_node('probe', context=context)
    executor.add_node(probe)
    nodes = []

    class Graph:
        def add(self, node_class, namespace='', **kwargs):
            node = node_class(context=context, namespace=namespace, **kwargs)
            executor.add_node(node)
            nodes.append(node)
            return node

        def remove(self, node):
            executor.remove_node(node)
            nodes.remove(node)
            node.destroy_node()

        def spin_until(self, predicate, timeout=15.0):
            end = time.monotonic() + timeout
            while not predicate() and time.monotonic() < end:
                executor.spin_once(timeout_sec=0.02)
            return predicate()

        def call(self, srv_type, name, request):
            client = probe.create_client(srv_type, name)
            assert self.spin_until(client.service_is_ready), f'{name} not available'
            future = client.call_async(request)
            assert self.spin_until(future.done)
            return future.result()

    g = Graph()
    g.probe = probe
    try:
        yield g
    finally:
        for node in nodes:
            executor.remove_node(node)
            node.destroy_node()
        probe.destroy_node()
        rclpy.try_shutdown(context=context)
