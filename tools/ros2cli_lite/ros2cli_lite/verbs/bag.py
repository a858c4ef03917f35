"""``ros2 bag record | play | info`` on the ``rosbags`` library, as rosbag2 Jazzy's.

``record`` subscribes to topics with serialized (raw) messages and a QoS compatible with
each topic's publishers, and writes a rosbag2 directory (``metadata.yaml`` and
``<name>_0.mcap``, metadata version 9) whose topics carry the publishers' offered QoS
profiles. ``play`` publishes a bag's serialized messages with the recorded timing (scaled by
``--rate``) and the recorded QoS. ``info`` prints rosbag2's summary of a bag.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
import os
from pathlib import Path
import re
import sys
import time
from typing import Any

from ros2cli_lite import interrupts
from ros2cli_lite.argtypes import nonnegative_float, positive_float
from ros2cli_lite.bagfile import bag_error, bag_warn
from ros2cli_lite.errors import CliError
from ros2cli_lite.interrupts import Terminated
from ros2cli_lite.session import RosSession, absolute, is_hidden

RECORD_QOS_DEPTH = 100   # subscription queue of the recorder: no effect on compatibility


def _existing_path(text: str) -> str:
    """Argparse type of ``bag_path``, with ros2bag's message."""
    if not os.path.exists(text):
        raise argparse.ArgumentTypeError(f"Bag path '{text}' does not exist!")
    return text


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``bag`` command to the ``ros2`` parser."""
    parser = commands.add_parser('bag', help='Various rosbag related sub-commands')
    verbs = parser.add_subparsers(title='Commands', metavar='', dest='verb')
    parser.set_defaults(_help_parser=parser)

    p = verbs.add_parser('info', help='Print information about a bag to the screen')
    p.add_argument('bag_path', type=_existing_path, help='Bag to open')
    p.add_argument('-s', '--storage', default='', choices=['mcap', 'sqlite3'],
                   help='Storage implementation of bag. By default attempts to detect '
                        'automatically - use this argument to override.')
    p.add_argument('-t', '--topic-name', action='store_true', help='Only display topic names.')
    p.set_defaults(func=info_main, _help_parser=p)

    p = verbs.add_parser('record', help='Record ROS data to a bag')
    p.add_argument('-o', '--output',
                   help='Destination of the bagfile to create, defaults to a timestamped '
                        'folder in the current directory.')
    p.add_argument('-s', '--storage', default='mcap', choices=['mcap'],
                   help="Storage identifier to be used, defaults to '%(default)s'.")
    group = p.add_mutually_exclusive_group()
    group.add_argument('topics_positional', type=str, default=[], metavar='[Topic ...]',
                       nargs='*', help='Space-delimited list of topics to record. (deprecated)')
    group.add_argument('--topics', type=str, default=[], metavar='Topic', nargs='+',
                       help='Space-delimited list of topics to record.')
    p.add_argument('--topic-types', nargs='+', default=[], metavar='TopicType',
                   help='Space-delimited list of topic types to record.')
    p.add_argument('-a', '--all', action='store_true',
                   help='Record all topics (Exclude hidden topic). Services are not recorded '
                        'by ros2cli_lite.')
    p.add_argument('--all-topics', action='store_true',
                   help='Record all topics (Exclude hidden topic).')
    p.add_argument('-e', '--regex', default='',
                   help='Record only topics containing provided regular expression. '
                        'Note: --all or --all-topics will override --regex.')
    p.add_argument('--exclude-regex', default='',
                   help='Exclude topics containing provided regular expression. Works on top '
                        'of --all, --all-topics, --topics or --regex.')
    p.add_argument('--exclude-topics', type=str, default=[], metavar='Topic', nargs='+',
                   help='Space-delimited list of topics not being recorded. Works on top of '
                        '--all, --all-topics, --topics or --regex.')
    p.add_argument('--include-hidden-topics', action='store_true',
                   help='Discover and record hidden topics as well. These are topics used '
                        'internally by ROS 2 implementation.')
    p.add_argument('--no-discovery', action='store_true',
                   help='Disables topic auto discovery during recording: only topics present '
                        'at startup will be recorded.')
    p.add_argument('-p', '--polling-interval', type=int, default=100,
                   help='Time in ms to wait between querying available topics for recording. '
                        'It has no effect if --no-discovery is enabled.')
    p.add_argument('--qos-profile-overrides-path',
                   help='Path to a yaml file defining overrides of the QoS profile for '
                        'specific topics.')
    p.add_argument('--max-cache-size', type=int, default=None,
                   help='Accepted for compatibility and ignored: ros2cli_lite writes every '
                        'message as it arrives.')
    p.add_argument('--node-name', type=str, default='rosbag2_recorder',
                   help='Specify the recorder node name. Default is %(default)s.')
    p.add_argument('--custom-data', type=str, metavar='KEY=VALUE', nargs='*',
                   help='Space-delimited list of key=value pairs. Store the custom data in '
                        'metadata under the "rosbag2_bagfile_information/custom_data".')
    p.add_argument('--disable-keyboard-controls', action='store_true',
                   help='Accepted for compatibility (ros2cli_lite has no keyboard controls).')
    p.set_defaults(func=record_main, _help_parser=p)

    p = verbs.add_parser('play', help='Play back ROS data from a bag')
    p.add_argument('bag_path', type=_existing_path, help='Bag to open')
    p.add_argument('-s', '--storage', default='', choices=['mcap', 'sqlite3'],
                   help='Storage implementation of bag. By default attempts to detect '
                        'automatically - use this argument to override.')
    p.add_argument('--read-ahead-queue-size', type=int, default=None,
                   help='Accepted for compatibility and ignored: ros2cli_lite reads the '
                        'messages as they are played.')
    p.add_argument('-r', '--rate', type=positive_float, default=1.0,
                   help='rate at which to play back messages. Valid range > 0.0.')
    p.add_argument('--topics', type=str, default=[], metavar='topic', nargs='+',
                   help='Space-delimited list of topics to play.')
    p.add_argument('-e', '--regex', default='',
                   help='Play only topics matches with regular expression.')
    p.add_argument('-x', '--exclude-regex', default='',
                   help='regular expressions to exclude topics from replay.')
    p.add_argument('--exclude-topics', type=str, default=[], metavar='topic', nargs='+',
                   help='Space-delimited list of topics not to play.')
    p.add_argument('--qos-profile-overrides-path',
                   help='Path to a yaml file defining overrides of the QoS profile for '
                        'specific topics.')
    p.add_argument('-l', '--loop', action='store_true',
                   help='enables loop playback when playing a bagfile: it starts back at the '
                        'beginning on reaching the end and plays indefinitely.')
    p.add_argument('--remap', '-m', default=[], nargs='+',
                   help='list of topics to be remapped: in the form '
                        '"old_topic1:=new_topic1 old_topic2:=new_topic2 etc." ')
    p.add_argument('-d', '--delay', type=nonnegative_float, default=0.0,
                   help='Sleep duration before play (each loop), in seconds. Negative '
                        'durations invalid.')
    p.add_argument('--start-offset', type=nonnegative_float, default=0.0,
                   help='Start the playback player this many seconds into the bag file.')
    p.add_argument('--disable-keyboard-controls', action='store_true',
                   help='Accepted for compatibility (ros2cli_lite has no keyboard controls).')
    p.set_defaults(func=play_main, _help_parser=p)


def _need_rosbags() -> None:
    try:
        import rosbags  # noqa: F401
    except ImportError as exc:
        raise CliError("ros2 bag needs the Python package 'rosbags' (pip install rosbags); "
                       'it is not installed') from exc


def _log(level: str, node: str, text: str) -> None:
    """Print a line as rclcpp's console logger does (on stderr)."""
    print(f'[{level}] [{time.time():.9f}] [{node}]: {text}', file=sys.stderr, flush=True)


