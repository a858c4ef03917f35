"""A short-lived, hidden rclpy node for one ``ros2`` command, with discovery helpers.

Without the daemon (:mod:`ros2cli_lite.daemon`) a command creates its own DDS participant,
so the ROS graph is empty at first and fills in as discovery proceeds (typically 0.05 to 2 s
on one host).
Listing verbs therefore spin until the graph has been quiet for a moment after a minimum
time, and look-ups of one named entity poll until it appears or a timeout passes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import logging
import os
import time
from typing import Any, TypeVar

from ros2cli_lite import interrupts

T = TypeVar('T')
logger = logging.getLogger(__name__)

DEFAULT_SPIN_TIME = 1.0
DEFAULT_LOOKUP_TIMEOUT = 3.0
NODE_NAME_PREFIX = '_ros2cli_lite'


def is_hidden(name: str) -> bool:
    """Whether a topic, service or node name has a token starting with ``_``.

    Parameters
    ----------
    name : str
        A fully qualified name.

    Returns
    -------
    bool
        True for hidden names.

    Examples
    --------
    >>> is_hidden('/_x/list_parameters'), is_hidden('/chatter')
    (True, False)
    """
    return any(token.startswith('_') for token in name.split('/') if token)


def full_name(name: str, namespace: str) -> str:
    """Join a node name and namespace into ``/ns/name``.

    Parameters
    ----------
    name, namespace : str
        As returned by ``get_node_names_and_namespaces``.

    Returns
    -------
    str
        The fully qualified node name.

    Examples
    --------
    >>> full_name('talker', '/'), full_name('cam', '/left')
    ('/talker', '/left/cam')
    """
    return namespace.rstrip('/') + '/' + name


def absolute(name: str) -> str:
    """Make a relative topic, service or node name absolute (relative to ``/``).

    Parameters
    ----------
    name : str
        ``'chatter'`` or ``'/chatter'``.

    Returns
    -------
    str
        ``'/chatter'``.

    Examples
    --------
    >>> absolute('chatter')
    '/chatter'
    """
    return name if name.startswith('/') else '/' + name


@dataclass(frozen=True)
class DiscoveryConfig:
    """How long a command waits for DDS discovery.

    Parameters
    ----------
    spin_time : float
        Minimum spin before a listing is printed (ros2cli ``--spin-time``), seconds.
    quiet_time : float
        The graph must not have changed for this long before a listing is printed.
    max_time : float
        Longest wait for a listing, seconds.
    lookup_timeout : float
        Wait for one named node, topic or service to appear, seconds, before it is reported
        missing (provided other nodes have been discovered and the graph is quiet).
    lookup_max_time : float
        Longest wait for a look-up when nothing at all has been discovered yet (a loaded
        machine can take several seconds for the first DDS discovery), seconds.
    """

    spin_time: float = DEFAULT_SPIN_TIME
    quiet_time: float = 0.4
    max_time: float = 3.0
    lookup_timeout: float = DEFAULT_LOOKUP_TIMEOUT
    lookup_max_time: float = 15.0

    def __post_init__(self) -> None:
        for key in ('spin_time', 'quiet_time', 'max_time', 'lookup_timeout', 'lookup_max_time'):
            value = getattr(self, key)
            if not value >= 0:
                raise ValueError(f'{key} must be >= 0, got {value}')


class RosSession:
    """Context manager owning rclpy, one hidden node and a single-threaded executor.

    Parameters
    ----------
    discovery : DiscoveryConfig, optional
        Discovery waits (default ``DiscoveryConfig()``).
    node_name : str, optional
        Node name (default ``_ros2cli_lite_<pid>``, hidden).
    """

    def __init__(self, discovery: DiscoveryConfig | None = None,
                 node_name: str | None = None) -> None:
        self.discovery = DiscoveryConfig() if discovery is None else discovery
        self.node_name = node_name or f'{NODE_NAME_PREFIX}_{os.getpid()}'
        self.node: Any = None
        self._executor: Any = None

    def __enter__(self) -> RosSession:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions
        rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node(
            self.node_name, start_parameter_services=False, enable_rosout=False)
        self._executor = SingleThreadedExecutor()
        self._executor.add_node(self.node)
        self.started = time.monotonic()
        return self

    def __exit__(self, *exc: object) -> None:
        import rclpy
        with interrupts.deferred():          # a second Ctrl-C does not cut the clean-up
            if self._executor is not None:
                self._executor.shutdown(timeout_sec=0.5)
            if self.node is not None:
                self.node.destroy_node()
            rclpy.try_shutdown()

    def spin_once(self, timeout: float = 0.05) -> None:
        """Run ready callbacks for at most ``timeout`` seconds.

        A Ctrl-C or SIGTERM that comes meanwhile is raised when the spin has returned
        (:mod:`ros2cli_lite.interrupts`), never inside the executor.
        """
        with interrupts.deferred():
            self._executor.spin_once(timeout_sec=timeout)
        interrupts.raise_pending()

    def spin_for(self, seconds: float) -> None:
        """Spin for ``seconds`` seconds."""
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            self.spin_once(min(left, 0.05))

    def wait_for(self, probe: Callable[[], T], timeout: float | None) -> T | None:
        """Spin until ``probe()`` returns a truthy value or ``timeout`` passes.

        Parameters
        ----------
        probe : callable
            Called repeatedly; its first truthy result is returned.
        timeout : float or None
            Seconds; None waits forever.

        Returns
        -------
        Any or None
            The truthy result, or None on timeout.
        """
        end = None if timeout is None else time.monotonic() + timeout
        while True:
            result = probe()
            if result:
                return result
            if end is not None and time.monotonic() >= end:
                return None
            self.spin_once(0.05)

    def lookup(self, probe: Callable[[], T],
               absent: Callable[[], bool] | None = None) -> T | None:
        """Spin until ``probe()`` finds something, or until it is safe to say it is absent.

        Parameters
        ----------
        probe : callable
            Returns the looked-up thing (truthy) or a falsy value.
        absent : callable, optional
            Extra condition for giving up (default: always true).

        Returns
        -------
        Any or None
            The first truthy result of ``probe``, or None when, after ``lookup_timeout``,
            another node has been discovered, the graph has been quiet for ``quiet_time``
            and ``absent()`` holds; or after ``lookup_max_time`` in any case.
        """
        cfg = self.discovery
        start = changed = time.monotonic()
        last = self.snapshot()
        while True:
            result = probe()
            now = time.monotonic()
            if result:
                logger.debug('look-up found after %.2f s', now - start)
                return result
            if now - start >= cfg.lookup_max_time or (
                    now - start >= cfg.lookup_timeout and now - changed >= cfg.quiet_time
                    and self.nodes(include_hidden=True) and (absent is None or absent())):
                logger.debug('look-up gave up after %.2f s', now - start)
                return None
            self.spin_once(0.05)
            snap = self.snapshot()
            if snap != last:
                last, changed = snap, time.monotonic()

    def wait_stable(self, probe: Callable[[], object]) -> None:
        """Spin until ``probe()`` has not changed for ``quiet_time`` (at most ``max_time``).

        Parameters
        ----------
        probe : callable
            Returns a comparable picture of what is being discovered.
        """
        cfg = self.discovery
        start = changed = time.monotonic()
        last = probe()
        while ((now := time.monotonic()) - changed < cfg.quiet_time
               and now - start < cfg.max_time):
            self.spin_once(0.05)
            current = probe()
            if current != last:
                last, changed = current, time.monotonic()

    def snapshot(self) -> tuple:
        """Return the current graph as comparable tuples (topics, services, nodes)."""
        node = self.node
        return (tuple((n, tuple(t)) for n, t in node.get_topic_names_and_types()),
                tuple((n, tuple(t)) for n, t in node.get_service_names_and_types()),
                tuple(node.get_node_names_and_namespaces()))

    def settle(self) -> None:
        """Spin until discovery has quietened, for listing verbs.

        Returns after ``spin_time`` once another node has been seen and the graph has not
        changed for ``quiet_time``; an empty graph is waited for until ``max_time``.
        """
        cfg = self.discovery
        start = time.monotonic()
        last = self.snapshot()
        last_change = start
        while True:
            now = time.monotonic()
            if now - start >= cfg.max_time or (
                    now - start >= cfg.spin_time and now - last_change >= cfg.quiet_time
                    and self.nodes(include_hidden=True)):
                logger.debug('discovery settled after %.2f s (last change at %.2f s)',
                             now - start, last_change - start)
                return
            self.spin_once(0.05)
            snap = self.snapshot()
            if snap != last:
                last, last_change = snap, time.monotonic()

    # ------------------------------------------------------------------ graph queries

    def topics(self, include_hidden: bool = False) -> dict[str, list[str]]:
        """Return topic name to types, sorted by name."""
        return {n: list(t) for n, t in sorted(self.node.get_topic_names_and_types())
                if include_hidden or not is_hidden(n)}

    def services(self, include_hidden: bool = False) -> dict[str, list[str]]:
        """Return service name to types, sorted by name."""
        return {n: list(t) for n, t in sorted(self.node.get_service_names_and_types())
                if include_hidden or not is_hidden(n)}

    def nodes(self, include_hidden: bool = False) -> list[tuple[str, str, str]]:
        """Return ``(full_name, name, namespace)`` of the nodes, sorted, without this one.

        Hidden nodes (a name starting with ``_``) are left out unless ``include_hidden``.
        """
        out = []
        for name, namespace in self.node.get_node_names_and_namespaces():
            fqn = full_name(name, namespace)
            if fqn == full_name(self.node.get_name(), self.node.get_namespace()):
                continue
            # As ros2cli: a node is hidden by its own name, not by its namespace.
            if include_hidden or not name.startswith('_'):
                out.append((fqn, name, namespace))
        return sorted(set(out))

    def action_names_and_types(self) -> list[tuple[str, list[str]]]:
        """Return the actions of the graph and their types, sorted by name."""
        from rclpy.action import graph as action_graph
        return [(n, list(t)) for n, t in action_graph.get_action_names_and_types(self.node)]

    def action_servers_by_node(self, name: str, namespace: str) -> list:
        """Return the action servers of one node and their types."""
        from rclpy.action import graph as action_graph
        return action_graph.get_action_server_names_and_types_by_node(
            self.node, name, namespace)

    def action_clients_by_node(self, name: str, namespace: str) -> list:
        """Return the action clients of one node and their types."""
        from rclpy.action import graph as action_graph
        return action_graph.get_action_client_names_and_types_by_node(
            self.node, name, namespace)

    def find_node(self, name: str, include_hidden: bool = True) -> list[tuple[str, str, str]]:
        """Look up the nodes with this full name (see :meth:`lookup`); return them."""
        fqn = absolute(name)
        found = self.lookup(lambda: [n for n in self.nodes(include_hidden) if n[0] == fqn])
        return found or []

    def find_topic_types(self, topic: str, timeout: float | None = None) -> list[str] | None:
        """Look up a topic (see :meth:`lookup`, or wait ``timeout`` s); return its types."""
        name = absolute(topic)
        if timeout is None:
            return self.lookup(lambda: self.topics(True).get(name))
        return self.wait_for(lambda: self.topics(True).get(name), timeout)

    def find_service_types(self, service: str,
                           timeout: float | None = None) -> list[str] | None:
        """Look up a service (see :meth:`lookup`, or wait ``timeout`` s); return its types."""
        name = absolute(service)
        if timeout is None:
            return self.lookup(lambda: self.services(True).get(name))
        return self.wait_for(lambda: self.services(True).get(name), timeout)
