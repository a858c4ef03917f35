"""Run ROS 2 XML and YAML launch files on the workspace's supervisor, without ``launch``.

    python -m eye_arm_nodes.supervision.launch_files <pkg> <file> [name:=value ...]
                                                     [--show-args] [--run-dir DIR]
    python -m eye_arm_nodes.supervision.launch_files <path> [name:=value ...] [--show-args]

With a system ROS 2, ``ros2 launch`` runs the package's launch files under the real launch.
In wheel mode the real ``launch`` and ``launch_ros`` cannot be installed, so this module reads
the same files and turns them into :class:`LaunchNodeSpec` (a
:class:`~eye_arm_nodes.supervision.node_spec.NodeSpec`) that
:class:`~eye_arm_nodes.supervision.process_graph.ProcessGraph` starts and supervises.

What is understood, with the real frontends' meaning:

- tags ``launch``, ``arg`` (name, default, description), ``let`` (name, value), ``node``
  (pkg, exec, name, namespace, args, output, respawn, respawn_delay, on_exit) with children
  ``param`` (name, value, type; or from=file), ``remap`` (from, to) and ``env`` (name,
  value), ``include`` (file, with ``arg`` children name/value), ``group`` (scoped),
  ``push-ros-namespace`` (namespace), ``set_env`` (name, value), ``unset_env`` (name);
  every action also takes ``if`` / ``unless`` (true, false, 1 or 0);
- substitutions ``$(arg x)``, ``$(var x [default])``, ``$(env X [default])``,
  ``$(optenv X [default])``, ``$(find-pkg-share pkg)``, ``$(find-pkg-prefix pkg)`` and
  ``$(dirname)`` (the folder of the file being read).

Anything else - a tag, an attribute, a substitution such as ``$(eval ...)`` (which would run
Python code) - is refused with a message that names it, the file and the line, before any
process starts. Differences from the real launch: every node needs a ``name`` (the supervisor
keys its processes by name, so names must also be unique); a launch argument that no file
declares is refused (the real launch ignores it); a node's parameters (every ``from`` file's
sections for that node, then inline values, in the order written) are merged into one
parameter file per node, as rcl would apply them; the output of every node goes both to the
screen and to a log file, whatever ``output`` says; ``respawn_delay`` is read but the
supervisor respawns at once (from a warm spare). A Ctrl-C (SIGINT) or SIGTERM stops every
process (SIGINT, then SIGTERM and SIGKILL after 5 s each, as launch does) and exits 0, as
``ros2 launch`` does; a node with ``on_exit="shutdown"`` that dies stops the graph, and the
exit status is then 1 (the real launch exits 0). As in the real launch, ``on_exit`` acts on
every exit of its node, so a node with both ``respawn="true"`` and ``on_exit="shutdown"``
ends the launch when it first dies (the package's files write each supervised node twice,
under ``unless``/``if`` of their ``respawn`` argument).
"""
from __future__ import annotations

import argparse
from collections.abc import Iterable
from dataclasses import dataclass, field
import logging
import os
from pathlib import Path
import re
import shlex
import signal
import sys
import tempfile
import threading
from typing import Any
import xml.parsers.expat

import yaml

from eye_arm_nodes.supervision.node_spec import NodeSpec
from eye_arm_nodes.supervision.process_graph import GraphDied, ProcessGraph

_LOG = logging.getLogger('launch')

#: Seconds each stop stage waits (launch's sigterm_timeout and sigkill_timeout).
STOP_TIMEOUT = 5.0
#: File names the runner reads as XML or YAML launch files.
XML_SUFFIXES = ('.launch.xml', '.xml')
YAML_SUFFIXES = ('.launch.yaml', '.launch.yml', '.yaml', '.yml')
_MAX_INCLUDE_DEPTH = 20

_CONDITION = ('if', 'unless')
#: tag -> (attributes, child tags) that each tag accepts.
_TAGS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    'launch': (('version',), ('arg', 'let', 'node', 'include', 'group', 'push-ros-namespace',
                              'set_env', 'unset_env')),
    'arg': (('name', 'default', 'description') + _CONDITION, ()),
    'let': (('name', 'value') + _CONDITION, ()),
    'node': (('pkg', 'exec', 'name', 'namespace', 'args', 'output', 'respawn', 'respawn_delay',
              'on_exit') + _CONDITION, ('param', 'remap', 'env')),
    'param': (('name', 'value', 'type', 'from'), ()),
    'remap': (('from', 'to'), ()),
    'env': (('name', 'value'), ()),
    'include': (('file',) + _CONDITION, ('arg',)),
    'include-arg': (('name', 'value'), ()),
    'group': (('scoped',) + _CONDITION, ('arg', 'let', 'node', 'include', 'group',
                                          'push-ros-namespace', 'set_env', 'unset_env')),
    'push-ros-namespace': (('namespace',) + _CONDITION, ()),
    'set_env': (('name', 'value') + _CONDITION, ()),
    'unset_env': (('name',) + _CONDITION, ()),
}
#: Child tags that YAML writes as a list under a key of the parent's mapping.
_YAML_LIST_CHILDREN = {'node': ('param', 'remap', 'env'), 'include': ('arg',)}
_SUBSTITUTIONS = ('arg', 'var', 'env', 'optenv', 'find-pkg-share', 'find-pkg-prefix',
                  'dirname')
