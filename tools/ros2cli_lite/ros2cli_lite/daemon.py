"""The ``ros2`` daemon: one warm, hidden rclpy node serving graph queries over XML-RPC.

As ros2cli's daemon, it listens on ``127.0.0.1`` at port ``11511 + ROS_DOMAIN_ID`` under the
path ``/ros2cli/`` (so a daemon of another domain is never asked: it has another port), and
binding that port is the lock that keeps one daemon per domain. The daemon's node sees the
graph that DDS discovery has built since it started, so a graph verb answers at once instead
of creating a participant and waiting for discovery.

Beyond ros2cli, the daemon reports the environment it was started with (domain id, RMW,
discovery range, peers, DDS profiles; :func:`settings`) and how long its graph has been
quiet; a client whose settings differ does not use it, and a client asking a young daemon
waits, as a direct command would, until its discovery has settled. The client side never
imports rclpy, which is what makes a warm command fast.
"""

from __future__ import annotations

import argparse
import errno
import logging
import os
import socket
import struct
import subprocess
import sys
import threading
import time
from typing import Any
import xmlrpc.client
from xmlrpc.server import SimpleXMLRPCRequestHandler, SimpleXMLRPCServer

from ros2cli_lite import interrupts
from ros2cli_lite.session import DiscoveryConfig, RosSession, full_name

logger = logging.getLogger(__name__)

BASE_PORT = 11511
RPC_PATH = '/ros2cli/'
DEFAULT_TIMEOUT = 2 * 60 * 60          # ros2cli: shut down after 2 h without a request
DEFAULT_EMPTY_TIMEOUT = 60.0           # a daemon spawned on first use: see serve()
POLL_PERIOD = 0.1
# The environment that decides which participants a node discovers.
SETTING_KEYS = (
    'ROS_DOMAIN_ID', 'RMW_IMPLEMENTATION', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_STATIC_PEERS',
    'ROS_LOCALHOST_ONLY', 'ROS_DISCOVERY_SERVER', 'ROS_SUPER_CLIENT',
    'FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE', 'CYCLONEDDS_URI',
    'ROS_SECURITY_ENABLE', 'ROS_SECURITY_STRATEGY', 'ROS_SECURITY_KEYSTORE',
    'ROS_SECURITY_ENCLAVE_OVERRIDE')


def domain_id(environ: dict[str, str] | None = None) -> int:
    """Return the ROS domain id of the environment (``ROS_DOMAIN_ID``, default 0).

    Raises
    ------
    ValueError
        When ``ROS_DOMAIN_ID`` is not an integer from 0 to 232.

    Examples
    --------
    >>> domain_id({'ROS_DOMAIN_ID': '74'}), domain_id({})
    (74, 0)
    """
    environ = os.environ if environ is None else environ
    text = environ.get('ROS_DOMAIN_ID', '').strip() or '0'
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"ROS_DOMAIN_ID must be an integer from 0 to 232, got '{text}'") \
            from None
    if not 0 <= value <= 232:
        raise ValueError(f"ROS_DOMAIN_ID must be an integer from 0 to 232, got '{text}'")
    return value


def port(environ: dict[str, str] | None = None) -> int:
    """Return the daemon's TCP port for the environment's domain (as ros2cli: 11511 + id).

    Examples
    --------
    >>> port({'ROS_DOMAIN_ID': '74'})
    11585
    """
    return BASE_PORT + domain_id(environ)


def url(environ: dict[str, str] | None = None) -> str:
    """Return the daemon's XML-RPC URL.

    Examples
    --------
    >>> url({'ROS_DOMAIN_ID': '0'})
    'http://127.0.0.1:11511/ros2cli/'
    """
    return f'http://127.0.0.1:{port(environ)}{RPC_PATH}'


def settings(environ: dict[str, str] | None = None) -> dict[str, str]:
    """Return the discovery-relevant environment (:data:`SETTING_KEYS`), unset as ``''``.

    Examples
    --------
    >>> settings({'ROS_DOMAIN_ID': '74'})['ROS_DOMAIN_ID'], settings({})['ROS_DOMAIN_ID']
    ('74', '0')
    """
    environ = os.environ if environ is None else environ
    out = {key: environ.get(key, '') for key in SETTING_KEYS}
    out['ROS_DOMAIN_ID'] = str(domain_id(environ))
    return out


