"""``ros2 pkg list | executables [<package>] [--full-path] | prefix <package>``."""

from __future__ import annotations

import argparse
import os

from ros2cli_lite import ament


def register(commands: argparse._SubParsersAction) -> None:
    """Add the ``pkg`` command to the ``ros2`` parser."""
    parser = commands.add_parser('pkg', help='Various package related sub-commands')
    verbs = parser.add_subparsers(title='Commands', metavar='', dest='verb')
    parser.set_defaults(_help_parser=parser)

    p = verbs.add_parser('list', help='Output a list of available packages')
    p.set_defaults(func=list_main, _help_parser=p)

    p = verbs.add_parser('executables', help='Output a list of package specific executables')
    p.add_argument('package_name', nargs='?', help='The package name')
    p.add_argument('--full-path', action='store_true',
                   help='Show the full path of each executable')
    p.set_defaults(func=executables_main, _help_parser=p)

    p = verbs.add_parser('prefix', help='Output the prefix path of a package')
    p.add_argument('package_name', help='The package name')
    p.add_argument('--share', action='store_true', help='Show share directory for the package')
    p.set_defaults(func=prefix_main, _help_parser=p)


def list_main(args: argparse.Namespace) -> int:
    """Print the package names, sorted."""
    for name in sorted(ament.get_packages()):
        print(name)
    return 0


def executables_main(args: argparse.Namespace) -> int:
    """Print ``<package> <executable>`` lines (or full paths)."""
    packages = [args.package_name] if args.package_name else sorted(ament.get_packages())
    for package in packages:
        base = ament.get_package_prefix(package) / 'lib' / package
        for path in ament.get_executables(package):
            print(str(path) if args.full_path else f'{package} {os.path.relpath(path, base)}')
    return 0


def prefix_main(args: argparse.Namespace) -> int:
    """Print the install prefix (or share folder) of a package."""
    prefix = ament.get_package_prefix(args.package_name)
    print(prefix / 'share' / args.package_name if args.share else prefix)
    return 0