_OUTPUTS = ('screen', 'log', 'both')
_PARAM_TYPES = {'str': str, 'int': int, 'float': float, 'bool': bool}
_TRUE, _FALSE = ('true', '1'), ('false', '0')


class LaunchFileError(ValueError):
    """A launch file that cannot be run: what is wrong, in which file, at which line."""


# ---------------------------------------------------------------------------- entities
@dataclass
class Entity:
    """One tag of a launch file, as read from XML or YAML.

    Attributes
    ----------
    tag : str
        ``node``, ``param``, ...
    attrs : dict
        Attribute name -> value (a str in XML; any YAML scalar or list in YAML).
    children : list of Entity
        Nested tags, in file order.
    file : pathlib.Path
        The launch file.
    line : int
        Line of the tag in that file (1-based).
    """

    tag: str
    attrs: dict
    children: list
    file: Path
    line: int

    def where(self) -> str:
        """``file:line`` of the tag."""
        return f'{self.file}:{self.line}'

    def error(self, message: str) -> LaunchFileError:
        """A :class:`LaunchFileError` located at this tag."""
        return LaunchFileError(f'{self.where()}: {message}')


def _check_entity(entity: Entity, kind: str | None = None) -> None:
    """Refuse tags and attributes that the runner does not understand, recursively."""
    kind = kind or entity.tag
    if kind not in _TAGS:
        raise entity.error(f'unsupported tag <{entity.tag}>; the runner understands: '
                           + ', '.join(t for t in _TAGS if t != 'include-arg'))
    attributes, children = _TAGS[kind]
    for name in entity.attrs:
        if name not in attributes:
            raise entity.error(f"unsupported attribute '{name}' of <{entity.tag}>; accepted: "
                               + ', '.join(attributes))
    for child in entity.children:
        if child.tag not in children:
            raise child.error(f'unsupported tag <{child.tag}> inside <{entity.tag}>; accepted '
                              'there: ' + (', '.join(children) or 'none'))
        _check_entity(child, 'include-arg' if kind == 'include' else None)


def _load_xml(path: Path, text: str) -> Entity:
    parser = xml.parsers.expat.ParserCreate()
    stack: list[Entity] = []
    roots: list[Entity] = []

    def start(tag: str, attrs: dict) -> None:
        entity = Entity(tag, dict(attrs), [], path, parser.CurrentLineNumber)
        (stack[-1].children if stack else roots).append(entity)
        stack.append(entity)

    def end(tag: str) -> None:
        stack.pop()

    def data(chunk: str) -> None:
        if chunk.strip() and stack:
            raise LaunchFileError(f'{path}:{parser.CurrentLineNumber}: unexpected text '
                                  f'{chunk.strip()[:40]!r} inside <{stack[-1].tag}>; launch '
                                  'files hold tags and attributes only')

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = data
    try:
        parser.Parse(text, True)
    except xml.parsers.expat.ExpatError as exc:
        raise LaunchFileError(f'{path}:{exc.lineno}: not well-formed XML: '
                              f'{xml.parsers.expat.ErrorString(exc.code)}') from None
    return roots[0]


def _yaml_entity(tag: str, node: yaml.Node, path: Path, loader: yaml.SafeLoader) -> Entity:
    line = node.start_mark.line + 1
    entity = Entity(tag, {}, [], path, line)
    if isinstance(node, yaml.SequenceNode):
        items = node.value
    elif isinstance(node, yaml.MappingNode):
        items = []
        for key_node, value_node in node.value:
            key = loader.construct_object(key_node, deep=True)
            if key == 'children' and isinstance(value_node, yaml.SequenceNode):
                items.extend(value_node.value)
            elif key in _YAML_LIST_CHILDREN.get(tag, ()):
                if not isinstance(value_node, yaml.SequenceNode):
                    raise LaunchFileError(f'{path}:{value_node.start_mark.line + 1}: '
                                          f"'{key}' of {tag} must be a list of mappings")
                entity.children += [_yaml_entity(key, item, path, loader)
                                    for item in value_node.value]
            else:
                entity.attrs[key] = loader.construct_object(value_node, deep=True)
    elif isinstance(node, yaml.ScalarNode) and node.value in ('', '~', 'null'):
        items = []
    else:
        raise LaunchFileError(f'{path}:{line}: {tag} must be a mapping of attributes or a '
                              'list of tags')
    for item in items:
        if not (isinstance(item, yaml.MappingNode) and len(item.value) == 1):
            raise LaunchFileError(f'{path}:{item.start_mark.line + 1}: each tag inside '
                                  f'{tag} must be a mapping with one key, the tag name')
        key_node, value_node = item.value[0]
        entity.children.append(_yaml_entity(str(loader.construct_object(key_node)),
                                            value_node, path, loader))
    return entity


def _load_yaml(path: Path, text: str) -> Entity:
    loader = yaml.SafeLoader(text)
    try:
        root = loader.get_single_node()
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        line = mark.line + 1 if mark is not None else 1
        raise LaunchFileError(f'{path}:{line}: not valid YAML: '
                              f'{getattr(exc, "problem", exc)}') from None
    finally:
        loader.dispose()
    if not (isinstance(root, yaml.MappingNode) and len(root.value) == 1):
        raise LaunchFileError(f'{path}:1: a YAML launch file is a mapping with one key, '
                              'launch')
    key_node, value_node = root.value[0]
    return _yaml_entity(str(loader.construct_object(key_node)), value_node, path, loader)