# ------------------------------------------------------------------------------ server side

class _Handler(SimpleXMLRPCRequestHandler):
    rpc_paths = (RPC_PATH,)

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - base signature
        pass


class _Server(SimpleXMLRPCServer):
    """XML-RPC server on an already bound socket, answering only this host."""

    allow_reuse_address = False

    def get_request(self) -> tuple[socket.socket, Any]:
        sock, addr = super().get_request()
        # No TIME_WAIT lingering of accepted connections (as ros2cli).
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack('ii', 1, 0))
        return sock, addr

    def verify_request(self, request: Any, client_address: Any) -> bool:
        return client_address[0].startswith('127.')


def bind_socket(environ: dict[str, str] | None = None) -> socket.socket | None:
    """Bind and listen on the daemon's port; return None when another process holds it."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack('ii', 1, 0))
    # On Linux SO_REUSEADDR still refuses a second listener (the port stays the lock), but
    # lets a new daemon bind while connections of a stopped one are in TIME_WAIT.
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(('127.0.0.1', port(environ)))
    except OSError as exc:
        sock.close()
        if exc.errno == errno.EADDRINUSE:
            return None
        raise
    sock.listen(16)
    return sock


def _endpoint(info: Any) -> dict[str, Any]:
    """An endpoint's information as XML-RPC data: its fields and rclpy's own text."""
    qos = info.qos_profile
    return {
        'node_name': info.node_name, 'node_namespace': info.node_namespace,
        'topic_type': info.topic_type, 'endpoint_type': info.endpoint_type.name,
        'reliability': qos.reliability.name, 'durability': qos.durability.name,
        'history': qos.history.name, 'depth': qos.depth,
        'liveliness': qos.liveliness.name,
        'deadline_ns': str(qos.deadline.nanoseconds),
        'lifespan_ns': str(qos.lifespan.nanoseconds),
        'lease_ns': str(qos.liveliness_lease_duration.nanoseconds),
        'text': str(info),
    }


class GraphWatcher:
    """Track when the graph a node sees last changed (polled every :data:`POLL_PERIOD`).

    Parameters
    ----------
    node : rclpy.node.Node
        The daemon's node.
    """

    def __init__(self, node: Any) -> None:
        self.node = node
        self.started = time.monotonic()
        self.changed = self.started
        self.others_seen = self.started      # last time another node was in the graph
        self._last: tuple | None = None
        self._lock = threading.Lock()

    def fingerprint(self) -> tuple:
        """Names, types and endpoint counts of the graph, and its nodes."""
        node = self.node
        topics = tuple(
            (n, tuple(t), node.count_publishers(n), node.count_subscribers(n))
            for n, t in sorted(node.get_topic_names_and_types()))
        services = tuple(
            (n, tuple(t), node.count_services(n), node.count_clients(n))
            for n, t in sorted(node.get_service_names_and_types()))
        nodes = tuple(sorted(node.get_node_names_and_namespaces()))
        return topics, services, nodes

    def poll(self) -> None:
        """Take one fingerprint and note a change."""
        snap = self.fingerprint()
        now = time.monotonic()
        own = full_name(self.node.get_name(), self.node.get_namespace())
        with self._lock:
            if snap != self._last:
                self._last, self.changed = snap, now
            if any(full_name(n, ns) != own for n, ns in snap[2]):
                self.others_seen = now

    def status(self) -> dict[str, Any]:
        """The daemon's age and quiet time (s), and whether it sees other nodes."""
        now = time.monotonic()
        with self._lock:
            return {'age': now - self.started, 'quiet': now - self.changed,
                    'has_nodes': self._has_others()}

    def _has_others(self) -> bool:
        own = full_name(self.node.get_name(), self.node.get_namespace())
        return bool(self._last) and any(full_name(n, ns) != own for n, ns in self._last[2])


