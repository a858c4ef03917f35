"""Read the ament resource index: packages, their prefixes, executables and interfaces.

The index lives under ``<prefix>/share/ament_index/resource_index/<resource_type>/`` for
every prefix in ``AMENT_PREFIX_PATH``. Wheels of ROS 2 install their packages into the
Python prefix (the venv), so that prefix is searched last when it holds an index and is not
already listed: ``ros2 interface show std_msgs/msg/String`` then works in a plain venv.
"""

from __future__ import annotations

import os
from pathlib import Path
import sys

from ros2cli_lite.errors import CliError

RESOURCE_INDEX = Path('share', 'ament_index', 'resource_index')
INTERFACE_KINDS = ('msg', 'srv', 'action')


class PackageNotFoundError(CliError):
    """The package is not registered in any prefix of the ament index."""

    def __init__(self, package_name: str) -> None:
        super().__init__(f"Package '{package_name}' not found")
        self.package_name = package_name


def get_prefixes(env: dict[str, str] | None = None) -> list[Path]:
    """Return the ament prefixes to search, in priority order.

    Parameters
    ----------
    env : dict of str to str, optional
        The environment to read ``AMENT_PREFIX_PATH`` from (default ``os.environ``).

    Returns
    -------
    list of pathlib.Path
        The prefixes of ``AMENT_PREFIX_PATH`` (empty entries dropped, duplicates removed),
        then ``sys.prefix`` when it holds a resource index and is not listed yet.

    Examples
    --------
    >>> [str(p) for p in get_prefixes({'AMENT_PREFIX_PATH': '/a:/b'})][:2]
    ['/a', '/b']
    """
    environ = os.environ if env is None else env
    prefixes: list[Path] = []
    for part in environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if part and Path(part) not in prefixes:
            prefixes.append(Path(part))
    own = Path(sys.prefix)
    if own not in prefixes and (own / RESOURCE_INDEX).is_dir():
        prefixes.append(own)
    return prefixes


def get_resources(resource_type: str, prefixes: list[Path] | None = None) -> dict[str, Path]:
    """Return every resource of a type with the prefix that provides it.

    Parameters
    ----------
    resource_type : str
        A folder name under the resource index, e.g. ``'packages'``.
    prefixes : list of pathlib.Path, optional
        The prefixes to search (default :func:`get_prefixes`).

    Returns
    -------
    dict of str to pathlib.Path
        Resource name to prefix; the first prefix in the list wins, as in ament.

    Examples
    --------
    >>> get_resources('packages', prefixes=[])
    {}
    """
    if not resource_type or '/' in resource_type:
        raise ValueError(f'resource_type must be a plain folder name, got {resource_type!r}')
    found: dict[str, Path] = {}
    for prefix in get_prefixes() if prefixes is None else prefixes:
        folder = prefix / RESOURCE_INDEX / resource_type
        if not folder.is_dir():
            continue
        for entry in sorted(folder.iterdir()):
            if entry.name.startswith('.') or not entry.is_file():
                continue
            found.setdefault(entry.name, prefix)
    return found


def get_packages(prefixes: list[Path] | None = None) -> dict[str, Path]:
    """Return all packages of the index with their prefixes.

    Parameters
    ----------
    prefixes : list of pathlib.Path, optional
        The prefixes to search (default :func:`get_prefixes`).

    Returns
    -------
    dict of str to pathlib.Path
        Package name to install prefix.

    Examples
    --------
    >>> get_packages(prefixes=[])
    {}
    """
    return get_resources('packages', prefixes)


def get_package_prefix(package_name: str, prefixes: list[Path] | None = None) -> Path:
    """Return the install prefix of a package.

    Parameters
    ----------
    package_name : str
        The package name.
    prefixes : list of pathlib.Path, optional
        The prefixes to search (default :func:`get_prefixes`).

    Returns
    -------
    pathlib.Path
        The prefix whose index registers the package.

    Raises
    ------
    PackageNotFoundError
        When no prefix registers the package.

    Examples
    --------
    >>> get_package_prefix('no_such_pkg', prefixes=[])
    Traceback (most recent call last):
    ...
    ros2cli_lite.ament.PackageNotFoundError: Package 'no_such_pkg' not found
    """
    packages = get_packages(prefixes)
    if package_name not in packages:
        raise PackageNotFoundError(package_name)
    return packages[package_name]