def load_file(path: str | os.PathLike) -> Entity:
    """Read and check a launch file: its ``launch`` tag, with every nested tag.

    Parameters
    ----------
    path : str or path-like
        An XML (``.xml``) or YAML (``.yaml``, ``.yml``) launch file.

    Returns
    -------
    Entity
        The root ``launch`` tag.

    Raises
    ------
    LaunchFileError
        If the file is missing, malformed, of another kind, or holds a tag or attribute the
        runner does not understand (the message names it, the file and the line).
    """
    path = Path(path).absolute()
    if not path.is_file():
        raise LaunchFileError(f'launch file {path} does not exist')
    text = path.read_text(encoding='utf-8')
    if path.name.endswith(XML_SUFFIXES):
        root = _load_xml(path, text)
    elif path.name.endswith(YAML_SUFFIXES):
        root = _load_yaml(path, text)
    else:
        raise LaunchFileError(f'{path}: not a launch file the runner reads; accepted: XML '
                              f'({", ".join(XML_SUFFIXES)}) or YAML '
                              f'({", ".join(YAML_SUFFIXES)}); Python launch files need the '
                              'real launch (a system ROS 2)')
    if root.tag != 'launch':
        raise root.error(f'the root tag must be <launch>, got <{root.tag}>')
    _check_entity(root)
    return root


# ---------------------------------------------------------------------------- substitutions
@dataclass
class _Sub:
    name: str
    args: list      # each a list of parts: str or _Sub
    column: int


def parse_substitutions(text: str) -> list:
    """Split a text into literal parts and substitutions.

    Parameters
    ----------
    text : str
        An attribute value, e.g. ``$(find-pkg-share eye_arm_nodes)/config/x.yaml``.

    Returns
    -------
    list
        ``str`` parts and substitutions (name, arguments, column), in order.

    Raises
    ------
    ValueError
        For an unclosed ``$(`` or quote, or a substitution without a name.

    Examples
    --------
    >>> [p if isinstance(p, str) else p.name for p in parse_substitutions('$(var a)/b')]
    ['var', '/b']
    """
    return _parse_template(text, 0)[0]


def _parse_template(text: str, pos: int) -> tuple[list, int]:
    parts: list = []
    literal = ''
    while pos < len(text):
        if text.startswith('$(', pos):
            if literal:
                parts.append(literal)
                literal = ''
            sub, pos = _parse_sub(text, pos)
            parts.append(sub)
        else:
            literal += text[pos]
            pos += 1
    if literal:
        parts.append(literal)
    return parts, pos


def _parse_sub(text: str, pos: int) -> tuple[_Sub, int]:
    start = pos
    pos += 2
    match = re.compile(r'[A-Za-z][A-Za-z0-9_-]*').match(text, pos)
    if match is None:
        raise ValueError(f'a substitution needs a name after $( at column {start + 1}')
    name, pos = match.group(), match.end()
    args: list = []
    while True:
        if pos >= len(text):
            raise ValueError(f'$({name} ... at column {start + 1} is not closed with )')
        if text[pos] == ')':
            return _Sub(name, args, start + 1), pos + 1
        if text[pos] != ' ':
            raise ValueError(f'expected a space or ) after $({name} at column {pos + 1}')
        pos += 1
        # launch's grammar (frontend/grammar.lark): one space before each argument, none at
        # the end; a line break in an XML attribute reads as a space, so a substitution
        # broken over two lines is refused there too
        if pos >= len(text) or text[pos].isspace() or text[pos] == ')':
            raise ValueError(f'$({name} ... at column {start + 1}: one space between its '
                             f'name and each argument, and none before the )')
        arg, pos = _parse_argument(text, pos, name, start)
        args.append(arg)


def _parse_argument(text: str, pos: int, name: str, start: int) -> tuple[list, int]:
    parts: list = []
    literal = ''
    while pos < len(text) and not text[pos].isspace() and text[pos] != ')':
        char = text[pos]
        if text.startswith('$(', pos):
            if literal:
                parts.append(literal)
                literal = ''
            sub, pos = _parse_sub(text, pos)
            parts.append(sub)
        elif char in '\'"':
            close = pos + 1
            inner: list = []
            chunk = ''
            while close < len(text) and text[close] != char:
                if text.startswith('$(', close):
                    if chunk:
                        inner.append(chunk)
                        chunk = ''
                    sub, close = _parse_sub(text, close)
                    inner.append(sub)
                else:
                    chunk += text[close]
                    close += 1
            if close >= len(text):
                raise ValueError(f'quote {char} in $({name} ... at column {start + 1} is not '
                                 'closed')
            if literal:
                parts.append(literal)
                literal = ''
            parts += inner + ([chunk] if chunk else [])
            pos = close + 1
        else:
            literal += char
            pos += 1
    if literal:
        parts.append(literal)
    return parts, pos


# ---------------------------------------------------------------------------- evaluation
@dataclass
class _Scope:
    """Launch configurations, environment changes and ROS namespace of a scope."""

    configs: dict = field(default_factory=dict)
    env: dict = field(default_factory=dict)     # name -> value, or None for unset
    namespace: str | None = None

    def copy(self) -> _Scope:
        return _Scope(dict(self.configs), dict(self.env), self.namespace)


