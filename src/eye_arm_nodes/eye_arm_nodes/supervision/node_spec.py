"""What one node of a graph is: executable, name, namespace, parameters, remappings, policy.

:class:`NodeSpec` is the description that
:class:`~eye_arm_nodes.supervision.process_graph.ProcessGraph` starts as a process (its
``ros2 run`` command line, from :meth:`NodeSpec.arguments`); :func:`resolve_executable` finds
an ament package's executable, and :func:`format_parameter` writes a parameter value as the
YAML of ``-p name:=value``.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
import math
import os
from pathlib import Path
import re
from typing import Any

from ament_index_python.packages import PackageNotFoundError, get_package_prefix

_NODE_NAME_RE = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')
_PARAM_NAME_RE = re.compile(r'^[A-Za-z_][A-Za-z0-9_.]*$')


def format_parameter(value: Any) -> str:
    """Return a parameter value as the YAML text of a ``-p name:=value`` argument.

    Parameters
    ----------
    value : bool, int, float, str or list of one of these
        The value; lists must be non-empty and hold one type (ints in a float list are
        accepted and written as floats).

    Returns
    -------
    str
        YAML that rcl parses back to the same type and value: strings are single-quoted
        (so ``'1.0'`` or ``'true'`` stay strings), floats always carry a ``.`` or exponent
        (so ``1.0`` stays a double), lists are flow sequences.

    Raises
    ------
    TypeError
        For other types (dicts, None, nested lists, mixed lists).
    ValueError
        For an empty list, whose type rcl cannot infer.

    Examples
    --------
    >>> format_parameter(2.0), format_parameter('a b'), format_parameter([1, 2])
    ('2.0', "'a b'", '[1, 2]')
    """
    if isinstance(value, (list, tuple)):
        if not value:
            raise ValueError('an empty list parameter has no type rcl can infer; '
                             'give at least one element')
        kinds = {_scalar_kind(v) for v in value}
        if kinds == {'int', 'float'}:
            kinds = {'float'}
            value = [float(v) for v in value]
        if len(kinds) != 1:
            raise TypeError(f'list parameters must hold one type, got {sorted(kinds)}')
        return '[' + ', '.join(_format_scalar(v) for v in value) + ']'
    return _format_scalar(value)


def _scalar_kind(value: Any) -> str:
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'int'
    if isinstance(value, float):
        return 'float'
    if isinstance(value, str):
        return 'str'
    raise TypeError(f'parameter values must be bool, int, float, str or a list of these, '
                    f'got {type(value).__name__}')


def _format_scalar(value: Any) -> str:
    kind = _scalar_kind(value)
    if kind == 'bool':
        return 'true' if value else 'false'
    if kind == 'int':
        return str(value)
    if kind == 'float':
        if math.isnan(value):
            return '.nan'
        if math.isinf(value):
            return '.inf' if value > 0 else '-.inf'
        mantissa, _, exponent = repr(value).partition('e')
        if '.' not in mantissa:
            mantissa += '.0'   # YAML 1.1 (and rcl) read 1e+20 as a string, 1.0e+20 as a float
        return mantissa + ('e' + exponent if exponent else '')
    if '\n' in value or '\r' in value:
        raise ValueError(f'string parameters cannot hold line breaks, got {value!r}')
    return "'" + value.replace("'", "''") + "'"


@dataclass
class NodeSpec:
    """One node of a :class:`ProcessGraph`.

    Parameters
    ----------
    name : str
        Node name, passed as ``-r __node:=name``; also the key of the node in the graph.
    executable : str
        Executable in ``<prefix>/lib/<package>/``, e.g. ``rtx_driver``.
    package : str
        Ament package that installs the executable.
    parameters : dict
        ``{name: value}`` passed as ``-p name:=value`` (see :func:`format_parameter`).
    params_file : str, optional
        YAML parameter file passed with ``--params-file``.
    remaps : dict
        ``{from: to}`` passed as ``-r from:=to``.
    env : dict
        Extra environment variables for this process.
    required : bool
        When a required node exits (and is not respawned), the whole graph stops.
    respawn : bool
        Start the node again when it exits by itself after running at least
        :data:`RESPAWN_MIN_UPTIME` seconds (one that dies sooner cannot start, and is not
        respawned: it would fail again at once).
    warm_spare : bool
        Keep a warm spare of the node, used by a respawn or :meth:`ProcessGraph.restart`.
        The executable must call :func:`wait_if_warm_spare` (every ``eye_arm_nodes``
        executable does, through ``run_node``).
    """

    name: str
    executable: str
    package: str = 'eye_arm_nodes'
    parameters: dict = field(default_factory=dict)
    params_file: str | None = None
    remaps: dict = field(default_factory=dict)
    env: dict = field(default_factory=dict)
    required: bool = True
    respawn: bool = False
    warm_spare: bool = False

    def __post_init__(self) -> None:
        for label in ('name', 'executable', 'package'):
            value = getattr(self, label)
            if not isinstance(value, str) or not value:
                raise ValueError(f'NodeSpec.{label} must be a non-empty str, got {value!r}')
        if not _NODE_NAME_RE.match(self.name):
            raise ValueError(f'NodeSpec.name must be a valid ROS node name (a letter, then '
                             f'letters, digits or _), got {self.name!r}')
        if '/' in self.executable:
            raise ValueError(f'NodeSpec.executable must be a file name in lib/<package>, '
                             f'not a path, got {self.executable!r}')
        for label in ('parameters', 'remaps', 'env'):
            if not isinstance(getattr(self, label), Mapping):
                raise TypeError(f'NodeSpec.{label} must be a dict, got '
                                f'{type(getattr(self, label)).__name__}')
        for key in self.parameters:
            if not isinstance(key, str) or not _PARAM_NAME_RE.match(key):
                raise ValueError(f'parameter names must be like gain or arm.speed, got {key!r}')
        for value in self.parameters.values():
            format_parameter(value)
        for key, value in list(self.remaps.items()) + list(self.env.items()):
            if not isinstance(key, str) or not key or not isinstance(value, str):
                raise TypeError(f'remaps and env must map non-empty str to str, got '
                                f'{key!r}: {value!r}')
        if self.params_file is not None and not isinstance(self.params_file, (str, Path)):
            raise TypeError(f'NodeSpec.params_file must be a str path or None, got '
                            f'{type(self.params_file).__name__}')
        for label in ('required', 'respawn', 'warm_spare'):
            if not isinstance(getattr(self, label), bool):
                raise TypeError(f'NodeSpec.{label} must be a bool, got '
                                f'{getattr(self, label)!r}')

    def arguments(self) -> list[str]:
        """Return the ``--ros-args`` part of the command line.

        Returns
        -------
        list of str
            ``['--ros-args', '-r', '__node:=<name>', '-p', ..., '--params-file', ...,
            '-r', ...]``.

        Examples
        --------
        >>> NodeSpec('cam', 'camera', parameters={'fps': 10}).arguments()
        ['--ros-args', '-r', '__node:=cam', '-p', 'fps:=10']
        """
        args = ['--ros-args', '-r', f'__node:={self.name}']
        for key, value in self.parameters.items():
            args += ['-p', f'{key}:={format_parameter(value)}']
        if self.params_file is not None:
            args += ['--params-file', os.fspath(self.params_file)]
        for source, target in self.remaps.items():
            args += ['-r', f'{source}:={target}']
        return args


def resolve_executable(package: str, executable: str) -> Path:
    """Find ``<prefix>/lib/<package>/<executable>`` through the ament index.

    Parameters
    ----------
    package : str
        Ament package name.
    executable : str
        Executable file name.

    Returns
    -------
    pathlib.Path
        The executable's path.

    Raises
    ------
    ValueError
        If the package is not in the ament index or the file is missing or not executable;
        the message lists the executables the package does install.

    Examples
    --------
    >>> resolve_executable('eye_arm_nodes', 'recorder')  # doctest: +SKIP
    PosixPath('.../install/eye_arm_nodes/lib/eye_arm_nodes/recorder')
    """
    try:
        prefix = get_package_prefix(package)
    except PackageNotFoundError:
        raise ValueError(
            f"package '{package}' is not in the ament index (AMENT_PREFIX_PATH="
            f"{os.environ.get('AMENT_PREFIX_PATH', '')!r}); build the workspace and source "
            'its install/setup.bash (or scripts/env.sh)') from None
    folder = Path(prefix) / 'lib' / package
    path = folder / executable
    if not (path.is_file() and os.access(path, os.X_OK)):
        found = sorted(p.name for p in folder.iterdir()
                       if p.is_file() and os.access(p, os.X_OK)) if folder.is_dir() else []
        raise ValueError(
            f"executable '{executable}' of package '{package}' not found: {path} "
            f"{'is not executable' if path.is_file() else 'does not exist'}; the package "
            f"installs: {', '.join(found) if found else 'no executable'}")
    return path
