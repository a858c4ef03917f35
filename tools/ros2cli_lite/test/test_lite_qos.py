"""QoS of ``topic pub`` and ``topic echo`` as ros2cli builds it (no DDS needed).

The expectations are rclpy's documented presets: ``default`` is keep-last 10, reliable,
volatile; ``sensor_data`` is keep-last 5, best effort, volatile.
"""

from types import SimpleNamespace

from rclpy.qos import QoSDurabilityPolicy as Durability
from rclpy.qos import QoSHistoryPolicy as History
from rclpy.qos import QoSReliabilityPolicy as Reliability

from ros2cli_lite import cli
from ros2cli_lite.verbs.topic import qos_from_args


def parse(*argv):
    return cli.build_parser().parse_args(list(argv))


def test_pub_default_profile_is_rclpy_default():
    args = parse('topic', 'pub', '/x', 'std_msgs/msg/String')
    assert args.qos_profile == 'default'
    qos = qos_from_args(args)
    assert (qos.history, qos.depth, qos.reliability, qos.durability) == (
        History.KEEP_LAST, 10, Reliability.RELIABLE, Durability.VOLATILE)


def test_pub_overrides_and_transient_local_depth():
    qos = qos_from_args(parse('topic', 'pub', '--qos-profile', 'sensor_data', '--qos-depth', '3',
                              '--qos-reliability', 'reliable', '/x', 'std_msgs/msg/String'))
    assert (qos.depth, qos.reliability, qos.durability) == (3, Reliability.RELIABLE,
                                                            Durability.VOLATILE)
    # a transient-local profile of depth 0 would keep nothing: ros2cli makes it 1
    qos = qos_from_args(parse('topic', 'pub', '--qos-profile', 'system_default',
                              '--qos-durability', 'transient_local', '/x', 'std_msgs/String'))
    assert (qos.depth, qos.durability) == (1, Durability.TRANSIENT_LOCAL)


def test_preset_is_not_modified():
    from rclpy.qos import QoSPresetProfiles
    qos_from_args(parse('topic', 'pub', '--qos-depth', '99', '/x', 'std_msgs/msg/String'))
    assert QoSPresetProfiles.get_from_short_key('default').depth == 10


class FakeSession:
    """Stands for a RosSession whose graph shows publishers with the given QoS."""

    def __init__(self, *profiles):
        infos = [SimpleNamespace(qos_profile=SimpleNamespace(reliability=r, durability=d))
                 for r, d in profiles]
        self.node = SimpleNamespace(get_publishers_info_by_topic=lambda name: infos)


def test_echo_follows_the_publishers_without_overrides(capsys):
    args = parse('topic', 'echo', '/x')
    assert args.qos_profile == 'sensor_data'
    latched = FakeSession((Reliability.RELIABLE, Durability.TRANSIENT_LOCAL))
    qos = qos_from_args(args, latched, '/x')
    assert (qos.depth, qos.reliability, qos.durability) == (
        5, Reliability.RELIABLE, Durability.TRANSIENT_LOCAL)
    mixed = FakeSession((Reliability.RELIABLE, Durability.VOLATILE),
                        (Reliability.BEST_EFFORT, Durability.VOLATILE))
    qos = qos_from_args(args, mixed, '/x')
    assert qos.reliability == Reliability.BEST_EFFORT
    assert 'Some, but not all, publishers are offering QoSReliabilityPolicy.RELIABLE' in \
        capsys.readouterr().out
    # even an explicit profile is adapted (ros2cli cannot tell it from the default)
    qos = qos_from_args(parse('topic', 'echo', '--qos-profile', 'default', '/x'), latched, '/x')
    assert (qos.depth, qos.durability) == (10, Durability.TRANSIENT_LOCAL)


def test_echo_overrides_disable_the_adaptation():
    latched = FakeSession((Reliability.RELIABLE, Durability.TRANSIENT_LOCAL))
    qos = qos_from_args(parse('topic', 'echo', '--qos-depth', '2', '/x'), latched, '/x')
    assert (qos.depth, qos.reliability, qos.durability) == (
        2, Reliability.BEST_EFFORT, Durability.VOLATILE)