@dataclass
class DeclaredArgument:
    """A launch argument as ``--show-args`` lists it."""

    name: str
    description: str
    default: str | None     # the default as written (its substitutions not performed)


class _Evaluator:
    def __init__(self, entity: Entity, attr: str) -> None:
        self.entity = entity
        self.attr = attr

    def error(self, message: str) -> LaunchFileError:
        return self.entity.error(f"attribute '{self.attr}' of <{self.entity.tag}>: {message}")

    def check(self, text: str) -> list:
        try:
            parts = parse_substitutions(text)
        except ValueError as exc:
            raise self.error(str(exc)) from None
        self._check_names(parts)
        return parts

    def _check_names(self, parts: list) -> None:
        for part in parts:
            if isinstance(part, _Sub):
                if part.name not in _SUBSTITUTIONS:
                    extra = (' ($(eval) would run Python code, which the runner refuses)'
                             if part.name == 'eval' else '')
                    raise self.error(f'unsupported substitution $({part.name}){extra}; '
                                     'supported: ' + ', '.join(f'$({s})' for s in
                                                               _SUBSTITUTIONS))
                for arg in part.args:
                    self._check_names(arg)

    def evaluate(self, text: str, scope: _Scope) -> str:
        return self._perform(self.check(text), scope)

    def _perform(self, parts: list, scope: _Scope) -> str:
        return ''.join(p if isinstance(p, str) else self._substitute(p, scope) for p in parts)

    def _substitute(self, sub: _Sub, scope: _Scope) -> str:
        args = [self._perform(a, scope) for a in sub.args]
        counts = {'arg': (1, 2), 'var': (1, 2), 'env': (1, 2), 'optenv': (1, 2),
                  'find-pkg-share': (1, 1), 'find-pkg-prefix': (1, 1), 'dirname': (0, 0)}
        low, high = counts[sub.name]
        if not low <= len(args) <= high:
            wanted = str(low) if low == high else f'{low} or {high}'
            raise self.error(f'$({sub.name}) takes {wanted} argument(s), got {len(args)}')
        if sub.name in ('arg', 'var'):
            if args[0] in scope.configs:
                return scope.configs[args[0]]
            if len(args) == 2:
                return args[1]
            raise self.error(f"launch configuration '{args[0]}' does not exist (declare it "
                             f'with <arg name="{args[0]}"/> or <let/> before its use)')
        if sub.name in ('env', 'optenv'):
            value = scope.env[args[0]] if args[0] in scope.env else os.environ.get(args[0])
            if value is not None:
                return value
            if len(args) == 2 or sub.name == 'optenv':
                return args[1] if len(args) == 2 else ''
            raise self.error(f"environment variable '{args[0]}' does not exist (give a "
                             f'default: $(env {args[0]} DEFAULT))')
        if sub.name == 'dirname':
            return str(self.entity.file.parent)
        from ament_index_python.packages import (
            PackageNotFoundError,
            get_package_prefix,
            get_package_share_directory,
        )
        try:
            if sub.name == 'find-pkg-share':
                return get_package_share_directory(args[0])
            return get_package_prefix(args[0])
        except PackageNotFoundError:
            raise self.error(f"package '{args[0]}' not found in the ament index") from None


def _attr(entity: Entity, name: str, scope: _Scope, required: bool = False,
          default: Any = None) -> Any:
    """The value of an attribute with its substitutions performed (YAML lists element-wise)."""
    if name not in entity.attrs:
        if required:
            raise entity.error(f"<{entity.tag}> needs the attribute '{name}'")
        return default
    value = entity.attrs[name]
    evaluator = _Evaluator(entity, name)
    if isinstance(value, str):
        return evaluator.evaluate(value, scope)
    if isinstance(value, list):
        return [evaluator.evaluate(v, scope) if isinstance(v, str) else v for v in value]
    return value


def _as_bool(entity: Entity, name: str, value: Any) -> bool:
    if isinstance(value, bool):
        return value
    text = str(value).strip().lower()
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    raise entity.error(f"attribute '{name}' of <{entity.tag}> must be true, false, 1 or 0, "
                       f'got {value!r}')


def _condition_holds(entity: Entity, scope: _Scope) -> bool:
    if 'if' in entity.attrs and not _as_bool(entity, 'if', _attr(entity, 'if', scope)):
        return False
    return not ('unless' in entity.attrs
                and _as_bool(entity, 'unless', _attr(entity, 'unless', scope)))


def _prefix_namespace(base: str | None, namespace: str | None) -> str | None:
    if namespace is None:
        return base
    if namespace.startswith('/') or not base:
        return namespace
    return base.rstrip('/') + '/' + namespace


def _absolute(namespace: str) -> str:
    namespace = '/' + namespace.strip('/')
    return namespace


# ---------------------------------------------------------------------------- parameters
def _section_matches(key: str, fqn: str) -> bool:
    """Whether a parameter file's section (``/**``, ``/ns/*``, ``/ns/name``) is for ``fqn``."""
    pattern = ''
    for token in ('/' + str(key).lstrip('/')).split('/')[1:]:
        if token == '**':
            pattern += r'(?:/[^/]+)*'
        else:
            pattern += '/' + re.escape(token).replace(r'\*', '[^/]*')
    return re.fullmatch(pattern, fqn) is not None