# ------------------------------------------------------------------------------ info

def info_main(args: argparse.Namespace) -> int:
    """Print the summary of a bag directory as rosbag2's ``ros2 bag info`` does."""
    _need_rosbags()
    from ros2cli_lite.bagfile import format_bag_info, is_service_event_topic, read_bag_info
    info = read_bag_info(args.bag_path)
    if args.topic_name:
        for topic in info.topics:
            if not is_service_event_topic(topic.name, topic.type):
                print(topic.name)
    else:
        print(format_bag_info(info))
    return 0


# ------------------------------------------------------------------------------ record

def _validate_record_args(args: argparse.Namespace, uri: str) -> None:
    if args.topics_positional:
        args.topics = args.topics_positional
    every = args.all or args.all_topics
    if not (every or args.topics or args.topic_types or args.regex):
        raise CliError(bag_error('Need to specify at least one option out of --all, '
                                 '--all-topics, --topics, --topic-types or --regex'))
    if args.exclude_regex and not (every or args.topic_types or args.regex):
        raise CliError(bag_error('--exclude-regex argument requires either --all, '
                                 '--all-topics, --topic-types or --regex'))
    if args.exclude_topics and not (every or args.topic_types or args.regex):
        raise CliError(bag_error('--exclude-topics argument requires either --all, '
                                 '--all-topics, --topic-types or --regex'))
    if every and args.topics:
        print(bag_warn('--all or --all-topics will override --topics'))
    if every and args.regex:
        print(bag_warn('--all or --all-topics will override --regex'))
    for key in ('regex', 'exclude_regex'):
        try:
            re.compile(getattr(args, key))
        except re.error as exc:
            raise CliError(bag_error(
                f"--{key.replace('_', '-')} '{getattr(args, key)}' is not a valid regular "
                f'expression: {exc}')) from exc
    if args.polling_interval <= 0:
        raise CliError(bag_error(
            f'--polling-interval must be a positive number of milliseconds, got '
            f'{args.polling_interval}'))
    for pair in args.custom_data or []:
        if '=' not in pair:
            raise CliError(bag_error(f"--custom-data '{pair}' is not of the form KEY=VALUE"))
    if os.path.isdir(uri):
        raise CliError(bag_error(f"Output folder '{uri}' already exists."))
    if os.path.exists(uri):
        raise CliError(bag_error(f"Output path '{uri}' exists and is not a folder."))


