"""``ros2 service list | type | info | find | call``."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from ros2cli_lite.argtypes import add_discovery_arguments, discovery_from_args, positive_float
from ros2cli_lite.daemon import graph_session
from ros2cli_lite.errors import CliError
from ros2cli_lite.session import RosSession, absolute


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``service`` command to the ``ros2`` parser."""
    parser = commands.add_parser('service', help='Various service related sub-commands')
    parser.add_argument('--include-hidden-services', action='store_true',
                        help='Consider hidden services as well')
    verbs = parser.add_subparsers(title='Commands', metavar='', dest='verb')
    parser.set_defaults(_help_parser=parser)

    p = verbs.add_parser('list', help='Output a list of available services')
    p.add_argument('-t', '--show-types', action='store_true',
                   help='Additionally show the service type')
    p.add_argument('-c', '--count-services', action='store_true',
                   help='Only display the number of services discovered')
    p.add_argument('--include-hidden-services', action='store_true',
                   default=argparse.SUPPRESS, help='Consider hidden services as well')
    add_discovery_arguments(p)
    p.set_defaults(func=list_main, _help_parser=p)

    p = verbs.add_parser('type', help="Output a service's type")
    p.add_argument('service_name', help="Name of the ROS service to get type (e.g. '/talker/"
                                        "list_parameters')")
    add_discovery_arguments(p)
    p.set_defaults(func=type_main, _help_parser=p)

    p = verbs.add_parser('info', help='Print information about a service')
    p.add_argument('service_name', help="Name of the ROS service to get info (e.g. "
                                        "'/add_two_ints')")
    add_discovery_arguments(p)
    p.set_defaults(func=info_main, _help_parser=p)

    p = verbs.add_parser('find', help='Output a list of available services of a given type')
    p.add_argument('service_type', help="Name of the ROS service type (e.g. "
                                        "'rcl_interfaces/srv/ListParameters')")
    p.add_argument('-c', '--count-services', action='store_true',
                   help='Only display the number of services discovered')
    p.add_argument('--include-hidden-services', action='store_true',
                   default=argparse.SUPPRESS, help='Consider hidden services as well')
    add_discovery_arguments(p)
    p.set_defaults(func=find_main, _help_parser=p)

    p = verbs.add_parser('call', help='Call a service')
    p.add_argument('service_name', help="Name of the ROS service to call to (e.g. "
                                        "'/add_two_ints')")
    p.add_argument('service_type', help="Type of the ROS service (e.g. 'std_srvs/srv/Empty')")
    values = p.add_mutually_exclusive_group()
    values.add_argument('values', nargs='?', default='{}',
                        help="Values to fill the service request with in YAML format (e.g. "
                             "'{a: 1, b: 2}'), otherwise the service request will be published "
                             'with default values')
    values.add_argument('--stdin', action='store_true', help='Read values from standard input')
    p.add_argument('-r', '--rate', metavar='N', type=positive_float,
                   help='Repeat the call at a specific rate in Hz')
    p.add_argument('--timeout', metavar='SECONDS', type=positive_float, default=None,
                   help='Longest wait for the service to appear and for each response '
                        '(ros2cli_lite extension; default: wait forever, as ros2cli)')
    p.set_defaults(func=call_main, _help_parser=p)


def _include_hidden(args: argparse.Namespace) -> bool:
    return bool(getattr(args, 'include_hidden_services', False))


def list_main(args: argparse.Namespace) -> int:
    """Print the services (``-t`` with types, ``-c`` count)."""
    with graph_session(args) as session:
        session.settle()
        services = session.services(_include_hidden(args))
    if args.count_services:
        print(len(services))
        return 0
    for name, types in services.items():
        print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0


def _lookup_service(session: RosSession, args: argparse.Namespace) -> list[str] | None:
    name = absolute(args.service_name)
    return session.lookup(lambda: session.services(_include_hidden(args)).get(name))


def type_main(args: argparse.Namespace) -> int:
    """Print the type of a service; as ros2cli, nothing and exit 1 when it is not there.

    A hidden service counts only with ``ros2 service --include-hidden-services type``.
    """
    with graph_session(args) as session:
        types = _lookup_service(session, args)
    if not types:
        return 1
    for type_name in types:
        print(type_name)
    return 0


def info_main(args: argparse.Namespace) -> int:
    """Print the type and the numbers of clients and servers of a service."""
    name = absolute(args.service_name)
    with RosSession(discovery_from_args(args)) as session:
        types = _lookup_service(session, args)
        if not types:
            raise CliError(f"Unknown service '{args.service_name}'")
        node = session.node
        session.wait_stable(lambda: (node.count_clients(name), node.count_services(name)))
        print(f"Type: {types[0] if len(types) == 1 else types}")
        print(f'Clients count: {node.count_clients(name)}')
        print(f'Services count: {node.count_services(name)}')
    return 0


def find_main(args: argparse.Namespace) -> int:
    """Print the services of one type (none, exit 0, for an unknown type)."""
    from ros2cli_lite.verbs.topic import wanted_type
    wanted = wanted_type(args.service_type, 'srv')
    with RosSession(discovery_from_args(args)) as session:
        session.settle()
        names = [n for n, t in session.services(_include_hidden(args)).items() if wanted in t]
    if args.count_services:
        print(len(names))
    else:
        for name in names:
            print(name)
    return 0


def call_main(args: argparse.Namespace) -> int:
    """Call a service once (or at ``--rate``) and print request and response."""
    from ros2cli_lite import msgconv
    srv_class = msgconv.import_type(args.service_type, 'srv')
    values = msgconv.parse_yaml_values(sys.stdin.read() if args.stdin else args.values)
    try:
        request = msgconv.fill_message(srv_class.Request(), values)
    except ValueError as exc:
        raise CliError(f'Failed to populate field: {exc}') from exc
    name = absolute(args.service_name)
    period = 1.0 / args.rate if args.rate else None
    with RosSession() as session:
        client = session.node.create_client(srv_class, name)
        if not client.service_is_ready():
            print('waiting for service to become available...')
            if not session.wait_for(client.service_is_ready, args.timeout):
                raise CliError(
                    f"Service '{name}' did not become available within {args.timeout:g} s")
        while True:
            print(f'requester: making request: {request!r}\n')
            last_call = time.monotonic()
            response = _call(session, client, request, args.timeout, name)
            print(f'response:\n{response!r}\n')
            if period is None:
                break
            session.spin_for(max(0.0, last_call + period - time.monotonic()))
    return 0


def _call(session: RosSession, client: Any, request: Any, timeout: float | None,
          name: str) -> Any:
    future = client.call_async(request)
    done = session.wait_for(future.done, timeout)
    if not done:
        client.remove_pending_request(future)
        raise CliError(f"Service '{name}' did not respond within {timeout:g} s")
    if future.exception() is not None:
        raise CliError(f'Exception while calling service: {future.exception()!r}')
    return future.result()
