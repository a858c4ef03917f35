"""experiments: run the chapter-6 experiments of the thesis and write one report.

    ros2 run eye_arm_nodes experiments [--only NAME[,NAME]] [--quick] [--out DIR]

Each experiment is seeded and reproducible; the report (``report.md``, PNGs and
``figures.json`` with every number of the report) goes to ``--out`` (default
``reports/experiments-<UTC time>`` under ``$APPRENTICE_ROOT`` or the current folder). While
it runs, a status line shows what is being done (rewritten every second on a terminal, a
new line every 10 s otherwise); the total wall time is printed at the end.
"""
from __future__ import annotations

import argparse
from datetime import datetime, timezone
import importlib
import logging
import os
from pathlib import Path
import shlex
import sys
import time

# One BLAS thread, set before numpy is first imported: the experiments multiply small
# matrices (a few hundred rows, at most a few thousand columns), where a multi-threaded
# OpenBLAS on two shared cores is several times slower than one thread.  A value set by the
# user is kept.
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

from eye_arm_nodes.experiments.data import ExperimentConfig  # noqa: E402
from eye_arm_nodes.experiments.progress import Heartbeat  # noqa: E402

#: Experiment names in report order, with their modules.
EXPERIMENTS = {
    'classic_vs_fuzzy': 'eye_arm_nodes.experiments.classic_vs_fuzzy',
    'coat': 'eye_arm_nodes.experiments.coat',
    'resolution': 'eye_arm_nodes.experiments.resolution',
    'appearance': 'eye_arm_nodes.experiments.appearance',
    'structured_noise': 'eye_arm_nodes.experiments.structured_noise',
    'three_d': 'eye_arm_nodes.experiments.three_d',
    'live_follow': 'eye_arm_nodes.experiments.live_follow',
    'pose_plans': 'eye_arm_nodes.experiments.pose_plans',
    'self_taught': 'eye_arm_nodes.experiments.self_taught',
    'self_taught_2d': 'eye_arm_nodes.experiments.self_taught_2d',
    'generalise_2d': 'eye_arm_nodes.experiments.generalise_2d',
}
#: Long sweeps, run only when ``--only`` names them: ``generalise_2d`` teaches 27 sessions
#: (3 plans x 3 budgets x 3 seeds) to ten candidates with nested CV, many times the rest.
LONG_EXPERIMENTS = ('generalise_2d',)


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Parse the command line.

    Parameters
    ----------
    argv : list of str
        Arguments without the program name.

    Returns
    -------
    argparse.Namespace
        ``only`` (list of names), ``quick``, ``out``, ``seed``, ``epochs``.
    """
    parser = argparse.ArgumentParser(prog='experiments', description=__doc__.split('\n\n')[0])
    parser.add_argument('--only', default='',
                        help='comma-separated experiments to run (default: all but the '
                             'long ' + ', '.join(LONG_EXPERIMENTS) + '): '
                             + ', '.join(EXPERIMENTS))
    parser.add_argument('--quick', action='store_true',
                        help='few poses and epochs (for tests; verdicts not meaningful)')
    parser.add_argument('--out', default='', help='output folder')
    parser.add_argument('--seed', type=int, default=0, help='seed of poses and errors')
    parser.add_argument('--epochs', type=int, default=8000,
                        help='batch epochs of the classic model (thesis: 8000)')
    # ROS arguments (``--ros-args ...``, as ``ros2 run`` may append) are not ours; anything
    # else unknown is an error, not silently ignored
    own = argv[:argv.index('--ros-args')] if '--ros-args' in argv else argv
    args = parser.parse_args(own)
    names = [n.strip() for n in args.only.split(',') if n.strip()] or \
        [n for n in EXPERIMENTS if n not in LONG_EXPERIMENTS]
    unknown = [n for n in names if n not in EXPERIMENTS]
    if unknown:
        parser.error(f'unknown experiment(s) {unknown}; accepted: {", ".join(EXPERIMENTS)}')
    args.only = names
    return args


def default_out() -> Path:
    """``reports/experiments-<UTC time>`` under ``$APPRENTICE_ROOT`` (or the cwd)."""
    root = Path(os.environ.get('APPRENTICE_ROOT', '.'))
    return root / 'reports' / datetime.now(timezone.utc).strftime('experiments-%Y%m%d-%H%M%S')


def main(argv: list[str] | None = None) -> int:
    """Run the selected experiments and write the report.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status (0 on success).
    """
    from eye_arm_nodes.experiments.report import write_report

    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format='%(levelname)s %(name)s: %(message)s')
    cfg = ExperimentConfig(quick=args.quick, seed=args.seed, classic_epochs=args.epochs)
    out = Path(args.out) if args.out else default_out()
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    results = []
    beat = Heartbeat(sys.stdout)
    beat.run_in_thread()
    try:
        for i, name in enumerate(args.only, 1):
            beat.say(f'[experiments] {i}/{len(args.only)} {name} ...')
            beat.begin(f'{i}/{len(args.only)} {name}')
            module = importlib.import_module(EXPERIMENTS[name])
            result = module.run(cfg, out)
            results.append(result)
            verdicts = ', '.join(c['agree'] for c in result.claims)
            beat.say(f'[experiments] {name} done in {result.seconds:.1f} s: {verdicts}')
    finally:
        beat.stop()
    total = time.monotonic() - t0
    command = 'experiments ' + shlex.join(argv)
    report, figures = write_report(results, cfg, out, command.strip(), total)
    print(f'[experiments] report: {report}')
    print(f'[experiments] figures: {figures}')
    print(f'[experiments] total wall time {total:.1f} s')
    return 0


if __name__ == '__main__':  # pragma: no cover
    sys.exit(main())
