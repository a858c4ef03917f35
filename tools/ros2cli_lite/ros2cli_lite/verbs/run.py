"""``ros2 run <package> <executable> [args]``: replace this process with the executable."""

from __future__ import annotations

import argparse
import os
import shlex
import sys

from ros2cli_lite import ament
from ros2cli_lite.errors import CliError


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``run`` command to the ``ros2`` parser."""
    parser = commands.add_parser(
        'run', help='Run a package specific executable',
        description='Run a package specific executable. The executable replaces this '
                    'process, so signals (Ctrl-C, SIGTERM) reach it directly and its exit '
                    'code is the exit code of `ros2 run`.')
    parser.add_argument(
        '--prefix', metavar='PREFIX',
        help='Prefix command, which should go before the executable. Command must be '
             'wrapped in quotes if it contains spaces (e.g. --prefix "gdb -ex run --args").')
    parser.add_argument('package_name', help='Name of the ROS package')
    parser.add_argument('executable_name', help='Name of the executable')
    parser.add_argument(
        'argv', nargs=argparse.REMAINDER,
        help='Pass arbitrary arguments to the executable (e.g. --ros-args -p a:=1 -r x:=y)')
    parser.set_defaults(func=main, _help_parser=parser)


def build_command(args: argparse.Namespace) -> list[str]:
    """Return the command line ``ros2 run`` executes.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed ``run`` arguments.

    Returns
    -------
    list of str
        ``[*prefix, executable_path, *argv]``.

    Raises
    ------
    CliError
        For an unknown package or executable, or an unparsable ``--prefix``.
    """
    path = ament.find_executable(args.package_name, args.executable_name)
    try:
        prefix = shlex.split(args.prefix) if args.prefix else []
    except ValueError as exc:
        raise CliError(f'Invalid --prefix {args.prefix!r}: {exc}') from exc
    return [*prefix, str(path), *args.argv]


def main(args: argparse.Namespace) -> int:
    """Execute the command; returns only if the exec fails."""
    command = build_command(args)
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        os.execvp(command[0], command)
    except OSError as exc:
        raise CliError(f"Failed to execute '{command[0]}': {exc.strerror}") from exc
    return 1  # pragma: no cover - execvp does not return