def serve(sock: socket.socket, timeout: float = DEFAULT_TIMEOUT,
          empty_timeout: float | None = None) -> None:
    """Serve the graph of a fresh hidden node on ``sock`` until told to stop.

    Parameters
    ----------
    sock : socket.socket
        The bound, listening socket (:func:`bind_socket`).
    timeout : float
        Stop after this many seconds without a request (ros2cli: 2 h).
    empty_timeout : float, optional
        Also stop once no other node has been in the graph for this many seconds (given
        for a daemon spawned on first use, so that daemons of finished test graphs and
        throw-away domains do not linger for hours).
    """
    import rclpy
    from rclpy.action import graph as action_graph
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(args=[], signal_handler_options=SignalHandlerOptions.NO)
    name = f'_ros2cli_daemon_{domain_id()}_{os.getpid()}'
    node = rclpy.create_node(name, start_parameter_services=False, enable_rosout=False)
    watcher = GraphWatcher(node)
    server = _Server(('127.0.0.1', 0), requestHandler=_Handler, logRequests=False,
                     allow_none=True, bind_and_activate=False)
    server.socket.close()
    server.socket = sock
    state = {'last_call': time.monotonic(), 'shutdown': False}
    my_settings = settings()

    def register(func: Any, rpc_name: str) -> None:
        def call(*args: Any) -> Any:
            state['last_call'] = time.monotonic()
            return func(*args)
        server.register_function(call, rpc_name)

    def pairs(result: Any) -> list:
        return [[n, list(t)] for n, t in result]

    graph_functions = {
        'get_name': node.get_name,
        'get_namespace': node.get_namespace,
        'get_node_names_and_namespaces':
            lambda: [list(x) for x in node.get_node_names_and_namespaces()],
        'get_topic_names_and_types': lambda: pairs(node.get_topic_names_and_types()),
        'get_service_names_and_types': lambda: pairs(node.get_service_names_and_types()),
        'get_action_names_and_types':
            lambda: pairs(action_graph.get_action_names_and_types(node)),
        'get_publisher_names_and_types_by_node':
            lambda n, ns: pairs(node.get_publisher_names_and_types_by_node(n, ns)),
        'get_subscriber_names_and_types_by_node':
            lambda n, ns: pairs(node.get_subscriber_names_and_types_by_node(n, ns)),
        'get_service_names_and_types_by_node':
            lambda n, ns: pairs(node.get_service_names_and_types_by_node(n, ns)),
        'get_client_names_and_types_by_node':
            lambda n, ns: pairs(node.get_client_names_and_types_by_node(n, ns)),
        'get_action_server_names_and_types_by_node':
            lambda n, ns: pairs(action_graph.get_action_server_names_and_types_by_node(
                node, n, ns)),
        'get_action_client_names_and_types_by_node':
            lambda n, ns: pairs(action_graph.get_action_client_names_and_types_by_node(
                node, n, ns)),
        'get_publishers_info_by_topic':
            lambda t: [_endpoint(i) for i in node.get_publishers_info_by_topic(t)],
        'get_subscriptions_info_by_topic':
            lambda t: [_endpoint(i) for i in node.get_subscriptions_info_by_topic(t)],
        'count_publishers': node.count_publishers,
        'count_subscribers': node.count_subscribers,
        'count_clients': node.count_clients,
        'count_services': node.count_services,
    }
    for rpc_name, func in graph_functions.items():
        register(func, rpc_name)
    server.register_function(
        lambda: {**watcher.status(), 'settings': my_settings, 'pid': os.getpid()},
        'ros2cli_lite.status')

    def shutdown() -> bool:
        state['shutdown'] = True
        return True
    server.register_function(shutdown, 'system.shutdown')
    server.register_introspection_functions()

    stop = threading.Event()

    def watch() -> None:
        while not stop.wait(POLL_PERIOD):
            try:
                watcher.poll()
            except Exception:  # noqa: BLE001 - a failed poll is retried
                logger.exception('graph poll failed')

    watcher.poll()
    thread = threading.Thread(target=watch, name='graph-watcher', daemon=True)
    thread.start()
    server.timeout = 0.2
    print(f'Serving XML-RPC on {url()}', flush=True)
    try:
        while not state['shutdown']:
            server.handle_request()
            now = time.monotonic()
            if now - state['last_call'] > timeout:
                print('Shutdown due to timeout', flush=True)
                break
            if empty_timeout is not None and now - watcher.others_seen > empty_timeout:
                print('Shutdown: no other node in the graph', flush=True)
                break
    except (KeyboardInterrupt, interrupts.Terminated):
        pass
    finally:
        stop.set()
        thread.join(1.0)
        server.server_close()
        node.destroy_node()
        rclpy.try_shutdown()


