"""``ros2 daemon start | stop | status``."""

from __future__ import annotations

import argparse

from ros2cli_lite.errors import CliError


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``daemon`` command to the ``ros2`` parser."""
    parser = commands.add_parser('daemon', help='Various daemon related sub-commands')
    verbs = parser.add_subparsers(title='Commands', metavar='', dest='verb')
    parser.set_defaults(_help_parser=parser)

    p = verbs.add_parser('start', help="Start the daemon if it isn't running")
    p.add_argument('--debug', '-d', action='store_true', dest='daemon_debug',
                   help='Print debug messages')
    p.set_defaults(func=start_main, _help_parser=p)

    p = verbs.add_parser('status', help='Output the status of the daemon')
    p.set_defaults(func=status_main, _help_parser=p)

    p = verbs.add_parser('stop', help='Stop the daemon if it is running')
    p.set_defaults(func=stop_main, _help_parser=p)


def _checked(call: object) -> object:
    from ros2cli_lite import daemon
    try:
        daemon.domain_id()
    except ValueError as exc:
        raise CliError(str(exc)) from None
    try:
        return call()
    except RuntimeError as exc:
        raise CliError(str(exc)) from None


def start_main(args: argparse.Namespace) -> int:
    """Start the daemon of this domain (and wait until it answers, 10 s at most)."""
    from ros2cli_lite import daemon
    started = _checked(lambda: daemon.spawn(wait=10.0, debug=args.daemon_debug,
                                            empty_timeout=None))
    print('The daemon has been started' if started else 'The daemon is already running')
    return 0


def status_main(args: argparse.Namespace) -> int:
    """Say whether a daemon answers on this domain's port."""
    from ros2cli_lite import daemon
    running = _checked(daemon.is_running)
    print('The daemon is running' if running else 'The daemon is not running')
    return 0


def stop_main(args: argparse.Namespace) -> int:
    """Stop the daemon of this domain (and wait until it has, 10 s at most)."""
    from ros2cli_lite import daemon
    stopped = _checked(lambda: daemon.shutdown(wait=10.0))
    print('The daemon has been stopped' if stopped else 'The daemon is not running')
    return 0