class _TopicFilter:
    """Which discovered topics a recording takes, as rosbag2's recorder chooses them."""

    def __init__(self, args: argparse.Namespace) -> None:
        self.every = args.all or args.all_topics
        self.topics = {absolute(t) for t in args.topics}
        self.types = set(args.topic_types)
        self.regex = re.compile(args.regex) if args.regex else None
        self.exclude_regex = re.compile(args.exclude_regex) if args.exclude_regex else None
        self.exclude_topics = {absolute(t) for t in args.exclude_topics}
        self.hidden = args.include_hidden_topics

    def wants(self, name: str, types: list[str]) -> bool:
        """Whether ``name`` (of ``types``) is to be recorded."""
        if name in self.exclude_topics:
            return False
        if self.exclude_regex is not None and self.exclude_regex.search(name):
            return False
        if name in self.topics:        # an explicitly named topic is recorded even if hidden
            return True
        if is_hidden(name) and not self.hidden:
            return False
        if self.every:
            return True
        if self.types and any(t in self.types for t in types):
            return True
        return self.regex is not None and bool(self.regex.search(name))

    def complete(self, subscribed: set[str]) -> bool:
        """Whether every requested topic is subscribed (only named topics can be complete)."""
        return (not self.every and not self.types and self.regex is None
                and self.topics <= subscribed)


