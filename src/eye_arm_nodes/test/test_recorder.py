"""Tests of the recorder node: in-process recording into a rosbag2 bag directory, the ~/stop
service, kill, SIGINT and SIGTERM; each bag is checked with rosbags' AnyReader (an independent
reader of rosbag2 bags) besides the package's own reader."""
from __future__ import annotations

import os
from pathlib import Path
import queue
import signal
import subprocess
import sys
import threading
import time

from apprentice_msgs.msg import ArmCommand
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import (
    DurabilityPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_sensor_data,
)
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
import yaml

from eye_arm_nodes.nodes.recorder import DEFAULT_TOPICS, Recorder, subscription_qos
from eye_arm_nodes.recording.mcap_io import read_messages, read_summary

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
_DOMAIN_BASE = os.getpid() % 100 + 100   # 100..199, distinct from tests/conftest.py (1..100)
_domains = iter(range(_DOMAIN_BASE, _DOMAIN_BASE + 30))
# A domain given in the environment is kept for every test (they run one after the other and
# each uses topics of its own), so that a run of this file stays on the caller's domain.
_GIVEN_DOMAIN = os.environ.get('ROS_DOMAIN_ID', '')


def _domain() -> int:
    if _GIVEN_DOMAIN.isdigit():
        return int(_GIVEN_DOMAIN)
    return min(next(_domains), 232)


def _any_reader(bag: Path) -> AnyReader:
    """rosbags' reader of a bag (ROS 2 Jazzy's types for the standard messages)."""
    return AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY))


def _metadata(bag: Path) -> dict:
    return yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']


@pytest.fixture
def ros(monkeypatch):
    """An rclpy context on a fresh domain with localhost discovery."""
    domain = _domain()
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    executor = SingleThreadedExecutor(context=context)
    try:
        yield context, executor, domain
    finally:
        executor.shutdown()
        rclpy.try_shutdown(context=context)


def _spin_until(executor, predicate, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        executor.spin_once(timeout_sec=0.05)
    return predicate()


def _joint_state(i: int) -> JointState:
    msg = JointState(name=['shoulder', 'elbow'], position=[0.01 * i, -0.02 * i],
                     velocity=[float(i), 0.5])
    msg.header.frame_id = f'js{i}'
    msg.header.stamp.sec = i
    return msg


def _command(i: int) -> ArmCommand:
    return ArmCommand(shoulder=i / 100.0, elbow=1.0 - i / 100.0, z=0.25, use_z=i % 2 == 0)


# ---------------------------------------------------------------- QoS rule
def test_subscription_qos_takes_the_weakest_offer():
    reliable = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    best = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)
    qos = subscription_qos('sensor_msgs/msg/JointState', [reliable])
    assert (qos.reliability, qos.durability) == (ReliabilityPolicy.RELIABLE,
                                                 DurabilityPolicy.VOLATILE)
    qos = subscription_qos('std_msgs/msg/String', [latched])
    assert qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
    qos = subscription_qos('std_msgs/msg/String', [latched, reliable])
    assert qos.durability == DurabilityPolicy.VOLATILE
    qos = subscription_qos('sensor_msgs/msg/JointState', [reliable, best])
    assert qos.reliability == ReliabilityPolicy.BEST_EFFORT
    qos = subscription_qos('sensor_msgs/Image', [reliable])
    assert qos.reliability == qos_profile_sensor_data.reliability
    assert qos.depth == qos_profile_sensor_data.depth
    with pytest.raises(ValueError, match='at least one QoS profile'):
        subscription_qos('sensor_msgs/msg/JointState', [])


# ---------------------------------------------------------------- in process
def _recorder(context, output, topics, **extra) -> Recorder:
    overrides = [Parameter('output', value=str(output)), Parameter('topics', value=topics),
                 Parameter('discovery_period', value=0.05)]
    overrides += [Parameter(k, value=v) for k, v in extra.items()]
    return Recorder(context=context, parameter_overrides=overrides)


