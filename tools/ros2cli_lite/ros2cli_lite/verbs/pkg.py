"""``ros2 pkg list | executables [<package>] [--full-path] | prefix <package> | xml``.

As ros2cli: ``prefix`` and ``xml`` of an unknown package say ``Package not found``,
``executables`` says ``Package '<name>' not found`` (exit 1 in both cases).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import sys
import xml.etree.ElementTree as ET

from ros2cli_lite import ament
from ros2cli_lite.errors import CliError

PACKAGE_NOT_FOUND = 'Package not found'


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

    p = verbs.add_parser('xml', help='Output the XML of the package manifest or a specific tag')
    p.add_argument('package_name', help='The package name')
    p.add_argument('-t', '--tag', help="The XML tag to output (e.g. 'version')")
    p.set_defaults(func=xml_main, _help_parser=p)


def _prefix(package_name: str) -> Path:
    try:
        return ament.get_package_prefix(package_name)
    except ament.PackageNotFoundError as exc:
        raise CliError(PACKAGE_NOT_FOUND) from exc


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
    prefix = _prefix(args.package_name)
    print(prefix / 'share' / args.package_name if args.share else prefix)
    return 0


def xml_main(args: argparse.Namespace) -> int:
    """Print a package's manifest, or the text of the elements ``--tag`` selects.

    The manifest ``share/<package>/package.xml`` is printed as parsed (no XML declaration,
    no comments), as ros2cli does.
    """
    manifest = _prefix(args.package_name) / 'share' / args.package_name / 'package.xml'
    if not manifest.is_file():
        raise CliError('Package XML manifest not found')
    try:
        tree = ET.parse(manifest)
    except ET.ParseError as exc:
        raise CliError(f'Invalid package manifest {manifest}: {exc}') from exc
    if args.tag is None:
        text = ET.tostring(tree.getroot(), encoding='unicode')
        sys.stdout.write(text if text.endswith('\n') else text + '\n')
        return 0
    try:
        elements = tree.getroot().findall(args.tag)
    except SyntaxError as exc:
        raise CliError(f'Invalid --tag {args.tag!r}: {exc}') from exc
    if not elements:
        raise CliError('XML tag not found')
    for element in elements:
        print(element.text)
    return 0
