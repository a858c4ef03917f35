"""The discovery helpers of RosSession, in-process (one rclpy context, no DDS peers needed)."""

import os

import pytest

from ros2cli_lite.session import DiscoveryConfig, RosSession


def test_discovery_config_validation():
    with pytest.raises(ValueError, match='spin_time must be >= 0, got -1'):
        DiscoveryConfig(spin_time=-1)
    with pytest.raises(ValueError, match='lookup_timeout must be >= 0, got nan'):
        DiscoveryConfig(lookup_timeout=float('nan'))


@pytest.fixture
def session(monkeypatch):
    # offset 22 of the session's domains (tests/conftest.py)
    monkeypatch.setenv('ROS_DOMAIN_ID', str(int(os.environ.get('ROS_DOMAIN_ID') or 74) + 22))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    with RosSession(DiscoveryConfig(spin_time=0.1, quiet_time=0.1, max_time=2.0,
                                    lookup_timeout=10.0)) as s:
        yield s


def test_graph_queries_see_a_local_node_and_hide_hidden_names(session):
    import rclpy
    from std_msgs.msg import String
    from std_srvs.srv import Trigger
    other = rclpy.create_node('lite_probe', context=session.node.context)
    try:
        other.create_publisher(String, 'lite_probe_topic', 1)
        other.create_publisher(String, '_hidden_topic', 1)
        other.create_service(Trigger, 'lite_probe_service', lambda req, res: res)
        assert session.find_topic_types('lite_probe_topic') == ['std_msgs/msg/String']
        assert session.find_service_types('/lite_probe_service') == ['std_srvs/srv/Trigger']
        assert [n[0] for n in session.find_node('lite_probe')] == ['/lite_probe']
        session.settle()
        assert '/_hidden_topic' not in session.topics()
        assert '/_hidden_topic' in session.topics(include_hidden=True)
        own = '/' + session.node.get_name()
        assert own not in [n[0] for n in session.nodes(include_hidden=True)]
        assert session.find_topic_types('/no_such_topic', timeout=0.2) is None
    finally:
        other.destroy_node()


def test_wait_for_returns_the_first_truthy_probe(session):
    calls = []

    def probe():
        calls.append(1)
        return len(calls) >= 3 and 'done'

    assert session.wait_for(probe, 5.0) == 'done'
    assert len(calls) == 3
    assert session.wait_for(lambda: 0, 0.1) is None


def test_wait_stable_returns_once_the_probe_stops_changing(session):
    calls = []

    def settling():
        calls.append(1)
        return min(len(calls), 3)

    session.wait_stable(settling)
    assert len(calls) > 3  # it kept looking after the last change

    counter = iter(range(10**9))
    session.wait_stable(lambda: next(counter))  # never stable: bounded by max_time


def test_lookup_gives_up_only_when_the_graph_is_known_and_quiet(monkeypatch):
    import rclpy
    monkeypatch.setenv('ROS_DOMAIN_ID', str(int(os.environ.get('ROS_DOMAIN_ID') or 74) + 23))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    config = DiscoveryConfig(spin_time=0.1, quiet_time=0.1, max_time=1.0, lookup_timeout=0.3,
                             lookup_max_time=20.0)
    with RosSession(config) as s:
        other = rclpy.create_node('lite_lookup_peer', context=s.node.context)
        try:
            assert s.lookup(lambda: [n for n in s.nodes() if n[0] == '/lite_lookup_peer'])
            # another node is known and nothing changes: the absent name is given up on
            assert s.lookup(lambda: None) is None
            # while `absent` says no, the look-up continues until lookup_max_time
            short = DiscoveryConfig(lookup_timeout=0.1, quiet_time=0.1, lookup_max_time=0.5)
            s.discovery = short
            calls = []
            assert s.lookup(lambda: calls.append(1), absent=lambda: False) is None
            assert len(calls) > 3
        finally:
            other.destroy_node()
