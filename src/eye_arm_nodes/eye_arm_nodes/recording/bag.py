"""rosbag2 bag directories: ``metadata.yaml`` (version 9) and an MCAP storage file.

A bag is a directory ``<name>/`` holding ``<name>_0.mcap`` and ``metadata.yaml``, as
``ros2 bag record -s mcap`` of ROS 2 Jazzy writes it; ``ros2 bag info``, ``ros2 bag play``,
Foxglove and the ``rosbags`` library open it. The MCAP file is written by
:class:`~eye_arm_nodes.recording.mcap_io.McapRecorderWriter` (CDR bytes as received, ``ros2msg``
schemas); this module adds the rosbag2 layer: each topic's offered QoS profiles and type
hash in the channel metadata and in ``metadata.yaml``, the ``rosbag2`` metadata record in the
MCAP file, and the directory's atomic finish.

A bag is written under ``<name>.part/`` and renamed to ``<name>/`` by
:meth:`BagWriter.close`, after ``metadata.yaml`` (the last file written) is on disk: a bag
under its final name is complete; a recorder that was killed leaves ``<name>.part/`` with the
MCAP data and no ``metadata.yaml``.
"""
from __future__ import annotations

from collections.abc import Sequence
import os
from pathlib import Path
import shutil
from typing import Any

import yaml

from eye_arm_nodes.recording.mcap_io import McapRecorderWriter, _fsync_directory

#: The rosbag2 metadata version written (ROS 2 Jazzy's).
METADATA_VERSION = 9
METADATA_FILE = 'metadata.yaml'
#: Suffix of a bag directory being written.
PART_SUFFIX = '.part'
#: The rmw's infinite duration (RMW_DURATION_INFINITE), nanoseconds.
INFINITE_NS = 9223372036854775807
_POLICY_NAMES = {
    'history': ('system_default', 'keep_last', 'keep_all', 'unknown'),
    'reliability': ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available'),
    'durability': ('system_default', 'transient_local', 'volatile', 'unknown',
                   'best_available'),
    'liveliness': ('system_default', 'automatic', 'manual_by_topic', 'unknown',
                   'best_available'),
}


def _duration(value: Any, label: str) -> dict[str, int]:
    """A duration (rclpy Duration or int nanoseconds) as rosbag2's ``{sec, nsec}``."""
    ns = value if isinstance(value, int) and not isinstance(value, bool) else \
        getattr(value, 'nanoseconds', None)
    if not isinstance(ns, int) or ns < 0:
        raise ValueError(f'{label} must be a duration of >= 0 ns (rclpy Duration or int), '
                         f'got {value!r}')
    return {'sec': ns // 1_000_000_000, 'nsec': ns % 1_000_000_000}


def _policy(value: Any, kind: str) -> str:
    """A QoS policy (rclpy enum or its name) as rosbag2 9's lower-case name."""
    name = str(getattr(value, 'name', value)).lower()
    if name not in _POLICY_NAMES[kind]:
        raise ValueError(f'{kind} policy must be one of {list(_POLICY_NAMES[kind])}, '
                         f'got {value!r}')
    return name


def qos_profile_dict(qos: Any) -> dict[str, Any]:
    """Return one QoS profile in the layout of rosbag2's metadata version 9.

    Parameters
    ----------
    qos : rclpy.qos.QoSProfile
        A profile, typically an offered one from ``Node.get_publishers_info_by_topic``
        (whose history is ``UNKNOWN`` and depth 0: DDS does not tell a publisher's history).

    Returns
    -------
    dict
        ``history``, ``depth``, ``reliability``, ``durability``, ``deadline``, ``lifespan``,
        ``liveliness``, ``liveliness_lease_duration``, ``avoid_ros_namespace_conventions``;
        policies by lower-case name (``keep_last``, ``best_effort``, ``transient_local``...),
        durations as ``{sec, nsec}`` (infinite: ``{sec: 9223372036, nsec: 854775807}``).

    Raises
    ------
    ValueError
        If a policy or a duration is not one rosbag2 knows.

    Examples
    --------
    >>> from rclpy.qos import qos_profile_sensor_data
    >>> d = qos_profile_dict(qos_profile_sensor_data)
    >>> d['history'], d['depth'], d['reliability'], d['durability'], d['deadline']
    ('keep_last', 5, 'best_effort', 'volatile', {'sec': 0, 'nsec': 0})
    """
    depth = qos.depth
    if isinstance(depth, bool) or not isinstance(depth, int) or depth < 0:
        raise ValueError(f'QoS depth must be an int >= 0, got {depth!r}')
    return {
        'history': _policy(qos.history, 'history'),
        'depth': depth,
        'reliability': _policy(qos.reliability, 'reliability'),
        'durability': _policy(qos.durability, 'durability'),
        'deadline': _duration(qos.deadline, 'deadline'),
        'lifespan': _duration(qos.lifespan, 'lifespan'),
        'liveliness': _policy(qos.liveliness, 'liveliness'),
        'liveliness_lease_duration': _duration(qos.liveliness_lease_duration,
                                               'liveliness_lease_duration'),
        'avoid_ros_namespace_conventions': bool(qos.avoid_ros_namespace_conventions),
    }


def _dump(data: Any) -> str:
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=False)


