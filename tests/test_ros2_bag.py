"""System test of ``ros2 bag record / info / play`` of the workspace's ``ros2`` (ros2cli_lite).

Real processes talk over real topics: a small rclpy talker written out at test time
publishes a counter on a reliable topic, a best-effort topic, a transient-local (latched)
topic and a ``geometry_msgs/msg/PoseStamped`` topic; ``ros2 bag record`` records it and is
stopped with SIGINT (and once with SIGTERM); the bag is then checked with the ``rosbags``
reader, independently of the code that wrote it: storage file name, message counts, types,
contents in order and the publishers' offered QoS in ``metadata.yaml`` (rosbag2 version 9
format). ``ros2 bag info`` is checked line by line against values worked out from the
messages themselves; ``ros2 bag play`` into a listener of our own checks that the recorded
messages arrive in order with their data, remapped, from the start offset on, and that the
played publishers offer the recorded QoS. Refusals: an existing output directory, a missing
bag, a directory without metadata and a corrupt metadata file.

Expectations come from rosbag2 Jazzy (``ros2bag/verb/*.py``, ``format_bag_metadata.cpp``,
``qos.cpp``). Nothing asserts on durations; waits poll with generous timeouts. The
processes use ``ROS_DOMAIN_ID`` from the environment when set, else one from the pid.
"""

from __future__ import annotations

from collections.abc import Iterator
import os
from pathlib import Path
import queue
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest
import yaml

pytestmark = pytest.mark.system

rosbags = pytest.importorskip('rosbags')

DOMAIN_ID = os.environ.get('ROS_DOMAIN_ID') or str(140 + os.getpid() % 60)
TIMEOUT = 90.0
PREFIX = '/bag_test'

TALKER = textwrap.dedent('''
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from geometry_msgs.msg import PoseStamped
    from std_msgs.msg import String

    rclpy.init()
    node = rclpy.create_node('bag_test_talker')
    chatter = node.create_publisher(String, '/bag_test/chatter', 10)
    fast = node.create_publisher(
        String, '/bag_test/fast', QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT))
    latched = node.create_publisher(
        String, '/bag_test/latched',
        QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    pose = node.create_publisher(PoseStamped, '/bag_test/pose', 10)
    latched.publish(String(data='latched once'))
    count = 0

    def tick():
        global count
        count += 1
        chatter.publish(String(data=f'hello {count}'))
        fast.publish(String(data=f'fast {count}'))
        msg = PoseStamped()
        msg.header.frame_id = 'world'
        msg.pose.position.x = float(count)
        msg.pose.orientation.w = 1.0
        pose.publish(msg)

    node.create_timer(0.1, tick)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
''')

LISTENER = textwrap.dedent('''
    import sys
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from std_msgs.msg import String

    topic = sys.argv[1]
    rclpy.init()
    node = rclpy.create_node('bag_test_listener')
    node.create_subscription(String, topic, lambda m: print('DATA', m.data, flush=True), 100)
    seen = set()

    def look():
        for info in node.get_publishers_info_by_topic(topic):
            key = (info.node_name, info.qos_profile.reliability.name,
                   info.qos_profile.durability.name)
            if key not in seen:
                seen.add(key)
                print('PUBLISHER', *key, flush=True)

    node.create_timer(0.2, look)
    print('READY', flush=True)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
''')


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = DOMAIN_ID
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
    env['PYTHONUNBUFFERED'] = '1'
    return env


def _ros2() -> str:
    exe = shutil.which('ros2')
    if exe is None:
        pytest.skip('no ros2 command on PATH')
    head = Path(exe).read_text(errors='replace')[:4000]
    if 'ros2cli_lite' not in head:
        pytest.skip('the ros2 on PATH is not ros2cli_lite (these cases test its bag verb)')
    return exe


