"""``ros2 interface list | packages | package | show | proto``.

As ros2cli, an unknown package is reported as ``Unknown package '<name>'`` (exit 1).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import functools
from typing import Any

from ros2cli_lite import ament, interfaces
from ros2cli_lite.errors import CliError


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``interface`` command to the ``ros2`` parser."""
    parser = commands.add_parser('interface', help='Show information about ROS interfaces')
    verbs = parser.add_subparsers(title='Commands', metavar='', dest='verb')
    parser.set_defaults(_help_parser=parser)

    p = verbs.add_parser('list', help='List all interface types available')
    group = p.add_mutually_exclusive_group()
    group.add_argument('-m', '--only-msgs', action='store_true',
                       help='Print out only the messages')
    group.add_argument('-s', '--only-srvs', action='store_true',
                       help='Print out only the services')
    group.add_argument('-a', '--only-actions', action='store_true',
                       help='Print out only the actions')
    p.set_defaults(func=list_main, _help_parser=p)

    p = verbs.add_parser('packages', help='Output a list of packages that provide interfaces')
    group = p.add_mutually_exclusive_group()
    group.add_argument('-m', '--only-msgs', action='store_true',
                       help='Only list packages that generate messages')
    group.add_argument('-s', '--only-srvs', action='store_true',
                       help='Only list packages that generate services')
    group.add_argument('-a', '--only-actions', action='store_true',
                       help='Only list packages that generate actions')
    p.set_defaults(func=packages_main, _help_parser=p)

    p = verbs.add_parser('package', help='Output a list of available interface types within '
                                          'one package')
    p.add_argument('-m', '--only-msgs', action='store_true',
                   help='Print out only the message types')
    p.add_argument('-s', '--only-srvs', action='store_true',
                   help='Print out only the service types')
    p.add_argument('-a', '--only-actions', action='store_true',
                   help='Print out only the action types')
    p.add_argument('package_name', help="Name of the ROS package (e.g. 'example_interfaces')")
    p.set_defaults(func=package_main, _help_parser=p)

    p = verbs.add_parser('show', help='Output the interface definition')
    group = p.add_mutually_exclusive_group()
    group.add_argument('--all-comments', action='store_true',
                       help='Show all comments, including for nested interface definitions')
    group.add_argument('--no-comments', action='store_true',
                       help='Show no comments or whitespace')
    p.add_argument('type', action=_TypeOrStdin,
                   help="Show an interface definition (e.g. 'std_msgs/msg/String'). Passing "
                        "'-' reads the argument from stdin (e.g. 'ros2 topic type /chatter | "
                        "ros2 interface show -').")
    p.set_defaults(func=show_main, _help_parser=p)

    p = verbs.add_parser('proto', help='Output an interface prototype')
    p.add_argument('type', help="Show an interface definition (e.g. 'std_msgs/msg/String')")
    p.add_argument('--no-quotes', action='store_true',
                   help='if true output has no outer quotes.')
    p.set_defaults(func=proto_main, _help_parser=p)


class _TypeOrStdin(argparse.Action):
    """Store the type name; ``-`` reads it from the first line of a standard input pipe."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        import sys
        if values == '-':
            if sys.stdin.isatty():
                parser.error('expected stdin pipe')
            values = sys.stdin.readline().strip()
        if not values:
            parser.error('the passed value is empty')
        setattr(namespace, self.dest, values)


def _unknown_package_as_ros2cli(func: Callable[[argparse.Namespace], int]
                                ) -> Callable[[argparse.Namespace], int]:
    """Report a missing package with ros2interface's words."""
    @functools.wraps(func)
    def wrapper(args: argparse.Namespace) -> int:
        try:
            return func(args)
        except ament.PackageNotFoundError as exc:
            raise CliError(f"Unknown package '{exc.package_name}'") from exc
    return wrapper


def _kinds(args: argparse.Namespace) -> tuple[str, ...]:
    if args.only_msgs:
        return ('msg',)
    if args.only_srvs:
        return ('srv',)
    if args.only_actions:
        return ('action',)
    return ament.INTERFACE_KINDS


def _all_interfaces() -> dict[str, dict[str, list[str]]]:
    return {pkg: ament.get_interfaces(pkg)
            for pkg in sorted(ament.get_resources('rosidl_interfaces'))}


def list_main(args: argparse.Namespace) -> int:
    """Print ``Messages:``, ``Services:`` and ``Actions:`` with indented type names."""
    titles = {'msg': 'Messages:', 'srv': 'Services:', 'action': 'Actions:'}
    everything = _all_interfaces()
    for kind in _kinds(args):
        print(titles[kind])
        for pkg, by_kind in everything.items():
            for name in by_kind[kind]:
                print(f'    {pkg}/{kind}/{name}')
    return 0


def packages_main(args: argparse.Namespace) -> int:
    """Print the packages that provide interfaces (of a kind)."""
    kinds = _kinds(args)
    for pkg, by_kind in _all_interfaces().items():
        if any(by_kind[k] for k in kinds):
            print(pkg)
    return 0


@_unknown_package_as_ros2cli
def package_main(args: argparse.Namespace) -> int:
    """Print the interface types of one package (``-m/-s/-a``: of those kinds, combinable)."""
    ament.get_package_prefix(args.package_name)
    by_kind = ament.get_interfaces(args.package_name)
    chosen = [k for k, flag in (('msg', args.only_msgs), ('srv', args.only_srvs),
                                ('action', args.only_actions)) if flag]
    if chosen:
        lines = [f'{args.package_name}/{k}/{n}' for k in chosen for n in by_kind[k]]
    else:
        lines = sorted(f'{args.package_name}/{k}/{n}' for k, names in by_kind.items()
                       for n in names)
    for line in lines:
        print(line)
    return 0


@_unknown_package_as_ros2cli
def show_main(args: argparse.Namespace) -> int:
    """Print an interface definition with nested types expanded."""
    lines = interfaces.show_lines(
        args.type, show_comments=args.all_comments or not args.no_comments,
        show_nested_comments=args.all_comments)
    for line in lines:
        print(line)
    return 0


def prototype(type_name: str) -> str:
    r"""The YAML of a default-constructed interface (a service's request, an action's goal).

    Parameters
    ----------
    type_name : str
        ``pkg/msg|srv|action/Name`` or ``pkg/Name``.

    Returns
    -------
    str
        The YAML text, with a final newline.

    Examples
    --------
    >>> prototype('std_srvs/srv/SetBool')
    'data: false\n'
    """
    from ros2cli_lite import msgconv
    package, kind, name, _path = interfaces.resolve_interface(type_name)
    cls: Any = msgconv.import_type(f'{package}/{kind}/{name}', kind)
    instance = {'msg': cls, 'srv': getattr(cls, 'Request', None),
                'action': getattr(cls, 'Goal', None)}[kind]()
    return msgconv.message_to_yaml(instance, msgconv.YamlOptions(truncate_length=None))


@_unknown_package_as_ros2cli
def proto_main(args: argparse.Namespace) -> int:
    """Print the prototype YAML of an interface, in double quotes unless ``--no-quotes``."""
    text = prototype(args.type)
    print(text if args.no_quotes else f'"{text}"')
    return 0
