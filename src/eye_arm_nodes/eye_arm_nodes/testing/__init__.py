"""Helpers for tests and benchmarks that start parts of the graph as real processes.

``graph_harness`` starts graph nodes in a ROS domain of the caller's own and gives a probe
client with bounded waits; the workspace's system tests (``tests/``) and ``bench/`` use it.
Nothing here asserts: the tests do.
"""
