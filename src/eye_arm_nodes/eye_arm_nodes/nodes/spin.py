"""Run one node class in its own process: the ``main`` of every executable."""
from __future__ import annotations

import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy

from eye_arm_nodes.supervision.warm_spare import wait_if_warm_spare


def run_node(node_class, args=None) -> None:
    """Initialise rclpy, spin ``node_class()`` until shutdown, and clean up.

    Parameters
    ----------
    node_class : type
        A ``rclpy.node.Node`` subclass whose constructor takes no positional argument.
    args : list of str, optional
        Command-line arguments (``--ros-args ...``).

    Notes
    -----
    Jazzy-compatible shutdown: ``try: spin ... finally: destroy_node(); try_shutdown()``.
    One thread spins the node: rclpy's multi-threaded executor costs several times the CPU
    per callback, so a long job belongs in a worker thread awaited by a coroutine callback,
    as the neuron's training is.
    In a warm spare of a :class:`~eye_arm_nodes.supervision.process_graph.ProcessGraph` (the
    node's module and its imports are loaded by then), it first waits, without a ROS context,
    until the graph starts it
    (:func:`~eye_arm_nodes.supervision.warm_spare.wait_if_warm_spare`).
    A SIGTERM that shuts the context down while the executor or a callback is inside an rcl
    call makes that call fail (``RCLError``; likely for a node whose timer queries the graph
    often): that is the requested shutdown, so the process ends with status 0
    as after a SIGINT; an ``RCLError`` with the context still valid is a fault and propagates.
    A constructor error (e.g. a parameter value out of its range or of the wrong type, or
    one the node does not accept) is logged as one line and ends the process with status 2,
    without a traceback; any error of a constructor interrupted by a SIGINT or SIGTERM (the
    context shut down) is that shutdown, and the process ends with status 0.
    """
    wait_if_warm_spare()
    rclpy.init(args=args)
    node = None
    try:
        try:
            node = node_class()
        except Exception as exc:
            if not rclpy.ok():
                # a SIGINT or SIGTERM shut the context down while the node was being built:
                # the shutdown asked for (an import under way then fails, MuJoCo's with
                # "ImportError: initialization failed")
                return
            if isinstance(exc, (ValueError, InvalidParameterValueException,
                                InvalidParameterTypeException)):
                # e.g. a bad parameter value given at start-up
                rclpy.logging.get_logger(node_class.__name__).fatal(str(exc))
                raise SystemExit(2) from None
            raise
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except _rclpy.RCLError:
        # rclpy's SIGTERM handler shuts the context down from wherever the main thread is;
        # when that is inside the executor (making its wait set) or a callback's rcl call,
        # that call fails on the invalid context: the shutdown asked for, not a fault
        if node is None or node.context.ok():
            raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