class BagWriter:
    """Write a rosbag2 bag directory (metadata version 9, one MCAP storage file).

    Parameters
    ----------
    compression : str
        MCAP chunk compression: ``'zstd'`` (default), ``'lz4'`` or ``'none'``. It is the
        storage's own compression, so ``metadata.yaml`` says no bag compression (as
        rosbag2 does for MCAP's chunk compression).
    chunk_size : int
        Uncompressed MCAP chunk size in bytes, > 0.

    Notes
    -----
    :meth:`open` creates ``<path>.part/`` and its ``<name>_0.mcap`` (written as
    ``<name>_0.mcap.part`` until closed); :meth:`close` finishes the MCAP file, writes
    ``metadata.yaml`` last, fsyncs and renames the directory to ``<path>``. Not
    thread-safe: use it from one thread.

    Examples
    --------
    >>> from rclpy.qos import QoSProfile
    >>> from rclpy.serialization import serialize_message
    >>> from std_msgs.msg import Header
    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), 'run')
    >>> bag = BagWriter()
    >>> bag.open(path)
    >>> bag.add_topic('/stamp', 'std_msgs/msg/Header', [QoSProfile(depth=10)])
    >>> bag.write('/stamp', serialize_message(Header(frame_id='a')), 5)
    >>> sorted(os.listdir(bag.close()))
    ['metadata.yaml', 'run_0.mcap']
    """

    def __init__(self, compression: str = 'zstd', chunk_size: int = 1024 * 1024) -> None:
        self._mcap = McapRecorderWriter(compression=compression, chunk_size=chunk_size)
        self._path: Path | None = None
        self._part: Path | None = None
        self._overwrite = False
        self._qos: dict[str, list[dict[str, Any]]] = {}
        self._hashes: dict[str, str] = {}
        self._first_ns: int | None = None
        self._last_ns = 0

    @property
    def is_open(self) -> bool:
        """Whether a bag is open for writing."""
        return self._mcap.is_open

    @property
    def path(self) -> Path | None:
        """The final directory of the bag being written (or last written), or None."""
        return self._path

    @property
    def part_path(self) -> Path | None:
        """The ``<path>.part`` directory written until :meth:`close`, or None."""
        return self._part

    @property
    def counts(self) -> dict[str, int]:
        """Messages written so far, per registered topic (a copy)."""
        return self._mcap.counts

    @property
    def topics(self) -> dict[str, str]:
        """Registered topics and their full type names (a copy)."""
        return self._mcap.topics

    def open(self, path: str | os.PathLike[str], overwrite: bool = False) -> None:
        """Start a bag whose final directory will be ``path``.

        Parameters
        ----------
        path : str or os.PathLike
            The bag directory; its last component names the storage file
            (``<name>_0.mcap``), as ``ros2 bag record -o <name>`` does.
        overwrite : bool
            Replace an existing bag (or a ``.part`` directory left by a killed recorder) at
            ``path``; if False (default) either is an error.

        Raises
        ------
        ValueError
            If a bag is already open, ``path`` is empty, its folder does not exist, or a
            directory or file is in the way and ``overwrite`` is False.
        """
        if self.is_open:
            raise ValueError(f'a bag is already open ({self._path}); close it first')
        if not isinstance(path, (str, os.PathLike)) or not os.fspath(path):
            raise ValueError(f'path must be a non-empty bag directory path, got {path!r}')
        final = Path(os.fspath(path)).absolute()
        if not final.parent.is_dir():
            raise ValueError(f'the folder of {final} does not exist')
        part = final.with_name(final.name + PART_SUFFIX)
        for existing, what in ((final, 'already exists'),
                               (part, 'exists (an unfinished bag of a killed recorder?)')):
            if existing.exists() and not overwrite:
                raise ValueError(f'{existing} {what}; choose another output or overwrite it')
        if final.exists() and not final.is_dir():
            raise ValueError(f'{final} is a file, not a bag directory; cannot overwrite it')
        if part.exists():
            shutil.rmtree(part) if part.is_dir() else part.unlink()
        part.mkdir()
        try:
            self._mcap.open(part / f'{final.name}_0.mcap')
        except BaseException:
            shutil.rmtree(part, ignore_errors=True)
            raise
        self._path, self._part, self._overwrite = final, part, overwrite
        self._qos, self._hashes = {}, {}
        self._first_ns, self._last_ns = None, 0

    def add_topic(self, topic: str, type_name: str, offered_qos: Sequence[Any] = (),
                  type_hash: str = '') -> None:
        """Register a topic with its publishers' offered QoS before writing its messages.

        Parameters
        ----------
        topic : str
            Topic name, starting with ``/``.
        type_name : str
            Message type, ``pkg/msg/Name`` or ``pkg/Name``.
        offered_qos : Sequence[rclpy.qos.QoSProfile]
            One profile per publisher, as the graph reports them.
        type_hash : str
            The type's ``RIHS01_...`` hash (``TopicEndpointInfo.topic_type_hash``), or ''.

        Raises
        ------
        ValueError
            If no bag is open, the topic is invalid or registered with another type, a
            profile cannot be written, or the type's definition cannot be found.
        """
        profiles = [qos_profile_dict(q) for q in offered_qos]
        type_hash = str(type_hash or '')
        self._mcap.add_topic(topic, type_name, metadata={
            'offered_qos_profiles': _dump(profiles).strip() if profiles else '',
            'topic_type_hash': type_hash})
        self._qos.setdefault(topic, profiles)
        self._hashes.setdefault(topic, type_hash)

    def write(self, topic: str, serialized: bytes, log_time_ns: int,
              publish_time_ns: int | None = None) -> None:
        """Append one serialised message (see :meth:`McapRecorderWriter.write`)."""
        self._mcap.write(topic, serialized, log_time_ns, publish_time_ns)
        self._first_ns = log_time_ns if self._first_ns is None else min(self._first_ns,
                                                                         log_time_ns)
        self._last_ns = max(self._last_ns, log_time_ns)

    def metadata(self) -> dict[str, Any]:
        """The bag's ``metadata.yaml`` content so far (``rosbag2_bagfile_information``)."""
        if self._path is None:
            raise ValueError('no bag was opened')
        counts = self._mcap.counts
        types = self._mcap.topics
        start = self._first_ns or 0
        duration = self._last_ns - start if self._first_ns is not None else 0
        total = sum(counts.values())
        file_name = f'{self._path.name}_0.mcap'
        return {'rosbag2_bagfile_information': {
            'version': METADATA_VERSION,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': total,
            'topics_with_message_count': [
                {'topic_metadata': {'name': topic, 'type': types[topic],
                                    'serialization_format': 'cdr',
                                    'offered_qos_profiles': self._qos.get(topic, []),
                                    'type_description_hash': self._hashes.get(topic, '')},
                 'message_count': counts[topic]}
                for topic in types],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [file_name],
            'files': [{'path': file_name, 'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': duration}, 'message_count': total}],
            'custom_data': {},
            'ros_distro': os.environ.get('ROS_DISTRO') or 'jazzy',
        }}

    def close(self) -> Path:
        """Finish the MCAP file, write ``metadata.yaml`` and rename the directory.

        Returns
        -------
        pathlib.Path
            The bag directory.

        Raises
        ------
        ValueError
            If no bag is open.
        """
        if not self.is_open:
            raise ValueError('no bag is open; call open(path) first')
        assert self._path is not None and self._part is not None
        metadata = self.metadata()
        # rosbag2's MCAP plugin keeps a copy of the bag's metadata inside the file (what
        # ``ros2 bag reindex`` and single-file readers use)
        self._mcap.add_metadata('rosbag2', {
            'serialized_metadata': _dump(metadata['rosbag2_bagfile_information']),
            'ROS_DISTRO': metadata['rosbag2_bagfile_information']['ros_distro']})
        self._mcap.close()
        meta_path = self._part / METADATA_FILE
        with open(meta_path, 'w', encoding='utf-8') as stream:
            stream.write(_dump(metadata))
            stream.flush()
            os.fsync(stream.fileno())
        _fsync_directory(self._part)
        if self._path.exists() and self._overwrite:
            old = self._path.with_name(self._path.name + '.old')
            shutil.rmtree(old, ignore_errors=True)
            os.replace(self._path, old)
            os.replace(self._part, self._path)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(self._part, self._path)
        _fsync_directory(self._path.parent)
        return self._path

    def abort(self) -> None:
        """Stop without finishing: ``<path>.part/`` stays, without ``metadata.yaml``."""
        self._mcap.abort()

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc_info: object) -> None:
        if self.is_open:
            self.close()


