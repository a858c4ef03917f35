"""Run one node class in its own process: the ``main`` of every executable."""
from __future__ import annotations

import rclpy
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor


def run_node(node_class, args=None, threads: int = 1) -> None:
    """Initialise rclpy, spin ``node_class()`` until shutdown, and clean up.

    Parameters
    ----------
    node_class : type
        A ``rclpy.node.Node`` subclass whose constructor takes no positional argument.
    args : list of str, optional
        Command-line arguments (``--ros-args ...``).
    threads : int
        1 spins in the calling thread; more uses a multi-threaded executor (rclpy's costs
        several times the CPU per callback; a long job is better a worker thread awaited by
        a coroutine callback, as the neuron's training is).

    Notes
    -----
    Jazzy-compatible shutdown: ``try: spin ... finally: destroy_node(); try_shutdown()``.
    A constructor error (e.g. a parameter value that is not accepted) is logged as one line
    and ends the process with status 2, without a traceback.
    """
    rclpy.init(args=args)
    node = None
    try:
        try:
            node = node_class()
        except ValueError as exc:
            rclpy.logging.get_logger(node_class.__name__).fatal(str(exc))
            raise SystemExit(2) from None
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
