"""run_node: the executables' main."""
from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time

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


def signalled(program: str, first_line: str, after: float, how: int,
              timeout: float) -> tuple[int, str]:
    """Run ``program``; once it printed ``first_line``, wait ``after`` s and send ``how``.

    Returns its exit status and the rest of its output (it is killed if it outlives
    ``timeout``).
    """
    proc = subprocess.Popen([sys.executable, '-c', program], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        assert proc.stdout.readline().strip() == first_line
        time.sleep(after)
        proc.send_signal(how)
        out, _ = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return proc.returncode, out


# a node whose timer is inside rcl graph queries most of the time: a SIGTERM then often shuts
# the context down in the middle of one, or of the executor's wait-set set-up
GRAPH_QUERIES = '''
from rclpy.node import Node
from eye_arm_nodes.nodes.spin import run_node


class QueriesTheGraph(Node):
    def __init__(self):
        super().__init__('spin_queries_the_graph')
        self.create_timer(0.001, self.query)
        print('ready', flush=True)

    def query(self):
        for _ in range(20):
            self.get_topic_names_and_types()
            self.get_publishers_info_by_topic('/nobody')


run_node(QueriesTheGraph, args=[])
'''


@pytest.mark.parametrize('how', [signal.SIGTERM, signal.SIGINT], ids=['sigterm', 'sigint'])
def test_a_signal_in_the_middle_of_an_rcl_call_ends_with_status_0(how):
    """Eight starts, each stopped by the signal at a random moment of its busy spin: every
    one ends with status 0 and no traceback, as a node stopped by its launch should."""
    rng = random.Random(7)
    for attempt in range(8):
        returncode, out = signalled(GRAPH_QUERIES, 'ready', rng.uniform(0.1, 0.5), how, 60.0)
        assert (returncode, 'Traceback' in out) == (0, False), (attempt, out[-2000:])


# a node whose construction is stopped by the signal inside an import of a C extension, which
# then fails with ImportError (MuJoCo's: "initialization failed") instead of the interrupt
INTERRUPTED_BUILD = '''
import time
from rclpy.node import Node
from eye_arm_nodes.nodes.spin import run_node


class BuildsSlowly(Node):
    def __init__(self):
        super().__init__('spin_builds_slowly')
        print('building', flush=True)
        try:
            for _ in range(300):   # SIGTERM: rclpy shuts the context down, no interrupt
                if not self.context.ok():
                    raise ImportError('initialization failed')
                time.sleep(0.1)
        except KeyboardInterrupt:
            raise ImportError('initialization failed') from None


run_node(BuildsSlowly, args=[])
'''


@pytest.mark.parametrize('how', [signal.SIGTERM, signal.SIGINT], ids=['sigterm', 'sigint'])
def test_a_signal_while_the_node_is_built_ends_with_status_0(how):
    returncode, out = signalled(INTERRUPTED_BUILD, 'building', 0.2, how, 20.0)
    assert (returncode, 'Traceback' in out) == (0, False), out[-2000:]
