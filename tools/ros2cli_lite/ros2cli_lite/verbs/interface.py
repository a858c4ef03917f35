"""``ros2 interface list | packages | package | show``."""

from __future__ import annotations

import argparse

from ros2cli_lite import ament, interfaces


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
    p.add_argument('package_name', help="Name of the ROS package (e.g. 'example_interfaces')")
    p.set_defaults(func=package_main, _help_parser=p)

    p = verbs.add_parser('show', help='Output the interface definition')
    group = p.add_mutually_exclusive_group()
    group.add_argument('--all-comments', action='store_true',
                       help='Show all comments, including for nested interface definitions')
    group.add_argument('--no-comments', action='store_true',
                       help='Show no comments or whitespace')
    p.add_argument('type', help="Show an interface definition (e.g. 'std_msgs/msg/String')")
    p.set_defaults(func=show_main, _help_parser=p)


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


def package_main(args: argparse.Namespace) -> int:
    """Print the interface types of one package."""
    ament.get_package_prefix(args.package_name)
    by_kind = ament.get_interfaces(args.package_name)
    for line in sorted(f'{args.package_name}/{k}/{n}' for k, names in by_kind.items()
                       for n in names):
        print(line)
    return 0


def show_main(args: argparse.Namespace) -> int:
    """Print an interface definition with nested types expanded."""
    lines = interfaces.show_lines(
        args.type, show_comments=args.all_comments or not args.no_comments,
        show_nested_comments=args.all_comments)
    for line in lines:
        print(line)
    return 0
