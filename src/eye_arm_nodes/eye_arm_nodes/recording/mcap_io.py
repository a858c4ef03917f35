"""Read and write MCAP recordings of serialised ROS 2 messages (rosbag2's storage files).

The writer stores messages exactly as they travelled on the wire (CDR bytes), with the
``ros2msg`` schema text that rosbag2 writes (the type's ``.msg`` file followed by every
nested definition), so the files open in Foxglove, ``ros2 bag`` and any MCAP reader that
decodes ROS 2 messages from their schema. The reader turns the bytes back into the real
ROS message classes with :func:`rclpy.serialization.deserialize_message`.

Files are written under ``<path>.part`` and renamed to ``<path>`` only by
:meth:`McapRecorderWriter.close`, so a recorder that is killed never leaves a truncated
file under the final name. The recorder wraps the file in a rosbag2 bag directory
(:mod:`eye_arm_nodes.recording.bag`); the readers here take a bag directory or, as older
recordings are, a single MCAP file.
"""
from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
import importlib
import logging
import os
from pathlib import Path
import re
from typing import IO, Any, NamedTuple

from ament_index_python.packages import (
    PackageNotFoundError,
    get_package_share_directory,
)
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

_LOG = logging.getLogger(__name__)

#: The line rosbag2 puts before every nested definition of a ``ros2msg`` schema.
DEFINITION_SEPARATOR = '=' * 80

#: Field types of the ROS 2 interface definition language that are not messages.
PRIMITIVE_TYPES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring',
})

_NAME = r'[A-Za-z][A-Za-z0-9_]*'
_TYPE_NAME_RE = re.compile(rf'^({_NAME})/(?:(msg)/)?({_NAME})$')
# A field type token: base type, an optional string bound (string<=10), an optional array
# suffix ([], [3], [<=3]).
_FIELD_TYPE_RE = re.compile(rf'^((?:{_NAME}/)*{_NAME})(?:<=\d+)?(?:\[[^\]]*\])?$')
_COMPRESSION = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
                'none': CompressionType.NONE}
_MAX_DEPTH = 50


class RecordedMessage(NamedTuple):
    """One message read back from a recording.

    Attributes
    ----------
    topic : str
        Topic name, e.g. ``/apprentice/joint_states``.
    type_name : str
        Full ROS type name, e.g. ``sensor_msgs/msg/JointState``.
    log_time_ns : int
        Time the recorder received the message, nanoseconds.
    msg : Any
        The deserialised message, an instance of the real ROS message class.
    """

    topic: str
    type_name: str
    log_time_ns: int
    msg: Any


def _split_type_name(type_name: str) -> tuple[str, str]:
    """Split ``pkg/msg/Name`` or ``pkg/Name`` into ``(pkg, Name)``."""
    if not isinstance(type_name, str):
        raise TypeError(f'type_name must be a str, got {type(type_name).__name__}')
    match = _TYPE_NAME_RE.match(type_name)
    if match is None:
        raise ValueError(
            f"type_name must look like 'pkg/msg/Name' or 'pkg/Name' (a message, not a "
            f"service or action), got {type_name!r}")
    return match.group(1), match.group(3)


def full_type_name(type_name: str) -> str:
    """Return the ``pkg/msg/Name`` form of a message type name.

    Parameters
    ----------
    type_name : str
        ``pkg/msg/Name`` or ``pkg/Name``.

    Returns
    -------
    str
        ``pkg/msg/Name``.

    Examples
    --------
    >>> full_type_name('std_msgs/Header')
    'std_msgs/msg/Header'
    """
    package, name = _split_type_name(type_name)
    return f'{package}/msg/{name}'


def _read_msg_file(package: str, name: str) -> str:
    """Return the text of ``<share of package>/msg/<name>.msg``."""
    try:
        share = get_package_share_directory(package)
    except PackageNotFoundError:
        raise ValueError(
            f"package '{package}' is not in the ament index (AMENT_PREFIX_PATH); "
            f"cannot find the definition of {package}/msg/{name}") from None
    path = Path(share) / 'msg' / f'{name}.msg'
    try:
        return path.read_text(encoding='utf-8')
    except FileNotFoundError:
        raise ValueError(
            f'no message definition {package}/msg/{name}: {path} does not exist') from None


