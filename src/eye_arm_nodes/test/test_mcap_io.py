"""Tests of eye_arm_nodes.recording.mcap_io: schema text, writer, reader, generic MCAP decoding."""
from __future__ import annotations

import os
from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from apprentice_msgs.msg import ArmCommand, EyeImage, TrainingExample
from mcap.reader import NonSeekingReader, make_reader
from mcap_ros2.decoder import DecoderFactory
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from eye_arm_nodes.recording.mcap_io import (
    McapRecorderWriter,
    full_type_name,
    message_class,
    message_definition,
    read_messages,
    read_summary,
)

SEP = '=' * 80


def _msg_text(package: str, name: str) -> str:
    return (Path(get_package_share_directory(package)) / 'msg' / f'{name}.msg').read_text()


def _joint_state(i: int) -> JointState:
    msg = JointState()
    msg.header.stamp.sec = i
    msg.header.stamp.nanosec = 1000 * i
    msg.header.frame_id = f'frame{i}'
    msg.name = ['shoulder', 'elbow']
    msg.position = [0.1 * i, -0.25 * i]
    msg.velocity = [float(i), 2.0]
    return msg


def _command(i: int) -> ArmCommand:
    return ArmCommand(shoulder=i / 10.0, elbow=1.0 - i / 10.0, z=0.5, use_z=bool(i % 2))


# ---------------------------------------------------------------- message_definition
def test_joint_state_definition_is_the_rosbag2_layout():
    # JointState -> std_msgs/Header -> builtin_interfaces/Time, each section once.
    expected = (_msg_text('sensor_msgs', 'JointState')
                + '\n' + SEP + '\nMSG: std_msgs/Header\n' + _msg_text('std_msgs', 'Header')
                + '\n' + SEP + '\nMSG: builtin_interfaces/Time\n'
                + _msg_text('builtin_interfaces', 'Time'))
    assert message_definition('sensor_msgs/msg/JointState') == expected
    assert message_definition('sensor_msgs/JointState') == expected


def test_nested_project_message_lists_each_dependency_once():
    text = message_definition('apprentice_msgs/msg/TrainingExample')
    headers = [line for line in text.splitlines() if line.startswith('MSG: ')]
    # Sorted dependencies, depth first: ArmCommand pulls Header and Time in first.
    assert headers == ['MSG: apprentice_msgs/ArmCommand', 'MSG: std_msgs/Header',
                       'MSG: builtin_interfaces/Time', 'MSG: apprentice_msgs/EyeImage']
    assert text.startswith(_msg_text('apprentice_msgs', 'TrainingExample'))


@pytest.fixture
def fake_prefix(tmp_path, monkeypatch):
    """An ament prefix with a fake_msgs package whose .msg files use every field form."""
    share = tmp_path / 'share'
    (share / 'ament_index' / 'resource_index' / 'packages').mkdir(parents=True)
    (share / 'ament_index' / 'resource_index' / 'packages' / 'fake_msgs').write_text('')
    msg = share / 'fake_msgs' / 'msg'
    msg.mkdir(parents=True)
    (msg / 'Outer.msg').write_text(
        '# Outer uses Fake words in comments: Leaf leaf\n'
        'Header header\n'
        'Inner[] inners\n'
        'Inner[<=3] bounded  # trailing comment Leaf x\n'
        'fake_msgs/Leaf leaf\n'
        'string<=10 label\n'
        'wstring wide\n'
        'uint8 MODE_A=1\n'
        'string GREETING="hi # there"\n'
        'builtin_interfaces/Duration[4] durations\n')
    (msg / 'Inner.msg').write_text('Leaf leaf\nfloat64 x\n')
    (msg / 'Leaf.msg').write_text('int32 v\n')
    monkeypatch.setenv('AMENT_PREFIX_PATH',
                       f"{tmp_path}{os.pathsep}{os.environ['AMENT_PREFIX_PATH']}")
    return msg