def daemon_main(argv: list[str] | None = None) -> int:
    """Entry point of the daemon process (``python -m ros2cli_lite.daemon``)."""
    parser = argparse.ArgumentParser(prog='ros2cli_lite.daemon')
    parser.add_argument('--fd', type=int, required=True,
                        help='The listening socket, bound by the spawning command')
    parser.add_argument('--ros-domain-id', type=int, required=True,
                        help='Shown in the process list; must match ROS_DOMAIN_ID')
    parser.add_argument('--rmw-implementation', default='',
                        help='Shown in the process list')
    parser.add_argument('--timeout', type=float, default=DEFAULT_TIMEOUT,
                        help='Shut down after this many seconds without a request')
    parser.add_argument('--empty-timeout', type=float, default=None,
                        help='Shut down once no other node has been seen for this long')
    args = parser.parse_args(argv)
    if args.ros_domain_id != domain_id():
        print('--ros-domain-id does not match ROS_DOMAIN_ID', file=sys.stderr)
        return 1
    sock = socket.socket(fileno=args.fd)
    previous = interrupts.install()
    try:
        serve(sock, timeout=args.timeout, empty_timeout=args.empty_timeout)
    finally:
        interrupts.restore(previous)
    return 0


# ------------------------------------------------------------------------------ client side

class DaemonProxy:
    """The daemon's graph functions, called like an rclpy node's.

    Parameters
    ----------
    proxy : xmlrpc.client.ServerProxy
        Connected to the daemon.
    """

    def __init__(self, proxy: xmlrpc.client.ServerProxy) -> None:
        self._proxy = proxy

    def __getattr__(self, name: str) -> Any:
        return getattr(self._proxy, name)

    def get_publishers_info_by_topic(self, topic: str) -> list[EndpointInfo]:
        """Endpoints publishing ``topic``, printed as rclpy prints them."""
        return [EndpointInfo(d) for d in self._proxy.get_publishers_info_by_topic(topic)]

    def get_subscriptions_info_by_topic(self, topic: str) -> list[EndpointInfo]:
        """Endpoints subscribed to ``topic``, printed as rclpy prints them."""
        return [EndpointInfo(d) for d in self._proxy.get_subscriptions_info_by_topic(topic)]


class EndpointInfo:
    """A topic endpoint sent by the daemon: attribute access, ``str`` is rclpy's text."""

    def __init__(self, data: dict[str, Any]) -> None:
        self.__dict__.update(data)

    def __str__(self) -> str:
        return self.text


def _server_proxy(environ: dict[str, str] | None = None,
                  timeout: float = 5.0) -> xmlrpc.client.ServerProxy:
    transport = _TimeoutTransport(timeout)
    return xmlrpc.client.ServerProxy(url(environ), allow_none=True, transport=transport)


class _TimeoutTransport(xmlrpc.client.Transport):
    def __init__(self, timeout: float) -> None:
        super().__init__()
        self._timeout = timeout

    def make_connection(self, host: Any) -> Any:
        conn = super().make_connection(host)
        conn.timeout = self._timeout
        return conn


def status(environ: dict[str, str] | None = None) -> dict[str, Any] | None:
    """Ask the daemon of the environment's domain for its status; None when none answers.

    Returns
    -------
    dict or None
        ``age``, ``quiet`` (seconds), ``has_nodes``, ``settings`` and ``pid``; a process
        that answers on the port but is not a ros2cli_lite daemon gives ``{'foreign':
        True}``.
    """
    try:
        return _server_proxy(environ, timeout=5.0).ros2cli_lite.status()
    except (TimeoutError, ConnectionRefusedError, ConnectionResetError):
        return None
    except (xmlrpc.client.Fault, xmlrpc.client.ProtocolError, OSError, ValueError,
            xmlrpc.client.ResponseError):
        return {'foreign': True}


def is_running(environ: dict[str, str] | None = None) -> bool:
    """Whether a daemon answers on the port of the environment's domain."""
    return status(environ) is not None


