"""rosbag2 bag directories: the writer's QoS and metadata, reading bags (and older single
MCAP files) back for the report and the repeat, refusals of bad bags, and TINMAN repeating a
follow that the recorder node recorded into a bag.

Bags are checked against rosbags' AnyReader (an independent reader of rosbag2 bags) and
against values worked by hand.
"""
from __future__ import annotations

from pathlib import Path
import types

from apprentice_msgs.msg import ArmCommand, TinmanState
from apprentice_msgs.srv import SetBehaviour
import numpy as np
import pytest
from rclpy.duration import Duration
from rclpy.qos import (
    DurabilityPolicy,
    LivelinessPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosDurability, QosLiveliness, QosReliability
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState
import yaml

from eye_arm_nodes.recording.bag import (
    BagWriter,
    qos_profile_dict,
    read_offered_qos,
    recording_files,
)
from eye_arm_nodes.recording.mcap_io import McapRecorderWriter, read_messages, read_summary
from eye_arm_nodes.recording.replay import repeat_buffer_from_recording
from eye_arm_nodes.report.run_report import Segment, joint_tracks, replay_shift
from rtx_sim import commands

NS = 1_000_000_000


def _any_reader(bag: Path) -> AnyReader:
    return AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY))


# ------------------------------------------------------------------------ QoS in rosbag2 9
def test_a_qos_profile_in_rosbag2_9_layout_worked_by_hand():
    qos = QoSProfile(depth=7, reliability=ReliabilityPolicy.BEST_EFFORT,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL,
                     deadline=Duration(seconds=1, nanoseconds=500_000_000),
                     liveliness=LivelinessPolicy.MANUAL_BY_TOPIC,
                     liveliness_lease_duration=Duration(nanoseconds=2_000_000_003))
    assert qos_profile_dict(qos) == {
        'history': 'keep_last', 'depth': 7, 'reliability': 'best_effort',
        'durability': 'transient_local', 'deadline': {'sec': 1, 'nsec': 500_000_000},
        'lifespan': {'sec': 0, 'nsec': 0}, 'liveliness': 'manual_by_topic',
        'liveliness_lease_duration': {'sec': 2, 'nsec': 3},
        'avoid_ros_namespace_conventions': False}


def test_a_qos_profile_that_rosbag2_cannot_hold_is_refused():
    good = qos_profile_dict(QoSProfile(depth=1))
    bad = types.SimpleNamespace(**{**{k: getattr(QoSProfile(depth=1), k) for k in good},
                                   'history': 'sometimes'})
    with pytest.raises(ValueError, match=r"history policy must be one of .*'keep_last'"):
        qos_profile_dict(bad)
    bad.history, bad.depth = QoSProfile(depth=1).history, -1
    with pytest.raises(ValueError, match='depth must be an int >= 0'):
        qos_profile_dict(bad)


# ----------------------------------------------------------------------- writing, reading
def _command(shoulder: float, elbow: float, t: float) -> ArmCommand:
    msg = ArmCommand(shoulder=shoulder, elbow=elbow)
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), round((t % 1) * NS)
    return msg


def _state(behaviour: str, t: float) -> TinmanState:
    msg = TinmanState(behaviour=behaviour, scenario='2d')
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), round((t % 1) * NS)
    return msg


def _joints(arm: str, q, t: float) -> JointState:
    # velocities and efforts given: rclpy's serialize_message pads an empty float64 sequence
    # (8 bytes more at the end), which rosbags' strict size check refuses; messages taken
    # from DDS, as the recorder takes them, have no such padding
    msg = JointState(name=[f'{arm}_shoulder', f'{arm}_elbow'], position=[float(v) for v in q],
                     velocity=[0.0, 0.0], effort=[0.0, 0.0])
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), round((t % 1) * NS)
    return msg


#: A follow from 10 s to 13 s: TINMAN follows, gives three commands, then idles and gives
#: one more (not of the follow); each arm's joint state at two times.
FOLLOW = [('/tinman/state', _state('follow', 10.0)),
          ('/apprentice/command', _command(0.3, 0.6, 10.5)),
          ('/apprentice/command', _command(0.35, 0.55, 11.0)),
          ('/apprentice/command', _command(0.4, 0.5, 11.5)),
          ('/tinman/state', _state('idle', 13.0)),
          ('/apprentice/command', _command(0.9, 0.9, 14.0)),
          ('/master/joint_states', _joints('human', commands.to_joint('human', [0.3, 0.6]),
                                           10.5)),
          ('/master/joint_states', _joints('human', commands.to_joint('human', [0.4, 0.5]),
                                           11.5)),
          ('/apprentice/joint_states', _joints('apprentice', commands.to_joint(
              'rtx', [0.25, 0.65]), 10.6)),
          ('/apprentice/joint_states', _joints('apprentice', commands.to_joint(
              'rtx', [0.35, 0.55]), 11.6))]