def test_dependencies_resolved_for_every_field_form(fake_prefix):
    outer = (fake_prefix / 'Outer.msg').read_text()
    expected = (outer
                + '\n' + SEP + '\nMSG: builtin_interfaces/Duration\n'
                + _msg_text('builtin_interfaces', 'Duration')
                + '\n' + SEP + '\nMSG: fake_msgs/Inner\nLeaf leaf\nfloat64 x\n'
                + '\n' + SEP + '\nMSG: fake_msgs/Leaf\nint32 v\n'
                + '\n' + SEP + '\nMSG: std_msgs/Header\n' + _msg_text('std_msgs', 'Header')
                + '\n' + SEP + '\nMSG: builtin_interfaces/Time\n'
                + _msg_text('builtin_interfaces', 'Time'))
    assert message_definition('fake_msgs/msg/Outer') == expected


def test_generic_parser_accepts_the_fake_schema(fake_prefix):
    from mcap_ros2._dynamic import generate_dynamic

    decoders = generate_dynamic('fake_msgs/msg/Outer', message_definition('fake_msgs/Outer'))
    assert 'fake_msgs/msg/Outer' in decoders


@pytest.mark.parametrize('name, text', [
    ('JointState', "must look like 'pkg/msg/Name'"),
    ('sensor_msgs/srv/JointState', "must look like 'pkg/msg/Name'"),
    ('no_such_pkg_xyz/msg/Thing', "package 'no_such_pkg_xyz' is not in the ament index"),
    ('std_msgs/msg/NoSuchMessage', 'no message definition std_msgs/msg/NoSuchMessage'),
])
def test_definition_errors(name, text):
    with pytest.raises(ValueError, match=text.replace('(', r'\(').replace(')', r'\)')):
        message_definition(name)


def test_definition_rejects_non_str():
    with pytest.raises(TypeError, match='type_name must be a str, got int'):
        message_definition(3)


def test_message_class_and_full_name():
    assert message_class('sensor_msgs/JointState') is JointState
    assert full_type_name('apprentice_msgs/ArmCommand') == 'apprentice_msgs/msg/ArmCommand'
    with pytest.raises(ValueError, match='cannot import the Python messages of no_pkg_q'):
        message_class('no_pkg_q/msg/X')
    with pytest.raises(ValueError, match='std_msgs.msg has no message class Nope'):
        message_class('std_msgs/msg/Nope')


# ---------------------------------------------------------------- writer and reader
def _record(path: Path) -> tuple[list[JointState], list[JointState], list[ArmCommand]]:
    apprentice = [_joint_state(i) for i in range(5)]
    master = [_joint_state(10 + i) for i in range(3)]
    commands = [_command(i) for i in range(4)]
    writer = McapRecorderWriter()
    writer.open(path)
    writer.add_topic('/apprentice/joint_states', 'sensor_msgs/msg/JointState')
    writer.add_topic('/master/joint_states', 'sensor_msgs/JointState')
    writer.add_topic('/apprentice/command', 'apprentice_msgs/msg/ArmCommand',
                     metadata={'note': 'x'})
    # Interleaved log times: 100 + 10 i for apprentice, 105 + 10 i for the others.
    for i, msg in enumerate(apprentice):
        writer.write('/apprentice/joint_states', serialize_message(msg), 100 + 10 * i, 50 + i)
    for i, msg in enumerate(master):
        writer.write('/master/joint_states', serialize_message(msg), 105 + 10 * i)
    for i, msg in enumerate(commands):
        writer.write('/apprentice/command', serialize_message(msg), 105 + 10 * i)
    assert writer.counts == {'/apprentice/joint_states': 5, '/master/joint_states': 3,
                             '/apprentice/command': 4}
    assert writer.close() == path.absolute()
    return apprentice, master, commands


