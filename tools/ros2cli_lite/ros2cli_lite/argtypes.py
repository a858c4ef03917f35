"""Argument types and shared options of the ``ros2`` verbs."""

from __future__ import annotations

import argparse


def positive_float(text: str) -> float:
    """Argparse type: a float > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected a positive number, got {text!r}') from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f'expected a positive number, got {text!r}')
    return value


def nonnegative_float(text: str) -> float:
    """Argparse type: a float >= 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected a number >= 0, got {text!r}') from None
    if not value >= 0:
        raise argparse.ArgumentTypeError(f'expected a number >= 0, got {text!r}')
    return value


def positive_int(text: str) -> int:
    """Argparse type: an int > 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected a positive integer, got {text!r}') from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f'expected a positive integer, got {text!r}')
    return value


def nonnegative_int(text: str) -> int:
    """Argparse type: an int >= 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected an integer >= 0, got {text!r}') from None
    if value < 0:
        raise argparse.ArgumentTypeError(f'expected an integer >= 0, got {text!r}')
    return value


#: Elements of an array, bytes or string printed before ``...`` (ros2cli's default).
DEFAULT_TRUNCATE_LENGTH = 128


def add_print_arguments(p: argparse.ArgumentParser) -> None:
    """The message-printing options of ``topic echo`` and ``service echo`` (as ros2cli's)."""
    p.add_argument('--full-length', '-f', action='store_true',
                   help="Output all elements for arrays, bytes, and string with a length > "
                        "'--truncate-length', by default they are truncated after "
                        "'--truncate-length' elements with '...'")
    p.add_argument('--truncate-length', '-l', type=nonnegative_int,
                   default=DEFAULT_TRUNCATE_LENGTH,
                   help='The length to truncate arrays, bytes, and string to '
                        f'(default: {DEFAULT_TRUNCATE_LENGTH})')
    p.add_argument('--no-arr', action='store_true', help="Don't print array fields of messages")
    p.add_argument('--no-str', action='store_true', help="Don't print string fields of messages")
    p.add_argument('--flow-style', action='store_true',
                   help='Print collections in the block style (not available with csv format)')


def add_discovery_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--spin-time`` and ``--no-daemon``, as ros2cli's graph verbs have them."""
    from ros2cli_lite.session import DEFAULT_SPIN_TIME
    parser.add_argument(
        '--spin-time', type=nonnegative_float, default=DEFAULT_SPIN_TIME, metavar='SECONDS',
        help='Spin time in seconds to wait for discovery (only applies when not using an '
             'already running daemon) (default: %(default)s)')
    parser.add_argument(
        '--no-daemon', action='store_true',
        help='Do not spawn nor use an already running daemon')


def discovery_from_args(args: argparse.Namespace) -> object:
    """Build the :class:`~ros2cli_lite.session.DiscoveryConfig` of a parsed command."""
    from ros2cli_lite.session import DEFAULT_LOOKUP_TIMEOUT, DEFAULT_SPIN_TIME, DiscoveryConfig
    spin = getattr(args, 'spin_time', DEFAULT_SPIN_TIME)
    return DiscoveryConfig(spin_time=spin, max_time=max(3.0, 2 * spin),
                           lookup_timeout=max(DEFAULT_LOOKUP_TIMEOUT, spin))