TYPES = {'/tinman/state': 'apprentice_msgs/msg/TinmanState',
         '/apprentice/command': 'apprentice_msgs/msg/ArmCommand',
         '/master/joint_states': 'sensor_msgs/msg/JointState',
         '/apprentice/joint_states': 'sensor_msgs/msg/JointState'}


def _stamp_ns(msg) -> int:
    return msg.header.stamp.sec * NS + msg.header.stamp.nanosec


def _write_follow_bag(path: Path) -> Path:
    bag = BagWriter()
    bag.open(path)
    for topic, type_name in TYPES.items():
        qos = [qos_profile_sensor_data] if 'joint' in topic else [QoSProfile(depth=10)]
        bag.add_topic(topic, type_name, qos)
    for topic, msg in FOLLOW:
        bag.write(topic, serialize_message(msg), _stamp_ns(msg))
    return bag.close()


def _write_follow_file(path: Path) -> Path:
    writer = McapRecorderWriter()
    writer.open(path)
    for topic, type_name in TYPES.items():
        writer.add_topic(topic, type_name)
    for topic, msg in FOLLOW:
        writer.write(topic, serialize_message(msg), _stamp_ns(msg))
    return writer.close()


def test_a_bag_holds_what_was_written_as_rosbags_reads_it(tmp_path):
    bag = _write_follow_bag(tmp_path / 'follow')
    assert sorted(p.name for p in bag.iterdir()) == ['follow_0.mcap', 'metadata.yaml']
    expected_counts = {'/tinman/state': 2, '/apprentice/command': 4,
                       '/master/joint_states': 2, '/apprentice/joint_states': 2}
    with _any_reader(bag) as reader:
        assert {c.topic: (c.msgtype, c.msgcount) for c in reader.connections} == {
            t: (TYPES[t], n) for t, n in expected_counts.items()}
        qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
        assert [(q.reliability, q.durability, q.depth) for q in qos['/master/joint_states']] \
            == [(QosReliability.BEST_EFFORT, QosDurability.VOLATILE, 5)]
        assert [(q.reliability, q.liveliness) for q in qos['/tinman/state']] == [
            (QosReliability.RELIABLE, QosLiveliness.SYSTEM_DEFAULT)]
        assert reader.start_time == 10 * NS and reader.end_time == 14 * NS + 1
        got = [(c.topic, t, reader.deserialize(raw, c.msgtype))
               for c, t, raw in reader.messages()]
    commands_read = [(m.shoulder, m.elbow) for topic, _, m in got
                     if topic == '/apprentice/command']
    assert commands_read == [(0.3, 0.6), (0.35, 0.55), (0.4, 0.5), (0.9, 0.9)]
    assert [m.behaviour for topic, _, m in got if topic == '/tinman/state'] == [
        'follow', 'idle']
    assert [t for _, t, _ in got] == sorted(_stamp_ns(m) for _, m in FOLLOW)
    # the package's reader gives the same, as the real message classes
    assert read_summary(bag) == {t: (TYPES[t], n) for t, n in expected_counts.items()}
    assert [r.msg for r in read_messages(bag)] == [
        m for _, m in sorted(FOLLOW, key=lambda item: _stamp_ns(item[1]))]
    assert read_offered_qos(bag)['/apprentice/command'] == [
        qos_profile_dict(QoSProfile(depth=10))]
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['message_count'] == 10
    assert info['duration'] == {'nanoseconds': 4 * NS}
    assert info['files'] == [{'path': 'follow_0.mcap',
                              'starting_time': {'nanoseconds_since_epoch': 10 * NS},
                              'duration': {'nanoseconds': 4 * NS}, 'message_count': 10}]