def _flatten(params: dict, prefix: str = '') -> dict:
    flat = {}
    for key, value in params.items():
        if isinstance(value, dict):
            flat.update(_flatten(value, f'{prefix}{key}.'))
        else:
            flat[f'{prefix}{key}'] = value
    return flat


def _nest(flat: dict) -> dict:
    nested: dict = {}
    for key, value in flat.items():
        *heads, last = key.split('.')
        target = nested
        for head in heads:
            target = target.setdefault(head, {})
        target[last] = value
    return nested


def _file_parameters(entity: Entity, path: str, fqn: str) -> dict:
    file = Path(path)
    if not file.is_file():
        raise entity.error(f'parameter file {file} does not exist')
    try:
        content = yaml.safe_load(file.read_text(encoding='utf-8')) or {}
    except yaml.YAMLError as exc:
        raise entity.error(f'parameter file {file} is not valid YAML: {exc}') from None
    if not isinstance(content, dict):
        raise entity.error(f'parameter file {file} must map node names to ros__parameters')
    merged: dict = {}
    for key, section in content.items():
        if _section_matches(key, fqn):
            if not (isinstance(section, dict) and isinstance(section.get('ros__parameters'),
                                                              dict)):
                raise entity.error(f"section '{key}' of parameter file {file} must hold a "
                                   'ros__parameters mapping')
            merged.update(_flatten(section['ros__parameters']))
    return merged


def _typed_value(entity: Entity, text: Any, type_name: str | None) -> Any:
    """A parameter value as launch_ros gives it: YAML-typed, or of the type asked for."""
    if type_name is not None:
        if type_name not in _PARAM_TYPES:
            raise entity.error(f"attribute 'type' of <param> must be one of "
                               f"{', '.join(_PARAM_TYPES)}, got {type_name!r}")
        kind = _PARAM_TYPES[type_name]
        if kind is str:
            return str(text)
        if kind is bool:
            return _as_bool(entity, 'value', text)
        try:
            return kind(text)
        except (TypeError, ValueError):
            raise entity.error(f'parameter value {text!r} is not a {type_name}') from None
    value = text
    if isinstance(text, str):
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError:
            value = text
        if value is None:
            value = text
    _check_parameter_value(entity, value)
    return value


def _check_parameter_value(entity: Entity, value: Any) -> None:
    scalars = (bool, int, float, str)
    if isinstance(value, scalars):
        return
    if isinstance(value, list) and value and all(isinstance(v, scalars) for v in value):
        kinds = {type(v) for v in value}
        if len(kinds) == 1 or kinds == {int, float}:
            return
    raise entity.error(f'parameter values must be a bool, int, float, str or a non-empty '
                       f'list of one of these, got {value!r}')


# ---------------------------------------------------------------------------- the walk
@dataclass
class LaunchNodeSpec(NodeSpec):
    """A :class:`NodeSpec` from a launch file, with the node's own arguments.

    Attributes
    ----------
    namespace : str
        The node's absolute namespace (also given as the ``__ns`` remapping).
    args : tuple of str
        The ``args`` of the node, before ``--ros-args``.
    output : str
        ``screen``, ``log`` or ``both`` as written (the supervisor does both).
    respawn_delay : float
        Seconds, as written (the supervisor respawns at once).
    unset_env : tuple of str
        Environment variables removed from the node's environment (``unset_env``).
    where : str
        ``file:line`` of the node's tag.
    """

    namespace: str = '/'
    args: tuple = ()
    output: str = 'screen'
    respawn_delay: float = 0.0
    unset_env: tuple = ()
    where: str = ''

    def arguments(self) -> list[str]:
        """The node's ``args``, then the ``--ros-args`` part of :class:`NodeSpec`."""
        return [*self.args, *super().arguments()]