def _dependencies(text: str, package: str) -> list[str]:
    """Return the sorted message types (``pkg/Name``) used by the fields of a .msg text.

    Bare names refer to the same package, except ``Header``, which outside std_msgs means
    ``std_msgs/Header`` (as in rosidl).
    """
    found: set[str] = set()
    for raw_line in text.splitlines():
        line = raw_line.split('#', 1)[0].strip()
        if not line:
            continue
        token = line.split()[0]
        match = _FIELD_TYPE_RE.match(token)
        if match is None:
            raise ValueError(f'cannot parse the field type {token!r} in a {package} message '
                             f'definition line {raw_line.strip()!r}')
        base = match.group(1)
        if base in PRIMITIVE_TYPES:
            continue
        if '/' in base:
            dep_package, dep_name = _split_type_name(base)
        elif base == 'Header' and package != 'std_msgs':
            dep_package, dep_name = 'std_msgs', 'Header'
        else:
            dep_package, dep_name = package, base
        found.add(f'{dep_package}/{dep_name}')
    return sorted(found)


def message_definition(type_name: str) -> str:
    r"""Return the complete ``ros2msg`` definition of a message type, as rosbag2 writes it.

    Parameters
    ----------
    type_name : str
        Message type, ``pkg/msg/Name`` or ``pkg/Name``, e.g. ``sensor_msgs/msg/JointState``.

    Returns
    -------
    str
        The type's own ``.msg`` text, followed by each nested message type once, in depth
        first order with the dependencies of one message sorted by name, each introduced by
        ``'\n' + '=' * 80 + '\nMSG: pkg/Name\n'``.

    Raises
    ------
    ValueError
        If the name is malformed, a package is not in the ament index or a ``.msg`` file is
        missing.

    Notes
    -----
    The layout is rosbag2's ``ros2msg`` message definition encoding (rosbag2
    ``docs/message_definition_encoding.md``); this is the schema text an MCAP reader parses
    to decode the CDR bytes without the generated ROS types.

    Examples
    --------
    >>> text = message_definition('std_msgs/msg/Header')
    >>> text.splitlines()[-1]
    'uint32 nanosec'
    """
    root_package, root_name = _split_type_name(type_name)
    seen: set[str] = set()

    def expand(package: str, name: str, depth: int) -> str:
        if depth > _MAX_DEPTH:
            raise ValueError(f'message definition of {type_name} nests deeper than '
                             f'{_MAX_DEPTH} levels')
        text = _read_msg_file(package, name)
        parts = [text]
        for dep in _dependencies(text, package):
            if dep in seen:
                continue
            seen.add(dep)
            dep_package, dep_name = dep.split('/')
            parts.append(f'\n{DEFINITION_SEPARATOR}\nMSG: {dep}\n')
            parts.append(expand(dep_package, dep_name, depth + 1))
        return ''.join(parts)

    return expand(root_package, root_name, 0)


def message_class(type_name: str) -> type:
    """Import and return the generated Python class of a ROS message type.

    Parameters
    ----------
    type_name : str
        ``pkg/msg/Name`` or ``pkg/Name``.

    Returns
    -------
    type
        The message class, e.g. ``sensor_msgs.msg.JointState``.

    Raises
    ------
    ValueError
        If the package's Python messages cannot be imported or lack that name.

    Examples
    --------
    >>> message_class('std_msgs/msg/Header').__name__
    'Header'
    """
    package, name = _split_type_name(type_name)
    try:
        module = importlib.import_module(f'{package}.msg')
    except ImportError as exc:
        raise ValueError(f'cannot import the Python messages of {package} for {type_name}: '
                         f'{exc}') from None
    cls = getattr(module, name, None)
    if not isinstance(cls, type):
        raise ValueError(f'{package}.msg has no message class {name} (from {type_name!r})')
    return cls