@pytest.mark.parametrize('kind', ['bag', 'single MCAP file'])
def test_the_repeat_and_the_report_read_a_bag_and_an_older_single_file(tmp_path, kind):
    path = (_write_follow_bag(tmp_path / 'follow') if kind == 'bag'
            else _write_follow_file(tmp_path / 'follow.mcap'))
    buffer = repeat_buffer_from_recording(path, 2)
    # the three commands given while following (stamps 10.5, 11, 11.5), not the one after
    np.testing.assert_allclose(buffer.times, [10.5, 11.0, 11.5])
    np.testing.assert_allclose(buffer.commands, [[0.3, 0.6], [0.35, 0.55], [0.4, 0.5]])
    tracks = joint_tracks(path, '2d')
    np.testing.assert_allclose(tracks['master'].t, [10.5, 11.5])
    np.testing.assert_allclose(tracks['master'].cmd, [[0.3, 0.6], [0.4, 0.5]], atol=1e-12)
    np.testing.assert_allclose(tracks['apprentice'].t, [10.6, 11.6])
    np.testing.assert_allclose(tracks['apprentice'].cmd, [[0.25, 0.65], [0.35, 0.55]],
                               atol=1e-12)
    # a repeat that began at 30 s replays the follow's first command (10.5 s) 19.5 s later
    assert replay_shift(path, 2, Segment('follow', 10.0, 13.0),
                        Segment('repeat', 30.0, 40.0)) == pytest.approx(19.5)