class _Walk:
    def __init__(self, run_dir: Path | None, show_args: bool = False) -> None:
        self.run_dir = run_dir
        self.show_args = show_args
        self.nodes: list[LaunchNodeSpec] = []
        self.declared: list[DeclaredArgument] = []
        self.files: list[Path] = []

    def file(self, path: Path, scope: _Scope, depth: int = 0, given: Iterable = ()) -> None:
        root = load_file(path)
        if depth > _MAX_INCLUDE_DEPTH:
            raise root.error(f'includes nest deeper than {_MAX_INCLUDE_DEPTH} files (does a '
                             'file include itself?)')
        self.files.append(root.file)
        self.entities(root.children, scope, depth, set(given))

    def entities(self, entities: list, scope: _Scope, depth: int, given: set) -> None:
        for entity in entities:
            if self.show_args:
                try:
                    self.entity(entity, scope, depth, given)
                except LaunchFileError as exc:
                    if exc.args and 'unsupported' in exc.args[0]:
                        raise
            else:
                self.entity(entity, scope, depth, given)

    def entity(self, entity: Entity, scope: _Scope, depth: int, given: set) -> None:
        if entity.tag == 'arg':
            self.declare(entity, scope, given)
            return
        if not _condition_holds(entity, scope) and not (self.show_args
                                                        and entity.tag in ('include', 'group')):
            return
        if entity.tag == 'let':
            scope.configs[_attr(entity, 'name', scope, True)] = \
                _attr(entity, 'value', scope, True)
        elif entity.tag == 'group':
            inner = scope.copy() if _as_bool(entity, 'scoped',
                                             _attr(entity, 'scoped', scope, default=True)) \
                else scope
            self.entities(entity.children, inner, depth, given)
        elif entity.tag == 'push-ros-namespace':
            scope.namespace = _prefix_namespace(scope.namespace,
                                                _attr(entity, 'namespace', scope, True))
        elif entity.tag == 'set_env':
            scope.env[_attr(entity, 'name', scope, True)] = _attr(entity, 'value', scope, True)
        elif entity.tag == 'unset_env':
            scope.env[_attr(entity, 'name', scope, True)] = None
        elif entity.tag == 'include':
            self.include(entity, scope, depth)
        elif entity.tag == 'node' and not self.show_args:
            self.node(entity, scope)

    def declare(self, entity: Entity, scope: _Scope, given: set) -> None:
        name = _attr(entity, 'name', scope, True)
        description = str(entity.attrs.get('description', 'no description given'))
        default = entity.attrs.get('default')
        if self.show_args:
            if name not in given and all(d.name != name for d in self.declared):
                self.declared.append(DeclaredArgument(
                    name, description, None if default is None else str(default)))
            if name not in scope.configs and default is not None:
                scope.configs[name] = str(_attr(entity, 'default', scope))
            return
        if name not in scope.configs:
            if default is None:
                raise entity.error(f"required launch argument '{name}' (description: "
                                   f"'{description}') was not provided; pass {name}:=VALUE "
                                   'or give it as an <arg> of the <include>')
            scope.configs[name] = str(_attr(entity, 'default', scope))

    def include(self, entity: Entity, scope: _Scope, depth: int) -> None:
        given = set()
        for arg in entity.children:
            name = _attr(arg, 'name', scope, True)
            scope.configs[name] = str(_attr(arg, 'value', scope, True))
            given.add(name)
        path = Path(_attr(entity, 'file', scope, True))
        if not path.is_absolute():
            path = entity.file.parent / path
        if not path.is_file():
            raise entity.error(f'included launch file {path} does not exist')
        self.file(path, scope, depth + 1, given)

    def node(self, entity: Entity, scope: _Scope) -> None:
        get = lambda name, **kw: _attr(entity, name, scope, **kw)  # noqa: E731
        name = get('name')
        if name is None:
            raise entity.error('<node> needs a name in wheel mode: the supervisor keys its '
                               'processes by node name')
        namespace = _prefix_namespace(scope.namespace, get('namespace'))
        namespace = '/' if namespace is None else _absolute(namespace)
        fqn = namespace.rstrip('/') + '/' + name
        for other in self.nodes:
            if other.name == name:
                raise entity.error(f"a second node named '{name}' (the first at "
                                   f'{other.where}); the supervisor needs unique node names')
        output = get('output', default='screen')
        if output not in _OUTPUTS:
            raise entity.error(f"attribute 'output' of <node> must be one of "
                               f"{', '.join(_OUTPUTS)}, got {output!r}")
        on_exit = get('on_exit')
        if on_exit not in (None, 'shutdown'):
            raise entity.error(f"attribute 'on_exit' of <node> accepts only shutdown, "
                               f'got {on_exit!r}')
        delay = get('respawn_delay', default=0.0)
        try:
            delay = float(delay)
        except (TypeError, ValueError):
            raise entity.error(f"attribute 'respawn_delay' of <node> must be a number of "
                               f'seconds, got {delay!r}') from None
        parameters: dict = {}
        remaps = {'__ns': namespace}
        env = {k: v for k, v in scope.env.items() if v is not None}
        unset = {k for k, v in scope.env.items() if v is None}
        for child in entity.children:
            if child.tag == 'param':
                parameters.update(self.param(child, scope, fqn))
            elif child.tag == 'remap':
                remaps[_attr(child, 'from', scope, True)] = _attr(child, 'to', scope, True)
            else:
                key = _attr(child, 'name', scope, True)
                env[key] = _attr(child, 'value', scope, True)
                unset.discard(key)
        # the real launch runs on_exit's Shutdown on every exit, a respawned node's too: the
        # launch ends at the first death, so there is nothing to respawn
        respawn = _as_bool(entity, 'respawn', get('respawn', default=False)) \
            and on_exit != 'shutdown'
        args = get('args', default='')
        args = tuple(shlex.split(args)) if isinstance(args, str) else tuple(map(str, args))
        params_file = None
        if parameters:
            params_file = self.write_parameters(name, fqn, parameters)
        try:
            spec = LaunchNodeSpec(
                name, get('exec', required=True), get('pkg', required=True),
                params_file=params_file, remaps=remaps, env=env,
                required=on_exit == 'shutdown', respawn=respawn, warm_spare=respawn,
                namespace=namespace, args=args, output=output, respawn_delay=delay,
                unset_env=tuple(sorted(unset)), where=entity.where())
        except (TypeError, ValueError) as exc:
            raise entity.error(str(exc)) from None
        self.nodes.append(spec)

    def param(self, entity: Entity, scope: _Scope, fqn: str) -> dict:
        if 'from' in entity.attrs:
            if set(entity.attrs) - {'from'}:
                raise entity.error("<param from=...> takes no other attribute (name, value "
                                   'and type belong to a single parameter)')
            path = Path(_attr(entity, 'from', scope)).absolute()
            return _file_parameters(entity, str(path), fqn)
        name = _attr(entity, 'name', scope)
        if name is None or 'value' not in entity.attrs:
            raise entity.error('<param> needs name and value, or from (a parameter file)')
        type_name = _attr(entity, 'type', scope)
        return {name: _typed_value(entity, _attr(entity, 'value', scope), type_name)}

    def write_parameters(self, name: str, fqn: str, parameters: dict) -> str:
        folder = Path(self.run_dir if self.run_dir is not None
                      else tempfile.mkdtemp(prefix='launch-')) / 'params'
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f'{name}.yaml'
        text = yaml.safe_dump({fqn: {'ros__parameters': _nest(parameters)}}, sort_keys=True)
        partial = path.with_suffix('.yaml.partial')
        partial.write_text(text, encoding='utf-8')
        os.replace(partial, path)
        return str(path)


