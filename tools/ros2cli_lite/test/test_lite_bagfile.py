"""Unit tests of ``ros2cli_lite.bagfile`` (no DDS): rosbag2's info text, QoS, metadata."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from ros2cli_lite import bagfile
from ros2cli_lite.errors import CliError

pytest.importorskip('rosbags')


def _qos(reliability='reliable', durability='volatile', depth=10, history='keep_last'):
    zero = {'sec': 0, 'nsec': 0}
    return {'history': history, 'depth': depth, 'reliability': reliability,
            'durability': durability, 'deadline': dict(zero), 'lifespan': dict(zero),
            'liveliness': 'automatic', 'liveliness_lease_duration': dict(zero),
            'avoid_ros_namespace_conventions': False}


def test_info_text_matches_rosbag2s_layout():
    info = bagfile.BagInfo(
        path=Path('b'), files=['b_0.mcap', 'b_1.mcap'], bag_size=3 * 1024 * 1024 // 2,
        storage_id='mcap', ros_distro='', duration_ns=2_500_000_000,
        start_ns=1_700_000_000_000_000_001, message_count=12,
        topics=[bagfile.TopicInfo('/a', 'std_msgs/msg/String', 'cdr', 5),
                bagfile.TopicInfo('/add/_service_event', 'ex/srv/Add_Event', 'cdr', 4),
                bagfile.TopicInfo('/b', 'std_msgs/msg/Int32', 'cdr', 3)])
    # worked out by hand from rosbag2 Jazzy's format_bag_metadata.cpp
    expected = '\n'.join([
        '',
        'Files:             b_0.mcap',
        '                   b_1.mcap',
        'Bag size:          1.5 MiB',
        'Storage id:        mcap',
        'ROS Distro:        unknown',
        'Duration:          2.500000000s',
        'Start:             Nov 14 2023 22:13:20.000000001 (1700000000.000000001)',
        'End:               Nov 14 2023 22:13:22.500000001 (1700000002.500000001)',
        'Messages:          8',
        'Topic information: Topic: /a | Type: std_msgs/msg/String | Count: 5 | '
        'Serialization Format: cdr',
        '                   Topic: /b | Type: std_msgs/msg/Int32 | Count: 3 | '
        'Serialization Format: cdr',
        'Service:           1',
        'Service information: Service: /add | Type: ex/srv/Add | Event Count: 4 | '
        'Serialization Format: cdr',
    ])
    assert bagfile.format_bag_info(info, utc=True) == expected


def test_info_text_of_an_empty_bag():
    info = bagfile.BagInfo(Path('e'), ['e_0.mcap'], 10, 'mcap', 'jazzy', 0, 0, 0, [])
    lines = bagfile.format_bag_info(info, utc=True).split('\n')
    assert lines[6] == 'Start:             Jan  1 1970 00:00:00.000000000 (0.000000000)'
    assert lines[9:] == ['Topic information: ', 'Service:           0', 'Service information: ']


@pytest.mark.parametrize('size, text', [(0, '0 B'), (1023, '1023 B'), (1024, '1.0 KiB'),
                                        (1536, '1.5 KiB'), (1024**2 * 3, '3.0 MiB')])
def test_file_size(size, text):
    assert bagfile.format_file_size(size) == text


def test_version_8_qos_numbers_become_names():
    text = yaml.safe_dump([{**_qos(), 'history': 1, 'reliability': 2, 'durability': 1,
                            'liveliness': 3}])
    parsed = bagfile.parse_offered_qos(text)[0]
    assert (parsed['history'], parsed['reliability'], parsed['durability'],
            parsed['liveliness']) == ('keep_last', 'best_effort', 'transient_local',
                                      'manual_by_topic')
    with pytest.raises(ValueError, match='not a list of QoS profiles'):
        bagfile.parse_offered_qos('{a: 1}')


def test_playback_profile_follows_the_recorded_offers():
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy
    profile, mixed = bagfile.profile_for_playback(
        [_qos('best_effort', 'transient_local', depth=0, history='unknown')] * 2)
    assert not mixed
    assert profile.reliability == ReliabilityPolicy.BEST_EFFORT
    assert profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert (profile.history, profile.depth) == (HistoryPolicy.KEEP_LAST, 10)
    profile, mixed = bagfile.profile_for_playback([_qos('reliable'), _qos('best_effort')])
    assert mixed and profile.reliability == ReliabilityPolicy.RELIABLE
    profile, mixed = bagfile.profile_for_playback([])
    assert not mixed and profile.durability == DurabilityPolicy.VOLATILE


def test_qos_overrides_file(tmp_path):
    from rclpy.qos import ReliabilityPolicy
    good = tmp_path / 'good.yaml'
    good.write_text('/chatter: {reliability: best_effort, depth: 3, '
                    'deadline: {sec: 1, nsec: 0}}\n')
    profile = bagfile.load_qos_overrides(str(good))['/chatter']
    assert profile.reliability == ReliabilityPolicy.BEST_EFFORT
    assert profile.depth == 3 and profile.deadline.nanoseconds == 10**9
    cases = {'/c: {colour: red}': 'Unexpected key `colour` for QoS profile.',
             '/c: {reliability: sometimes}': 'Unknown reliability policy `sometimes`',
             '/c: {deadline: {sec: 1}}': 'Time overrides must include both seconds',
             '/c: {depth: -1}': '`depth` may not be a negative value.',
             '[1, 2]': 'must map topic names to QoS profiles'}
    for text, message in cases.items():
        bad = tmp_path / 'bad.yaml'
        bad.write_text(text)
        with pytest.raises(CliError, match=message.replace('(', r'\(')):
            bagfile.load_qos_overrides(str(bad))


def test_read_bag_info_refuses_bad_bags(tmp_path):
    with pytest.raises(CliError, match='does not exist'):
        bagfile.read_bag_info(tmp_path / 'missing')
    with pytest.raises(CliError, match='Could not find metadata in bag directory'):
        bagfile.read_bag_info(tmp_path)
    (tmp_path / 'metadata.yaml').write_text('rosbag2_bagfile_information: [oops\n')
    with pytest.raises(CliError, match='Exception on parsing info file') as err:
        bagfile.read_bag_info(tmp_path)
    assert '\n' not in err.value.message


def test_writer_names_the_first_file_as_rosbag2(tmp_path):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_JAZZY)
    bag = tmp_path / 'mybag'
    writer = bagfile.make_writer(bag)
    writer.open()
    defs = bagfile.MessageDefinitions()
    msgdef, rihs01 = defs.definition('geometry_msgs/msg/PoseStamped')
    assert 'MSG: std_msgs/Header' in msgdef and rihs01.startswith('RIHS01_')
    assert rihs01 == store.hash_rihs01('geometry_msgs/msg/PoseStamped')
    conn = writer.add_connection(
        '/p', 'geometry_msgs/msg/PoseStamped', msgdef=msgdef, rihs01=rihs01,
        offered_qos_profiles=[bagfile.dict_to_rosbags_qos(_qos('best_effort'))])
    from geometry_msgs.msg import PoseStamped
    from rclpy.serialization import serialize_message
    msg = PoseStamped()
    msg.header.frame_id = 'map'
    msg.pose.position.y = 2.5
    writer.write(conn, 42, serialize_message(msg))
    writer.close()
    assert sorted(p.name for p in bag.iterdir()) == ['metadata.yaml', 'mybag_0.mcap']
    with Reader(bag) as reader:
        got = [(c.topic, t, store.deserialize_cdr(d, c.msgtype))
               for c, t, d in reader.messages()]
        assert [(topic, t) for topic, t, _ in got] == [('/p', 42)]
        assert (got[0][2].header.frame_id, got[0][2].pose.position.y) == ('map', 2.5)
        assert reader.connections[0].ext.offered_qos_profiles[0].reliability.name == \
            'BEST_EFFORT'
    # without a type store of its own, the reader decodes with the definition we stored
    from rosbags.highlevel import AnyReader
    with AnyReader([bag]) as reader:
        (conn, _, raw), = reader.messages()
        assert reader.deserialize(raw, conn.msgtype).header.frame_id == 'map'