def compatible(info: dict[str, Any] | None, environ: dict[str, str] | None = None) -> bool:
    """Whether a daemon's status says it discovers as this environment would."""
    return bool(info) and not info.get('foreign') and info.get('settings') == settings(environ)


def spawn(wait: float | None = None, debug: bool = False,
          empty_timeout: float | None = DEFAULT_EMPTY_TIMEOUT) -> bool:
    """Start the daemon of the current domain unless one holds its port.

    The port is bound here and the socket handed to the daemon process, so two commands
    spawning at once start one daemon (the second finds the port taken).

    Parameters
    ----------
    wait : float, optional
        Wait up to this many seconds for the daemon to answer.
    debug : bool
        Let the daemon write to this process's stdout and stderr.
    empty_timeout : float, optional
        See :func:`serve`.

    Returns
    -------
    bool
        True when a daemon was started, False when the port was already held.

    Raises
    ------
    RuntimeError
        When the daemon died at once or did not answer within ``wait``.
    """
    sock = bind_socket()
    if sock is None:
        return False
    try:
        cmd = [sys.executable, '-m', 'ros2cli_lite.daemon', '--fd', str(sock.fileno()),
               '--ros-domain-id', str(domain_id()),
               '--rmw-implementation', os.environ.get('RMW_IMPLEMENTATION', ''),
               '--timeout', str(DEFAULT_TIMEOUT)]
        if empty_timeout is not None:
            cmd += ['--empty-timeout', str(empty_timeout)]
        out = None if debug else subprocess.DEVNULL
        process = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=out, stderr=out,
                                   pass_fds=(sock.fileno(),), start_new_session=True,
                                   cwd='/')
    finally:
        sock.close()
    if wait is not None:
        end = time.monotonic() + wait
        while (info := status()) is None or info.get('foreign'):
            if process.poll() is not None:
                raise RuntimeError(f'Daemon process died with returncode {process.returncode}')
            if time.monotonic() > end:
                process.terminate()
                raise RuntimeError('Timed out waiting for daemon to become ready')
            time.sleep(0.05)
    elif process.poll() is not None:
        raise RuntimeError(f'Daemon process died with returncode {process.returncode}')
    return True


def shutdown(wait: float = 10.0) -> bool:
    """Ask the daemon of the current domain to stop; wait until its port is free.

    Returns
    -------
    bool
        True when a daemon was stopped, False when none was running.

    Raises
    ------
    RuntimeError
        When it is still answering after ``wait`` seconds.
    """
    if not is_running():
        return False
    try:
        _server_proxy().system.shutdown()
    except (OSError, xmlrpc.client.Error):
        pass
    end = time.monotonic() + wait
    while is_running():
        if time.monotonic() > end:
            raise RuntimeError('Timed out waiting for daemon to shutdown')
        time.sleep(0.05)
    return True