def _initial_scope(arguments: dict | None) -> _Scope:
    arguments = dict(arguments or {})
    for key, value in arguments.items():
        if not isinstance(key, str) or not key or not isinstance(value, str):
            raise LaunchFileError(f'launch arguments map names to str values, got '
                                  f'{key!r}: {value!r}')
    return _Scope(configs=arguments)


def declared_arguments(path: str | os.PathLike,
                       arguments: dict | None = None) -> list[DeclaredArgument]:
    """The launch arguments of a file and of the files it includes, as ``--show-args`` does.

    Parameters
    ----------
    path : str or path-like
        The launch file.
    arguments : dict, optional
        Argument values already given (they choose which files are included).

    Returns
    -------
    list of DeclaredArgument
        In the order declared; an argument that an include sets with an ``<arg>`` child is
        not listed (it is not the user's to give), nor is one of an include whose file
        cannot be resolved.
    """
    walk = _Walk(None, show_args=True)
    walk.file(Path(path), _initial_scope(arguments))
    return walk.declared


def load_launch(path: str | os.PathLike, arguments: dict | None = None,
                run_dir: str | os.PathLike | None = None) -> list[LaunchNodeSpec]:
    """Read a launch file and return the nodes it starts.

    Parameters
    ----------
    path : str or path-like
        The XML or YAML launch file.
    arguments : dict, optional
        Launch argument values (``name:=value`` on the command line), str to str.
    run_dir : str or path-like, optional
        Folder where the merged parameter file of each node is written
        (``params/<name>.yaml``); a new temporary folder if None.

    Returns
    -------
    list of LaunchNodeSpec
        In the order the file starts them.

    Raises
    ------
    LaunchFileError
        For a malformed file, an unsupported tag, attribute or substitution, a required
        argument not given, an argument no file declares, or a bad value (the message says
        which, where, and what is accepted).
    """
    arguments = dict(arguments or {})
    known = {d.name for d in declared_arguments(path, arguments)}
    unknown = sorted(set(arguments) - known)
    if unknown:
        raise LaunchFileError(f'{Path(path).absolute()}: unknown launch argument(s) '
                              f"{', '.join(unknown)}; the file declares: "
                              f"{', '.join(sorted(known)) or 'none'}")
    walk = _Walk(Path(run_dir) if run_dir is not None else
                 Path(tempfile.mkdtemp(prefix='launch-')))
    walk.file(Path(path), _initial_scope(arguments))
    return walk.nodes


def format_show_args(declared: list[DeclaredArgument]) -> str:
    """The text ``ros2 launch --show-args`` prints for these arguments.

    Examples
    --------
    >>> print(format_show_args([DeclaredArgument('mode', 'the mode', 'fast')]))
    Arguments (pass arguments as '<name>:=<value>'):
    <BLANKLINE>
        'mode':
            the mode
            (default: 'fast')
    """
    lines = ["Arguments (pass arguments as '<name>:=<value>'):"]
    for arg in declared:
        lines += ['', f"    '{arg.name}':", f'        {arg.description}']
        if arg.default is not None:
            lines.append(f'        (default: {_describe(arg.default)})')
    if not declared:
        lines += ['', '  No arguments.']
    return '\n'.join(lines)


def _describe(text: str) -> str:
    """A default as launch describes its substitutions: ``'text' + LaunchConfig('x')``."""
    try:
        parts = parse_substitutions(text)
    except ValueError:
        parts = [text]
    if not parts:
        return "''"
    out = []
    for part in parts:
        if isinstance(part, str):
            out.append(f"'{part}'")
        elif part.name in ('var', 'arg'):
            out.append('LaunchConfig(' + ' + '.join(_describe(_join(a)) for a in part.args[:1])
                       + ')')
        elif part.name == 'env':
            out.append('EnvVar(' + ' + '.join(_describe(_join(a)) for a in part.args[:1])
                       + ')')
        elif part.name == 'find-pkg-share':
            out.append('FindPackageShare(pkg=' + ' + '.join(
                _describe(_join(a)) for a in part.args[:1]) + ')')
        else:
            out.append(f'$({part.name})')
    return ' + '.join(out)


