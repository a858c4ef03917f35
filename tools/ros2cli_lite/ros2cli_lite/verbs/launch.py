"""``ros2 launch <package> <file> [name:=value ...]``: run an XML or YAML launch file.

The real ``ros2 launch`` (ros2launch with launch and launch_ros) is not on any registry
these wheels come from. In wheel mode this verb hands the launch file to the workspace's
own runner, ``eye_arm_nodes.supervision.launch_files``, which reads the same XML and YAML
files (the tags and substitutions it accepts, and how it differs from the real launch, are
in the eye_arm_nodes OPERATIONS.md). The runner replaces this process, so Ctrl-C and
SIGTERM reach it directly and its exit code is that of ``ros2 launch``.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys

from ros2cli_lite.errors import CliError

#: The module that runs launch files in wheel mode.
RUNNER = 'eye_arm_nodes.supervision.launch_files'


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``launch`` command to the ``ros2`` parser."""
    parser = commands.add_parser(
        'launch', help='Run a launch file',
        description='Run an XML or YAML launch file of a package, or a launch file given by '
                    'its path, with name:=value launch arguments.')
    parser.add_argument('-s', '--show-args', '--show-arguments', action='store_true',
                        help='Show arguments that may be given to the launch file.')
    parser.add_argument('package_name',
                        help='Name of the ROS package which contains the launch file, or '
                             'the path of a launch file')
    parser.add_argument('launch_file_name', nargs='?',
                        help='Name of the launch file (when a package is given)')
    parser.add_argument('launch_arguments', nargs='*', metavar='name:=value',
                        help='Arguments to the launch file')
    parser.set_defaults(func=main, _help_parser=parser)


def build_command(args: argparse.Namespace) -> list[str]:
    """Return the command line that runs the launch file.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed ``launch`` arguments.

    Returns
    -------
    list of str
        ``[python, -m, RUNNER, package_or_path, [file], *arguments, [--show-args]]``.

    Examples
    --------
    >>> ns = argparse.Namespace(package_name='pkg', launch_file_name='a.launch.xml',
    ...                         launch_arguments=['x:=1'], show_args=False)
    >>> build_command(ns)[1:]
    ['-m', 'eye_arm_nodes.supervision.launch_files', 'pkg', 'a.launch.xml', 'x:=1']
    """
    command = [sys.executable, '-m', RUNNER, args.package_name]
    if args.launch_file_name is not None:
        command.append(args.launch_file_name)
    command += list(args.launch_arguments)
    if args.show_args:
        command.append('--show-args')
    return command


def main(args: argparse.Namespace) -> int:
    """Execute the runner; returns only if the exec fails."""
    try:
        found = importlib.util.find_spec(RUNNER) is not None
    except ModuleNotFoundError:
        found = False
    if not found:
        raise CliError(f'ros2 launch needs the workspace\'s launch runner ({RUNNER}), which '
                       'is not importable: source the workspace (scripts/env.sh) first')
    command = build_command(args)
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        os.execv(command[0], command)
    except OSError as exc:
        raise CliError(f"Failed to execute '{command[0]}': {exc.strerror}") from exc
    return 1  # pragma: no cover - execv does not return