def test_records_joint_states_and_commands_and_stops_by_service(ros, tmp_path):
    context, executor, _ = ros
    output = tmp_path / 'run'
    part = tmp_path / 'run.part'
    js_topic, cmd_topic, latched_topic = '/t/joint_states', '/t/command', '/t/latched'
    recorder = _recorder(context, output, [js_topic, cmd_topic, latched_topic, '/t/never'])
    talker = rclpy.create_node('talker', context=context)
    js_pub = talker.create_publisher(JointState, js_topic, 10)
    cmd_pub = talker.create_publisher(ArmCommand, cmd_topic, qos_profile_sensor_data)
    latched_qos = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    latched_pub = talker.create_publisher(JointState, latched_topic, latched_qos)
    latched_pub.publish(_joint_state(999))   # before the recorder subscribed
    client = talker.create_client(Trigger, '/recorder/stop')
    executor.add_node(recorder)
    executor.add_node(talker)
    # while recording: the unfinished bag, without metadata.yaml, under <output>.part
    assert part.is_dir() and not (part / 'metadata.yaml').exists()
    assert (part / 'run_0.mcap.part').is_file()
    assert not output.exists()

    published_js: dict[int, JointState] = {}
    published_cmd: dict[int, ArmCommand] = {}
    i = 0

    def enough() -> bool:
        nonlocal i
        counts = recorder.counts
        if (counts.get(js_topic, 0) >= 5 and counts.get(cmd_topic, 0) >= 5
                and counts.get(latched_topic, 0) >= 1):
            return True
        published_js[i], published_cmd[i] = _joint_state(i), _command(i)
        js_pub.publish(published_js[i])
        cmd_pub.publish(published_cmd[i])
        i += 1
        return False

    assert _spin_until(executor, enough, timeout=30.0), recorder.counts
    assert recorder.qos_mismatches == []
    # A best-effort publisher that appears after the reliable subscription is reported.
    late = talker.create_publisher(JointState, js_topic, qos_profile_sensor_data)
    assert _spin_until(executor, lambda: recorder.qos_mismatches == [js_topic], timeout=30.0)
    talker.destroy_publisher(late)
    assert client.wait_for_service(timeout_sec=10.0)
    future = client.call_async(Trigger.Request())
    assert _spin_until(executor, future.done, timeout=10.0)
    assert future.result().success
    assert future.result().message == str(output.absolute())
    assert not recorder.recording
    counts = recorder.counts
    second = client.call_async(Trigger.Request())
    assert _spin_until(executor, second.done, timeout=10.0)
    assert not second.result().success
    assert 'already closed' in second.result().message

    # the finished bag: the directory of ros2 bag record -o run -s mcap
    assert output.is_dir() and not part.exists()
    assert sorted(p.name for p in output.iterdir()) == ['metadata.yaml', 'run_0.mcap']
    summary = read_summary(output)
    assert set(summary) == {js_topic, cmd_topic, latched_topic}   # /t/never: no publisher
    assert summary[js_topic][0] == 'sensor_msgs/msg/JointState'
    assert summary[cmd_topic][0] == 'apprentice_msgs/msg/ArmCommand'

    records = list(read_messages(output))
    got_js = [r.msg for r in records if r.topic == js_topic]
    got_cmd = [r.msg for r in records if r.topic == cmd_topic]
    assert len(got_js) >= 5 and len(got_cmd) >= 5
    # Each recorded message equals the published one with the same index, in order.
    js_index = [m.header.stamp.sec for m in got_js]
    assert js_index == sorted(set(js_index))
    assert got_js == [published_js[k] for k in js_index]
    cmd_index = [round(c.shoulder * 100) for c in got_cmd]
    assert cmd_index == sorted(set(cmd_index))
    assert got_cmd == [published_cmd[k] for k in cmd_index]
    assert [r.msg for r in records if r.topic == latched_topic] == [_joint_state(999)]

    # rosbags reads the bag: topics, types, counts, the publishers' QoS and the messages.
    # It also checks each type hash of the metadata against the type's definition.
    with _any_reader(output) as reader:
        connections = {c.topic: c for c in reader.connections}
        assert {t: (c.msgtype, c.msgcount) for t, c in connections.items()} == {
            js_topic: ('sensor_msgs/msg/JointState', counts[js_topic]),
            cmd_topic: ('apprentice_msgs/msg/ArmCommand', counts[cmd_topic]),
            latched_topic: ('sensor_msgs/msg/JointState', counts[latched_topic])}
        offered = {t: [(q.reliability.name, q.durability.name)
                       for q in c.ext.offered_qos_profiles] for t, c in connections.items()}
        # one profile per publisher at subscription time, as the talker created them
        assert offered == {js_topic: [('RELIABLE', 'VOLATILE')],
                           cmd_topic: [('BEST_EFFORT', 'VOLATILE')],
                           latched_topic: [('RELIABLE', 'TRANSIENT_LOCAL')]}
        assert all(c.digest.startswith('RIHS01_') for c in connections.values())
        decoded: dict[str, list] = {js_topic: [], cmd_topic: [], latched_topic: []}
        for connection, _, raw in reader.messages():
            decoded[connection.topic].append(reader.deserialize(raw, connection.msgtype))
    assert [(list(m.position), list(m.velocity), m.header.frame_id, m.header.stamp.sec)
            for m in decoded[js_topic]] == [
        (list(m.position), list(m.velocity), m.header.frame_id, m.header.stamp.sec)
        for m in got_js]
    assert [(m.shoulder, m.elbow, m.z, m.use_z) for m in decoded[cmd_topic]] == [
        (c.shoulder, c.elbow, c.z, c.use_z) for c in got_cmd]
    assert [m.header.frame_id for m in decoded[latched_topic]] == ['js999']
    # metadata.yaml as rosbag2 9 writes it: policies by name, infinite durations as the
    # rmw's RMW_DURATION_INFINITE (9223372036 s 854775807 ns), total count = sum of topics
    info = _metadata(output)
    assert (info['version'], info['storage_identifier']) == (9, 'mcap')
    assert info['relative_file_paths'] == ['run_0.mcap']
    assert info['message_count'] == sum(counts.values())
    (cmd_meta,) = [t['topic_metadata'] for t in info['topics_with_message_count']
                   if t['topic_metadata']['name'] == cmd_topic]
    (profile,) = cmd_meta['offered_qos_profiles']
    assert (profile['reliability'], profile['durability']) == ('best_effort', 'volatile')
    assert profile['deadline'] == {'sec': 9223372036, 'nsec': 854775807}

    # The generic MCAP/ROS 2 decoder (what Foxglove relies on) reads the same values.
    with open(output / 'run_0.mcap', 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        decoded_mcap = [(c.topic, m) for _, c, _, m in reader.iter_decoded_messages()]
        channels = reader.get_summary().channels.values()
    dec_js = [m for t, m in decoded_mcap if t == js_topic]
    assert [list(m.position) for m in dec_js] == [list(m.position) for m in got_js]
    assert [m.header.frame_id for m in dec_js] == [m.header.frame_id for m in got_js]
    dec_cmd = [m for t, m in decoded_mcap if t == cmd_topic]
    assert [(m.shoulder, m.elbow, m.use_z) for m in dec_cmd] == [
        (c.shoulder, c.elbow, c.use_z) for c in got_cmd]
    # rosbag2's MCAP channels carry the offered QoS (a YAML string) and the type hash
    (cmd_channel,) = [c for c in channels if c.topic == cmd_topic]
    assert yaml.safe_load(cmd_channel.metadata['offered_qos_profiles']) == [profile]
    assert cmd_channel.metadata['topic_type_hash'] == cmd_meta['type_description_hash']
    recorder.destroy_node()
    talker.destroy_node()


def test_destroy_node_closes_the_file(ros, tmp_path):
    context, executor, _ = ros
    output = tmp_path / 'closed'
    recorder = _recorder(context, output, ['/d/joint_states'], compression='lz4')
    talker = rclpy.create_node('talker_d', context=context)
    pub = talker.create_publisher(JointState, '/d/joint_states', 10)
    executor.add_node(recorder)
    executor.add_node(talker)

    def one() -> bool:
        pub.publish(_joint_state(7))
        return recorder.counts.get('/d/joint_states', 0) >= 1

    assert _spin_until(executor, one, timeout=30.0)
    executor.remove_node(recorder)
    recorder.destroy_node()
    assert (output / 'metadata.yaml').is_file()
    records = list(read_messages(output))
    assert records and all(r.msg == _joint_state(7) for r in records)
    with _any_reader(output) as reader:
        assert [c.msgcount for c in reader.connections] == [len(records)]
    talker.destroy_node()


def test_parameter_errors(ros, tmp_path):
    context, _, _ = ros
    with pytest.raises(ValueError, match="parameter output must be the path of the bag dir"):
        Recorder(context=context)
    with pytest.raises(ValueError, match="absolute topic names starting with '/'"):
        _recorder(context, tmp_path / 'x', ['relative'])
    existing = tmp_path / 'exists'
    existing.mkdir()
    (existing / 'keep').write_bytes(b'keep me')
    with pytest.raises(ValueError, match='already exists'):
        _recorder(context, existing, ['/a'])
    assert (existing / 'keep').read_bytes() == b'keep me'
    unfinished = tmp_path / 'killed.part'
    unfinished.mkdir()
    with pytest.raises(ValueError, match='unfinished bag of a killed recorder'):
        _recorder(context, tmp_path / 'killed', ['/a'])
    with pytest.raises(ValueError, match='folder of .* does not exist'):
        _recorder(context, tmp_path / 'nowhere' / 'bag', ['/a'])
    with pytest.raises(ValueError, match='compression=.gzip. is not accepted'):
        _recorder(context, tmp_path / 'y', ['/a'], compression='gzip')
    assert sorted(p.name for p in tmp_path.iterdir()) == ['exists', 'killed.part']


def test_overwrite_replaces_an_existing_bag(ros, tmp_path):
    context, _, _ = ros
    output = tmp_path / 'again'
    output.mkdir()
    (output / 'old_file').write_text('old')
    recorder = _recorder(context, output, ['/o/never'], overwrite=True)
    assert (output / 'old_file').is_file()   # the old bag stays until the new one is done
    recorder.destroy_node()
    assert sorted(p.name for p in output.iterdir()) == ['again_0.mcap', 'metadata.yaml']
    assert _metadata(output)['message_count'] == 0


def test_default_topics_and_descriptions(ros, tmp_path):
    context, _, _ = ros
    recorder = _recorder(context, tmp_path / 'z', list(DEFAULT_TOPICS))
    try:
        assert recorder.get_parameter('topics').value == DEFAULT_TOPICS
        for name in ('topics', 'output', 'discovery_period'):
            (descriptor,) = recorder.describe_parameters([name])
            assert descriptor.description
    finally:
        recorder.destroy_node()
    assert (tmp_path / 'z' / 'metadata.yaml').is_file()


# ---------------------------------------------------------------- separate process
def _start_recorder_process(output: Path, topic: str, domain: int) -> subprocess.Popen:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONPATH'] = os.pathsep.join([str(PACKAGE_ROOT), env.get('PYTHONPATH', '')])
    env['PYTHONUNBUFFERED'] = '1'
    code = 'from eye_arm_nodes.nodes.recorder import main; main()'
    return subprocess.Popen(
        [sys.executable, '-c', code, '--ros-args', '-p', f'output:={output}',
         '-p', f'topics:=[{topic}]', '-p', 'discovery_period:=0.1'],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _lines(proc: subprocess.Popen) -> queue.Queue:
    lines: queue.Queue = queue.Queue()

    def pump():
        for line in proc.stdout:
            lines.put(line)
        lines.put(None)

    threading.Thread(target=pump, daemon=True).start()
    return lines


def _publish_until_line(executor, pub, lines: queue.Queue, text: str, timeout: float,
                        seen: list[str]) -> bool:
    deadline = time.monotonic() + timeout
    i = 0
    while time.monotonic() < deadline:
        pub.publish(_joint_state(i))
        i += 1
        executor.spin_once(timeout_sec=0.05)
        try:
            while True:
                line = lines.get_nowait()
                if line is None:
                    return False
                seen.append(line)
                if text in line:
                    return True
        except queue.Empty:
            pass
    return False


@pytest.mark.parametrize('how', ['sigkill', 'sigint', 'sigterm'])
def test_process_killed_leaves_no_final_bag_and_sigint_or_sigterm_finish_it(ros, tmp_path,
                                                                            how):
    context, executor, domain = ros
    output = tmp_path / how
    topic = '/p/joint_states'
    talker = rclpy.create_node('talker_p', context=context)
    pub = talker.create_publisher(JointState, topic, 10)
    executor.add_node(talker)
    proc = _start_recorder_process(output, topic, domain)
    try:
        lines = _lines(proc)
        seen: list[str] = []
        assert _publish_until_line(executor, pub, lines, f'first message on {topic}', 60.0,
                                   seen), ''.join(seen)
        part = tmp_path / f'{how}.part'
        assert part.is_dir()
        if how == 'sigkill':
            proc.send_signal(signal.SIGKILL)
            assert proc.wait(timeout=30) == -signal.SIGKILL
            assert not output.exists()
            # recognisably unfinished: no metadata.yaml, the MCAP file still a .part
            assert sorted(p.name for p in part.iterdir()) == [f'{how}_0.mcap.part']
            with pytest.raises(ValueError, match='not a finished rosbag2 bag'):
                list(read_messages(part))
            with pytest.raises(ValueError, match='does not exist'):
                list(read_messages(output))
        else:
            proc.send_signal(signal.SIGINT if how == 'sigint' else signal.SIGTERM)
            status = proc.wait(timeout=30)
            rest = []
            while (line := lines.get(timeout=30)) is not None:
                rest.append(line)
            assert status == 0, ''.join(seen + rest)
            assert output.is_dir() and not part.exists()
            records = list(read_messages(output))
            assert records, 'the recorder logged a first message, so the bag holds one'
            assert all(r.msg == _joint_state(r.msg.header.stamp.sec) for r in records)
            # every message the recorder wrote is in the bag: the count it logged on exit
            # is what the bag holds, and what rosbags counts
            assert any(f'wrote {len(records)} messages to {output}' in x for x in rest), rest
            with _any_reader(output) as reader:
                assert [c.msgcount for c in reader.connections] == [len(records)]
                assert sum(1 for _ in reader.messages()) == len(records)
            assert _metadata(output)['message_count'] == len(records)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)
        talker.destroy_node()


def test_recorder_under_process_graph_finishes_its_file_on_stop(ros, tmp_path, monkeypatch):
    from eye_arm_nodes.supervision.process_graph import NodeSpec, ProcessGraph

    context, executor, domain = ros
    root = tmp_path / 'prefix'
    index = root / 'share' / 'ament_index' / 'resource_index' / 'packages'
    index.mkdir(parents=True)
    (index / 'rec_pkg').write_text('')
    exe = root / 'lib' / 'rec_pkg' / 'recorder'
    exe.parent.mkdir(parents=True)
    exe.write_text(f'#!{sys.executable}\nfrom eye_arm_nodes.nodes.recorder import main\nmain()\n')
    exe.chmod(0o755)
    monkeypatch.setenv('AMENT_PREFIX_PATH', f"{root}{os.pathsep}{os.environ['AMENT_PREFIX_PATH']}")
    output = tmp_path / 'graph'
    topic = '/g/joint_states'
    spec = NodeSpec('bag', 'recorder', package='rec_pkg',
                    parameters={'output': str(output), 'topics': [topic],
                                'discovery_period': 0.1},
                    env={'ROS_DOMAIN_ID': str(domain),
                         'PYTHONPATH': os.pathsep.join([str(PACKAGE_ROOT),
                                                        os.environ.get('PYTHONPATH', '')])})
    talker = rclpy.create_node('talker_g', context=context)
    pub = talker.create_publisher(JointState, topic, 10)
    executor.add_node(talker)
    lines = Lines()
    with ProcessGraph([spec], stream=lines, log_dir=tmp_path / 'logs') as graph:
        graph.start()
        i = 0

        def recorded() -> bool:
            nonlocal i
            pub.publish(_joint_state(i))
            i += 1
            executor.spin_once(timeout_sec=0.05)
            return any(f'first message on {topic}' in line for line in lines.text())

        assert graph.run_until(recorded, timeout=60, poll=0.05), lines.text()
        # The node got its name from -r __node:=bag.
        assert talker.get_node_names().count('bag') == 1
        assert graph.stop(timeout=20) == {'bag': 0}
    assert (output / 'metadata.yaml').is_file()
    records = list(read_messages(output))
    assert records and all(r.msg == _joint_state(r.msg.header.stamp.sec) for r in records)
    assert any(f'wrote {len(records)} messages to {output}' in x for x in lines.text())
    talker.destroy_node()


class Lines:
    def __init__(self) -> None:
        self._parts: list[str] = []
        self._lock = threading.Lock()

    def write(self, text: str) -> int:
        with self._lock:
            self._parts.append(text)
        return len(text)

    def flush(self) -> None:
        pass

    def text(self) -> list[str]:
        with self._lock:
            return ''.join(self._parts).splitlines()
