"""bringup: start the whole apprentice graph for a scenario, as separate processes.

    ros2 run eye_arm_nodes bringup [--scenario 2d|3d] [--memory-dir DIR] [--record FILE]
                                   [--respawn] [--visualize] [--sim-time]
                                   [--set NODE.PARAM=VALUE ...]

Every node runs in its own process with the scenario's parameters (``config/``); the
bringup prints a line when TINMAN's state changes - its behaviour, model, age or follow mode,
the kind of its status (not the numbers in it), its progress by a tenth, or, outside
learn and watch, its example count by ten - and stops every process cleanly on Ctrl-C or
when one dies. Unknown options are refused (``--ros-args ...`` sections are left to ROS).
With ``--respawn`` a node whose process dies is started again at once from a warm spare (a
process that has done its imports), and the graph goes on; one that dies within 3 s of its
start still stops the graph.
Then drive the apprentice with ``ros2 service call /tinman/set_behaviour ...``.
"""
from __future__ import annotations

import argparse
import logging
from pathlib import Path
import re
import sys
import tempfile

import yaml

from eye_arm_nodes.supervision.graph_spec import GraphOptions, apprentice_graph, split_ros_args
from eye_arm_nodes.supervision.process_graph import (
    GraphDied,
    ProcessGraph,
    install_signal_handlers,
)

#: Behaviours whose progress (poses done, time replayed) means something.
PROGRESSING = ('learn', 'watch', 'repeat', 'test')
_NUMBER = re.compile(r'-?\d+(?:\.\d+)?')
_COUNTED_PLURAL = re.compile(r'# (\w+?)s\b')


def status_kind(status: str) -> str:
    """A status without its numbers (and the plural they take): what kind of status it is.

    Examples
    --------
    >>> status_kind('following (open_loop), 1 command') == status_kind(
    ...     'following (open_loop), 2 commands')
    True
    >>> status_kind('watch: pose 3/97 stored, 2+1 examples')
    'watch: pose #/# stored, #+# example'
    """
    return _COUNTED_PLURAL.sub(r'# \1', _NUMBER.sub('#', status))


class StateLines:
    """Which TINMAN states are worth a line: changes, not ticks.

    Parameters
    ----------
    progress_step : float
        A progressing behaviour (learn, watch, repeat, test) gets a line each time its
        progress enters a new step of this size.
    count_step : int
        Outside learn and watch, a line each time the example count enters a new step of
        this size (examples added from outside, e.g. by the main job).

    Examples
    --------
    >>> from types import SimpleNamespace as S
    >>> lines = StateLines()
    >>> state = S(behaviour='follow', progress=0.0, age=0, n_train=88, n_test=9,
    ...           model_kind='rbf', follow_mode='open_loop', status='following, 5 commands')
    >>> lines.line(state)
    'TINMAN follow | age 0, 88+9 examples, model rbf | following, 5 commands'
    >>> state.status = 'following, 6 commands'
    >>> lines.line(state) is None
    True
    """

    def __init__(self, progress_step: float = 0.1, count_step: int = 10) -> None:
        if not 0.0 < progress_step <= 1.0 or count_step < 1:
            raise ValueError(f'progress_step must be in (0, 1] and count_step >= 1, got '
                             f'{progress_step} and {count_step}')
        self.progress_step = progress_step
        self.count_step = count_step
        self._shown: tuple | None = None

    def key(self, state) -> tuple:
        """What must change for a new line."""
        progressing = state.behaviour in PROGRESSING
        teaching = state.behaviour in ('learn', 'watch')
        return (state.behaviour, state.model_kind, state.age, state.follow_mode,
                status_kind(state.status),
                int(min(state.progress, 1.0) / self.progress_step + 1e-9) if progressing
                else None,
                None if teaching else (state.n_train + state.n_test) // self.count_step)

    def line(self, state) -> str | None:
        """The line to print for ``state`` (a TinmanState), or None when nothing changed."""
        key = self.key(state)
        if key == self._shown:
            return None
        self._shown = key
        progress = f' {100 * min(state.progress, 1.0):3.0f}%' \
            if state.behaviour in PROGRESSING else ''
        return (f'TINMAN {state.behaviour}{progress} | age {state.age}, '
                f'{state.n_train}+{state.n_test} examples, model {state.model_kind or "-"} | '
                f'{state.status}')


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
    parser.add_argument('--visualize', action='store_true',
                        help='also start arm_state_publisher: the arms\' URDF on '
                        '/robot_description and their markers for RViz or Foxglove')
    parser.add_argument('--sim-time', action='store_true',
                        help='run the graph on the simulated clock (/clock from sim_clock, '
                        'use_sim_time): as fast as the graph keeps up, or see '
                        '--real-time-factor; default: real time')
    parser.add_argument('--real-time-factor', type=float, default=0.0, metavar='F',
                        help='with --sim-time: at most F simulated seconds per wall second '
                        '(0: no limit)')
    parser.add_argument('--respawn', action='store_true',
                        help='start a node that dies again, from a warm spare')
    parser.add_argument('--set', action='append', default=[], metavar='NODE.PARAM=VALUE',
                        help='override a node parameter, e.g. tinman.n_poses=20')
    own, _ros_args = split_ros_args(list(sys.argv[1:] if argv is None else argv))
    args = parser.parse_args(own)   # a mistyped option is refused, with the usage
    try:
        overrides = parse_overrides(args.set)
        run_dir = Path(args.run_dir or tempfile.mkdtemp(prefix='apprentice-'))
        specs = apprentice_graph(GraphOptions(args.scenario, args.memory_dir, args.record,
                                              overrides, respawn=args.respawn,
                                              visualize=args.visualize,
                                              use_sim_time=args.sim_time,
                                              real_time_factor=args.real_time_factor),
                                 run_dir)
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
        from eye_arm_nodes.job.graph_client import GraphClient
        client = GraphClient('bringup_progress', use_sim_time=args.sim_time)
        lines = StateLines()

        def show_progress() -> bool:
            client.spin_for(0.2)
            if client.state is not None:
                line = lines.line(client.state)
                if line is not None:
                    print(f'[bringup] {line}', flush=True)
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