class Proc:
    """A background process whose output lines are collected by a thread."""

    def __init__(self, args: list[str], cwd: Path | None = None) -> None:
        self.proc = subprocess.Popen(args, env=_env(), cwd=cwd, text=True,
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     start_new_session=True)
        self.lines: list[str] = []
        self._queue: queue.Queue[str] = queue.Queue()
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.lines.append(line.rstrip('\n'))

    def wait_for(self, predicate, timeout: float = TIMEOUT) -> bool:
        """Poll the collected lines until ``predicate(lines)`` holds or ``timeout`` passes."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate(list(self.lines)):
                return True
            if self.proc.poll() is not None:
                self._thread.join(timeout=5)
                return predicate(list(self.lines))
            time.sleep(0.1)
        return False

    def send(self, sig: int) -> None:
        try:
            os.killpg(self.proc.pid, sig)
        except ProcessLookupError:
            pass

    def finish(self, sig: int = signal.SIGINT, timeout: float = 60.0) -> int:
        """Send ``sig`` (as Ctrl-C does, to the process group) and return the exit code."""
        if self.proc.poll() is None:
            self.send(sig)
        try:
            code = self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.send(signal.SIGKILL)
            self.proc.wait(timeout=10)
            raise
        self._thread.join(timeout=5)
        return code

    def text(self) -> str:
        return '\n'.join(self.lines)


@pytest.fixture(scope='module')
def talker(tmp_path_factory) -> Iterator[Proc]:
    script = tmp_path_factory.mktemp('talker') / 'talker.py'
    script.write_text(TALKER)
    proc = Proc([sys.executable, str(script)])
    yield proc
    proc.finish()


def _record(ros2: str, out: Path, args: list[str], sig: int,
            topics: tuple[str, ...], extra_seconds: float = 3.0) -> tuple[int, str]:
    """Record until every topic is subscribed and a little longer, then stop with ``sig``."""
    rec = Proc([ros2, 'bag', 'record', '-o', str(out), *args], cwd=out.parent)
    try:
        subscribed = rec.wait_for(lambda lines: all(
            any(f"Subscribed to topic '{t}'" in line for line in lines) for t in topics))
        assert subscribed, rec.text()
        time.sleep(extra_seconds)      # let some messages come; no assertion on time
    finally:
        code = rec.finish(sig)
    return code, rec.text()


def _read_bag(path: Path) -> dict[str, list[tuple[int, object]]]:
    """Topic -> [(timestamp, message)] read with rosbags' reader (not our code)."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    out: dict[str, list[tuple[int, object]]] = {}
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, stamp, raw in reader.messages():
            out.setdefault(conn.topic, []).append((stamp, reader.deserialize(raw, conn.msgtype)))
    return out


def _consecutive(values: list[int]) -> bool:
    return values == list(range(values[0], values[0] + len(values)))


TOPICS = (f'{PREFIX}/chatter', f'{PREFIX}/fast', f'{PREFIX}/latched', f'{PREFIX}/pose')


@pytest.fixture(scope='module')
def recorded(talker, tmp_path_factory) -> tuple[Path, str]:
    ros2 = _ros2()
    out = tmp_path_factory.mktemp('bags') / 'talk'
    code, text = _record(ros2, out, ['-e', f'^{PREFIX}/'], signal.SIGINT, TOPICS)
    assert code == 0, text
    return out, text


