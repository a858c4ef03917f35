"""The wait of a warm spare: a node process that has done its imports and waits to be started.

Kept apart from :mod:`eye_arm_nodes.supervision.process_graph` so that every node's ``main``
(through :func:`eye_arm_nodes.nodes.spin.run_node`) needs only this small module, not the
supervisor.
"""
from __future__ import annotations

import os
import sys

#: Set to 1 in a warm spare's environment (see :func:`wait_if_warm_spare`).
SPARE_ENV = 'EYE_ARM_NODES_WARM_SPARE'
#: The line a warm spare prints when its imports are done and it waits.
SPARE_READY = '--- warm spare ready'
#: What the graph writes to a warm spare's stdin to start it.
_SPARE_START = b'start\n'


def wait_if_warm_spare() -> None:
    """In a warm spare, wait until the graph starts it; elsewhere return at once.

    A :class:`ProcessGraph` starts a node's warm spare with ``EYE_ARM_NODES_WARM_SPARE=1``
    and its stdin on a pipe. Call this after the imports and before anything else (no ROS
    context may exist yet: a spare must be invisible to the graph). It prints
    :data:`SPARE_READY`, then blocks until a line arrives on stdin.

    Raises
    ------
    SystemExit
        With status 0 when stdin closes (or SIGINT comes) before the start line: the graph
        stopped, or no longer needs this spare.
    """
    if os.environ.pop(SPARE_ENV, None) != '1':
        return
    print(SPARE_READY, flush=True)
    try:
        line = sys.stdin.buffer.readline()
    except KeyboardInterrupt:
        line = b''
    if line != _SPARE_START:
        raise SystemExit(0)