def get_executables(package_name: str, prefixes: list[Path] | None = None) -> list[Path]:
    """Return the executables a package installs under ``<prefix>/lib/<package>/``.

    Parameters
    ----------
    package_name : str
        The package name.
    prefixes : list of pathlib.Path, optional
        The prefixes to search (default :func:`get_prefixes`).

    Returns
    -------
    list of pathlib.Path
        Executable regular files, sorted, walking sub-folders that do not start with '.'.

    Raises
    ------
    PackageNotFoundError
        When no prefix registers the package.

    Examples
    --------
    >>> get_executables('no_such_pkg', prefixes=[])
    Traceback (most recent call last):
    ...
    ros2cli_lite.ament.PackageNotFoundError: Package 'no_such_pkg' not found
    """
    base = get_package_prefix(package_name, prefixes) / 'lib' / package_name
    paths: list[Path] = []
    for dirpath, dirnames, filenames in os.walk(base):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith('.'))
        for filename in sorted(filenames):
            path = Path(dirpath, filename)
            if path.is_file() and os.access(path, os.X_OK):
                paths.append(path)
    return paths


def find_executable(
    package_name: str, executable_name: str, prefixes: list[Path] | None = None
) -> Path:
    """Return the path of one executable of a package, as ``ros2 run`` resolves it.

    Parameters
    ----------
    package_name : str
        The package name.
    executable_name : str
        The file name of the executable.
    prefixes : list of pathlib.Path, optional
        The prefixes to search (default :func:`get_prefixes`).

    Returns
    -------
    pathlib.Path
        The single executable with that file name.

    Raises
    ------
    PackageNotFoundError
        When no prefix registers the package.
    CliError
        When the package has no such executable (listing those it has), or several.

    Examples
    --------
    >>> find_executable('no_such_pkg', 'talker', prefixes=[])
    Traceback (most recent call last):
    ...
    ros2cli_lite.ament.PackageNotFoundError: Package 'no_such_pkg' not found
    """
    executables = get_executables(package_name, prefixes)
    matches = [p for p in executables if p.name == executable_name]
    if not matches:
        names = ', '.join(sorted({p.name for p in executables})) or 'none'
        raise CliError(
            f"No executable found: package '{package_name}' has no executable "
            f"'{executable_name}' (it has: {names})")
    if len(matches) > 1:
        raise CliError('Multiple executables found:' + ''.join(f'\n- {p}' for p in matches))
    return matches[0]


def get_interfaces(
    package_name: str, prefixes: list[Path] | None = None
) -> dict[str, list[str]]:
    """Return the interfaces a package registers, by kind.

    Parameters
    ----------
    package_name : str
        The package name.
    prefixes : list of pathlib.Path, optional
        The prefixes to search (default :func:`get_prefixes`).

    Returns
    -------
    dict of str to list of str
        ``{'msg': [...], 'srv': [...], 'action': [...]}`` with interface names such as
        ``'String'``, sorted and without duplicates (the index lists ``.idl`` and ``.msg``).

    Examples
    --------
    >>> get_interfaces('no_such_pkg', prefixes=[])
    {'msg': [], 'srv': [], 'action': []}
    """
    result: dict[str, set[str]] = {kind: set() for kind in INTERFACE_KINDS}
    owners = get_resources('rosidl_interfaces', prefixes)
    if package_name in owners:
        index_file = owners[package_name] / RESOURCE_INDEX / 'rosidl_interfaces' / package_name
        for line in index_file.read_text(encoding='utf-8').splitlines():
            kind, _, filename = line.strip().partition('/')
            if kind in result and filename:
                result[kind].add(filename.rsplit('.', 1)[0])
    return {kind: sorted(names) for kind, names in result.items()}


def get_interface_file(
    package_name: str, kind: str, name: str, prefixes: list[Path] | None = None
) -> Path:
    """Return the ``.msg``, ``.srv`` or ``.action`` file of an interface.

    Parameters
    ----------
    package_name : str
        The package name, e.g. ``'std_msgs'``.
    kind : {'msg', 'srv', 'action'}
        The interface kind.
    name : str
        The interface name, e.g. ``'String'``.
    prefixes : list of pathlib.Path, optional
        The prefixes to search (default :func:`get_prefixes`).

    Returns
    -------
    pathlib.Path
        ``<prefix>/share/<package>/<kind>/<name>.<kind>``.

    Raises
    ------
    CliError
        When the package or the file does not exist.

    Examples
    --------
    >>> get_interface_file('no_such_pkg', 'msg', 'X', prefixes=[])
    Traceback (most recent call last):
    ...
    ros2cli_lite.ament.PackageNotFoundError: Package 'no_such_pkg' not found
    """
    if kind not in INTERFACE_KINDS:
        raise ValueError(f"kind must be one of {', '.join(INTERFACE_KINDS)}, got {kind!r}")
    prefix = get_package_prefix(package_name, prefixes)
    path = prefix / 'share' / package_name / kind / f'{name}.{kind}'
    if not path.is_file():
        raise CliError(f"Could not find the interface '{package_name}/{kind}/{name}' ({path})")
    return path