def test_record_writes_a_rosbag2_directory(recorded):
    bag, _ = recorded
    assert sorted(p.name for p in bag.iterdir()) == ['metadata.yaml', 'talk_0.mcap']
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9
    assert meta['storage_identifier'] == 'mcap'
    assert meta['relative_file_paths'] == ['talk_0.mcap']
    messages = _read_bag(bag)
    assert set(messages) == set(TOPICS)
    counts = {t['topic_metadata']['name']: t['message_count']
              for t in meta['topics_with_message_count']}
    # nothing lost at the stop: the metadata counts what the storage file holds
    assert counts == {topic: len(msgs) for topic, msgs in messages.items()}
    assert meta['message_count'] == sum(counts.values())
    types = {t['topic_metadata']['name']: t['topic_metadata']['type']
             for t in meta['topics_with_message_count']}
    assert types == {f'{PREFIX}/chatter': 'std_msgs/msg/String',
                     f'{PREFIX}/fast': 'std_msgs/msg/String',
                     f'{PREFIX}/latched': 'std_msgs/msg/String',
                     f'{PREFIX}/pose': 'geometry_msgs/msg/PoseStamped'}
    chatter = [int(m.data.split()[1]) for _, m in messages[f'{PREFIX}/chatter']]
    assert len(chatter) >= 5 and _consecutive(chatter)           # reliable: none missing
    poses = [m.pose.position.x for _, m in messages[f'{PREFIX}/pose']]
    assert poses == [float(v) for v in range(int(poses[0]), int(poses[0]) + len(poses))]
    assert all(m.header.frame_id == 'world' for _, m in messages[f'{PREFIX}/pose'])
    # the latched message was published before the recorder started: transient local got it
    assert [m.data for _, m in messages[f'{PREFIX}/latched']] == ['latched once']
    stamps = [s for msgs in messages.values() for s, _ in msgs]
    assert meta['starting_time']['nanoseconds_since_epoch'] == min(stamps)
    assert meta['duration']['nanoseconds'] == max(stamps) - min(stamps)


def test_record_keeps_the_publishers_offered_qos(recorded):
    bag, _ = recorded
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    qos = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
           for t in meta['topics_with_message_count']}
    expected = {f'{PREFIX}/chatter': ('reliable', 'volatile'),
                f'{PREFIX}/fast': ('best_effort', 'volatile'),
                f'{PREFIX}/latched': ('reliable', 'transient_local'),
                f'{PREFIX}/pose': ('reliable', 'volatile')}
    keys = {'history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan',
            'liveliness', 'liveliness_lease_duration', 'avoid_ros_namespace_conventions'}
    for topic, (reliability, durability) in expected.items():
        assert len(qos[topic]) == 1, qos[topic]          # one publisher each
        profile = qos[topic][0]
        assert set(profile) == keys
        assert (profile['reliability'], profile['durability']) == (reliability, durability)
        assert profile['liveliness'] == 'automatic'
        assert set(profile['deadline']) == {'sec', 'nsec'}
    # rosbags' reader understands them as well
    from rosbags.rosbag2 import Reader
    with Reader(bag) as reader:
        fast = next(c for c in reader.connections if c.topic == f'{PREFIX}/fast')
        assert fast.ext.offered_qos_profiles[0].reliability.name == 'BEST_EFFORT'