def is_bag(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a directory (a finished or unfinished bag, or any folder)."""
    return Path(os.fspath(path)).is_dir()


def bag_storage_files(path: str | os.PathLike[str]) -> list[Path]:
    """Return the MCAP files of a finished bag directory, in the order of its metadata.

    Parameters
    ----------
    path : str or os.PathLike
        A bag directory with ``metadata.yaml``.

    Returns
    -------
    list[pathlib.Path]
        Its storage files (``relative_file_paths``), each existing.

    Raises
    ------
    ValueError
        If the directory holds no ``metadata.yaml`` (an unfinished bag), the metadata is
        not rosbag2's, its storage is not MCAP, it is compressed per file or message, or a
        storage file is missing.
    """
    bag = Path(os.fspath(path))
    meta_path = bag / METADATA_FILE
    if not meta_path.is_file():
        hint = (' (the recorder was killed before it finished; its MCAP data may still be '
                'readable one file at a time)' if bag.name.endswith(PART_SUFFIX)
                or any(bag.glob('*_0.mcap*')) else '')
        raise ValueError(f'{bag} is not a finished rosbag2 bag: it has no {METADATA_FILE}'
                         f'{hint}')
    try:
        data = yaml.safe_load(meta_path.read_text(encoding='utf-8'))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ValueError(f'{meta_path} cannot be read as YAML: {exc}') from None
    info = data.get('rosbag2_bagfile_information') if isinstance(data, dict) else None
    if not isinstance(info, dict):
        raise ValueError(f'{meta_path} is not rosbag2 metadata (no '
                         'rosbag2_bagfile_information mapping)')
    storage = info.get('storage_identifier')
    if storage != 'mcap':
        raise ValueError(f'{bag} uses storage {storage!r}; only mcap bags are read here')
    if info.get('compression_mode') or info.get('compression_format'):
        raise ValueError(f'{bag} is compressed per {info.get("compression_mode")!r} with '
                         f'{info.get("compression_format")!r}; only bags without rosbag2 '
                         'compression (MCAP chunk compression is fine) are read here')
    names = info.get('relative_file_paths')
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise ValueError(f'{meta_path} lists no storage files (relative_file_paths)')
    files = [bag / name for name in names]
    missing = [str(f) for f in files if not f.is_file()]
    if missing:
        raise ValueError(f'{bag} is incomplete: storage files {missing} are missing')
    return files


def read_offered_qos(path: str | os.PathLike[str]) -> dict[str, list[dict[str, Any]]]:
    """Return each topic's offered QoS profiles as a bag's ``metadata.yaml`` lists them.

    Parameters
    ----------
    path : str or os.PathLike
        A finished bag directory.

    Returns
    -------
    dict
        ``{topic: [profile, ...]}`` (see :func:`qos_profile_dict`).
    """
    bag_storage_files(path)   # the checks
    info = yaml.safe_load((Path(os.fspath(path)) / METADATA_FILE).read_text(
        encoding='utf-8'))['rosbag2_bagfile_information']
    out: dict[str, list[dict[str, Any]]] = {}
    for entry in info.get('topics_with_message_count') or []:
        meta = entry['topic_metadata']
        profiles = meta.get('offered_qos_profiles') or []
        if isinstance(profiles, str):   # metadata versions before 9: a YAML string
            profiles = yaml.safe_load(profiles) or []
        out[meta['name']] = profiles
    return out


def recording_files(path: str | os.PathLike[str]) -> list[Path]:
    """The MCAP files of a recording: a bag directory's storage files, or the file itself.

    Parameters
    ----------
    path : str or os.PathLike
        A bag directory or a single MCAP file (older recordings).

    Raises
    ------
    ValueError
        As :func:`bag_storage_files` for a directory; if ``path`` is neither a directory
        nor a file.
    """
    if not isinstance(path, (str, os.PathLike)) or not os.fspath(path):
        raise ValueError(f'path must be a non-empty recording path, got {path!r}')
    file = Path(os.fspath(path))
    if file.is_dir():
        return bag_storage_files(file)
    if not file.is_file():
        raise ValueError(f'recording {file} does not exist (a rosbag2 bag directory or an '
                         'MCAP file is accepted)')
    return [file]

