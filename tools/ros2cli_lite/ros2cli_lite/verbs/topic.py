"""``ros2 topic list | info | type | find | echo | pub | hz | bw | delay``."""

from __future__ import annotations

import argparse
import sys
import time
from typing import TYPE_CHECKING, Any

from ros2cli_lite.argtypes import (
    add_discovery_arguments,
    add_print_arguments,
    discovery_from_args,
    nonnegative_float,
    nonnegative_int,
    positive_float,
    positive_int,
)
from ros2cli_lite.daemon import graph_session
from ros2cli_lite.errors import CliError
from ros2cli_lite.session import RosSession, absolute

if TYPE_CHECKING:
    from ros2cli_lite import msgconv

# The short keys of rclpy's QoSPresetProfiles and policies (Jazzy), as ros2cli offers them;
# written out so that building the parser does not import rclpy.
QOS_PROFILES = ('unknown', 'default', 'system_default', 'sensor_data', 'services_default',
                'parameters', 'parameter_events', 'action_status_default', 'best_available')
QOS_HISTORIES = ('system_default', 'keep_last', 'keep_all', 'unknown')
QOS_RELIABILITIES = ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available')
QOS_DURABILITIES = ('system_default', 'transient_local', 'volatile', 'unknown',
                    'best_available')
QOS_LIVELINESSES = ('system_default', 'automatic', 'manual_by_topic', 'unknown',
                    'best_available')