class DaemonSession(RosSession):
    """A :class:`~ros2cli_lite.session.RosSession` whose graph is the daemon's.

    ``node`` answers the graph queries through the daemon; waiting is sleeping (the daemon's
    node discovers meanwhile). Listings and stability waits use the daemon's own age and
    quiet time, so a warm daemon answers at once. When the daemon does not answer on
    entering (it stopped since its status was asked), the session is a direct one
    (``direct`` is then True).
    """

    def __init__(self, discovery: DiscoveryConfig | None = None) -> None:
        super().__init__(discovery)
        self._rpc = _server_proxy(timeout=10.0)
        self.direct = False

    def __enter__(self) -> DaemonSession:
        self.node = DaemonProxy(self._rpc)
        try:
            self.node.get_name()
        except (OSError, xmlrpc.client.Error) as exc:
            # the daemon went away since it was asked for its status (its timeout, a stop)
            logger.debug('the daemon did not answer (%s); discovering directly', exc)
            self.direct = True
            return super().__enter__()
        self.started = time.monotonic()
        return self

    def __exit__(self, *exc: object) -> None:
        if self.direct:
            super().__exit__(*exc)
        self.node = None

    def spin_once(self, timeout: float = 0.05) -> None:
        """Sleep ``timeout`` seconds (a pending Ctrl-C or SIGTERM is raised)."""
        if self.direct:
            super().spin_once(timeout)
            return
        interrupts.raise_pending()
        time.sleep(timeout)

    def nodes(self, include_hidden: bool = False) -> list[tuple[str, str, str]]:
        """As :meth:`RosSession.nodes`; the daemon's own (hidden) node is one of them."""
        if self.direct:
            return super().nodes(include_hidden)
        out = []
        for name, namespace in self.node.get_node_names_and_namespaces():
            if include_hidden or not name.startswith('_'):
                out.append((full_name(name, namespace), name, namespace))
        return sorted(set(out))

    def _daemon_status(self) -> dict[str, Any]:
        return self._rpc.ros2cli_lite.status()

    def settle(self) -> None:
        """Wait until the daemon's discovery has settled as a direct command's would.

        Done when the daemon has been up ``spin_time`` with other nodes seen (or up
        ``max_time``) and its graph has been quiet for ``quiet_time``; at most
        ``max_time`` for this command.
        """
        if self.direct:
            super().settle()
            return
        cfg = self.discovery
        start = time.monotonic()
        while True:
            st = self._daemon_status()
            if time.monotonic() - start >= cfg.max_time or (
                    st['quiet'] >= cfg.quiet_time and (
                        st['age'] >= cfg.max_time
                        or (st['age'] >= cfg.spin_time and st['has_nodes']))):
                return
            self.spin_once(0.05)

    def wait_stable(self, probe: Any) -> None:
        """Wait until the daemon's graph has been quiet for ``quiet_time``."""
        if self.direct:
            super().wait_stable(probe)
            return
        cfg = self.discovery
        start = time.monotonic()
        while (self._daemon_status()['quiet'] < cfg.quiet_time
               and time.monotonic() - start < cfg.max_time):
            self.spin_once(0.05)

    def snapshot(self) -> tuple:
        """The daemon's graph as comparable tuples (topics, services, nodes)."""
        if self.direct:
            return super().snapshot()
        node = self.node
        return (tuple((n, tuple(t)) for n, t in node.get_topic_names_and_types()),
                tuple((n, tuple(t)) for n, t in node.get_service_names_and_types()),
                tuple(tuple(x) for x in node.get_node_names_and_namespaces()))

    def action_names_and_types(self) -> list[tuple[str, list[str]]]:
        """Actions and their types, from the daemon."""
        if self.direct:
            return super().action_names_and_types()
        return [(n, list(t)) for n, t in self.node.get_action_names_and_types()]

    def action_servers_by_node(self, name: str, namespace: str) -> list:
        """Action servers of one node, from the daemon."""
        if self.direct:
            return super().action_servers_by_node(name, namespace)
        return self.node.get_action_server_names_and_types_by_node(name, namespace)

    def action_clients_by_node(self, name: str, namespace: str) -> list:
        """Action clients of one node, from the daemon."""
        if self.direct:
            return super().action_clients_by_node(name, namespace)
        return self.node.get_action_client_names_and_types_by_node(name, namespace)


def graph_session(args: argparse.Namespace) -> RosSession:
    """Return the session a graph verb uses: the daemon's, or a direct one.

    As ros2cli's ``NodeStrategy``: without ``--no-daemon``, a running daemon of this domain
    (with this environment's discovery settings) is used; when none runs, one is spawned
    for the next commands and this one discovers directly.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments (``no_daemon``, ``spin_time``).

    Returns
    -------
    RosSession
        A :class:`DaemonSession` or a direct :class:`~ros2cli_lite.session.RosSession`.
    """
    from ros2cli_lite.argtypes import discovery_from_args
    discovery = discovery_from_args(args)
    if getattr(args, 'no_daemon', False):
        return RosSession(discovery)
    try:
        info = status()
    except ValueError as exc:           # a bad ROS_DOMAIN_ID: rclpy will say so
        logger.debug('no daemon: %s', exc)
        return RosSession(discovery)
    if info is None:
        try:
            spawn()
        except (OSError, RuntimeError) as exc:
            logger.debug('could not spawn the daemon: %s', exc)
        return RosSession(discovery)
    if compatible(info):
        return DaemonSession(discovery)
    logger.debug('the daemon on port %d has other settings; discovering directly', port())
    return RosSession(discovery)


if __name__ == '__main__':
    sys.exit(daemon_main())
