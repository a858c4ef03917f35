"""rosbag2 directories for ``ros2 bag``: metadata, QoS profiles, message definitions, writer.

A rosbag2 directory holds ``metadata.yaml`` and the storage files (``<name>_0.mcap``).
Reading and writing go through the ``rosbags`` library; this module adds what rosbag2 does
on top of it: the file is named ``<name>_0.<ext>`` as rosbag2 names the first file, the
publishers' offered QoS profiles are converted between rclpy and the metadata's format
(version 9: a list of mappings with the policy names as text, durations as ``sec`` and
``nsec``), message definitions come from the installed ``.msg`` files, and ``ros2 bag info``
text is formatted as rosbag2 Jazzy's ``format_bag_meta_data`` does.

Nothing here imports rclpy at module level.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import datetime
from pathlib import Path
import time
from typing import Any

import yaml

from ros2cli_lite.errors import CliError

METADATA_FILE = 'metadata.yaml'
INFINITE_NS = 2**63 - 1
# Durations older rosbag2 releases (Foxy) wrote for "infinite"; rosbag2 reads them as such.
_FOXY_INFINITES = {(0x7FFFFFFF, 0xFFFFFFFF), (0x7FFFFFFF, 0x7FFFFFFF), (9223372036, 854775807)}
_INDENT = ' ' * 19        # rosbag2: the longest label ("Topic information: ") plus one space


def bag_error(text: str) -> str:
    """Return ``text`` as ros2bag prints an error.

    Examples
    --------
    >>> bag_error("Output folder 'x' already exists.")
    "[ERROR] [ros2bag]: Output folder 'x' already exists."
    """
    return f'[ERROR] [ros2bag]: {text}'


def bag_warn(text: str) -> str:
    """Return ``text`` as ros2bag prints a warning.

    Examples
    --------
    >>> bag_warn('--all will override --topics')
    '[WARN] [ros2bag]: --all will override --topics'
    """
    return f'[WARN] [ros2bag]: {text}'


def default_bag_name(now: datetime.datetime | None = None) -> str:
    """Return rosbag2's default output name, ``rosbag2_YYYY_MM_DD-HH_MM_SS`` (local time).

    Examples
    --------
    >>> default_bag_name(datetime.datetime(2024, 5, 1, 13, 2, 3))
    'rosbag2_2024_05_01-13_02_03'
    """
    return (now or datetime.datetime.now()).strftime('rosbag2_%Y_%m_%d-%H_%M_%S')


# ----------------------------------------------------------------------------- QoS

def _duration_to_dict(nanoseconds: int) -> dict[str, int]:
    return {'sec': nanoseconds // 1_000_000_000, 'nsec': nanoseconds % 1_000_000_000}


def qos_to_dict(profile: Any) -> dict[str, Any]:
    """Convert an rclpy ``QoSProfile`` to rosbag2's version 9 metadata mapping.

    Parameters
    ----------
    profile : rclpy.qos.QoSProfile
        E.g. a publisher's profile from ``get_publishers_info_by_topic``.

    Returns
    -------
    dict
        ``history``, ``depth``, ``reliability``, ``durability``, ``deadline``, ``lifespan``,
        ``liveliness``, ``liveliness_lease_duration``, ``avoid_ros_namespace_conventions``;
        policies as rmw's short names (``keep_last``, ``best_effort``, ``transient_local``,
        ``automatic``, ``unknown`` ...), durations as ``{sec, nsec}``.
    """
    def name(policy: Any) -> str:
        return policy.name.lower()

    return {
        'history': name(profile.history),
        'depth': int(profile.depth),
        'reliability': name(profile.reliability),
        'durability': name(profile.durability),
        'deadline': _duration_to_dict(profile.deadline.nanoseconds),
        'lifespan': _duration_to_dict(profile.lifespan.nanoseconds),
        'liveliness': name(profile.liveliness),
        'liveliness_lease_duration': _duration_to_dict(
            profile.liveliness_lease_duration.nanoseconds),
        'avoid_ros_namespace_conventions': bool(profile.avoid_ros_namespace_conventions),
    }


def dict_to_rosbags_qos(item: dict[str, Any]) -> Any:
    """Convert one metadata QoS mapping to the ``rosbags.interfaces.Qos`` the writer takes.

    Examples
    --------
    >>> q = dict_to_rosbags_qos({'history': 'keep_last', 'depth': 7,
    ...     'reliability': 'best_effort', 'durability': 'volatile',
    ...     'deadline': {'sec': 0, 'nsec': 0}, 'lifespan': {'sec': 1, 'nsec': 5},
    ...     'liveliness': 'automatic', 'liveliness_lease_duration': {'sec': 0, 'nsec': 0},
    ...     'avoid_ros_namespace_conventions': False})
    >>> q.reliability.name, q.depth, tuple(q.lifespan)
    ('BEST_EFFORT', 7, (1, 5))
    """
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    def policy(enum: Any, key: str) -> Any:
        return enum.__members__.get(str(item[key]).upper(), enum.UNKNOWN)

    def duration(key: str) -> Any:
        return QosTime(int(item[key]['sec']), int(item[key]['nsec']))

    return Qos(policy(QosHistory, 'history'), int(item['depth']),
               policy(QosReliability, 'reliability'), policy(QosDurability, 'durability'),
               duration('deadline'), duration('lifespan'), policy(QosLiveliness, 'liveliness'),
               duration('liveliness_lease_duration'),
               bool(item['avoid_ros_namespace_conventions']))


def parse_offered_qos(value: Any) -> list[dict[str, Any]]:
    r"""Read a topic's ``offered_qos_profiles`` from metadata of any version.

    Version 9 stores a list of mappings; versions 4 to 8 a YAML text of the list with the
    policies as rmw enum numbers, which are translated to names here.

    Parameters
    ----------
    value : list, str or None
        The metadata entry.

    Returns
    -------
    list of dict
        Mappings as :func:`qos_to_dict` returns them.

    Raises
    ------
    ValueError
        When the entry is neither.

    Examples
    --------
    >>> parse_offered_qos('- history: 1\n  depth: 5\n  reliability: 2\n  durability: 1\n'
    ...     '  deadline: {sec: 0, nsec: 0}\n  lifespan: {sec: 0, nsec: 0}\n  liveliness: 1\n'
    ...     '  liveliness_lease_duration: {sec: 0, nsec: 0}\n'
    ...     '  avoid_ros_namespace_conventions: false')[0]['reliability']
    'best_effort'
    """
    if value in (None, ''):
        return []
    if isinstance(value, str):
        value = yaml.safe_load(value)
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise ValueError(f'offered_qos_profiles is not a list of QoS profiles: {value!r}')
    numbers = {  # rmw enum values (rmw/types.h), as versions <= 8 stored them
        'history': ('system_default', 'keep_last', 'keep_all', 'unknown'),
        'reliability': ('system_default', 'reliable', 'best_effort', 'unknown',
                        'best_available'),
        'durability': ('system_default', 'transient_local', 'volatile', 'unknown',
                       'best_available'),
        'liveliness': ('system_default', 'automatic', 'manual_by_node', 'manual_by_topic',
                       'unknown', 'best_available'),
    }
    out = []
    for item in value:
        item = dict(item)
        for key, names in numbers.items():
            if isinstance(item.get(key), int) and not isinstance(item[key], bool):
                item[key] = names[item[key]] if 0 <= item[key] < len(names) else 'unknown'
        out.append(item)
    return out


def _duration_from_dict(value: dict[str, int]) -> Any:
    from rclpy.duration import Duration
    pair = (int(value['sec']), int(value['nsec']))
    if pair in _FOXY_INFINITES:
        return Duration()        # unspecified: the same as infinite for these policies
    return Duration(seconds=pair[0], nanoseconds=pair[1])


def _policy(enum: Any, text: str) -> Any:
    try:
        return enum(enum.get_from_short_key(str(text)))   # rclpy returns the number
    except (KeyError, AttributeError, ValueError):
        return enum.SYSTEM_DEFAULT


def profile_for_playback(offered: list[dict[str, Any]]) -> tuple[Any, bool]:
    """Choose the publisher QoS for playing a topic back, as rosbag2's player does.

    When all the recorded publishers offered the same compatibility-relevant policies
    (reliability, durability, deadline, liveliness and its lease duration), that profile
    is offered again with the default history (keep last 10); otherwise, or when nothing was
    recorded, rosbag2's default publisher profile (keep last 10, reliable, volatile).

    Parameters
    ----------
    offered : list of dict
        The topic's recorded profiles (:func:`parse_offered_qos`).

    Returns
    -------
    tuple
        ``(QoSProfile, mixed)``; ``mixed`` is True when the publishers differed.
    """
    from rclpy.qos import (
        QoSDurabilityPolicy,
        QoSHistoryPolicy,
        QoSLivelinessPolicy,
        QoSProfile,
        QoSReliabilityPolicy,
    )
    default = QoSProfile(history=QoSHistoryPolicy.KEEP_LAST, depth=10)
    if not offered:
        return default, False
    keys = ('reliability', 'durability', 'deadline', 'liveliness',
            'liveliness_lease_duration')
    first = offered[0]
    if any(any(p.get(k) != first.get(k) for k in keys) for p in offered[1:]):
        return default, True
    reliability = _policy(QoSReliabilityPolicy, first['reliability'])
    durability = _policy(QoSDurabilityPolicy, first['durability'])
    liveliness = _policy(QoSLivelinessPolicy, first['liveliness'])
    # 'unknown' is what an endpoint query returns when the middleware does not say; it is not
    # a valid request, so it falls back to the defaults of a new publisher.
    if reliability.name == 'UNKNOWN':
        reliability = QoSReliabilityPolicy.RELIABLE
    if durability.name == 'UNKNOWN':
        durability = QoSDurabilityPolicy.VOLATILE
    if liveliness.name == 'UNKNOWN':
        liveliness = QoSLivelinessPolicy.SYSTEM_DEFAULT
    return QoSProfile(
        history=QoSHistoryPolicy.KEEP_LAST, depth=10, reliability=reliability,
        durability=durability, deadline=_duration_from_dict(first['deadline']),
        lifespan=_duration_from_dict(first['lifespan']), liveliness=liveliness,
        liveliness_lease_duration=_duration_from_dict(first['liveliness_lease_duration']),
        avoid_ros_namespace_conventions=bool(first.get('avoid_ros_namespace_conventions'))), False


def load_qos_overrides(path: str) -> dict[str, Any]:
    """Read a ``--qos-profile-overrides-path`` file as rosbag2 does.

    The file maps topic names to partial QoS profiles: ``history``, ``reliability``,
    ``durability``, ``liveliness`` (short names), ``depth``, ``avoid_ros_namespace_conventions``
    and the durations ``deadline``, ``lifespan``, ``liveliness_lease_duration`` as
    ``{sec: S, nsec: N}``.

    Parameters
    ----------
    path : str
        The YAML file.

    Returns
    -------
    dict
        Topic name to ``rclpy.qos.QoSProfile``.

    Raises
    ------
    CliError
        With ros2bag's text for an unreadable file, an unknown key, a bad policy name or a
        negative value.
    """
    from rclpy.duration import Duration
    from rclpy.qos import (
        QoSDurabilityPolicy,
        QoSHistoryPolicy,
        QoSLivelinessPolicy,
        QoSProfile,
        QoSReliabilityPolicy,
    )
    policies = {'history': QoSHistoryPolicy, 'reliability': QoSReliabilityPolicy,
                'durability': QoSDurabilityPolicy, 'liveliness': QoSLivelinessPolicy}
    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise CliError(bag_error(f"Cannot read the QoS overrides file '{path}': {exc}"),
                       2) from exc
    if not isinstance(data, dict) or not all(isinstance(v, dict) for v in data.values()):
        raise CliError(bag_error(
            f"QoS overrides file '{path}' must map topic names to QoS profiles "
            '(e.g. "/chatter: {reliability: best_effort, depth: 5}")'))
    out = {}
    for topic, profile in data.items():
        kwargs: dict[str, Any] = {}
        for key, value in profile.items():
            if key in ('deadline', 'lifespan', 'liveliness_lease_duration'):
                if not isinstance(value, dict) or 'sec' not in value or 'nsec' not in value:
                    raise CliError(bag_error(
                        'Time overrides must include both seconds (sec) and nanoseconds '
                        '(nsec).'))
                duration = Duration(seconds=value['sec'], nanoseconds=value['nsec'])
                if duration.nanoseconds < 0:
                    raise CliError(bag_error('Time duration may not be a negative value.'))
                kwargs[key] = duration
            elif key in policies:
                try:
                    kwargs[key] = policies[key].get_from_short_key(str(value))
                except KeyError as exc:
                    raise CliError(bag_error(
                        f'Unknown {key} policy `{value}` for topic {topic}; accepted: '
                        f"{', '.join(p.name.lower() for p in policies[key])}")) from exc
            elif key in ('depth', 'avoid_ros_namespace_conventions'):
                if not isinstance(value, (int, bool)) or value < 0:
                    raise CliError(bag_error(f'`{key}` may not be a negative value.'))
                kwargs[key] = value
            else:
                raise CliError(bag_error(f'Unexpected key `{key}` for QoS profile.'))
        kwargs.setdefault('depth', 10)
        out[str(topic)] = QoSProfile(**kwargs)
    return out


# ----------------------------------------------------------------------------- types

class MessageDefinitions:
    """Message definitions (``ros2msg`` text with dependencies) and hashes of installed types.

    The ``.msg`` files of the installed interface packages are parsed into a ``rosbags``
    type store, which produces the MCAP schema text rosbag2 writes (the type's definition
    followed by ``MSG: pkg/msg/Dep`` sections) and the ``RIHS01_`` type hash.
    """

    def __init__(self) -> None:
        from rosbags.typesys import Stores, get_typestore
        self.typestore = get_typestore(Stores.EMPTY)

    def _load(self, type_name: str) -> None:
        from rosbags.interfaces import Nodetype
        from rosbags.typesys import get_types_from_msg

        from ros2cli_lite.interfaces import resolve_interface
        todo = [type_name]
        while todo:
            name = todo.pop()
            if name in self.typestore.fielddefs:
                continue
            path = resolve_interface(name)[3]
            types = get_types_from_msg(path.read_text(), name)
            self.typestore.register(types)
            for _consts, fields in types.values():
                for _fname, (kind, detail) in fields:
                    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
                        kind, detail = detail[0]
                    if kind == Nodetype.NAME:
                        todo.append(detail)

    def definition(self, type_name: str) -> tuple[str, str]:
        """Return ``(msgdef, rihs01)`` of ``pkg/msg/Name``.

        Raises
        ------
        CliError
            When the type or one of its field types is not installed.
        """
        self._load(type_name)
        msgdef, _ = self.typestore.generate_msgdef(type_name, ros_version=2)
        return msgdef, self.typestore.hash_rihs01(type_name)


def make_writer(path: Path) -> Any:
    """Return an unopened ``rosbags`` MCAP writer whose storage file is ``<name>_0.mcap``.

    Parameters
    ----------
    path : pathlib.Path
        The bag directory to create (it must not exist).

    Returns
    -------
    rosbags.rosbag2.Writer
        Version 9 metadata, MCAP storage.
    """
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.storage_mcap import McapWriter

    class FirstMcapFile(McapWriter):
        """The ``rosbags`` MCAP storage, its file numbered as rosbag2 numbers the first."""

        def __init__(self, path: Path, compression: Any) -> None:
            super().__init__(path, compression)
            numbered = self.path.with_name(f'{path.name}_0.mcap')
            self.path.rename(numbered)        # just created and still empty but the header
            self.path = numbered

    class RosbagWriter(Writer):
        STORAGE_PLUGINS = {StoragePlugin.MCAP: FirstMcapFile}

    return RosbagWriter(path, version=9, storage_plugin=StoragePlugin.MCAP)


# ----------------------------------------------------------------------------- info

@dataclass
class TopicInfo:
    """One entry of ``topics_with_message_count``."""

    name: str
    type: str
    serialization_format: str
    count: int
    offered_qos_profiles: list[dict[str, Any]] = field(default_factory=list)


@dataclass
class BagInfo:
    """What ``ros2 bag info`` shows of a bag (``metadata.yaml`` and the directory)."""

    path: Path
    files: list[str]
    bag_size: int
    storage_id: str
    ros_distro: str
    duration_ns: int
    start_ns: int
    message_count: int
    topics: list[TopicInfo]


def is_service_event_topic(name: str, type_name: str) -> bool:
    """Whether a topic is a service's introspection topic (rosbag2's rule).

    Examples
    --------
    >>> is_service_event_topic('/add/_service_event', 'example/srv/Add_Event')
    True
    >>> is_service_event_topic('/chatter', 'std_msgs/msg/String')
    False
    """
    return ('/srv/' in type_name and type_name.endswith('_Event')
            and name.endswith('/_service_event'))


def read_bag_info(bag: str | Path) -> BagInfo:
    """Read a bag directory's ``metadata.yaml`` as rosbag2's ``Info`` does.

    Parameters
    ----------
    bag : str or pathlib.Path
        The bag directory.

    Returns
    -------
    BagInfo
        The size is that of the files in the directory, as rosbag2 computes it.

    Raises
    ------
    CliError
        One line, ``[ERROR] [ros2bag]: ...``: the path does not exist, is not a directory
        with a metadata file, or the metadata cannot be parsed.
    """
    path = Path(bag)
    if not path.exists():
        raise CliError(bag_error(f'Bag path {bag} does not exist.'))
    meta = path / METADATA_FILE
    if not path.is_dir():
        raise CliError(bag_error(
            f'{bag} is not a bag directory; ros2bag (lite) reads rosbag2 directories with '
            f'a {METADATA_FILE}, not single storage files'))
    if not meta.is_file():
        raise CliError(bag_error(f'Could not find metadata in bag directory {bag}'))
    try:
        data = yaml.safe_load(meta.read_text())
        info = data['rosbag2_bagfile_information']
        topics = []
        for entry in info.get('topics_with_message_count') or []:
            tm = entry['topic_metadata']
            topics.append(TopicInfo(
                str(tm['name']), str(tm['type']), str(tm['serialization_format']),
                int(entry['message_count']), parse_offered_qos(tm.get('offered_qos_profiles'))))
        result = BagInfo(
            path=path,
            files=[str(f) for f in info.get('relative_file_paths') or []],
            bag_size=sum(p.stat().st_size for p in path.iterdir() if p.is_file()),
            storage_id=str(info.get('storage_identifier', '')),
            ros_distro=str(info.get('ros_distro') or ''),
            duration_ns=int(info['duration']['nanoseconds']),
            start_ns=int(info['starting_time']['nanoseconds_since_epoch']),
            message_count=int(info['message_count']),
            topics=topics)
    except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError, IndexError) as exc:
        detail = str(exc).replace('\n', ' ')
        if isinstance(exc, KeyError):
            detail = f'missing key {exc}'
        raise CliError(bag_error(
            f'Exception on parsing info file {meta}: {detail}')) from exc
    return result


def format_file_size(size: int) -> str:
    """Format a byte count as rosbag2 does (``B``, ``KiB`` ... one decimal above bytes).

    Examples
    --------
    >>> format_file_size(512), format_file_size(1536), format_file_size(5 * 1024**3)
    ('512 B', '1.5 KiB', '5.0 GiB')
    """
    value = float(size)
    units = ('B', 'KiB', 'MiB', 'GiB', 'TiB')
    index = 0
    while value >= 1024 and index < 4:
        value /= 1024
        index += 1
    return f'{value:.0f} {units[0]}' if index == 0 else f'{value:.1f} {units[index]}'


def _seconds_text(ns: int) -> str:
    return f'{ns // 1_000_000_000}.{ns % 1_000_000_000:09d}'


def format_time_point(ns: int, utc: bool = False) -> str:
    """Format nanoseconds since the epoch as rosbag2 does (local time, or UTC).

    Examples
    --------
    >>> format_time_point(1_700_000_000_123_456_789, utc=True)
    'Nov 14 2023 22:13:20.123456789 (1700000000.123456789)'
    >>> format_time_point((1_700_000_000 + 17 * 86400) * 10**9, utc=True)[:11]
    'Dec  1 2023'
    """
    seconds = ns // 1_000_000_000
    moment = time.gmtime(seconds) if utc else time.localtime(seconds)
    day = f'{moment.tm_mday:2d}'     # %e: space-padded day of the month
    date = time.strftime(f'%b {day} %Y', moment)
    clock = time.strftime('%H:%M:%S', moment)
    return f'{date} {clock}.{ns % 1_000_000_000:09d} ({_seconds_text(ns)})'


def format_bag_info(info: BagInfo, utc: bool = False) -> str:
    """Return the text ``ros2 bag info`` prints, laid out as rosbag2 Jazzy's.

    Service event topics are counted and listed under "Service information", not among
    the topics, as rosbag2 does. Times are local unless ``utc``.
    """
    topics = [t for t in info.topics if not is_service_event_topic(t.name, t.type)]
    services = [t for t in info.topics if is_service_event_topic(t.name, t.type)]
    lines = ['', 'Files:             ' + (info.files[0] if info.files else '')]
    lines += [_INDENT + f for f in info.files[1:]]
    lines += [
        'Bag size:          ' + format_file_size(info.bag_size),
        'Storage id:        ' + info.storage_id,
        'ROS Distro:        ' + (info.ros_distro or 'unknown'),
        'Duration:          ' + _seconds_text(info.duration_ns) + 's',
        'Start:             ' + format_time_point(info.start_ns, utc),
        'End:               ' + format_time_point(info.start_ns + info.duration_ns, utc),
        'Messages:          ' + str(info.message_count - sum(s.count for s in services)),
    ]
    topic_lines = [f'Topic: {t.name} | Type: {t.type} | Count: {t.count} | '
                   f'Serialization Format: {t.serialization_format}' for t in topics]
    lines.append('Topic information: ' + (topic_lines[0] if topic_lines else ''))
    lines += [_INDENT + line for line in topic_lines[1:]]
    lines.append(f'Service:           {len(services)}')
    service_lines = []
    for s in services:
        name = s.name[:-len('/_service_event')]
        type_name = s.type[:-len('_Event')]
        service_lines.append(f'Service: {name} | Type: {type_name} | Event Count: {s.count} | '
                             f'Serialization Format: {s.serialization_format}')
    lines.append('Service information: ' + (service_lines[0] if service_lines else ''))
    lines += [_INDENT + '  ' + line for line in service_lines[1:]]
    return '\n'.join(lines)