DEFAULT_WINDOW_SIZE = 10000
DEFAULT_BW_WINDOW_SIZE = 100


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``topic`` command to the ``ros2`` parser."""
    parser = commands.add_parser('topic', help='Various topic related sub-commands')
    parser.add_argument('--include-hidden-topics', action='store_true',
                        help='Consider hidden topics as well')
    verbs = parser.add_subparsers(title='Commands', metavar='', dest='verb')
    parser.set_defaults(_help_parser=parser)

    p = verbs.add_parser('list', help='Output a list of available topics')
    p.add_argument('-t', '--show-types', action='store_true',
                   help='Additionally show the topic type')
    p.add_argument('-c', '--count-topics', action='store_true',
                   help='Only display the number of topics discovered')
    p.add_argument('-v', '--verbose', action='store_true',
                   help='List full details about each topic')
    p.add_argument('--include-hidden-topics', action='store_true', default=argparse.SUPPRESS,
                   help='Consider hidden topics as well')
    add_discovery_arguments(p)
    p.set_defaults(func=list_main, _help_parser=p)

    p = verbs.add_parser('info', help='Print information about a topic')
    p.add_argument('topic_name', help="Name of the ROS topic to get info (e.g. '/chatter')")
    p.add_argument('-v', '--verbose', action='store_true',
                   help='Print detailed information like the node name, node namespace, '
                        'topic type, GUID and QoS Profile of the publishers and subscribers')
    add_discovery_arguments(p)
    p.set_defaults(func=info_main, _help_parser=p)

    p = verbs.add_parser('type', help='Print a topic\'s type')
    p.add_argument('topic_name', help="Name of the ROS topic to get type (e.g. '/chatter')")
    add_discovery_arguments(p)
    p.set_defaults(func=type_main, _help_parser=p)

    p = verbs.add_parser('find', help='Output a list of available topics of a given type')
    p.add_argument('topic_type', help="Name of the ROS topic type (e.g. 'std_msgs/msg/String')")
    p.add_argument('-c', '--count-topics', action='store_true',
                   help='Only display the number of topics discovered')
    p.add_argument('--include-hidden-topics', action='store_true', default=argparse.SUPPRESS,
                   help='Consider hidden topics as well')
    add_discovery_arguments(p)
    p.set_defaults(func=find_main, _help_parser=p)

    p = verbs.add_parser('echo', help='Output messages from a topic')
    p.add_argument('topic_name', help="Name of the ROS topic to listen to (e.g. '/chatter')")
    p.add_argument('message_type', nargs='?',
                   help="Type of the ROS message (e.g. 'std_msgs/msg/String')")
    _add_qos_arguments(p, 'subscribe', 'sensor_data')
    p.add_argument('--csv', action='store_true',
                   help='Output all recursive fields separated by commas (e.g. for plotting)')
    p.add_argument('--field', type=str, default=None,
                   help="Echo a selected field of a message. Use '.' to select sub-fields "
                        "(e.g. 'ros2 topic echo /odom --field pose.pose.position')")
    add_print_arguments(p)
    p.add_argument('--no-lost-messages', action='store_true',
                   help="Don't report when a message is lost")
    p.add_argument('--raw', action='store_true', help='Echo the raw binary representation')
    p.add_argument('--filter', dest='filter_expr',
                   help='Python expression to filter messages that are printed. Expression can '
                        'use Python builtins as well as m (the message, or the --field value)')
    p.add_argument('--once', action='store_true',
                   help='Print the first message received and then exit')
    p.add_argument('--timeout', metavar='N', type=positive_float, default=None,
                   help='Stop after N seconds; without a message type, also the longest wait '
                        'for the topic to appear')
    p.add_argument('--include-message-info', '-i', action='store_true',
                   help='Shows the associated message info')
    add_discovery_arguments(p)
    p.set_defaults(func=echo_main, _help_parser=p)

    p = verbs.add_parser('pub', help='Publish a message to a topic')
    p.add_argument('topic_name', help="Name of the ROS topic to publish to (e.g. '/chatter')")
    p.add_argument('message_type', help="Type of the ROS message (e.g. 'std_msgs/String')")
    values = p.add_mutually_exclusive_group()
    values.add_argument('values', nargs='?', default='{}',
                        help="Values to fill the message with in YAML format (e.g. 'data: "
                             "Hello World'), otherwise the message will be published with "
                             'default values')
    values.add_argument('--stdin', action='store_true', help='Read values from standard input')
    p.add_argument('-r', '--rate', metavar='N', type=positive_float, default=1.0,
                   help='Publishing rate in Hz (default: 1)')
    p.add_argument('-p', '--print', metavar='N', type=nonnegative_int, default=1,
                   help='Only print every N-th published message (default: 1, 0: never)')
    group = p.add_mutually_exclusive_group()
    group.add_argument('-1', '--once', action='store_true',
                       help='Publish one message and exit')
    group.add_argument('-t', '--times', type=positive_int, metavar='N',
                       help='Publish this number of times and then exit')
    p.add_argument('-w', '--wait-matching-subscriptions', type=nonnegative_int, default=None,
                   metavar='N',
                   help='Wait until finding the specified number of matching subscriptions. '
                        "Defaults to 1 when using '-1'/'--once'/'--times', otherwise 0")
    p.add_argument('--max-wait-time-secs', type=positive_float, default=None, metavar='S',
                   help='Longest wait for the matching subscriptions (default: forever)')
    p.add_argument('--keep-alive', metavar='N', type=nonnegative_float, default=0.1,
                   help='Keep publishing node alive for N seconds after the last msg '
                        '(default: 0.1)')
    p.add_argument('-n', '--node-name', help='Name of the created publishing node')
    _add_qos_arguments(p, 'publish', 'default')
    p.set_defaults(func=pub_main, _help_parser=p)

    p = verbs.add_parser('hz', help='Print the average receiving rate to screen')
    p.add_argument('topic_name', help="Name of the ROS topic to listen to (e.g. '/chatter')")
    p.add_argument('--window', '-w', dest='window_size', type=positive_int,
                   default=DEFAULT_WINDOW_SIZE, metavar='WINDOW',
                   help='window size, in # of messages, for calculating rate '
                        f'(default: {DEFAULT_WINDOW_SIZE})')
    p.add_argument('--filter', dest='filter_expr', default=None, metavar='EXPR',
                   help='only measure messages matching the specified Python expression')
    p.add_argument('--wall-time', dest='use_wtime', action='store_true',
                   help='Accepted for compatibility: rates always use the wall clock here')
    p.add_argument('--timeout', metavar='N', type=positive_float, default=None,
                   help='Stop after N seconds (ros2cli_lite extension); exits 1 if the topic '
                        'never appeared or no rate could be computed')
    add_discovery_arguments(p)
    p.set_defaults(func=hz_main, _help_parser=p)

    p = verbs.add_parser('bw', help='Display bandwidth used by topic')
    p.add_argument('topic_name', metavar='topic',
                   help='Topic name to monitor for bandwidth utilization')
    p.add_argument('--window', '-w', type=positive_int, default=DEFAULT_BW_WINDOW_SIZE,
                   metavar='WINDOW',
                   help='maximum window size, in # of messages, for calculating rate '
                        f'(default: {DEFAULT_BW_WINDOW_SIZE})')
    add_discovery_arguments(p)
    p.set_defaults(func=bw_main, _help_parser=p)

    p = verbs.add_parser('delay', help='Display delay of topic from timestamp in header')
    p.add_argument('topic_name', metavar='topic', help='Topic name to calculate the delay for')
    p.add_argument('--window', '-w', type=positive_int, default=DEFAULT_WINDOW_SIZE,
                   metavar='WINDOW',
                   help='window size, in # of messages, for calculating the delay '
                        f'(default: {DEFAULT_WINDOW_SIZE})')
    add_discovery_arguments(p)
    p.set_defaults(func=delay_main, _help_parser=p)


def _add_qos_arguments(parser: argparse.ArgumentParser, entity: str, default: str) -> None:
    parser.add_argument(
        '--qos-profile', choices=QOS_PROFILES, default=default,
        help=f'Quality of service preset profile to {entity} with (default: {default})')
    parser.add_argument('--qos-depth', metavar='N', type=nonnegative_int, default=None,
                        help=f'Queue size setting to {entity} with (overrides depth value of '
                             '--qos-profile option)')
    parser.add_argument('--qos-history', choices=QOS_HISTORIES, default=None,
                        help=f'History of samples setting to {entity} with (overrides history '
                             'value of --qos-profile option)')
    adapted = (', default: compatible profile with running endpoints'
               if entity == 'subscribe' else '')
    parser.add_argument('--qos-reliability', choices=QOS_RELIABILITIES, default=None,
                        help=f'Quality of service reliability setting to {entity} with '
                             f'(overrides reliability value of --qos-profile option{adapted})')
    parser.add_argument('--qos-durability', choices=QOS_DURABILITIES, default=None,
                        help=f'Quality of service durability setting to {entity} with '
                             f'(overrides durability value of --qos-profile option{adapted})')
    parser.add_argument('--qos-liveliness', choices=QOS_LIVELINESSES, default=None,
                        help=f'Quality of service liveliness setting to {entity} with '
                             '(overrides liveliness value of --qos-profile option)')
    parser.add_argument('--qos-liveliness-lease-duration-seconds', metavar='S',
                        type=nonnegative_float, default=None,
                        help=f'Quality of service liveliness lease duration setting to {entity} '
                             'with (overrides liveliness lease duration value of --qos-profile '
                             'option)')


def qos_from_args(args: argparse.Namespace, session: RosSession | None = None,
                  topic: str | None = None) -> Any:
    """Build the QoS profile of a command as ros2cli does.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments with the ``--qos-*`` options.
    session : RosSession, optional
        When given with ``topic`` and no ``--qos-depth/-history/-reliability/-durability/
        -liveliness/-liveliness-lease-duration-seconds`` override, the reliability and
        durability of the preset follow the topic's publishers (reliable / transient local
        only if all of them offer it, with a note when only some do), as ros2cli's echo does.
    topic : str, optional
        The topic name.

    Returns
    -------
    rclpy.qos.QoSProfile
        A copy of the ``--qos-profile`` preset, adapted or overridden. As ros2cli, a depth of
        0 is no override, and a transient-local profile of depth 0 gets depth 1.
    """
    from rclpy.duration import Duration
    from rclpy.qos import (
        QoSDurabilityPolicy,
        QoSHistoryPolicy,
        QoSLivelinessPolicy,
        QoSPresetProfiles,
        QoSProfile,
        QoSReliabilityPolicy,
    )
    base = QoSPresetProfiles.get_from_short_key(args.qos_profile)
    profile = QoSProfile(history=base.history, depth=base.depth, reliability=base.reliability,
                         durability=base.durability, lifespan=base.lifespan,
                         deadline=base.deadline, liveliness=base.liveliness,
                         liveliness_lease_duration=base.liveliness_lease_duration,
                         avoid_ros_namespace_conventions=base.avoid_ros_namespace_conventions)
    lease = args.qos_liveliness_lease_duration_seconds
    overridden = any(v is not None for v in (
        args.qos_depth, args.qos_history, args.qos_reliability, args.qos_durability,
        args.qos_liveliness, lease))
    if session is not None and topic is not None and not overridden:
        infos = session.node.get_publishers_info_by_topic(absolute(topic))
        if infos:
            reliable = [i.qos_profile.reliability == QoSReliabilityPolicy.RELIABLE
                        for i in infos]
            latched = [i.qos_profile.durability == QoSDurabilityPolicy.TRANSIENT_LOCAL
                       for i in infos]
            if any(reliable) and not all(reliable):
                print('Some, but not all, publishers are offering '
                      'QoSReliabilityPolicy.RELIABLE. Falling back to '
                      'QoSReliabilityPolicy.BEST_EFFORT as it will connect to all publishers')
            if any(latched) and not all(latched):
                print('Some, but not all, publishers are offering '
                      'QoSDurabilityPolicy.TRANSIENT_LOCAL. Falling back to '
                      'QoSDurabilityPolicy.VOLATILE as it will connect to all publishers')
            profile.reliability = (QoSReliabilityPolicy.RELIABLE if all(reliable)
                                   else QoSReliabilityPolicy.BEST_EFFORT)
            profile.durability = (QoSDurabilityPolicy.TRANSIENT_LOCAL if all(latched)
                                  else QoSDurabilityPolicy.VOLATILE)
        return profile
    if args.qos_history is not None:
        profile.history = QoSHistoryPolicy.get_from_short_key(args.qos_history)
    if args.qos_durability is not None:
        profile.durability = QoSDurabilityPolicy.get_from_short_key(args.qos_durability)
    if args.qos_reliability is not None:
        profile.reliability = QoSReliabilityPolicy.get_from_short_key(args.qos_reliability)
    if args.qos_liveliness is not None:
        profile.liveliness = QoSLivelinessPolicy.get_from_short_key(args.qos_liveliness)
    if lease:
        profile.liveliness_lease_duration = Duration(seconds=lease)
    if args.qos_depth:
        profile.depth = args.qos_depth
    elif profile.durability == QoSDurabilityPolicy.TRANSIENT_LOCAL and profile.depth == 0:
        profile.depth = 1
    return profile


def _include_hidden(args: argparse.Namespace) -> bool:
    return bool(getattr(args, 'include_hidden_topics', False))


# ------------------------------------------------------------------------------ list/info

def list_main(args: argparse.Namespace) -> int:
    """Print the topics (``-t`` with types, ``-c`` count, ``-v`` publishers/subscribers)."""
    with graph_session(args) as session:
        session.settle()
        topics = session.topics(_include_hidden(args))
        if args.count_topics:
            print(len(topics))
            return 0
        if args.verbose:
            for title, count, word in (
                    ('Published topics:', session.node.count_publishers, 'publisher'),
                    ('Subscribed topics:', session.node.count_subscribers, 'subscriber')):
                print(title)
                for name, types in topics.items():
                    n = count(name)
                    if n:
                        print(f" * {name} [{', '.join(types)}] {n} {word}{'s' if n > 1 else ''}")
                print()
            return 0
        for name, types in topics.items():
            print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0


def _lookup_topic(session: RosSession, topic: str) -> list[str]:
    types = session.find_topic_types(topic)
    if not types:
        raise CliError(f"Unknown topic '{absolute(topic)}'")
    return types


def info_main(args: argparse.Namespace) -> int:
    """Print the type and publisher/subscription counts (``-v``: endpoints and QoS)."""
    with graph_session(args) as session:
        topic = absolute(args.topic_name)
        types = _lookup_topic(session, topic)
        node = session.node
        session.wait_stable(lambda: (node.count_publishers(topic), node.count_subscribers(topic)))
        end = '\n\n' if args.verbose else '\n'
        print(f"Type: {types[0] if len(types) == 1 else ', '.join(types)}", end=end)
        if args.verbose:
            session.wait_for(lambda: all(
                i.node_name != '_NODE_NAME_UNKNOWN_'
                for i in [*node.get_publishers_info_by_topic(topic),
                          *node.get_subscriptions_info_by_topic(topic)]),
                session.discovery.lookup_timeout)
        print(f'Publisher count: {node.count_publishers(topic)}', end=end)
        if args.verbose:
            for info in node.get_publishers_info_by_topic(topic):
                print(info, end=end)
        print(f'Subscription count: {node.count_subscribers(topic)}', end=end)
        if args.verbose:
            for info in node.get_subscriptions_info_by_topic(topic):
                print(info, end=end)
    return 0


def type_main(args: argparse.Namespace) -> int:
    """Print the type(s) of a topic; as ros2cli, nothing and exit 1 when it is not there.

    A hidden topic counts only with ``ros2 topic --include-hidden-topics type``.
    """
    name = absolute(args.topic_name)
    with graph_session(args) as session:
        types = session.lookup(lambda: session.topics(_include_hidden(args)).get(name))
    if not types:
        return 1
    for type_name in types:
        print(type_name)
    return 0


def wanted_type(type_name: str, kind: str) -> str:
    """The ``pkg/kind/Name`` form of a type to find, or the text as given if it is not one.

    Parameters
    ----------
    type_name : str
        ``pkg/kind/Name`` or ``pkg/Name``.
    kind : {'msg', 'srv'}
        The kind of the two-part form.

    Returns
    -------
    str
        The three-part name; any other text unchanged (it then matches nothing, and
        ``find`` prints nothing and exits 0, as ros2cli).

    Examples
    --------
    >>> wanted_type('std_msgs/String', 'msg'), wanted_type('nonsense', 'msg')
    ('std_msgs/msg/String', 'nonsense')
    """
    from ros2cli_lite import msgconv
    try:
        return '/'.join(msgconv.split_type_name(type_name, kind))
    except CliError:
        return type_name


def find_main(args: argparse.Namespace) -> int:
    """Print the topics of one type."""
    wanted = wanted_type(args.topic_type, 'msg')
    with RosSession(discovery_from_args(args)) as session:
        session.settle()
        names = [n for n, t in session.topics(_include_hidden(args)).items() if wanted in t]
    if args.count_topics:
        print(len(names))
    else:
        for name in names:
            print(name)
    return 0


# ------------------------------------------------------------------------------ echo

def _resolve_message_class(session: RosSession, topic: str, type_name: str | None,
                           timeout: float | None, blocking: bool) -> type:
    from ros2cli_lite import msgconv
    if type_name is not None:
        return msgconv.import_type(type_name, 'msg')
    name = absolute(topic)
    start = time.monotonic()
    if timeout is None:
        types = session.find_topic_types(name)
    else:
        types = session.find_topic_types(
            name, timeout=min(session.discovery.lookup_timeout, timeout))
    if not types:
        print(f'WARNING: topic [{name}] does not appear to be published yet')
        if blocking or timeout is not None:
            left = None if timeout is None else max(0.0, timeout - (time.monotonic() - start))
            types = session.wait_for(lambda: session.topics(True).get(name), left)
    if not types:
        raise CliError('Could not determine the type for the passed topic')
    if len(types) > 1:
        raise CliError(f"Cannot echo topic '{topic}', as it contains more than one type: "
                       f"[{', '.join(types)}]")
    return msgconv.import_type(types[0], 'msg')


def _csv_line(value: Any) -> str:
    # As ros2cli: a comma goes before a part only once the line is non-empty.
    if isinstance(value, (dict, list)):
        line = ''
        for item in (value.values() if isinstance(value, dict) else value):
            part = _csv_line(item)
            line = f'{line},{part}' if line else part
        return line
    return str(value)


def format_echo(value: Any, options: msgconv.YamlOptions, csv: bool = False) -> str:
    r"""Return the text ``ros2 topic echo`` prints for one message (or selected field).

    Parameters
    ----------
    value : Any
        A message, the value of the ``--field`` sub-field, or the bytes of ``--raw``.
    options : msgconv.YamlOptions
        Truncation, abbreviation and style.
    csv : bool
        One comma-separated line instead of YAML.

    Returns
    -------
    str
        A message: YAML text followed by ``---`` (with ``csv``, the line alone). Anything
        else (a field that is not a message, raw bytes): ``str(value)`` and ``---``, as
        ros2cli prints it (an array field is the Python array, not truncated). Ends with a
        newline.

    Examples
    --------
    >>> from std_msgs.msg import String
    >>> from ros2cli_lite.msgconv import YamlOptions
    >>> format_echo(String(data='hi'), YamlOptions())
    'data: hi\n---\n'
    >>> format_echo([1.5, 2.0], YamlOptions())
    '[1.5, 2.0]\n---\n'
    """
    from ros2cli_lite import msgconv
    if not hasattr(value, 'get_fields_and_field_types'):
        return f'{value}\n---\n'
    if csv:
        return _csv_line(msgconv.value_to_plain(value, None, options)) + '\n'
    return msgconv.message_to_yaml(value, options) + '---\n'


def compile_filter(expr: str | None) -> Any:
    """Compile a ``--filter`` expression into a predicate of ``m``.

    Parameters
    ----------
    expr : str or None
        A Python expression using ``m`` and the builtins, e.g. ``"'5' in m.data"``.

    Returns
    -------
    callable or None
        ``predicate(m) -> bool``; None without an expression.

    Raises
    ------
    CliError
        When the expression is not valid Python.

    Examples
    --------
    >>> compile_filter('m > 2')(3), compile_filter('m > 2')(1)
    (True, False)
    """
    if not expr:
        return None
    try:
        code = compile(expr, '<--filter>', 'eval')
    except SyntaxError as exc:
        raise CliError(f'Invalid --filter expression {expr!r}: {exc.msg}') from exc

    def predicate(m: Any) -> bool:
        try:
            return bool(eval(code, {}, {'m': m}))  # noqa: S307 - the user's own expression
        except Exception as exc:  # noqa: BLE001 - reported as the user's error
            raise CliError(f'The --filter expression {expr!r} failed: '
                           f'{type(exc).__name__}: {exc}') from exc
    return predicate


def _message_info_text(info: dict[str, int], csv: bool) -> str:
    import yaml
    if csv:
        return ','.join(str(v) for v in info.values())
    return yaml.safe_dump(dict(info)) + '---\n'


def echo_main(args: argparse.Namespace) -> int:
    """Subscribe and print messages until Ctrl-C, ``--once`` or ``--timeout``.

    As ros2cli, the end of ``--timeout`` is a normal end (exit 0) even without a message;
    ``--filter`` sees ``m``, the message or its ``--field`` value.
    """
    from rclpy.event_handler import SubscriptionEventCallbacks, UnsupportedEventTypeError

    from ros2cli_lite import msgconv
    options = msgconv.YamlOptions(
        truncate_length=None if args.full_length else args.truncate_length,
        no_arr=args.no_arr, no_str=args.no_str, flow_style=args.flow_style)
    if args.raw and args.field:
        raise CliError('--field cannot be used with --raw (the raw message is bytes)')
    keep = compile_filter(args.filter_expr)
    topic = absolute(args.topic_name)
    start = time.monotonic()
    given = msgconv.import_type(args.message_type, 'msg') if args.message_type else None
    if given is not None and args.field:
        msgconv.check_field_path(given, args.field)
    with RosSession(discovery_from_args(args)) as session:
        if given is None:
            msg_class = _resolve_message_class(session, topic, None, args.timeout,
                                               blocking=False)
        else:
            msg_class = given
            session.find_topic_types(topic, timeout=session.discovery.spin_time)
        parts = msgconv.check_field_path(msg_class, args.field) if args.field else None
        qos = qos_from_args(args, session, topic)
        received = 0

        def callback(msg: Any, info: dict[str, int]) -> None:
            nonlocal received
            if args.once and received:
                return
            value = msgconv.get_field(msg, parts) if parts else msg
            if keep is not None and not keep(value):
                return
            received += 1
            text = format_echo(value, options, args.csv)
            if args.include_message_info:
                if args.csv and hasattr(value, 'get_fields_and_field_types'):
                    text = f'{_message_info_text(info, True)},{text}'
                elif not hasattr(value, 'get_fields_and_field_types'):
                    text = ('---Got new message, message info:---\n'
                            f'{info}\n---Message data:---\n{text}')
                else:
                    text = _message_info_text(info, False) + text
            sys.stdout.write(text)
            sys.stdout.flush()

        def lost(status: Any) -> None:
            sys.stdout.write('A message was lost!!!\n\ttotal count change:'
                             f'{status.total_count_change}\n\ttotal count: '
                             f'{status.total_count}---\n')

        events = None if args.no_lost_messages else SubscriptionEventCallbacks(
            message_lost=lost)
        try:
            session.node.create_subscription(msg_class, topic, callback, qos,
                                             event_callbacks=events, raw=args.raw)
        except UnsupportedEventTypeError:  # an RMW without the message-lost event
            session.node.create_subscription(msg_class, topic, callback, qos, raw=args.raw)
        while not (args.once and received):
            if args.timeout is not None and time.monotonic() - start >= args.timeout:
                break
            session.spin_once(0.05)
    return 0


# ------------------------------------------------------------------------------ pub

def pub_main(args: argparse.Namespace) -> int:
    """Publish a message once, N times or at a rate until Ctrl-C."""
    from ros2cli_lite import msgconv
    msg_class = msgconv.import_type(args.message_type, 'msg')
    text = read_stdin() if args.stdin else args.values
    values = msgconv.parse_yaml_values(text)

    def make() -> Any:
        try:
            return msgconv.fill_message(msg_class(), values)
        except ValueError as exc:
            raise CliError(f'Failed to populate field: {exc}') from exc

    msg = make()
    refresh = any(word in str(text) for word in ('now', 'auto'))
    times = 1 if args.once else args.times
    wait_subs = args.wait_matching_subscriptions
    if wait_subs is None:
        wait_subs = 1 if times else 0
    with RosSession(node_name=args.node_name) as session:
        publisher = session.node.create_publisher(msg_class, absolute(args.topic_name),
                                                  qos_from_args(args))
        if wait_subs:
            print(f'Waiting for at least {wait_subs} matching subscription(s)...')
            found = session.wait_for(lambda: publisher.get_subscription_count() >= wait_subs,
                                     args.max_wait_time_secs)
            if not found:
                raise CliError(
                    f'Timed out waiting for subscribers: Expected {wait_subs} subscribers but '
                    f'only got {publisher.get_subscription_count()} subscribers')
        print('publisher: beginning loop')
        period = 1.0 / args.rate
        count = 0
        next_time = time.monotonic()
        while times is None or count < times:
            if refresh and count:
                msg = make()
            publisher.publish(msg)
            count += 1
            if args.print and count % args.print == 0:
                print(f'publishing #{count}: {msg!r}\n')
            if times is not None and count >= times:
                break
            next_time += period
            while (left := next_time - time.monotonic()) > 0:
                session.spin_once(min(left, 0.05))
        session.spin_for(args.keep_alive)
        _wait_for_acks(publisher)
    return 0


def read_stdin() -> str:
    """Read all of standard input (the values of ``--stdin``) as text.

    Returns
    -------
    str
        Everything up to end of file.
    """
    return sys.stdin.read()


def _wait_for_acks(publisher: Any, timeout: float = 2.0) -> None:
    """Give a reliable publisher up to ``timeout`` s for its subscribers to acknowledge."""
    from rclpy.duration import Duration
    from rclpy.qos import QoSReliabilityPolicy
    if publisher.qos_profile.reliability == QoSReliabilityPolicy.RELIABLE:
        publisher.wait_for_all_acked(Duration(seconds=timeout))


# ------------------------------------------------------------------------------ hz

def hz_main(args: argparse.Namespace) -> int:
    """Print the receive rate about once a second until Ctrl-C (or ``--timeout``)."""
    from rclpy.qos import qos_profile_sensor_data

    from ros2cli_lite.stats import RateWindow
    keep = compile_filter(args.filter_expr)
    topic = absolute(args.topic_name)
    start = time.monotonic()
    window = RateWindow(args.window_size)
    printed = False
    with RosSession(discovery_from_args(args)) as session:
        msg_class = _resolve_message_class(session, topic, None, args.timeout, blocking=True)
        fresh = False

        def callback(msg: Any) -> None:
            nonlocal fresh
            if keep is not None and not keep(msg):
                return
            window.add(time.monotonic_ns())
            fresh = True

        # As ros2cli: the sensor-data profile (best effort matches every publisher); the
        # messages are only deserialised when a --filter needs them.
        session.node.create_subscription(msg_class, topic, callback, qos_profile_sensor_data,
                                         raw=keep is None)
        last_print = time.monotonic()
        while args.timeout is None or time.monotonic() - start < args.timeout:
            session.spin_once(0.05)
            now = time.monotonic()
            if fresh and now - last_print >= 1.0:
                stats = window.stats()
                if stats is not None:
                    print(stats.format(), flush=True)
                    printed = True
                    last_print, fresh = now, False
    if not printed:
        raise CliError(f'No rate computed for [{topic}] within {args.timeout:g} s')
    return 0


# ------------------------------------------------------------------------------ bw

def bw_main(args: argparse.Namespace) -> int:
    """Print the received bandwidth about once a second until Ctrl-C.

    The sizes are those of the serialised messages (CDR, with its 4-byte header), as
    ros2cli measures them; ``sensor_data`` QoS.
    """
    from rclpy.qos import qos_profile_sensor_data

    from ros2cli_lite.stats import BandwidthWindow
    topic = absolute(args.topic_name)
    window = BandwidthWindow(args.window)
    with RosSession(discovery_from_args(args)) as session:
        msg_class = _resolve_message_class(session, topic, None, None, blocking=True)
        session.node.create_subscription(
            msg_class, topic, lambda raw: window.add(time.monotonic_ns(), len(raw)),
            qos_profile_sensor_data, raw=True)
        print(f'Subscribed to [{topic}]')
        next_print = time.monotonic() + 1.0
        while True:
            session.spin_once(0.05)
            if time.monotonic() >= next_print:
                next_print += 1.0
                stats = window.stats(time.monotonic_ns())
                if stats is not None:
                    print(stats.format(), flush=True)


# ------------------------------------------------------------------------------ delay

def delay_main(args: argparse.Namespace) -> int:
    """Print the delay from ``header.stamp`` to reception about once a second until Ctrl-C.

    The reception time is the system clock (``--use-sim-time`` is not supported); a type
    without a ``header`` field fails with ros2cli's ``msg does not have header``.
    """
    from rclpy.qos import qos_profile_sensor_data

    from ros2cli_lite.stats import DelayWindow
    topic = absolute(args.topic_name)
    window = DelayWindow(args.window)
    with RosSession(discovery_from_args(args)) as session:
        msg_class = _resolve_message_class(session, topic, None, None, blocking=True)
        if 'header' not in msg_class.get_fields_and_field_types():
            raise CliError('msg does not have header')

        def callback(msg: Any) -> None:
            stamp = msg.header.stamp
            window.add(time.time_ns(), stamp.sec * 1_000_000_000 + stamp.nanosec)

        session.node.create_subscription(msg_class, topic, callback, qos_profile_sensor_data)
        next_print = time.monotonic() + 1.0
        while True:
            session.spin_once(0.05)
            if time.monotonic() >= next_print:
                next_print += 1.0
                text = window.format()
                if text is not None:
                    print(text, flush=True)