# ----------------------------------------------------------------------------- refusals
def test_missing_unfinished_and_corrupt_bags_are_refused_saying_why(tmp_path):
    with pytest.raises(ValueError, match='it does not exist.*bag directory'):
        repeat_buffer_from_recording(tmp_path / 'nowhere', 2)
    with pytest.raises(ValueError, match=r'does not exist \(a rosbag2 bag directory'):
        recording_files(tmp_path / 'nowhere')
    # killed while recording: the .part directory, no metadata.yaml
    unfinished = BagWriter()
    unfinished.open(tmp_path / 'killed')
    unfinished.add_topic('/apprentice/command', TYPES['/apprentice/command'])
    unfinished.write('/apprentice/command', serialize_message(_command(0.3, 0.6, 1.0)), NS)
    unfinished.abort()
    assert not (tmp_path / 'killed').exists()
    with pytest.raises(ValueError, match='not a finished rosbag2 bag: it has no metadata.yaml'
                       ' .the recorder was killed'):
        repeat_buffer_from_recording(tmp_path / 'killed.part', 2)

    bag = _write_follow_bag(tmp_path / 'good')
    storage = bag / 'good_0.mcap'
    data = storage.read_bytes()
    storage.write_bytes(data[:len(data) // 2])      # truncated storage file
    with pytest.raises(ValueError, match='not a readable MCAP file .truncated or corrupt'):
        repeat_buffer_from_recording(bag, 2)
    storage.unlink()
    with pytest.raises(ValueError, match='is incomplete: storage files .* are missing'):
        read_summary(bag)
    (bag / 'metadata.yaml').write_text('rosbag2_bagfile_information: [\n')
    with pytest.raises(ValueError, match='cannot be read as YAML'):
        read_messages(bag)
    (bag / 'metadata.yaml').write_text('just: text\n')
    with pytest.raises(ValueError, match='is not rosbag2 metadata'):
        read_messages(bag)
    (bag / 'metadata.yaml').write_text(yaml.safe_dump({'rosbag2_bagfile_information': {
        'version': 9, 'storage_identifier': 'sqlite3', 'relative_file_paths': ['x.db3']}}))
    with pytest.raises(ValueError, match="uses storage 'sqlite3'; only mcap bags"):
        read_messages(bag)
    # a bag without a follow (no state said follow) has nothing to repeat
    empty = BagWriter()
    empty.open(tmp_path / 'no_follow')
    empty.add_topic('/tinman/state', TYPES['/tinman/state'])
    empty.write('/tinman/state', serialize_message(_state('watch', 1.0)), NS)
    empty.close()
    with pytest.raises(ValueError, match='holds no /apprentice/command commands given '
                       'during follow'):
        repeat_buffer_from_recording(tmp_path / 'no_follow', 2)


def test_a_writer_refuses_to_write_over_a_bag_or_an_unfinished_one(tmp_path):
    _write_follow_bag(tmp_path / 'follow')
    with pytest.raises(ValueError, match='follow already exists'):
        BagWriter().open(tmp_path / 'follow')
    (tmp_path / 'other.part').mkdir()
    with pytest.raises(ValueError, match='other.part exists .an unfinished bag'):
        BagWriter().open(tmp_path / 'other')
    (tmp_path / 'file').write_text('x')
    with pytest.raises(ValueError, match='is a file, not a bag directory'):
        BagWriter().open(tmp_path / 'file', overwrite=True)
    # overwrite replaces the old bag, once the new one is done
    writer = BagWriter()
    writer.open(tmp_path / 'follow', overwrite=True)
    assert (tmp_path / 'follow' / 'follow_0.mcap').is_file()
    writer.close()
    assert read_summary(tmp_path / 'follow') == {}


# ------------------------------------------------------------------- the main job's option
def test_the_main_job_refuses_a_repeat_bag_before_starting(tmp_path, capsys):
    from eye_arm_nodes.job.apprentice_scenario import parse_args
    with pytest.raises(SystemExit) as exit_info:
        parse_args(['--repeat-from', str(tmp_path / 'nowhere')])
    assert exit_info.value.code == 2
    assert '--repeat-from:' in capsys.readouterr().err
    bag = _write_follow_bag(tmp_path / 'follow')
    assert parse_args(['--repeat-from', str(bag)]).repeat_from == str(bag.absolute())
    # a follow TINMAN recorded in 2D is no follow of the 3D scenario
    with pytest.raises(SystemExit):
        parse_args(['--scenario', '3d', '--repeat-from', str(bag)])
    assert 'was recorded in the 2d scenario; this run is 3d' in capsys.readouterr().err


# ----------------------------------------------------------- TINMAN repeats a recorded bag
def test_tinman_repeats_a_follow_the_recorder_recorded_into_a_bag(graph, tmp_path):
    from rclpy.parameter import Parameter

    from eye_arm_nodes.nodes.recorder import Recorder
    from eye_arm_nodes.nodes.tinman import Tinman

    output = tmp_path / 'follow'
    recorder = graph.add(Recorder, parameter_overrides=[
        Parameter('output', value=str(output)),
        Parameter('topics', value=['/apprentice/command', '/tinman/state']),
        Parameter('discovery_period', value=0.05)])
    probe = graph.probe
    state_pub = probe.create_publisher(TinmanState, '/tinman/state', 10)
    command_pub = probe.create_publisher(ArmCommand, '/apprentice/command', 10)
    assert graph.spin_until(lambda: set(recorder.counts) == {'/apprentice/command',
                                                             '/tinman/state'}
                            and state_pub.get_subscription_count() == 1
                            and command_pub.get_subscription_count() == 1, 30.0)
    follow = [m for t, m in FOLLOW if t in ('/tinman/state', '/apprentice/command')]
    for msg in follow:
        (state_pub if isinstance(msg, TinmanState) else command_pub).publish(msg)
    assert graph.spin_until(lambda: recorder.counts == {'/apprentice/command': 4,
                                                        '/tinman/state': 2}, 30.0)
    assert recorder.stop() == output.absolute()
    with _any_reader(output) as reader:
        assert {c.topic: c.msgcount for c in reader.connections} == {
            '/apprentice/command': 4, '/tinman/state': 2}

    tinman = graph.add(Tinman, '/tinman')
    sent = []
    probe.create_subscription(ArmCommand, '/apprentice/command', sent.append, 10)
    unfinished = BagWriter()
    unfinished.open(tmp_path / 'killed')
    unfinished.abort()
    for bad, why in ((tmp_path / 'nowhere', 'does not exist'),
                     (tmp_path / 'killed.part', 'not a finished rosbag2 bag')):
        response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                              SetBehaviour.Request(behaviour='repeat', mode=str(bad)))
        assert not response.success and why in response.message, response.message
        assert tinman.machine.behaviour == 'idle'
    response = graph.call(SetBehaviour, '/tinman/set_behaviour',
                          SetBehaviour.Request(behaviour='repeat', mode=str(output)))
    assert response.success, response.message
    assert response.message == 'repeating 3 commands'   # the follow's, not the one after
    assert len(tinman.machine.repeat) == 3 and tinman.machine.behaviour == 'repeat'
    assert graph.spin_until(lambda: bool(sent))
    assert (sent[0].shoulder, sent[0].elbow) == pytest.approx((0.3, 0.6))
