"""Text of interface definitions as ``ros2 interface show`` prints it.

The ``.msg``/``.srv``/``.action`` file of the type is read from the ament index; every field
whose type is another message is followed by that message's definition, indented by one tab
per level, recursively. Comments and blank lines are kept at the top level and dropped in
nested definitions (``--all-comments`` keeps them everywhere, ``--no-comments`` nowhere).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ros2cli_lite import ament
from ros2cli_lite.errors import CliError

PRIMITIVE_TYPES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring',
})
SEPARATOR = '---'


@dataclass(frozen=True)
class InterfaceLine:
    """One line of an interface file, classified.

    Parameters
    ----------
    text : str
        The line without its line break and trailing white space.
    code : str
        The part before a comment, stripped.
    nested_type : str or None
        ``pkg/msg/Name`` when the line declares a field of another message type.
    """

    text: str
    code: str
    nested_type: str | None

    @property
    def is_blank_or_comment(self) -> bool:
        """Whether the line has no field, constant or separator."""
        return not self.code


def parse_line(text: str, package: str) -> InterfaceLine:
    """Classify one line of a ``.msg`` (or ``.srv``/``.action``) file.

    Parameters
    ----------
    text : str
        The raw line.
    package : str
        The package of the file, for field types written without a package.

    Returns
    -------
    InterfaceLine
        The line, its code part and the nested message type it refers to, if any.

    Examples
    --------
    >>> parse_line('Point position  # where', 'geometry_msgs').nested_type
    'geometry_msgs/msg/Point'
    >>> parse_line('float64[9] k', 'sensor_msgs').nested_type is None
    True
    """
    line = text.rstrip()
    stripped = line.strip()
    if stripped == SEPARATOR:
        return InterfaceLine(line, SEPARATOR, None)
    code = _strip_comment(stripped)
    if not code:
        return InterfaceLine(line, '', None)
    tokens = code.split()
    base = tokens[0].split('[', 1)[0].split('<=', 1)[0]
    is_constant = '=' in code.replace('<=', '')
    nested = None
    if len(tokens) >= 2 and not is_constant and base not in PRIMITIVE_TYPES:
        if '/' in base:
            pkg, _, name = base.partition('/')
            name = name.split('/')[-1]
        else:
            pkg, name = package, base
        nested = f'{pkg}/msg/{name}'
    return InterfaceLine(line, code, nested)


def _strip_comment(stripped: str) -> str:
    if stripped.startswith('#'):
        return ''
    quote = None
    for i, ch in enumerate(stripped):
        if quote:
            if ch == quote:
                quote = None
        elif ch in '"\'' and '=' in stripped[:i]:
            quote = ch
        elif ch == '#':
            return stripped[:i].strip()
    return stripped


def resolve_interface(type_name: str) -> tuple[str, str, str, Path]:
    """Find the definition file of ``pkg/msg|srv|action/Name`` or ``pkg/Name``.

    Parameters
    ----------
    type_name : str
        The interface type; the two-part form tries msg, then srv, then action.

    Returns
    -------
    tuple
        ``(package, kind, name, path)``.

    Raises
    ------
    CliError
        When the name is malformed, the package unknown or the file missing.

    Examples
    --------
    >>> resolve_interface('std_msgs/msg/String')[:3]
    ('std_msgs', 'msg', 'String')
    """
    parts = type_name.split('/')
    if len(parts) == 3 and all(parts) and parts[1] in ament.INTERFACE_KINDS:
        return parts[0], parts[1], parts[2], ament.get_interface_file(*parts)
    if len(parts) == 2 and all(parts):
        for kind in ament.INTERFACE_KINDS:
            try:
                return parts[0], kind, parts[1], ament.get_interface_file(
                    parts[0], kind, parts[1])
            except ament.PackageNotFoundError:
                raise
            except CliError:
                continue
        raise CliError(f"Could not find the interface '{type_name}' (tried msg, srv, action)")
    raise CliError(
        f"Invalid name '{type_name}'. Expected '<package>/<msg|srv|action>/<Name>' or "
        "'<package>/<Name>'")


def show_lines(
    type_name: str,
    show_comments: bool = True,
    show_nested_comments: bool = False,
    indent: int = 0,
    _seen: tuple[str, ...] = (),
) -> list[str]:
    """Return the lines ``ros2 interface show`` prints for a type.

    Parameters
    ----------
    type_name : str
        The interface type (see :func:`resolve_interface`).
    show_comments : bool
        Keep comments and blank lines of this definition.
    show_nested_comments : bool
        Keep them in nested definitions too.
    indent : int
        Number of tabs before every line (the nesting level).
    _seen : tuple of str
        Types being expanded (guards against a recursive definition).

    Returns
    -------
    list of str
        The lines, without line breaks.

    Examples
    --------
    >>> show_lines('geometry_msgs/msg/Point32', show_comments=False)
    ['float32 x', 'float32 y', 'float32 z']
    """
    package, kind, name, path = resolve_interface(type_name)
    key = f'{package}/{kind}/{name}'
    if key in _seen:
        raise CliError(f"Recursive interface definition: {' -> '.join((*_seen, key))}")
    out: list[str] = []
    tabs = '\t' * indent
    for raw in path.read_text(encoding='utf-8').splitlines():
        line = parse_line(raw, package)
        if show_comments:
            out.append(f'{tabs}{line.text}' if line.text else '')
        elif not line.is_blank_or_comment:
            out.append(f'{tabs}{line.code}')
        if line.nested_type:
            out.extend(show_lines(
                line.nested_type, show_nested_comments, show_nested_comments, indent + 1,
                (*_seen, key)))
    return out