def test_round_trip_gives_equal_ros_messages(tmp_path):
    path = tmp_path / 'run.mcap'
    apprentice, master, commands = _record(path)
    assert path.is_file()
    assert not (tmp_path / 'run.mcap.part').exists()
    records = list(read_messages(path))
    assert len(records) == 12
    times = [r.log_time_ns for r in records]
    assert times == sorted(times)
    by_topic: dict[str, list] = {}
    for topic, type_name, _, msg in records:
        by_topic.setdefault(topic, []).append((type_name, msg))
    assert [m for _, m in by_topic['/apprentice/joint_states']] == apprentice
    assert [m for _, m in by_topic['/master/joint_states']] == master
    assert [m for _, m in by_topic['/apprentice/command']] == commands
    assert {t for t, _ in by_topic['/apprentice/command']} == {'apprentice_msgs/msg/ArmCommand'}
    assert isinstance(by_topic['/apprentice/command'][0][1], ArmCommand)


def test_topic_filter_and_summary(tmp_path):
    path = tmp_path / 'run.mcap'
    _, master, _ = _record(path)
    records = list(read_messages(path, topics=['/master/joint_states']))
    assert [r.msg for r in records] == master
    assert [r.log_time_ns for r in records] == [105, 115, 125]
    assert read_summary(path) == {
        '/apprentice/joint_states': ('sensor_msgs/msg/JointState', 5),
        '/master/joint_states': ('sensor_msgs/msg/JointState', 3),
        '/apprentice/command': ('apprentice_msgs/msg/ArmCommand', 4),
    }
    with pytest.raises(TypeError, match='not a single str'):
        read_messages(path, topics='/master/joint_states')


def test_file_layout_for_generic_readers(tmp_path):
    path = tmp_path / 'run.mcap'
    _record(path)
    with open(path, 'rb') as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}
        # Two JointState topics share one schema.
        assert sorted(s.name for s in summary.schemas.values()) == [
            'apprentice_msgs/msg/ArmCommand', 'sensor_msgs/msg/JointState']
        assert {c.message_encoding for c in summary.channels.values()} == {'cdr'}
        assert all(c.metadata['offered_qos_profiles'] == ''
                   for c in summary.channels.values())
    # A linear read that checks every CRC (chunks and summary) sees all 12 messages.
    with open(path, 'rb') as stream:
        linear = NonSeekingReader(stream, validate_crcs=True)
        assert sum(1 for _ in linear.iter_messages()) == 12


