"""``ros2 action list | info | type | send_goal``."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ros2cli_lite.argtypes import add_discovery_arguments
from ros2cli_lite.daemon import graph_session
from ros2cli_lite.errors import CliError
from ros2cli_lite.session import RosSession, absolute

# action_msgs/msg/GoalStatus
STATUS_NAMES = {0: 'UNKNOWN', 1: 'ACCEPTED', 2: 'EXECUTING', 3: 'CANCELING', 4: 'SUCCEEDED',
                5: 'CANCELED', 6: 'ABORTED'}
ACTIVE_STATUSES = (0, 1, 2)


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``action`` command to the ``ros2`` parser."""
    parser = commands.add_parser('action', help='Various action related sub-commands')
    verbs = parser.add_subparsers(title='Commands', metavar='', dest='verb')
    parser.set_defaults(_help_parser=parser)

    p = verbs.add_parser('info', help='Print information about an action')
    p.add_argument('action_name', help="Name of the ROS action to get info (e.g. '/fibonacci')")
    p.add_argument('-t', '--show-types', action='store_true',
                   help='Additionally show the action type')
    p.add_argument('-c', '--count', action='store_true',
                   help='Only display the number of action clients and action servers')
    add_discovery_arguments(p)
    p.set_defaults(func=info_main, _help_parser=p)

    p = verbs.add_parser('list', help='Output a list of action names')
    p.add_argument('-t', '--show-types', action='store_true',
                   help='Additionally show the action type')
    p.add_argument('-c', '--count-actions', action='store_true',
                   help='Only display the number of actions discovered')
    add_discovery_arguments(p)
    p.set_defaults(func=list_main, _help_parser=p)

    p = verbs.add_parser('send_goal', help='Send an action goal')
    p.add_argument('action_name', help="Name of the ROS action (e.g. '/fibonacci')")
    p.add_argument('action_type',
                   help="Type of the ROS action (e.g. 'example_interfaces/action/Fibonacci')")
    group = p.add_mutually_exclusive_group()
    group.add_argument('goal', nargs='?', default='{}',
                       help="Goal request values in YAML format (e.g. '{order: 10}')")
    group.add_argument('--stdin', action='store_true', help='Read goal from standard input')
    p.add_argument('-f', '--feedback', action='store_true',
                   help='Echo feedback messages for the goal')
    p.set_defaults(func=send_goal_main, _help_parser=p)

    p = verbs.add_parser('type', help="Print a action's type")
    p.add_argument('action_name', help="Name of the ROS action to get info (e.g. '/fibonacci')")
    add_discovery_arguments(p)
    p.set_defaults(func=type_main, _help_parser=p)


def validate_name(name: str, kind: str) -> None:
    """Refuse a name that is not a valid absolute ROS name, saying why.

    Parameters
    ----------
    name : str
        An absolute name (``/fibonacci``).
    kind : str
        What it names, for the message (``'action'``).

    Raises
    ------
    CliError
        For an empty token (``//``, a trailing ``/``), a token starting with a digit, or a
        character other than letters, digits, ``_`` and ``/``.

    Examples
    --------
    >>> validate_name('/robot/fibonacci', 'action')
    >>> try:
    ...     validate_name('/robot/2fast', 'action')
    ... except CliError as exc:
    ...     print(exc.message)
    Invalid action name '/robot/2fast': a token must not start with a digit
    """
    tokens = name[1:].split('/')
    if name == '/' or any(not t for t in tokens):
        why = 'it must not be empty, end with / or contain //'
    elif any(not all(c.isascii() and (c.isalnum() or c == '_') for c in t) for t in tokens):
        why = 'only letters, digits, _ and / are allowed'
    elif any(t[0].isdigit() for t in tokens):
        why = 'a token must not start with a digit'
    else:
        return
    raise CliError(f"Invalid {kind} name '{name}': {why}")


def _actions(session: RosSession) -> dict[str, list[str]]:
    return {n: list(t) for n, t in sorted(session.action_names_and_types())}


def list_main(args: argparse.Namespace) -> int:
    """Print the actions (``-t`` with types, ``-c`` count)."""
    with graph_session(args) as session:
        session.settle()
        actions = _actions(session)
    if args.count_actions:
        print(len(actions))
        return 0
    for name, types in actions.items():
        print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0


def type_main(args: argparse.Namespace) -> int:
    """Print the type of an action; as ros2cli, nothing and exit 1 when it is not there."""
    name = absolute(args.action_name)
    with graph_session(args) as session:
        types = session.lookup(lambda: _actions(session).get(name))
    if not types:
        return 1
    for type_name in types:
        print(type_name)
    return 0


