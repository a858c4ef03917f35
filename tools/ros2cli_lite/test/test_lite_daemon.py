"""The daemon's pieces without DDS: domain and port, settings, the graph watcher, settling."""

from __future__ import annotations

import pytest

from ros2cli_lite import daemon
from ros2cli_lite.session import DiscoveryConfig


@pytest.mark.parametrize('text', ['x', '-1', '233', '1.5'])
def test_bad_domain_ids_are_refused_with_the_accepted_range(text):
    with pytest.raises(ValueError, match='integer from 0 to 232'):
        daemon.domain_id({'ROS_DOMAIN_ID': text})


def test_port_and_url_follow_ros2cli():
    # ros2cli: 11511 + ROS_DOMAIN_ID, path /ros2cli/
    assert daemon.port({'ROS_DOMAIN_ID': '232'}) == 11743
    assert daemon.url({'ROS_DOMAIN_ID': '5'}) == 'http://127.0.0.1:11516/ros2cli/'


def test_settings_compatibility():
    env = {'ROS_DOMAIN_ID': '74', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    info = {'settings': daemon.settings(env)}
    assert daemon.compatible(info, env)
    assert not daemon.compatible(info, {**env, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'})
    assert not daemon.compatible({'foreign': True}, env)
    assert not daemon.compatible(None, env)


class FakeNode:
    """The graph calls GraphWatcher makes, on a graph the test edits."""

    def __init__(self):
        self.topics = [('/a', ['std_msgs/msg/String'])]
        self.publishers = {'/a': 1}
        self.node_list = [('_ros2cli_daemon_74_1', '/')]

    def get_name(self):
        return '_ros2cli_daemon_74_1'

    def get_namespace(self):
        return '/'

    def get_topic_names_and_types(self):
        return self.topics

    def get_service_names_and_types(self):
        return []

    def get_node_names_and_namespaces(self):
        return self.node_list

    def count_publishers(self, name):
        return self.publishers.get(name, 0)

    def count_subscribers(self, name):
        return 0

    def count_services(self, name):
        return 0

    def count_clients(self, name):
        return 0


def test_graph_watcher_notes_changes_of_counts_and_other_nodes(monkeypatch):
    clock = [100.0]
    monkeypatch.setattr(daemon.time, 'monotonic', lambda: clock[0])
    node = FakeNode()
    watcher = daemon.GraphWatcher(node)
    watcher.poll()
    clock[0] = 105.0
    watcher.poll()                     # nothing changed for 5 s
    assert watcher.status() == {'age': 5.0, 'quiet': 5.0, 'has_nodes': False}
    node.publishers['/a'] = 2          # a second publisher: same names, other counts
    watcher.poll()
    assert watcher.status()['quiet'] == 0.0
    assert watcher.others_seen == 100.0      # only the daemon's own node so far
    node.node_list = [*node.node_list, ('talker', '/')]
    clock[0] = 106.0
    watcher.poll()
    assert watcher.status()['has_nodes'] is True and watcher.others_seen == 106.0


class FakeStatusSession(daemon.DaemonSession):
    """A DaemonSession whose daemon status is scripted, on a fake clock."""

    def __init__(self, script, clock):
        super().__init__(DiscoveryConfig(spin_time=1.0, quiet_time=0.4, max_time=3.0))
        self.script, self.clock, self.asked = script, clock, 0

    def _daemon_status(self):
        self.asked += 1
        age, quiet, has_nodes = self.script(self.clock[0])
        return {'age': age, 'quiet': quiet, 'has_nodes': has_nodes}

    def spin_once(self, timeout=0.05):
        self.clock[0] += timeout


@pytest.mark.parametrize(('script', 'waited'), [
    # warm and quiet: no wait
    (lambda t: (500.0 + t, 100.0 + t, True), 0.0),
    # warm, graph changed 0.1 s ago: until it has been quiet 0.4 s
    (lambda t: (500.0 + t, 0.1 + t, True), 0.3),
    # started 0.2 s ago, a node seen, quiet since start: until it is 1 s old (spin time)
    (lambda t: (0.2 + t, 0.2 + t, True), 0.8),
    # warm but empty: no wait (a direct command would have given up after 3 s)
    (lambda t: (500.0 + t, 500.0 + t, False), 0.0),
    # young and empty: until 3 s old (max time)
    (lambda t: (0.5 + t, 0.5 + t, False), 2.5),
    # never quiet: at most max time for this command
    (lambda t: (500.0 + t, 0.0, True), 3.0),
])
def test_settle_waits_as_a_direct_command_would(monkeypatch, script, waited):
    clock = [0.0]
    monkeypatch.setattr(daemon.time, 'monotonic', lambda: clock[0])
    session = FakeStatusSession(script, clock)
    session.settle()
    assert clock[0] == pytest.approx(waited, abs=0.051)