def _subscription_qos(infos: list[Any], override: Any) -> Any:
    """A QoS that connects to all of ``infos``' publishers, as rosbag2's recorder requests."""
    from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy
    if override is not None:
        return override
    reliable = all(i.qos_profile.reliability == QoSReliabilityPolicy.RELIABLE for i in infos)
    latched = all(i.qos_profile.durability == QoSDurabilityPolicy.TRANSIENT_LOCAL
                  for i in infos)
    return QoSProfile(
        depth=RECORD_QOS_DEPTH,
        reliability=QoSReliabilityPolicy.RELIABLE if reliable
        else QoSReliabilityPolicy.BEST_EFFORT,
        durability=QoSDurabilityPolicy.TRANSIENT_LOCAL if latched
        else QoSDurabilityPolicy.VOLATILE)


def record_main(args: argparse.Namespace) -> int:
    """Record topics into a new rosbag2 directory until Ctrl-C or SIGTERM.

    The bag is finished (``metadata.yaml`` written, every received message in the storage
    file) when the recording is stopped; the exit code is then 0, as rosbag2's.
    """
    from ros2cli_lite import msgconv
    from ros2cli_lite.bagfile import (
        MessageDefinitions,
        default_bag_name,
        dict_to_rosbags_qos,
        load_qos_overrides,
        qos_to_dict,
    )
    _need_rosbags()
    uri = args.output or default_bag_name()
    _validate_record_args(args, uri)
    overrides = ({absolute(k): v for k, v in
                  load_qos_overrides(args.qos_profile_overrides_path).items()}
                 if args.qos_profile_overrides_path else {})
    if args.max_cache_size is not None:
        print(bag_warn('--max-cache-size is ignored: ros2cli_lite writes every message to '
                       'the bag as it arrives.'))
    wanted = _TopicFilter(args)
    definitions = MessageDefinitions()
    node_name = args.node_name
    writer = _open_writer(Path(uri))
    for pair in args.custom_data or []:
        key, _, value = pair.partition('=')
        writer.set_custom_data(key, value)
    subscribed: dict[str, Any] = {}
    refused: set[str] = set()
    try:
        with RosSession(node_name=node_name) as session:
            node = session.node
            _log('INFO', node_name, 'Listening for topics...')
            discovering = True
            first = True
            polling = args.polling_interval / 1000.0
            next_poll = time.monotonic()
            while True:
                if discovering and time.monotonic() >= next_poll:
                    for name, types in node.get_topic_names_and_types():
                        if name in subscribed or name in refused:
                            continue
                        if not wanted.wants(name, list(types)):
                            continue
                        infos = node.get_publishers_info_by_topic(name)
                        if not infos:
                            continue      # rosbag2 subscribes only once a publisher is seen
                        if len(types) != 1:
                            _log('WARN', node_name, f"Topic '{name}' has several types "
                                 f"({', '.join(types)}); it is not recorded.")
                            refused.add(name)
                            continue
                        try:
                            msg_class = msgconv.import_type(types[0], 'msg')
                            msgdef, rihs01 = definitions.definition(types[0])
                        except (CliError, Exception) as exc:  # noqa: BLE001
                            text = exc.message if isinstance(exc, CliError) else str(exc)
                            _log('WARN', node_name, f"Topic '{name}' of type '{types[0]}' "
                                 f'cannot be recorded: {text}')
                            refused.add(name)
                            continue
                        graph_hash = str(getattr(infos[0], 'topic_type_hash', ''))
                        if graph_hash.startswith('RIHS01_'):
                            rihs01 = graph_hash
                        offered = [dict_to_rosbags_qos(qos_to_dict(i.qos_profile))
                                   for i in infos]
                        connection = writer.add_connection(
                            name, types[0], msgdef=msgdef, rihs01=rihs01,
                            serialization_format='cdr', offered_qos_profiles=offered)
                        qos = _subscription_qos(infos, overrides.get(name))

                        def on_message(data: bytes, connection: Any = connection) -> None:
                            writer.write(connection, time.time_ns(), data)

                        subscribed[name] = node.create_subscription(
                            msg_class, name, on_message, qos, raw=True)
                        _log('INFO', node_name, f"Subscribed to topic '{name}'")
                    if first:
                        _log('INFO', node_name, 'Recording...')
                        first = False
                    if wanted.complete(set(subscribed)):
                        _log('INFO', node_name,
                             'All requested topics are subscribed. Stopping discovery...')
                        discovering = False
                    elif args.no_discovery:
                        discovering = False
                    next_poll = time.monotonic() + polling
                session.spin_once(0.05)
    except (KeyboardInterrupt, Terminated):
        pass
    finally:
        with interrupts.deferred():        # a second Ctrl-C does not cut the bag short
            if not any(writer.counts.values()):
                writer.min_timestamp = writer.max_timestamp = 0   # as rosbag2: start 0
            writer.close()
    _log('INFO', node_name, f"Recording stopped; bag written to '{uri}'")
    return 0


