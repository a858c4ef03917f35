# PYTHON_ARGCOMPLETE_OK
"""Entry point of the ``ros2`` command: argument parsing, dispatch and error reporting.

Every verb module registers its sub-commands on the parser; rclpy and the message
packages are imported by the verbs only after the arguments are parsed, so ``ros2 --help``
and ``ros2 pkg list`` start quickly. Errors print one line on stderr and give a non-zero
exit code; ``ros2 --debug ...`` (or ``ROS2CLI_LITE_DEBUG=1``) shows the traceback instead.
"""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sys

from ros2cli_lite import __version__, completion, interrupts
from ros2cli_lite.errors import CliError
from ros2cli_lite.helplayout import apply_ros2cli_layout
from ros2cli_lite.interrupts import Terminated

DESCRIPTION = 'ros2 is an extensible command-line tool for ROS 2.'


def build_parser() -> argparse.ArgumentParser:
    """Return the full argument parser of the ``ros2`` command.

    Returns
    -------
    argparse.ArgumentParser
        With one sub-parser per command and per verb.

    Examples
    --------
    >>> build_parser().parse_args(['pkg', 'prefix', 'std_msgs']).package_name
    'std_msgs'
    """
    from ros2cli_lite.verbs import (
        action,
        bag,
        daemon,
        doctor,
        interface,
        launch,
        node,
        param,
        pkg,
        run,
        service,
        topic,
    )
    parser = argparse.ArgumentParser(
        prog='ros2', description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument(
        '--use-python-default-buffering', action='store_true', default=False,
        help='Do not force line buffering in stdout and instead use the python default '
             'buffering, which might be affected by PYTHONUNBUFFERED/-u and depends on '
             'whatever stdout is interactive or not')
    # ros2cli_lite's own options, left out of the help to keep ros2cli's (see the README)
    parser.add_argument('--version', action='version', version=f'ros2cli_lite {__version__}',
                        help=argparse.SUPPRESS)
    parser.add_argument('--debug', action='store_true', help=argparse.SUPPRESS)
    commands = parser.add_subparsers(title='Commands', dest='command')
    for module in (action, bag, daemon, doctor, interface, launch, node, param, pkg, run,
                   service, topic):
        module.register(commands)
    apply_ros2cli_layout(parser)
    parser.set_defaults(_help_parser=parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the ``ros2`` command.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code: 0 on success, 1 on a reported error, 2 on a usage error; as
        ros2cli, the signal number on Ctrl-C (``SIGINT``, 2) and on ``SIGTERM`` (15).
        ``ros2 run`` replaces the process with the node and exits with its code.
    """
    parser = build_parser()
    completion.autocomplete(parser)      # answers a shell's <TAB> and exits, when asked
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if not args.use_python_default_buffering:
        try:
            sys.stdout.reconfigure(line_buffering=True)
        except (AttributeError, ValueError):
            pass
    debug = args.debug or os.environ.get('ROS2CLI_LITE_DEBUG', '') not in ('', '0')
    logging.basicConfig(level=logging.DEBUG if debug else logging.WARNING,
                        format='%(levelname)s %(name)s: %(message)s')
    func = getattr(args, 'func', None)
    if func is None:
        args._help_parser.print_help()
        return 0
    previous = interrupts.install()   # Ctrl-C and SIGTERM never land inside rclpy
    try:
        result = func(args)
    except CliError as exc:
        if debug:
            raise
        print(exc.message, file=sys.stderr)
        return exc.returncode
    except KeyboardInterrupt:
        return int(signal.SIGINT)
    except Terminated:
        return int(signal.SIGTERM)
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    except Exception as exc:  # noqa: BLE001 - the top level must never show a traceback
        if debug:
            raise
        print(f'Error: {type(exc).__name__}: {exc} (run with --debug for a traceback)',
              file=sys.stderr)
        return 1
    finally:
        interrupts.restore(previous)
    return int(result or 0)


if __name__ == '__main__':
    sys.exit(main())
