"""``ros2 service list | type | info | find | call``."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from ros2cli_lite.argtypes import (
    add_discovery_arguments,
    add_print_arguments,
    discovery_from_args,
    positive_float,
)
from ros2cli_lite.daemon import graph_session
from ros2cli_lite.errors import CliError
from ros2cli_lite.session import RosSession, absolute

# service_msgs/msg/ServiceEventInfo's constants, by value
EVENT_TYPE_NAMES = {0: 'REQUEST_SENT', 1: 'REQUEST_RECEIVED', 2: 'RESPONSE_SENT',
                    3: 'RESPONSE_RECEIVED'}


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

    p = verbs.add_parser('echo', help='Echo a service')
    p.add_argument('service_name',
                   help="Name of the ROS service to echo (e.g. '/add_two_ints')")
    p.add_argument('service_type', nargs='?',
                   help="Type of the ROS service (e.g. 'example_interfaces/srv/AddTwoInts')")
    p.add_argument('--csv', action='store_true', default=False,
                   help='Output all recursive fields separated by commas (e.g. for plotting).')
    add_print_arguments(p)
    p.add_argument('--timeout', metavar='SECONDS', type=positive_float, default=None,
                   help='Stop after this many seconds (ros2cli_lite extension; default: run '
                        'until Ctrl-C, as ros2cli)')
    add_discovery_arguments(p)
    p.set_defaults(func=echo_main, _help_parser=p)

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


def format_event(event: Any, options: Any, csv: bool = False) -> str:
    r"""Return what ``ros2 service echo`` prints for one service event message.

    Parameters
    ----------
    event : message instance
        A ``<service type>_Event`` message.
    options : msgconv.YamlOptions
        Truncation, abbreviation and style.
    csv : bool
        One comma-separated line (the event type stays a number, as ros2cli's).

    Returns
    -------
    str
        YAML with ``info.event_type`` by name (``REQUEST_SENT``, ``REQUEST_RECEIVED``,
        ``RESPONSE_SENT``, ``RESPONSE_RECEIVED``), then ``---``; ends with a newline.
    """
    from ros2cli_lite import msgconv
    from ros2cli_lite.verbs.topic import format_echo
    if csv:
        return format_echo(event, options, csv=True)
    data = msgconv.message_to_dict(event, options)
    info = data.get('info')
    if isinstance(info, dict) and 'event_type' in info:
        info['event_type'] = EVENT_TYPE_NAMES.get(info['event_type'], info['event_type'])
    return msgconv.dump_yaml(data, flow_style=options.flow_style) + '---\n'


def echo_main(args: argparse.Namespace) -> int:
    """Print the events of a service's introspection topic (``<service>/_service_event``)."""
    from rclpy.qos import QoSPresetProfiles

    from ros2cli_lite import msgconv
    name = absolute(args.service_name)
    options = msgconv.YamlOptions(
        truncate_length=None if args.full_length else args.truncate_length,
        no_arr=args.no_arr, no_str=args.no_str, flow_style=args.flow_style)
    srv_class = None
    if args.service_type is not None:
        try:
            srv_class = msgconv.import_type(args.service_type, 'srv')
        except CliError as exc:
            raise CliError(f"The service type '{args.service_type}' is invalid: "
                           f'{exc.message}') from None
    event_topic = name + '/_service_event'
    with RosSession(discovery_from_args(args)) as session:
        if srv_class is None:
            types = session.find_service_types(name)
            if not types:
                raise CliError('Could not load the type for the passed service '
                               f"('{name}' was not found; give its type after the name)")
            srv_class = msgconv.import_type(types[0], 'srv')

        def callback(event: Any) -> None:
            print(format_event(event, options, args.csv), end='')

        sub = session.node.create_subscription(
            srv_class.Event, event_topic, callback,
            QoSPresetProfiles.get_from_short_key('services_default'))
        if not session.wait_for(lambda: sub.get_publisher_count() > 0,
                                session.discovery.spin_time):
            print(f"No publishers on topic '{event_topic}'; is service introspection on the "
                  'client or server enabled?')
        end = None if args.timeout is None else time.monotonic() + args.timeout
        while end is None or time.monotonic() < end:
            session.spin_once(0.05)
    return 0
