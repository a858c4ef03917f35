"""The ``recorder`` node: record topics as serialised bytes into a rosbag2 bag directory.

It waits for each wanted topic to have a publisher, takes the type from the graph,
subscribes with ``raw=True`` and a QoS compatible with the publishers (sensor-data QoS for
images) and writes the CDR bytes with :class:`~eye_arm_nodes.recording.bag.BagWriter`:
``output`` names the bag directory, which holds ``<name>_0.mcap`` (zstd chunks, ``ros2msg``
schemas) and ``metadata.yaml`` (rosbag2 version 9, as ``ros2 bag record -s mcap`` of Jazzy
writes it), with each topic's ``offered_qos_profiles``: its publishers' QoS as
``get_publishers_info_by_topic`` reports them when the recorder subscribes. The bag opens in
``ros2 bag info``/``play``, Foxglove and ``rosbags``.

The bag is written under ``<output>.part/``; when the node shuts down (SIGINT, SIGTERM) or
on the ``~/stop`` service (std_srvs/Trigger) the MCAP file is finished, ``metadata.yaml``
written last and the directory renamed to ``<output>``. A recorder killed outright leaves
``<output>.part/`` without ``metadata.yaml``: recognisably unfinished.

Run: ``ros2 run eye_arm_nodes recorder --ros-args -p output:=run`` (writes ``run/``).
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import rclpy.logging
from rclpy.node import Node
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)
from std_srvs.srv import Trigger

from eye_arm_nodes.nodes.params import declare
from eye_arm_nodes.nodes.spin import run_node
from eye_arm_nodes.recording.bag import BagWriter
from eye_arm_nodes.recording.mcap_io import full_type_name, message_class

DEFAULT_TOPICS = ['/apprentice/joint_states', '/master/joint_states', '/apprentice/command',
                  '/tinman/state']
#: Types recorded with sensor-data QoS (best effort, depth 5), as cameras publish them.
IMAGE_TYPES = frozenset({'sensor_msgs/msg/Image', 'sensor_msgs/msg/CompressedImage'})
_DEPTH = 10
# Discovery periods to wait before saying once that a topic has no publisher yet.
_PATIENCE = 10


def subscription_qos(type_name: str, publishers: Sequence[QoSProfile]) -> QoSProfile:
    """Return a subscription QoS that matches every given publisher QoS.

    Parameters
    ----------
    type_name : str
        Message type of the topic, e.g. ``sensor_msgs/msg/Image``.
    publishers : Sequence[rclpy.qos.QoSProfile]
        The QoS profiles offered by the topic's publishers (at least one).

    Returns
    -------
    rclpy.qos.QoSProfile
        Sensor-data QoS (best effort, volatile, keep last 5) for image types; otherwise keep
        last 10, reliable if every publisher is reliable else best effort, transient local
        if every publisher is transient local else volatile.

    Notes
    -----
    A reliable subscription does not match a best-effort publisher and a transient-local
    subscription does not match a volatile one, so each policy takes the weaker value
    offered by any publisher (the rule rosbag2 follows when it adapts to offered QoS).

    Examples
    --------
    >>> from rclpy.qos import qos_profile_sensor_data, QoSProfile
    >>> qos = subscription_qos('sensor_msgs/msg/JointState',
    ...                        [QoSProfile(depth=10), qos_profile_sensor_data])
    >>> qos.reliability.name
    'BEST_EFFORT'
    """
    if not publishers:
        raise ValueError('publishers must hold at least one QoS profile, got none')
    if full_type_name(type_name) in IMAGE_TYPES:
        return QoSProfile(history=qos_profile_sensor_data.history,
                          depth=qos_profile_sensor_data.depth,
                          reliability=qos_profile_sensor_data.reliability,
                          durability=qos_profile_sensor_data.durability)
    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in publishers)
    latched = all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in publishers)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class Recorder(Node):
    """Record the ``topics`` parameter's topics into the bag directory named by ``output``.

    Parameters
    ----------
    **kwargs
        Passed to :class:`rclpy.node.Node` (e.g. ``parameter_overrides``, ``context``).

    Raises
    ------
    ValueError
        If ``output`` is empty, its folder is missing, the bag (or an unfinished
        ``<output>.part``) exists and ``overwrite`` is false, or a topic name is not absolute.

    Notes
    -----
    Parameters: ``topics`` (string array), ``output`` (path), ``discovery_period`` (s),
    ``overwrite`` (bool), ``compression`` (zstd, lz4, none), ``chunk_size`` (bytes).
    Service ``~/stop`` (std_srvs/Trigger) finishes the bag; its message is the bag's path.

    Examples
    --------
    >>> import rclpy
    >>> from rclpy.parameter import Parameter
    >>> rclpy.init()  # doctest: +SKIP
    >>> overrides = [Parameter('output', value='run')]
    >>> node = Recorder(parameter_overrides=overrides)  # doctest: +SKIP
    >>> node.stop()  # doctest: +SKIP
    PosixPath('/.../run')
    """

    def __init__(self, **kwargs) -> None:
        super().__init__('recorder', **kwargs)
        topics = declare(self, 'topics', list(DEFAULT_TOPICS),
                         'Absolute names of the topics to record; each is subscribed when a '
                         'publisher appears, with the type found in the graph.',
                         read_only=True)
        output = declare(self, 'output', '',
                         'Path of the rosbag2 bag directory to write (required), holding '
                         '<name>_0.mcap and metadata.yaml. Data goes to <output>.part/ until '
                         'the recorder stops.', read_only=True)
        period = declare(self, 'discovery_period', 0.5,
                         'Seconds between two looks at the graph for the wanted topics.',
                         value_range=(0.01, 60.0), read_only=True)
        overwrite = declare(self, 'overwrite', False,
                            'Replace an existing bag (or an unfinished <output>.part) instead '
                            'of refusing to start.',
                            read_only=True)
        compression = declare(self, 'compression', 'zstd', 'MCAP chunk compression.',
                              choices=('zstd', 'lz4', 'none'), read_only=True)
        chunk_size = declare(self, 'chunk_size', 1024 * 1024,
                             'Uncompressed bytes per MCAP chunk (smaller chunks lose less '
                             'data if the recorder is killed).',
                             value_range=(256, 1 << 30), read_only=True)
        if not output:
            raise ValueError("parameter output must be the path of the bag directory to "
                             "write (e.g. -p output:=run), got ''")
        bad = [t for t in topics if not t.startswith('/')]
        if bad or not topics:
            raise ValueError('parameter topics must be a non-empty list of absolute topic '
                             f"names starting with '/', got {list(topics)!r}")
        self._wanted: list[str] = list(dict.fromkeys(topics))
        self._writer = BagWriter(compression=compression, chunk_size=chunk_size)
        self._writer.open(output, overwrite=overwrite)
        self._subscriptions_by_topic: dict = {}
        self._refused: set[str] = set()
        self._seen_first: set[str] = set()
        self._mismatched: list[str] = []
        self._looks = 0
        self._stop_service = self.create_service(Trigger, '~/stop', self._on_stop)
        self._timer = self.create_timer(period, self._discover)
        self.get_logger().info(f'recording {", ".join(self._wanted)} to '
                               f'{self._writer.part_path} (final name {self._writer.path})')
        self._discover()

    @property
    def recording(self) -> bool:
        """Whether the file is still open."""
        return self._writer.is_open

    @property
    def output_path(self) -> Path | None:
        """Final path of the recording."""
        return self._writer.path

    @property
    def counts(self) -> dict[str, int]:
        """Messages written per subscribed topic."""
        return self._writer.counts

    @property
    def qos_mismatches(self) -> list[str]:
        """Topics with a publisher whose QoS the recorder's subscription does not match."""
        return list(self._mismatched)

    def _discover(self) -> None:
        """Subscribe to every wanted topic that now has a publisher."""
        if not self._writer.is_open:
            return
        self._looks += 1
        types = dict(self.get_topic_names_and_types())
        for topic in self._wanted:
            if topic in self._subscriptions_by_topic or topic in self._refused:
                continue
            offered = types.get(topic, [])
            publishers = self.get_publishers_info_by_topic(topic) if offered else []
            if not publishers:
                if self._looks == _PATIENCE:
                    self.get_logger().info(f'still waiting for a publisher on {topic}')
                continue
            if len(offered) > 1:
                self.get_logger().warning(f'{topic} has several types {offered}; '
                                          f'recording {offered[0]}')
            same_type = [p for p in publishers if p.topic_type == offered[0]]
            self._subscribe(topic, offered[0], same_type or publishers)
        self._check_late_publishers()

    def _check_late_publishers(self) -> None:
        """Warn once per topic when a publisher that came later cannot reach the recorder."""
        for topic, subscription in self._subscriptions_by_topic.items():
            if topic in self._mismatched:
                continue
            qos = subscription.qos_profile
            for info in self.get_publishers_info_by_topic(topic):
                offered = info.qos_profile
                if ((qos.reliability == ReliabilityPolicy.RELIABLE
                     and offered.reliability == ReliabilityPolicy.BEST_EFFORT)
                        or (qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
                            and offered.durability == DurabilityPolicy.VOLATILE)):
                    self._mismatched.append(topic)
                    self.get_logger().warning(
                        f'publisher {info.node_namespace.rstrip("/")}/{info.node_name} on '
                        f'{topic} offers {offered.reliability.name.lower()}, '
                        f'{offered.durability.name.lower()}: the recorder subscribed '
                        f'{qos.reliability.name.lower()}, {qos.durability.name.lower()} '
                        'and receives nothing from it; restart the recorder to include it')
                    break

    def _subscribe(self, topic: str, type_name: str, publishers: list) -> None:
        offered = [p.qos_profile for p in publishers]
        type_hash = next((str(p.topic_type_hash) for p in publishers
                          if getattr(p, 'topic_type_hash', None) is not None), '')
        try:
            cls = message_class(type_name)
            self._writer.add_topic(topic, type_name, offered, type_hash)
        except ValueError as exc:
            self.get_logger().error(f'cannot record {topic}: {exc}')
            self._refused.add(topic)
            return
        qos = subscription_qos(type_name, offered)
        self._subscriptions_by_topic[topic] = self.create_subscription(
            cls, topic, self._callback_for(topic), qos, raw=True)
        self.get_logger().info(f'subscribed to {topic} ({type_name}, '
                               f'{qos.reliability.name.lower()}, '
                               f'{qos.durability.name.lower()})')

    def _callback_for(self, topic: str) -> Callable[[bytes, dict], None]:
        def on_message(data: bytes, info: dict) -> None:
            self._write(topic, data, info)
        return on_message

    def _write(self, topic: str, data: bytes, info: dict) -> None:
        if not self._writer.is_open:
            return
        log_time = self.get_clock().now().nanoseconds
        source = info.get('source_timestamp', 0) if isinstance(info, dict) else 0
        self._writer.write(topic, data, log_time, source if source > 0 else log_time)
        if topic not in self._seen_first:
            self._seen_first.add(topic)
            self.get_logger().info(f'first message on {topic}')

    def stop(self) -> Path | None:
        """Stop recording: drop the subscriptions and finish the bag.

        Returns
        -------
        pathlib.Path or None
            The bag directory, or None if the bag was already finished.
        """
        if not self._writer.is_open:
            return None
        self._timer.cancel()
        for subscription in self._subscriptions_by_topic.values():
            self.destroy_subscription(subscription)
        self._subscriptions_by_topic.clear()
        counts = self._writer.counts
        path = self._writer.close()
        # After a SIGINT/SIGTERM the context is shut down and the node logger could no longer
        # publish to /rosout: log through a logger of another name (not bound to /rosout).
        logger = (self.get_logger() if self.context.ok()
                  else rclpy.logging.get_logger(f'{self.get_name()}_file'))
        summary = ', '.join(f'{topic}: {n}' for topic, n in counts.items()) or 'no topic'
        logger.info(f'wrote {sum(counts.values())} messages to {path} ({summary})')
        for topic in self._wanted:
            if topic not in counts:
                logger.warning(f'{topic} never had a publisher: not in {path}')
        return path

    def _on_stop(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        path = self.stop()
        if path is None:
            response.success = False
            response.message = f'not recording; {self._writer.path} was already closed'
        else:
            response.success = True
            response.message = str(path)
        return response

    def destroy_node(self) -> None:
        """Finish the bag (if still open), then destroy the node."""
        self.stop()
        super().destroy_node()


def main(args: list[str] | None = None) -> None:
    """Run the recorder until SIGINT/SIGTERM, then finish the bag."""
    run_node(Recorder, args=args)


if __name__ == '__main__':
    main()