def clients_and_servers(session: RosSession, action: str) -> tuple[list, list]:
    """Return ``[(node, types)]`` of the clients and of the servers of an action.

    Parameters
    ----------
    session : RosSession
        A direct or daemon session.
    action : str
        The absolute action name.

    Returns
    -------
    tuple of list
        Clients, then servers, each sorted by node name.
    """
    clients, servers = [], []
    for fqn, name, namespace in session.nodes(include_hidden=True):
        for entries, out in ((session.action_clients_by_node(name, namespace), clients),
                             (session.action_servers_by_node(name, namespace), servers)):
            out.extend((fqn, list(t)) for n, t in entries if n == action)
    return sorted(clients), sorted(servers)


def info_main(args: argparse.Namespace) -> int:
    """Print the clients and servers of an action (``-t`` types, ``-c`` counts only)."""
    action = absolute(args.action_name)
    validate_name(action, 'action')
    with graph_session(args) as session:
        # as ros2cli, an action nobody offers or uses is listed with zero of each; wait for
        # it to show up with its nodes as one would for a named look-up (its topics can be
        # discovered before the nodes that own them), then for the graph to be quiet
        session.lookup(lambda: action in _actions(session)
                       and any(clients_and_servers(session, action)))
        session.wait_stable(lambda: clients_and_servers(session, action))
        clients, servers = clients_and_servers(session, action)
    print(f'Action: {args.action_name}')
    for title, entries in (('Action clients', clients), ('Action servers', servers)):
        print(f'{title}: {len(entries)}')
        if not args.count:
            for node_name, types in entries:
                print(f"    {node_name} [{', '.join(types)}]" if args.show_types
                      else f'    {node_name}')
    return 0


def send_goal_main(args: argparse.Namespace) -> int:
    """Send one goal, print feedback (``-f``) and the result; Ctrl-C cancels the goal."""
    from ros2cli_lite import msgconv
    try:
        action_class = msgconv.import_type(args.action_type, 'action')
    except CliError as exc:
        raise CliError(f'The passed action type is invalid: {exc.message}') from None
    values = msgconv.parse_yaml_values(sys.stdin.read() if args.stdin else args.goal)
    try:
        goal = msgconv.fill_message(action_class.Goal(), values)
    except ValueError as exc:
        raise CliError(f'Failed to populate message fields: {exc}') from exc
    name = absolute(args.action_name)
    validate_name(name, 'action')
    options = msgconv.YamlOptions(truncate_length=None)
    node_name = f"_ros2cli_lite_send_goal_{args.action_type.replace('/', '_')}"
    with RosSession(node_name=node_name) as session:
        return _send_goal(session, action_class, name, goal, args.feedback, options)


def _send_goal(session: RosSession, action_class: Any, name: str, goal: Any,
               feedback: bool, options: Any) -> int:
    from rclpy.action import ActionClient

    from ros2cli_lite import msgconv
    client = ActionClient(session.node, action_class, name)

    def on_feedback(message: Any) -> None:
        print(f'Feedback:\n    {msgconv.message_to_yaml(message.feedback, options)}')

    goal_handle = None
    try:
        print('Waiting for an action server to become available...')
        session.wait_for(client.server_is_ready, None)
        print(f'Sending goal:\n     {msgconv.message_to_yaml(goal, options)}')
        goal_future = client.send_goal_async(goal, on_feedback if feedback else None)
        session.wait_for(goal_future.done, None)
        goal_handle = goal_future.result()
        if goal_handle is None:
            raise CliError(f'Exception while sending goal: {goal_future.exception()!r}')
        if not goal_handle.accepted:
            print('Goal was rejected.')
            goal_handle = None
            return 0
        print(f'Goal accepted with ID: {bytes(goal_handle.goal_id.uuid).hex()}\n')
        result_future = goal_handle.get_result_async()
        session.wait_for(result_future.done, None)
        result = result_future.result()
        if result is None:
            raise CliError(f'Exception while getting result: {result_future.exception()!r}')
        goal_handle = None
        print(f'Result:\n    {msgconv.message_to_yaml(result.result, options)}')
        print(f'Goal finished with status: {STATUS_NAMES.get(result.status, "UNKNOWN")}')
        return 0
    finally:
        if goal_handle is not None and goal_handle.status in ACTIVE_STATUSES:
            _cancel(session, goal_handle)
        client.destroy()


def _cancel(session: RosSession, goal_handle: Any) -> None:
    print('Canceling goal...')
    future = goal_handle.cancel_goal_async()
    if not session.wait_for(future.done, 10.0) or future.result() is None:
        raise CliError('Exception while canceling goal: no response from the action server')
    canceling = future.result().goals_canceling
    if len(canceling) == 0:
        raise CliError('Failed to cancel goal')
    if len(canceling) > 1:
        raise CliError('More than one goal canceled')
    if bytes(canceling[0].goal_id.uuid) != bytes(goal_handle.goal_id.uuid):
        raise CliError('Canceled goal with incorrect goal ID')
    print('Goal canceled.')

