"""Run one node class in its own process: the ``main`` of every executable."""
from __future__ import annotations

import importlib
import os

import rclpy
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor
from rclpy.node import Node


def _load(node_class):
    """The class named ``'package.module:Class'``, imported now."""
    module, sep, name = node_class.partition(':')
    if not sep or not module or not name:
        raise ValueError(f'a node class is named as "package.module:Class", got {node_class!r}')
    return getattr(importlib.import_module(module), name)


def run_node(node_class, args=None, threads: int = 1) -> None:
    """Initialise rclpy, spin ``node_class()`` until shutdown, and clean up.

    Parameters
    ----------
    node_class : type or str
        A ``rclpy.node.Node`` subclass whose constructor takes no positional argument, or
        its name as ``'package.module:Class'``: the process then joins the ROS graph before
        it imports the module (see Notes).
    args : list of str, optional
        Command-line arguments (``--ros-args ...``).
    threads : int
        1 spins in the calling thread; more uses a multi-threaded executor (rclpy's costs
        several times the CPU per callback; a long job is better a worker thread awaited by
        a coroutine callback, as the neuron's training is).

    Notes
    -----
    Jazzy-compatible shutdown: ``try: spin ... finally: destroy_node(); try_shutdown()``.
    A constructor error (e.g. a parameter value out of its range or of the wrong type, or
    one the node does not accept) is logged as one line and ends the process with status 2,
    without a traceback.

    A class given by name is imported after a hidden node (``_starting_<pid>``, no
    parameter services, no rosout, no command-line remappings) has been created: rclpy's
    first node creates the process's DDS participant, which then discovers the other
    processes' endpoints while the module imports numpy, MuJoCo or the models (a few
    tenths of a second). The node, created in the same participant, matches them at once;
    the hidden node is destroyed once the node exists. A restarted node rejoins that much sooner:
    a new participant learns the others' endpoints in 0.1 to 0.4 s, and in 1 s or more
    when the first endpoint announcements reach it before it knows their participant.
    """
    rclpy.init(args=args)
    node = None
    early = None
    try:
        try:
            if isinstance(node_class, str):
                early = Node(f'_starting_{os.getpid()}', use_global_arguments=False,
                             start_parameter_services=False, enable_rosout=False)
                node_class = _load(node_class)
            node = node_class()
        except (ValueError, InvalidParameterValueException, InvalidParameterTypeException) \
                as exc:   # a bad parameter value given at start-up, a bad class name
            name = node_class if isinstance(node_class, str) else node_class.__name__
            rclpy.logging.get_logger(name.rpartition(':')[2]).fatal(str(exc))
            raise SystemExit(2) from None
        finally:
            if early is not None:
                early.destroy_node()
        if threads > 1:
            executor = MultiThreadedExecutor(num_threads=threads)
            executor.add_node(node)
            executor.spin()
        else:
            rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