def _fsync_directory(directory: Path) -> None:
    """Flush a directory entry to disk (after a rename); ignored where unsupported."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


class McapRecorderWriter:
    """Write serialised ROS 2 messages to an MCAP file with the ``ros2`` profile.

    Parameters
    ----------
    compression : str
        Chunk compression: ``'zstd'`` (default, as rosbag2), ``'lz4'`` or ``'none'``.
    chunk_size : int
        Uncompressed chunk size in bytes before a chunk is written, > 0.

    Notes
    -----
    Schemas are registered with encoding ``ros2msg`` (text from
    :func:`message_definition`), channels with message encoding ``cdr``. The file is
    written to ``path + '.part'``; :meth:`close` finishes the summary, fsyncs and renames
    it to ``path``. The class is not thread-safe: call it from one thread (one executor).

    Examples
    --------
    >>> from rclpy.serialization import serialize_message
    >>> from std_msgs.msg import Header
    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), 'run.mcap')
    >>> writer = McapRecorderWriter()
    >>> writer.open(path)
    >>> writer.add_topic('/stamp', 'std_msgs/msg/Header')
    >>> writer.write('/stamp', serialize_message(Header(frame_id='a')), 5, 5)
    >>> str(writer.close()) == path
    True
    """

    def __init__(self, compression: str = 'zstd', chunk_size: int = 1024 * 1024) -> None:
        if compression not in _COMPRESSION:
            raise ValueError(f'compression must be one of {sorted(_COMPRESSION)}, '
                             f'got {compression!r}')
        if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size <= 0:
            raise ValueError(f'chunk_size must be an int > 0, got {chunk_size!r}')
        self._compression = _COMPRESSION[compression]
        self._chunk_size = chunk_size
        self._path: Path | None = None
        self._part: Path | None = None
        self._stream: IO[bytes] | None = None
        self._writer: Writer | None = None
        self._channels: dict[str, int] = {}
        self._types: dict[str, str] = {}
        self._schemas: dict[str, int] = {}
        self._counts: dict[str, int] = {}

    @property
    def is_open(self) -> bool:
        """Whether a file is open for writing."""
        return self._writer is not None

    @property
    def path(self) -> Path | None:
        """The final path of the file being written (or last written), or None."""
        return self._path

    @property
    def part_path(self) -> Path | None:
        """The temporary ``.part`` path written until :meth:`close`, or None."""
        return self._part

    @property
    def counts(self) -> dict[str, int]:
        """Messages written so far, per registered topic (a copy)."""
        return dict(self._counts)

    @property
    def topics(self) -> dict[str, str]:
        """Registered topics and their full type names (a copy)."""
        return dict(self._types)

    def open(self, path: str | os.PathLike[str], overwrite: bool = False) -> None:
        """Start a new recording whose final name will be ``path``.

        Parameters
        ----------
        path : str or os.PathLike
            Final file name; the data goes to ``path + '.part'`` until :meth:`close`.
        overwrite : bool
            Replace an existing file at ``path`` on close; if False (default) an existing
            file is an error.

        Raises
        ------
        ValueError
            If a file is already open, ``path`` is empty, its folder does not exist or the
            file exists and ``overwrite`` is False.
        """
        if self._writer is not None:
            raise ValueError(f'a recording is already open ({self._path}); close it first')
        if not isinstance(path, (str, os.PathLike)) or not os.fspath(path):
            raise ValueError(f'path must be a non-empty file path, got {path!r}')
        final = Path(os.fspath(path)).absolute()
        if not final.parent.is_dir():
            raise ValueError(f'the folder of {final} does not exist')
        if final.exists() and not overwrite:
            raise ValueError(f'{final} already exists; choose another path or overwrite it')
        part = final.with_name(final.name + '.part')
        stream = open(part, 'wb')
        try:
            writer = Writer(stream, chunk_size=self._chunk_size, compression=self._compression)
            writer.start(profile='ros2', library='eye_arm_nodes mcap_io')
        except BaseException:
            stream.close()
            raise
        self._path, self._part, self._stream, self._writer = final, part, stream, writer
        self._channels, self._types, self._schemas, self._counts = {}, {}, {}, {}
        _LOG.debug('recording to %s', part)

    def _require_open(self) -> Writer:
        if self._writer is None:
            raise ValueError('no recording is open; call open(path) first')
        return self._writer

    def add_topic(self, topic: str, type_name: str,
                  metadata: Mapping[str, str] | None = None) -> None:
        """Register a topic (schema and channel) before writing its messages.

        Parameters
        ----------
        topic : str
            Topic name, starting with ``/``.
        type_name : str
            Message type, ``pkg/msg/Name`` or ``pkg/Name``.
        metadata : Mapping[str, str], optional
            Channel metadata. ``offered_qos_profiles`` defaults to ``''``, which rosbag2's
            player reads as "use the default QoS" (its YAML layout changed between bag
            versions, so no profile is written unless given here).

        Raises
        ------
        ValueError
            If no file is open, the topic name is invalid, the topic is already registered
            with another type, or the type's definition cannot be found.
        """
        writer = self._require_open()
        if not isinstance(topic, str) or not topic.startswith('/'):
            raise ValueError(f"topic must be a str starting with '/', got {topic!r}")
        full = full_type_name(type_name)
        if topic in self._channels:
            if self._types[topic] != full:
                raise ValueError(f'topic {topic} is already registered with type '
                                 f'{self._types[topic]}, cannot add it as {full}')
            return
        meta = {'offered_qos_profiles': ''}
        meta.update({str(k): str(v) for k, v in (metadata or {}).items()})
        schema_id = self._schemas.get(full)
        if schema_id is None:
            text = message_definition(full)
            schema_id = writer.register_schema(name=full, encoding='ros2msg',
                                               data=text.encode('utf-8'))
            self._schemas[full] = schema_id
        self._channels[topic] = writer.register_channel(
            topic=topic, message_encoding='cdr', schema_id=schema_id, metadata=meta)
        self._types[topic] = full
        self._counts[topic] = 0

    def write(self, topic: str, serialized: bytes, log_time_ns: int,
              publish_time_ns: int | None = None) -> None:
        """Append one serialised message.

        Parameters
        ----------
        topic : str
            A topic registered with :meth:`add_topic`.
        serialized : bytes
            The CDR bytes as received (``raw=True`` subscription).
        log_time_ns : int
            Receive time, nanoseconds, >= 0.
        publish_time_ns : int, optional
            Publish (source) time, nanoseconds, >= 0; defaults to ``log_time_ns``.

        Raises
        ------
        ValueError
            If no file is open, the topic is unknown or a time is negative.
        TypeError
            If ``serialized`` is not bytes-like.
        """
        writer = self._require_open()
        channel = self._channels.get(topic)
        if channel is None:
            raise ValueError(f'topic {topic!r} is not registered; call add_topic first '
                             f'(registered: {sorted(self._channels)})')
        if not isinstance(serialized, (bytes, bytearray, memoryview)):
            raise TypeError(f'serialized must be bytes, got {type(serialized).__name__}')
        if publish_time_ns is None:
            publish_time_ns = log_time_ns
        for label, value in (('log_time_ns', log_time_ns), ('publish_time_ns', publish_time_ns)):
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f'{label} must be an int >= 0, got {value!r}')
        writer.add_message(channel_id=channel, log_time=log_time_ns, data=bytes(serialized),
                           publish_time=publish_time_ns, sequence=self._counts[topic])
        self._counts[topic] += 1

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        """Add an MCAP metadata record (e.g. rosbag2's ``rosbag2`` record).

        Parameters
        ----------
        name : str
            Record name.
        data : Mapping[str, str]
            Its key-value pairs.

        Raises
        ------
        ValueError
            If no file is open.
        """
        writer = self._require_open()
        writer.add_metadata(name, {str(k): str(v) for k, v in data.items()})

    def close(self) -> Path:
        """Finish the file, fsync it and rename ``path.part`` to ``path``.

        Returns
        -------
        pathlib.Path
            The final path.

        Raises
        ------
        ValueError
            If no file is open.
        """
        writer = self._require_open()
        stream = self._stream
        assert stream is not None and self._part is not None and self._path is not None
        try:
            writer.finish()
            stream.flush()
            os.fsync(stream.fileno())
        finally:
            stream.close()
            self._writer = None
            self._stream = None
        os.replace(self._part, self._path)
        _fsync_directory(self._path.parent)
        _LOG.info('wrote %s (%d messages)', self._path, sum(self._counts.values()))
        return self._path

    def abort(self) -> None:
        """Close the stream without finishing: the ``.part`` file stays, no final file."""
        if self._stream is not None:
            self._stream.close()
        self._writer = None
        self._stream = None

    def __enter__(self) -> McapRecorderWriter:
        return self

    def __exit__(self, *exc_info: object) -> None:
        if self._writer is not None:
            self.close()


def _open_checked(path: str | os.PathLike[str]) -> tuple[IO[bytes], Any, dict[int, Any]]:
    """Open an MCAP file, read its summary and return (stream, reader, channels)."""
    if not isinstance(path, (str, os.PathLike)) or not os.fspath(path):
        raise ValueError(f'path must be a non-empty file path, got {path!r}')
    file = Path(os.fspath(path))
    if not file.is_file():
        raise ValueError(f'MCAP file {file} does not exist or is not a file')
    stream = open(file, 'rb')
    try:
        reader = make_reader(stream)
        summary = reader.get_summary()
    except Exception as exc:  # McapError, struct.error, EOFError... on truncated data
        stream.close()
        raise ValueError(f'{file} is not a readable MCAP file (truncated or corrupt: '
                         f'{type(exc).__name__}: {exc})') from None
    if summary is None:
        stream.close()
        raise ValueError(f'{file} has no MCAP summary section: it was not closed properly '
                         '(a .part file from a killed recorder?)')
    return stream, reader, dict(summary.channels)


def read_summary(path: str | os.PathLike[str]) -> dict[str, tuple[str, int]]:
    """Return the topics of a recording with their type and message count.

    Parameters
    ----------
    path : str or os.PathLike
        A rosbag2 bag directory (its MCAP storage files are summed) or an MCAP file.

    Returns
    -------
    dict[str, tuple[str, int]]
        ``{topic: (type_name, message_count)}``.

    Raises
    ------
    ValueError
        If the file is missing, truncated or corrupt, or the bag is unfinished.

    Examples
    --------
    >>> read_summary('run')  # doctest: +SKIP
    {'/apprentice/joint_states': ('sensor_msgs/msg/JointState', 120)}
    """
    from eye_arm_nodes.recording.bag import recording_files

    total: dict[str, tuple[str, int]] = {}
    for file in recording_files(path):
        for topic, (type_name, count) in _read_file_summary(file).items():
            total[topic] = (total.get(topic, (type_name, 0))[0],
                            total.get(topic, ('', 0))[1] + count)
    return total


def _read_file_summary(path: Path) -> dict[str, tuple[str, int]]:
    """``{topic: (type_name, count)}`` of one MCAP file."""
    stream, reader, channels = _open_checked(path)
    try:
        summary = reader.get_summary()
        schemas = summary.schemas
        counts = summary.statistics.channel_message_counts if summary.statistics else {}
        return {ch.topic: (schemas[ch.schema_id].name if ch.schema_id in schemas else '',
                           int(counts.get(ch.id, 0)))
                for ch in channels.values()}
    finally:
        stream.close()


def read_messages(path: str | os.PathLike[str],
                  topics: Iterable[str] | None = None) -> Iterator[RecordedMessage]:
    """Read a recording back as real ROS messages, in log-time order.

    Parameters
    ----------
    path : str or os.PathLike
        A rosbag2 bag directory (written by the recorder or by ``ros2 bag record -s
        mcap``) or a single MCAP file (older recordings, :class:`McapRecorderWriter`).
    topics : Iterable[str], optional
        Only these topics; all topics if None.

    Returns
    -------
    Iterator[RecordedMessage]
        ``(topic, type_name, log_time_ns, msg)`` tuples; ``msg`` is deserialised with
        :func:`rclpy.serialization.deserialize_message` into the class named by the
        channel's schema.

    Raises
    ------
    ValueError
        If the file is missing, truncated or corrupt, or the bag unfinished (raised by this
        call, before iterating), or a message cannot be decoded (raised while iterating).

    Examples
    --------
    >>> for topic, type_name, t, msg in read_messages('run'):  # doctest: +SKIP
    ...     print(topic, msg.position)
    """
    import heapq

    from eye_arm_nodes.recording.bag import recording_files

    if isinstance(topics, str):
        raise TypeError('topics must be an iterable of topic names, not a single str')
    files = recording_files(path)
    iterators = [_read_file_messages(file, topics) for file in files]
    if len(iterators) == 1:
        return iterators[0]
    return heapq.merge(*iterators, key=lambda record: record.log_time_ns)


def _read_file_messages(path: Path, topics: Iterable[str] | None) -> Iterator[RecordedMessage]:
    """:func:`read_messages` of one MCAP file."""
    from rclpy.serialization import deserialize_message

    wanted = None if topics is None else set(topics)
    stream, reader, _ = _open_checked(path)

    def generate() -> Iterator[RecordedMessage]:
        classes: dict[str, type] = {}
        try:
            for schema, channel, message in reader.iter_messages(
                    topics=None if wanted is None else sorted(wanted)):
                if schema is None:
                    raise ValueError(f'channel {channel.topic} in {path} has no schema')
                if channel.message_encoding != 'cdr':
                    raise ValueError(f'channel {channel.topic} in {path} has message encoding '
                                     f'{channel.message_encoding!r}; only cdr is supported')
                type_name = full_type_name(schema.name)
                cls = classes.get(type_name)
                if cls is None:
                    cls = classes[type_name] = message_class(type_name)
                try:
                    msg = deserialize_message(message.data, cls)
                except Exception as exc:
                    raise ValueError(f'cannot deserialise a {type_name} message on '
                                     f'{channel.topic} in {path}: {exc}') from None
                yield RecordedMessage(channel.topic, type_name, message.log_time, msg)
        except ValueError:
            raise
        except Exception as exc:
            raise ValueError(f'{path} is corrupt: {type(exc).__name__}: {exc}') from None
        finally:
            stream.close()

    return generate()