def _join(parts: list) -> str:
    return ''.join(p if isinstance(p, str) else
                   '$(' + ' '.join([p.name] + [_join(a) for a in p.args]) + ')'
                   for p in parts)


# ---------------------------------------------------------------------------- running
class LaunchGraph(ProcessGraph):
    """A :class:`ProcessGraph` that also removes each node's ``unset_env`` variables."""

    def _environment(self, child) -> dict[str, str]:
        env = super()._environment(child)
        for name in getattr(child.spec, 'unset_env', ()):
            env.pop(name, None)
        return env


def find_launch_file(package: str, name: str) -> Path:
    """Find a launch file by name in a package's share folder, as ``ros2 launch`` does.

    Raises
    ------
    LaunchFileError
        If the package is unknown, or no file or more than one has that name.
    """
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    try:
        share = Path(get_package_share_directory(package))
    except (PackageNotFoundError, ValueError):
        raise LaunchFileError(f"package '{package}' not found in the ament index (nor is it "
                              'a launch file path)') from None
    found = sorted(p for p in share.rglob(name) if p.is_file())
    if not found:
        raise LaunchFileError(f"file '{name}' was not found in the share directory of package "
                              f"'{package}' which is at '{share}'")
    if len(found) > 1:
        raise LaunchFileError(f"file '{name}' was found more than once in the share directory "
                              f"of package '{package}': {', '.join(map(str, found))}")
    return found[0]


def parse_launch_arguments(items: list[str]) -> dict:
    """``['a:=1', 'b:=x y']`` -> ``{'a': '1', 'b': 'x y'}``; anything else is refused."""
    arguments = {}
    for item in items:
        name, sep, value = item.partition(':=')
        if not sep or not name:
            raise LaunchFileError(f"malformed launch argument '{item}', expected format "
                                  "'<name>:=<value>'")
        arguments[name] = value
    return arguments


def run(specs: list[LaunchNodeSpec], run_dir: Path) -> int:
    """Start the nodes and supervise them until SIGINT/SIGTERM (0) or a shutdown node dies (1).

    Parameters
    ----------
    specs : list of LaunchNodeSpec
    run_dir : pathlib.Path
        The node logs go to ``run_dir/logs``.

    Returns
    -------
    int
        The exit status.
    """
    stop = threading.Event()

    def handler(signum: int, frame: object) -> None:
        # a second Ctrl-C must not cut the stop short: the stop escalates by itself
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        _LOG.info('user interrupted with ctrl-c (SIGINT)' if signum == signal.SIGINT
                  else 'signal SIGTERM: stopping')
        stop.set()

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    graph = LaunchGraph(specs, log_dir=run_dir / 'logs', stop_timeout=STOP_TIMEOUT)
    _LOG.info('All log files can be found below %s', run_dir / 'logs')
    for spec in specs:
        if spec.respawn_delay > 0:
            _LOG.warning('%s: respawn_delay %g s is not honoured: the supervisor respawns at '
                         'once, from a warm spare', spec.where, spec.respawn_delay)
    status = 0
    try:
        graph.start()
        graph.run_until(stop.is_set, timeout=float('inf'))
    except GraphDied as exc:
        _LOG.error('%s; stopping every process', exc)
        status = 1
    finally:
        graph.stop(STOP_TIMEOUT)
    return status


def main(argv: list[str] | None = None) -> int:
    """The ``launch`` command: run a launch file, or list its arguments."""
    parser = argparse.ArgumentParser(
        prog='launch_files', description='Run an XML or YAML launch file on the supervisor.')
    parser.add_argument('package_name', help='package of the launch file, or a file path')
    parser.add_argument('launch_file_name', nargs='?', help='launch file name in the package')
    parser.add_argument('launch_arguments', nargs='*', metavar='name:=value')
    parser.add_argument('-s', '--show-args', '--show-arguments', action='store_true',
                        help='list the launch arguments and exit')
    parser.add_argument('--run-dir', default='',
                        help='folder of the logs and parameter files (default: a tmp dir)')
    args = parser.parse_intermixed_args(argv)
    logging.basicConfig(level=logging.INFO, format='[%(levelname)s] [launch]: %(message)s')
    try:
        items = list(args.launch_arguments)
        # as ros2 launch: a first argument that is a file is the launch file itself
        if args.launch_file_name is None or Path(args.package_name).is_file():
            if args.launch_file_name is not None:
                items.insert(0, args.launch_file_name)
            path = Path(args.package_name)
            if not path.is_file():
                raise LaunchFileError(f'launch file {path} does not exist (give a package and '
                                      'a file name, or the path of a file)')
        else:
            path = find_launch_file(args.package_name, args.launch_file_name)
        arguments = parse_launch_arguments(items)
        if args.show_args:
            print(format_show_args(declared_arguments(path, arguments)))
            return 0
        run_dir = Path(args.run_dir or tempfile.mkdtemp(prefix='launch-'))
        specs = load_launch(path, arguments, run_dir)
        if not specs:
            _LOG.info('the launch file starts no node')
            return 0
    except LaunchFileError as exc:
        _LOG.error('%s', exc)
        return 1
    try:
        return run(specs, run_dir)
    except ValueError as exc:    # an executable that cannot be found: nothing was started
        _LOG.error('%s', exc)
        return 1


if __name__ == '__main__':
    sys.exit(main())