def _open_writer(path: Path) -> Any:
    from rosbags.rosbag2 import WriterError

    from ros2cli_lite.bagfile import make_writer
    try:
        writer = make_writer(path)
        writer.open()
    except (WriterError, OSError) as exc:
        raise CliError(bag_error(f"Could not create bag folder '{path}': {exc}")) from exc
    return writer


# ------------------------------------------------------------------------------ play

def _parse_remaps(rules: list[str]) -> dict[str, str]:
    """Parse ``old:=new`` rules.

    Examples
    --------
    >>> _parse_remaps(['chatter:=/talk'])
    {'/chatter': '/talk'}
    """
    out = {}
    for rule in rules:
        old, sep, new = rule.partition(':=')
        if not sep or not old or not new:
            raise CliError(bag_error(
                f"Invalid remapping rule '{rule}': expected 'old_topic:=new_topic'"))
        out[absolute(old)] = absolute(new)
    return out


def _open_reader(path: str) -> Any:
    from rosbags.rosbag2 import Reader, ReaderError
    try:
        reader = Reader(path)
        reader.open()
    except (ReaderError, OSError, KeyError, TypeError, ValueError) as exc:
        detail = str(exc).replace('\n', ' ')
        raise CliError(bag_error(f"Could not open bag '{path}': {detail}")) from exc
    return reader


def _messages(reader: Any, connections: list[Any], start: int) -> Iterator[tuple[Any, int, bytes]]:
    from rosbags.rosbag2 import ReaderError
    try:
        yield from reader.messages(connections=connections, start=start)
    except (ReaderError, OSError, ValueError, KeyError) as exc:
        detail = str(exc).replace('\n', ' ')
        raise CliError(bag_error(f'Could not read the messages of the bag: {detail}')) from exc


