"""run_node: the executables' main (a node class, or its name imported after joining)."""
from __future__ import annotations

import os

import pytest
import rclpy
from rclpy.exceptions import InvalidParameterValueException
from rclpy.node import Node

from eye_arm_nodes.spin import run_node

os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 80))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

SEEN: dict[str, list[str]] = {}


class NamesAtStart(Node):
    """Records the node names of its process while it is made, then ends the spin."""

    def __init__(self) -> None:
        super().__init__('spin_probe')
        SEEN['at_start'] = [name for name, _ in self.get_node_names_and_namespaces()]
        self.create_timer(0.2, self._done)

    def _done(self) -> None:
        SEEN['later'] = [name for name, _ in self.get_node_names_and_namespaces()]
        rclpy.shutdown()


class RefusesItsParameter(Node):
    def __init__(self) -> None:
        super().__init__('spin_refuses')
        raise InvalidParameterValueException('rate', -5.0, 'out of range [1.0, 500.0]')


def test_a_class_given_by_name_is_made_while_a_hidden_node_holds_the_participant():
    SEEN.clear()
    run_node(f'{__name__}:NamesAtStart', args=[])
    starting = f'_starting_{os.getpid()}'
    assert starting in SEEN['at_start'] and 'spin_probe' in SEEN['at_start']
    assert starting not in SEEN['later'] and 'spin_probe' in SEEN['later']


def test_a_class_given_itself_makes_no_hidden_node():
    SEEN.clear()
    run_node(NamesAtStart, args=[])
    assert not any(name.startswith('_starting_') for name in SEEN['at_start'])


@pytest.mark.parametrize('node_class', [RefusesItsParameter, f'{__name__}:RefusesItsParameter',
                                        'no_module_and_class'])
def test_a_refused_start_ends_with_status_2_and_one_line(node_class, capfd):
    with pytest.raises(SystemExit) as stop:
        run_node(node_class, args=[])
    assert stop.value.code == 2
    err = capfd.readouterr().err
    assert 'Traceback' not in err
    assert ('out of range' in err) if node_class != 'no_module_and_class' else \
        ('"package.module:Class"' in err)
