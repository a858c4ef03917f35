"""run_node: the executables' main."""
from __future__ import annotations

import os

import pytest
from rclpy.exceptions import InvalidParameterValueException
from rclpy.node import Node

from eye_arm_nodes.nodes.spin import run_node

os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 80))
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')


class RefusesItsParameter(Node):
    def __init__(self) -> None:
        super().__init__('spin_refuses')
        raise InvalidParameterValueException('rate', -5.0, 'out of range [1.0, 500.0]')


def test_a_refused_start_ends_with_status_2_and_one_line(capfd):
    with pytest.raises(SystemExit) as stop:
        run_node(RefusesItsParameter, args=[])
    assert stop.value.code == 2
    err = capfd.readouterr().err
    assert 'Traceback' not in err and 'out of range' in err