def play_main(args: argparse.Namespace) -> int:
    """Publish a bag's messages with their recorded timing until the end or Ctrl-C."""
    from ros2cli_lite import msgconv
    from ros2cli_lite.bagfile import load_qos_overrides, parse_offered_qos, profile_for_playback
    _need_rosbags()
    remaps = _parse_remaps(args.remap)
    overrides = ({absolute(k): v for k, v in
                  load_qos_overrides(args.qos_profile_overrides_path).items()}
                 if args.qos_profile_overrides_path else {})
    for key in ('regex', 'exclude_regex'):
        try:
            re.compile(getattr(args, key))
        except re.error as exc:
            raise CliError(bag_error(
                f"--{key.replace('_', '-')} '{getattr(args, key)}' is not a valid regular "
                f'expression: {exc}')) from exc
    regex = re.compile(args.regex) if args.regex else None
    exclude_regex = re.compile(args.exclude_regex) if args.exclude_regex else None
    chosen = {absolute(t) for t in args.topics}
    excluded = {absolute(t) for t in args.exclude_topics}
    node_name = 'rosbag2_player'
    reader = _open_reader(args.bag_path)
    try:
        connections = []
        for conn in reader.connections:
            name = conn.topic
            if (chosen and name not in chosen) or name in excluded:
                continue
            if regex is not None and not regex.search(name):
                continue
            if exclude_regex is not None and exclude_regex.search(name):
                continue
            connections.append(conn)
        with RosSession(node_name=node_name) as session:
            publishers = {}
            for conn in connections:
                if conn.topic in publishers:
                    continue
                try:
                    msg_class = msgconv.import_type(conn.msgtype, 'msg')
                except CliError as exc:
                    _log('WARN', node_name, f"Topic '{conn.topic}' of type '{conn.msgtype}' "
                         f'is not played: {exc.message}')
                    continue
                offered = parse_offered_qos(
                    [_rosbags_qos_dict(q) for q in conn.ext.offered_qos_profiles])
                qos, mixed = profile_for_playback(offered)
                if mixed:
                    _log('WARN', node_name,
                         f'Not all original publishers on topic {conn.topic} offered the same '
                         'QoS profiles. Falling back to the default publisher offer.')
                qos = overrides.get(conn.topic, qos)
                publishers[conn.topic] = session.node.create_publisher(
                    msg_class, remaps.get(conn.topic, conn.topic), qos)
            playable = [c for c in connections if c.topic in publishers]
            if not playable:
                _log('WARN', node_name, 'No topic of the bag is to be played.')
                return 0
            _wait_for_matches(session, list(publishers.values()))
            start = reader.start_time + int(round(args.start_offset * 1e9))
            while True:
                if args.delay:
                    session.spin_for(args.delay)
                began = time.monotonic()
                for conn, stamp, data in _messages(reader, playable, start):
                    due = began + (stamp - start) / 1e9 / args.rate
                    while (left := due - time.monotonic()) > 0:
                        session.spin_once(min(left, 0.05))
                    publishers[conn.topic].publish(bytes(data))
                    interrupts.raise_pending()
                if not args.loop:
                    break
            _wait_for_acks(session, list(publishers.values()))
    except (KeyboardInterrupt, Terminated):
        pass
    finally:
        reader.close()
    return 0


def _rosbags_qos_dict(qos: Any) -> dict[str, Any]:
    return {
        'history': qos.history.name.lower(), 'depth': qos.depth,
        'reliability': qos.reliability.name.lower(),
        'durability': qos.durability.name.lower(),
        'deadline': {'sec': qos.deadline.sec, 'nsec': qos.deadline.nsec},
        'lifespan': {'sec': qos.lifespan.sec, 'nsec': qos.lifespan.nsec},
        'liveliness': qos.liveliness.name.lower(),
        'liveliness_lease_duration': {'sec': qos.liveliness_lease_duration.sec,
                                      'nsec': qos.liveliness_lease_duration.nsec},
        'avoid_ros_namespace_conventions': qos.avoid_ros_namespace_conventions,
    }


def _wait_for_matches(session: RosSession, publishers: list[Any], timeout: float = 3.0) -> None:
    """Give discovery up to ``timeout`` s to match the subscriptions already in the graph.

    rosbag2's player starts at once; a subscriber that DDS has not matched yet then misses
    the first messages. Waiting for the subscriptions the graph already shows (and at least
    half a second for discovery to bring them) avoids that.
    """
    began = time.monotonic()

    def matched() -> bool:
        if time.monotonic() - began < 0.5:
            return False
        return all(p.get_subscription_count() >= session.node.count_subscribers(p.topic_name)
                   for p in publishers)

    session.wait_for(matched, timeout)


def _wait_for_acks(session: RosSession, publishers: list[Any], timeout: float = 2.0) -> None:
    """Give reliable publishers up to ``timeout`` s for their subscribers to acknowledge."""
    from rclpy.duration import Duration
    from rclpy.qos import QoSReliabilityPolicy
    end = time.monotonic() + timeout
    for publisher in publishers:
        if publisher.qos_profile.reliability == QoSReliabilityPolicy.RELIABLE:
            left = max(0.0, end - time.monotonic())
            with interrupts.deferred():
                publisher.wait_for_all_acked(Duration(seconds=left))
            interrupts.raise_pending()
