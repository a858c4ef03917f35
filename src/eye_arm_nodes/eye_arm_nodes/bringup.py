"""bringup: start the whole apprentice graph for a scenario, as separate processes.

    ros2 run eye_arm_nodes bringup [--scenario 2d|3d] [--memory-dir DIR] [--record FILE]
                                   [--respawn] [--set NODE.PARAM=VALUE ...]

Every node runs in its own process with the scenario's parameters (``config/``); the
bringup prints a line each time TINMAN's behaviour, progress or status changes, and stops
every process cleanly on Ctrl-C or when one dies. With ``--respawn`` a node whose process
dies is started again at once from a warm spare (a process that has done its imports), and
the graph goes on; one that dies within 3 s of its start still stops the graph.
Then drive the apprentice with ``ros2 service call /tinman/set_behaviour ...``.
"""
from __future__ import annotations

import argparse
import logging
from pathlib import Path
import sys
import tempfile

import yaml

from eye_arm_nodes.graph import GraphOptions, apprentice_graph
from eye_arm_nodes.process_graph import GraphDied, ProcessGraph, install_signal_handlers


def parse_overrides(items: list[str]) -> dict:
    """``['tinman.n_poses=20']`` -> ``{'tinman': {'n_poses': 20}}`` (values parsed as YAML)."""
    overrides: dict = {}
    for item in items:
        key, sep, value = item.partition('=')
        node, dot, name = key.partition('.')
        if not sep or not dot or not node or not name:
            raise ValueError(f'--set takes NODE.PARAM=VALUE, got {item!r}')
        overrides.setdefault(node, {})[name] = yaml.safe_load(value)
    return overrides


def main(argv=None) -> None:
    """Bring the graph up and supervise it until Ctrl-C or a node dies."""
    parser = argparse.ArgumentParser(prog='bringup', description=__doc__.split('\n\n')[0])
    parser.add_argument('--scenario', choices=('2d', '3d'), default='2d')
    parser.add_argument('--memory-dir', default='', help='TINMAN\'s memory directory')
    parser.add_argument('--record', default='', help='MCAP file to record the run to')
    parser.add_argument('--run-dir', default='', help='logs and parameters (default: a tmp dir)')
    parser.add_argument('--respawn', action='store_true',
                        help='start a node that dies again, from a warm spare')
    parser.add_argument('--set', action='append', default=[], metavar='NODE.PARAM=VALUE',
                        help='override a node parameter, e.g. tinman.n_poses=20')
    args, _ros_args = parser.parse_known_args(sys.argv[1:] if argv is None else argv)
    try:
        overrides = parse_overrides(args.set)
        run_dir = Path(args.run_dir or tempfile.mkdtemp(prefix='apprentice-'))
        specs = apprentice_graph(GraphOptions(args.scenario, args.memory_dir, args.record,
                                              overrides, respawn=args.respawn), run_dir)
    except ValueError as exc:
        print(f'bringup: {exc}', file=sys.stderr)
        sys.exit(2)
    # the supervisor says what it does: starts, respawns, ports held, segments removed
    logging.basicConfig(level=logging.INFO, format='[bringup] %(message)s')
    graph = ProcessGraph(specs, log_dir=run_dir / 'logs')
    install_signal_handlers(graph)
    print(f'[bringup] {args.scenario} graph: ' + ', '.join(s.name for s in specs)
          + f'; logs in {run_dir / "logs"}', flush=True)
    status = 0
    client = None
    try:
        graph.start()
        from eye_arm_nodes.graph_client import GraphClient
        client = GraphClient('bringup_progress')
        shown = ['']

        def show_progress() -> bool:
            client.spin_for(0.2)
            state = client.state
            if state is not None:
                line = (f'[bringup] TINMAN {state.behaviour} {100 * state.progress:3.0f}% | '
                        f'age {state.age}, {state.n_train}+{state.n_test} examples, '
                        f'model {state.model_kind or "-"} | {state.status}')
                if line != shown[0]:
                    print(line, flush=True)
                    shown[0] = line
            return False

        graph.run_until(show_progress, timeout=float('inf'))
    except GraphDied as exc:
        print(f'[bringup] {exc}; stopping the graph', file=sys.stderr, flush=True)
        status = 1
    finally:
        if client is not None:
            client.close()
        graph.stop()
    sys.exit(status)