def test_record_stops_cleanly_on_sigterm(talker, tmp_path):
    ros2 = _ros2()
    out = tmp_path / 'termed'
    code, text = _record(ros2, out, ['--topics', f'{PREFIX}/chatter'], signal.SIGTERM,
                         (f'{PREFIX}/chatter',), extra_seconds=2.0)
    assert code == 0, text
    meta = yaml.safe_load((out / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    messages = _read_bag(out)
    assert list(messages) == [f'{PREFIX}/chatter']
    assert meta['message_count'] == len(messages[f'{PREFIX}/chatter']) >= 3
    assert 'All requested topics are subscribed. Stopping discovery...' in text


def _format_size(size: int) -> str:
    # hand-worked from rosbag2's format_file_size: bytes without decimals, else one decimal
    for unit in ('B', 'KiB', 'MiB', 'GiB'):
        if size < 1024 or unit == 'GiB':
            return f'{size} B' if unit == 'B' else f'{size:.1f} {unit}'
        size /= 1024
    raise AssertionError


def test_info_prints_rosbag2s_fields(recorded):
    ros2 = _ros2()
    bag, _ = recorded
    env = _env()
    env['TZ'] = 'UTC'
    result = subprocess.run([ros2, 'bag', 'info', str(bag)], env=env, capture_output=True,
                            text=True, timeout=TIMEOUT, check=False)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.split('\n')
    messages = _read_bag(bag)
    stamps = sorted(s for msgs in messages.values() for s, _ in msgs)
    start, end = stamps[0], stamps[-1]
    size = sum(p.stat().st_size for p in bag.iterdir())
    start_text = time.strftime('%H:%M:%S', time.gmtime(start // 10**9))
    assert lines[0] == ''
    assert lines[1] == 'Files:             talk_0.mcap'
    assert lines[2] == f'Bag size:          {_format_size(size)}'
    assert lines[3] == 'Storage id:        mcap'
    assert lines[4].startswith('ROS Distro:        ')
    assert lines[5] == (f'Duration:          {(end - start) // 10**9}.'
                        f'{(end - start) % 10**9:09d}s')
    assert re.fullmatch(r'Start: {13}[A-Z][a-z]{2} [ \d]\d \d{4} '
                        + re.escape(f'{start_text}.{start % 10**9:09d} '
                                    f'({start // 10**9}.{start % 10**9:09d})'), lines[6])
    assert lines[7].startswith('End:               ')
    assert lines[7].endswith(f'({end // 10**9}.{end % 10**9:09d})')
    assert lines[8] == f'Messages:          {len(stamps)}'
    topic_lines = [lines[9][len('Topic information: '):]] + [
        line[19:] for line in lines[10:10 + len(TOPICS) - 1]]
    assert lines[9].startswith('Topic information: ')
    assert all(line.startswith(' ' * 19) for line in lines[10:10 + len(TOPICS) - 1])
    types = {t: 'std_msgs/msg/String' for t in TOPICS}
    types[f'{PREFIX}/pose'] = 'geometry_msgs/msg/PoseStamped'
    expected = {f'Topic: {t} | Type: {types[t]} | Count: {len(messages[t])} | '
                'Serialization Format: cdr' for t in TOPICS}
    assert set(topic_lines) == expected
    assert lines[9 + len(TOPICS)] == 'Service:           0'
    assert lines[10 + len(TOPICS)] == 'Service information: '

    names = subprocess.run([ros2, 'bag', 'info', '-t', str(bag)], env=env,
                           capture_output=True, text=True, timeout=TIMEOUT, check=False)
    assert names.returncode == 0
    assert set(names.stdout.split()) == set(TOPICS)


def test_play_delivers_the_messages_in_order_with_their_qos(recorded, tmp_path):
    ros2 = _ros2()
    bag, _ = recorded
    messages = _read_bag(bag)
    chatter = messages[f'{PREFIX}/chatter']
    first = min(s for msgs in messages.values() for s, _ in msgs)
    offset = 1.0
    # rosbag2 starts playing at the bag's start time plus the offset
    expected = [m.data for s, m in chatter if s >= first + int(offset * 1e9)]
    assert 0 < len(expected) < len(chatter)
    script = tmp_path / 'listener.py'
    script.write_text(LISTENER)
    listener = Proc([sys.executable, str(script), f'{PREFIX}/replayed'])
    fast_listener = Proc([sys.executable, str(script), f'{PREFIX}/fast_replayed'])
    try:
        assert listener.wait_for(lambda lines: 'READY' in lines), listener.text()
        assert fast_listener.wait_for(lambda lines: 'READY' in lines), fast_listener.text()
        result = subprocess.run(
            [ros2, 'bag', 'play', str(bag), '--rate', '2', '--start-offset', str(offset),
             # rosbag2's delay before playing: the listeners, started before, are
             # matched by then even on a loaded machine (without it the player may not
             # yet know them, and they miss the first messages)
             '--delay', '3',
             '--topics', f'{PREFIX}/chatter', f'{PREFIX}/fast',
             '--remap', f'{PREFIX}/chatter:={PREFIX}/replayed',
             f'{PREFIX}/fast:={PREFIX}/fast_replayed',
             '--read-ahead-queue-size', '10'],
            env=_env(), capture_output=True, text=True, timeout=TIMEOUT * 2, check=False)
        assert result.returncode == 0, result.stdout + result.stderr

        def received(lines: list[str]) -> list[str]:
            return [line[len('DATA '):] for line in lines if line.startswith('DATA ')]

        listener.wait_for(lambda lines: len(received(lines)) >= len(expected))
        assert received(listener.lines) == expected
        assert any(line.startswith('PUBLISHER rosbag2_player RELIABLE VOLATILE')
                   for line in listener.lines), listener.text()
        # the best-effort topic is played best effort, as recorded
        fast_listener.wait_for(lambda lines: any(
            line.startswith('PUBLISHER rosbag2_player') for line in lines), timeout=60)
        assert any(line.startswith('PUBLISHER rosbag2_player BEST_EFFORT VOLATILE')
                   for line in fast_listener.lines), fast_listener.text()
    finally:
        listener.finish()
        fast_listener.finish()


def test_record_refuses_an_existing_output_dir(tmp_path):
    ros2 = _ros2()
    out = tmp_path / 'exists'
    out.mkdir()
    (out / 'keep.txt').write_text('mine')
    result = subprocess.run([ros2, 'bag', 'record', '-o', str(out), '-a'], env=_env(),
                            capture_output=True, text=True, timeout=TIMEOUT, check=False)
    assert result.returncode == 1
    assert result.stderr.strip() == f"[ERROR] [ros2bag]: Output folder '{out}' already exists."
    assert sorted(p.name for p in out.iterdir()) == ['keep.txt']


def test_record_needs_topics(tmp_path):
    ros2 = _ros2()
    result = subprocess.run([ros2, 'bag', 'record', '-o', str(tmp_path / 'x')], env=_env(),
                            capture_output=True, text=True, timeout=TIMEOUT, check=False)
    assert result.returncode == 1
    assert result.stderr.startswith('[ERROR] [ros2bag]: Need to specify at least one option')
    assert not (tmp_path / 'x').exists()


@pytest.mark.parametrize('verb', ['info', 'play'])
def test_missing_bag_is_refused(verb, tmp_path):
    ros2 = _ros2()
    missing = tmp_path / 'nothing_here'
    result = subprocess.run([ros2, 'bag', verb, str(missing)], env=_env(),
                            capture_output=True, text=True, timeout=TIMEOUT, check=False)
    assert result.returncode == 2          # an argparse error, as ros2bag's check_path_exists
    assert result.stderr.strip().splitlines()[-1].endswith(
        f"argument bag_path: Bag path '{missing}' does not exist!")


def test_bad_bags_give_one_line_errors(tmp_path):
    ros2 = _ros2()
    empty = tmp_path / 'no_metadata'
    empty.mkdir()
    result = subprocess.run([ros2, 'bag', 'info', str(empty)], env=_env(),
                            capture_output=True, text=True, timeout=TIMEOUT, check=False)
    assert result.returncode == 1
    assert result.stderr == (
        f'[ERROR] [ros2bag]: Could not find metadata in bag directory {empty}\n')

    corrupt = tmp_path / 'corrupt'
    corrupt.mkdir()
    (corrupt / 'metadata.yaml').write_text('rosbag2_bagfile_information: {version: 9}\n')
    for verb in ('info', 'play'):
        result = subprocess.run([ros2, 'bag', verb, str(corrupt)], env=_env(),
                                capture_output=True, text=True, timeout=TIMEOUT, check=False)
        assert result.returncode == 1, (verb, result.stderr)
        assert len(result.stderr.splitlines()) == 1, (verb, result.stderr)
        assert result.stderr.startswith('[ERROR] [ros2bag]: '), (verb, result.stderr)