def test_mcap_ros2_decoder_reads_the_messages(tmp_path):
    path = tmp_path / 'run.mcap'
    apprentice, master, commands = _record(path)
    decoded: dict[str, list] = {}
    with open(path, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages(log_time_order=False):
            decoded.setdefault(channel.topic, []).append(msg)
    got = decoded['/apprentice/joint_states']
    assert [list(m.position) for m in got] == [list(m.position) for m in apprentice]
    assert [m.header.frame_id for m in got] == [m.header.frame_id for m in apprentice]
    assert [m.header.stamp.nanosec for m in got] == [m.header.stamp.nanosec for m in apprentice]
    assert [list(m.name) for m in decoded['/master/joint_states']] == [
        list(m.name) for m in master]
    assert [(c.shoulder, c.elbow, c.z, c.use_z) for c in decoded['/apprentice/command']] == [
        (c.shoulder, c.elbow, c.z, c.use_z) for c in commands]


def test_mcap_ros2_decodes_deeply_nested_project_message(tmp_path):
    example = TrainingExample(arm='human', camera='human_overhead')
    example.eye = EyeImage(camera='human_overhead', rows=2, cols=2, data=[0.0, 0.25, 0.5, 1.0])
    example.command = _command(3)
    example.command.header.frame_id = 'cmd'
    path = tmp_path / 'ex.mcap'
    with McapRecorderWriter(compression='lz4') as writer:
        writer.open(path)
        writer.add_topic('/examples', 'apprentice_msgs/msg/TrainingExample')
        writer.write('/examples', serialize_message(example), 7)
    assert [r.msg for r in read_messages(path)] == [example]
    with open(path, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        (_, _, _, msg), = list(reader.iter_decoded_messages())
    assert list(msg.eye.data) == [0.0, 0.25, 0.5, 1.0]
    assert msg.command.header.frame_id == 'cmd'
    assert msg.command.shoulder == pytest.approx(0.3)
    assert msg.arm == 'human'


# ---------------------------------------------------------------- atomicity and errors
def test_unclosed_recording_is_only_a_part_file(tmp_path):
    path = tmp_path / 'run.mcap'
    writer = McapRecorderWriter(chunk_size=64)
    writer.open(path)
    writer.add_topic('/js', 'sensor_msgs/msg/JointState')
    for i in range(20):
        writer.write('/js', serialize_message(_joint_state(i)), i)
    part = tmp_path / 'run.mcap.part'
    assert part.is_file() and part.stat().st_size > 0
    assert not path.exists()
    writer.abort()
    assert not path.exists()
    with pytest.raises(ValueError, match='not closed properly|truncated or corrupt'):
        list(read_messages(part))
    with pytest.raises(ValueError, match='does not exist'):
        read_messages(path)


def test_corrupt_and_truncated_files(tmp_path):
    garbage = tmp_path / 'garbage.mcap'
    garbage.write_bytes(b'this is not an mcap file at all' * 10)
    with pytest.raises(ValueError, match='garbage.mcap is not a readable MCAP file'):
        read_messages(garbage)
    empty = tmp_path / 'empty.mcap'
    empty.write_bytes(b'')
    with pytest.raises(ValueError, match='empty.mcap is not a readable MCAP file'):
        read_messages(empty)
    good = tmp_path / 'good.mcap'
    _record(good)
    data = good.read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:len(data) // 2])
    with pytest.raises(ValueError, match='cut.mcap'):
        list(read_messages(cut))
    # a directory is read as a rosbag2 bag: this one has no metadata.yaml
    with pytest.raises(ValueError, match=r'is not a finished rosbag2 bag: it has no '
                       r'metadata.yaml$'):
        read_messages(tmp_path)
    with pytest.raises(ValueError, match=r'missing.mcap does not exist \(a rosbag2 bag'):
        read_messages(tmp_path / 'missing.mcap')


def test_writer_errors(tmp_path):
    writer = McapRecorderWriter()
    with pytest.raises(ValueError, match=r'no recording is open; call open\(path\) first'):
        writer.add_topic('/js', 'sensor_msgs/msg/JointState')
    with pytest.raises(ValueError, match='the folder of .* does not exist'):
        writer.open(tmp_path / 'missing' / 'x.mcap')
    existing = tmp_path / 'exists.mcap'
    existing.write_bytes(b'old')
    with pytest.raises(ValueError, match='already exists'):
        writer.open(existing)
    writer.open(existing, overwrite=True)
    with pytest.raises(ValueError, match='a recording is already open'):
        writer.open(tmp_path / 'other.mcap')
    with pytest.raises(ValueError, match="topic must be a str starting with '/', got 'js'"):
        writer.add_topic('js', 'sensor_msgs/msg/JointState')
    writer.add_topic('/js', 'sensor_msgs/msg/JointState')
    writer.add_topic('/js', 'sensor_msgs/JointState')  # same type again is accepted
    with pytest.raises(ValueError, match='already registered with type sensor_msgs/msg/Joint'):
        writer.add_topic('/js', 'apprentice_msgs/msg/ArmCommand')
    with pytest.raises(ValueError, match=r"topic '/other' is not registered; .*\['/js'\]"):
        writer.write('/other', b'', 0)
    with pytest.raises(ValueError, match='log_time_ns must be an int >= 0, got -1'):
        writer.write('/js', serialize_message(_joint_state(0)), -1)
    with pytest.raises(ValueError, match='publish_time_ns must be an int >= 0, got 1.5'):
        writer.write('/js', serialize_message(_joint_state(0)), 1, 1.5)
    with pytest.raises(TypeError, match='serialized must be bytes, got JointState'):
        writer.write('/js', _joint_state(0), 1)
    writer.close()
    assert existing.read_bytes() != b'old'
    assert list(read_messages(existing)) == []
    with pytest.raises(ValueError, match='compression must be one of'):
        McapRecorderWriter(compression='gzip')
    with pytest.raises(ValueError, match='chunk_size must be an int > 0, got 0'):
        McapRecorderWriter(chunk_size=0)
