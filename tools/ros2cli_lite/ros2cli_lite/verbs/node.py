"""``ros2 node list | info``."""

from __future__ import annotations

import argparse
import sys

from ros2cli_lite.argtypes import add_discovery_arguments
from ros2cli_lite.daemon import graph_session
from ros2cli_lite.errors import CliError
from ros2cli_lite.session import absolute


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``node`` command to the ``ros2`` parser."""
    parser = commands.add_parser('node', help='Various node related sub-commands')
    verbs = parser.add_subparsers(title='Commands', metavar='', dest='verb')
    parser.set_defaults(_help_parser=parser)

    p = verbs.add_parser('list', help='Output a list of available nodes')
    p.add_argument('-a', '--all', action='store_true', help='Display all nodes even hidden ones')
    p.add_argument('-c', '--count-nodes', action='store_true',
                   help='Only display the number of nodes discovered')
    add_discovery_arguments(p)
    p.set_defaults(func=list_main, _help_parser=p)

    p = verbs.add_parser('info', help='Output information about a node')
    p.add_argument('node_name', help='Fully qualified node name to request information with')
    p.add_argument('--include-hidden', action='store_true',
                   help='Display hidden topics, services, and actions as well')
    add_discovery_arguments(p)
    p.set_defaults(func=info_main, _help_parser=p)


def list_main(args: argparse.Namespace) -> int:
    """Print the fully qualified node names, sorted."""
    with graph_session(args) as session:
        session.settle()
        nodes = session.nodes(include_hidden=args.all)
    if args.count_nodes:
        print(len(nodes))
        return 0
    for fqn, _name, _ns in nodes:
        print(fqn)
    return 0


def format_section(title: str, names_and_types: list[tuple[str, list[str]]]) -> str:
    r"""Return one section of ``ros2 node info`` (an empty section keeps a blank line).

    Parameters
    ----------
    title : str
        E.g. ``'Publishers'``.
    names_and_types : list of (str, list of str)
        Entities and their types.

    Returns
    -------
    str
        ``'  Title:\n    /name: type\n...'`` with a final newline.

    Examples
    --------
    >>> format_section('Publishers', [('/chatter', ['std_msgs/msg/String'])])
    '  Publishers:\n    /chatter: std_msgs/msg/String\n'
    >>> format_section('Service Clients', [])
    '  Service Clients:\n\n'
    """
    lines = [f'    {name}: {", ".join(types)}' for name, types in names_and_types]
    return f'  {title}:\n' + '\n'.join(lines) + '\n'


def info_main(args: argparse.Namespace) -> int:
    """Print the publishers, subscribers, services and actions of a node."""
    from ros2cli_lite.session import is_hidden
    fqn = absolute(args.node_name)
    with graph_session(args) as session:
        # As ros2cli, a hidden node is only found with --include-hidden.
        matches = session.find_node(fqn, include_hidden=args.include_hidden)
        if not matches:
            raise CliError(f"Unable to find node '{args.node_name}'")
        if len(matches) > 1:
            print(f'There are {len(matches)} nodes in the graph with the exact name '
                  f'"{fqn}". You are seeing information about only one of them.',
                  file=sys.stderr)
        _fqn, name, namespace = matches[0]
        node = session.node
        session.wait_stable(lambda: (
            node.get_publisher_names_and_types_by_node(name, namespace),
            node.get_subscriber_names_and_types_by_node(name, namespace),
            node.get_service_names_and_types_by_node(name, namespace),
            node.get_client_names_and_types_by_node(name, namespace)))

        def visible(entries: list) -> list:
            return sorted((n, list(t)) for n, t in entries
                          if args.include_hidden or not is_hidden(n))

        sections = [
            ('Subscribers', node.get_subscriber_names_and_types_by_node(name, namespace)),
            ('Publishers', node.get_publisher_names_and_types_by_node(name, namespace)),
            ('Service Servers', node.get_service_names_and_types_by_node(name, namespace)),
            ('Service Clients', node.get_client_names_and_types_by_node(name, namespace)),
            ('Action Servers', session.action_servers_by_node(name, namespace)),
            ('Action Clients', session.action_clients_by_node(name, namespace)),
        ]
        text = fqn + '\n' + ''.join(format_section(t, visible(e)) for t, e in sections)
    print(text, end='')
    return 0
