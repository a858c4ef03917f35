"""Conversions between ``rcl_interfaces/msg/ParameterValue`` and Python values.

Used by ``ros2 param get|set|dump``: the type labels ros2cli prints (``Integer value is:``),
the parsing of a value typed on the command line (YAML, as ``ros2 param set`` does) and
the nesting of dotted parameter names in a dump.
"""

from __future__ import annotations

from typing import Any

import yaml

# ParameterType constants of rcl_interfaces/msg/ParameterType.
NOT_SET, BOOL, INTEGER, DOUBLE, STRING = 0, 1, 2, 3, 4
BYTE_ARRAY, BOOL_ARRAY, INTEGER_ARRAY, DOUBLE_ARRAY, STRING_ARRAY = 5, 6, 7, 8, 9

_FIELDS = {
    BOOL: ('bool_value', 'Boolean value is:'),
    INTEGER: ('integer_value', 'Integer value is:'),
    DOUBLE: ('double_value', 'Double value is:'),
    STRING: ('string_value', 'String value is:'),
    BYTE_ARRAY: ('byte_array_value', 'Byte values are:'),
    BOOL_ARRAY: ('bool_array_value', 'Boolean values are:'),
    INTEGER_ARRAY: ('integer_array_value', 'Integer values are:'),
    DOUBLE_ARRAY: ('double_array_value', 'Double values are:'),
    STRING_ARRAY: ('string_array_value', 'String values are:'),
}
TYPE_NAMES = {NOT_SET: 'not set', BOOL: 'boolean', INTEGER: 'integer', DOUBLE: 'double',
              STRING: 'string', BYTE_ARRAY: 'byte array', BOOL_ARRAY: 'boolean array',
              INTEGER_ARRAY: 'integer array', DOUBLE_ARRAY: 'double array',
              STRING_ARRAY: 'string array'}


def to_python(value: Any) -> Any:
    """Return the Python value held by a ``ParameterValue``.

    Parameters
    ----------
    value : rcl_interfaces.msg.ParameterValue
        The message.

    Returns
    -------
    Any
        ``bool``, ``int``, ``float``, ``str``, a list of them, ``bytes`` or None (not set).

    Examples
    --------
    >>> from rcl_interfaces.msg import ParameterValue
    >>> to_python(ParameterValue(type=7, integer_array_value=[1, 2]))
    [1, 2]
    """
    if value.type == NOT_SET:
        return None
    if value.type not in _FIELDS:
        raise ValueError(f'unknown parameter type {value.type}')
    raw = getattr(value, _FIELDS[value.type][0])
    if value.type == BYTE_ARRAY:
        return b''.join(raw)
    if value.type in (BOOL_ARRAY, INTEGER_ARRAY, DOUBLE_ARRAY, STRING_ARRAY):
        return list(raw)
    return raw


def get_line(value: Any, hide_type: bool = False) -> str:
    """Return the line ``ros2 param get`` prints.

    Parameters
    ----------
    value : rcl_interfaces.msg.ParameterValue
        The value returned by the node's ``get_parameters`` service.
    hide_type : bool
        Print only the value (``--hide-type``).

    Returns
    -------
    str
        E.g. ``'Integer value is: 5'`` or ``'Parameter not set.'``.

    Examples
    --------
    >>> from rcl_interfaces.msg import ParameterValue
    >>> get_line(ParameterValue(type=3, double_value=1.5))
    'Double value is: 1.5'
    """
    if value.type == NOT_SET:
        return 'Parameter not set.'
    python = to_python(value)
    if hide_type:
        return str(python)
    return f'{_FIELDS[value.type][1]} {python}'


def from_python(python: Any) -> Any:
    """Build a ``ParameterValue`` from a Python value.

    Parameters
    ----------
    python : bool, int, float, str, bytes, list or None
        Lists must hold one kind of item (bools, ints, floats (ints allowed) or strings).

    Returns
    -------
    rcl_interfaces.msg.ParameterValue
        The typed message.

    Raises
    ------
    TypeError
        For a value no parameter type can hold.

    Examples
    --------
    >>> from_python([1, 2.5]).type == DOUBLE_ARRAY
    True
    """
    from rcl_interfaces.msg import ParameterValue
    if python is None:
        return ParameterValue(type=NOT_SET)
    if isinstance(python, bool):
        return ParameterValue(type=BOOL, bool_value=python)
    if isinstance(python, int):
        return ParameterValue(type=INTEGER, integer_value=python)
    if isinstance(python, float):
        return ParameterValue(type=DOUBLE, double_value=python)
    if isinstance(python, str):
        return ParameterValue(type=STRING, string_value=python)
    if isinstance(python, bytes):
        return ParameterValue(type=BYTE_ARRAY, byte_array_value=[bytes([b]) for b in python])
    if isinstance(python, (list, tuple)):
        items = list(python)
        if all(isinstance(v, bool) for v in items):
            return ParameterValue(type=BOOL_ARRAY, bool_array_value=items)
        if all(isinstance(v, int) and not isinstance(v, bool) for v in items):
            return ParameterValue(type=INTEGER_ARRAY, integer_array_value=items)
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in items):
            return ParameterValue(type=DOUBLE_ARRAY, double_array_value=[float(v) for v in items])
        if all(isinstance(v, str) for v in items):
            return ParameterValue(type=STRING_ARRAY, string_array_value=items)
    raise TypeError(
        'a parameter holds a bool, int, float, str, bytes or a list of one of bool, int, '
        f'float, str; got {python!r}')


def from_text(text: str) -> Any:
    """Parse a value typed on the command line, as ``ros2 param set`` does.

    Parameters
    ----------
    text : str
        YAML scalar or list, e.g. ``'5'``, ``'1.5'``, ``'true'``, ``'[1, 2]'``, ``'foo'``.

    Returns
    -------
    rcl_interfaces.msg.ParameterValue
        Typed by the YAML value; text that YAML cannot read, a mapping or a mixed list is a
        string parameter holding ``text``.

    Examples
    --------
    >>> from_text('5').integer_value, from_text('foo').string_value
    (5, 'foo')
    """
    try:
        python = yaml.safe_load(text)
    except yaml.YAMLError:
        python = text
    if python is None:
        python = text
    try:
        return from_python(python)
    except TypeError:
        return from_python(text)


def nest_parameters(names: list[str], values: list[Any]) -> dict[str, Any]:
    """Nest dotted parameter names into dicts, as ``ros2 param dump`` writes them.

    Parameters
    ----------
    names : list of str
        Parameter names such as ``'a.b.c'``.
    values : list
        Their Python values, same length.

    Returns
    -------
    dict
        ``{'a': {'b': {'c': value}}}``.

    Examples
    --------
    >>> nest_parameters(['a.b', 'a.c', 'd'], [1, 2, 3])
    {'a': {'b': 1, 'c': 2}, 'd': 3}
    """
    if len(names) != len(values):
        raise ValueError(f'names and values must have the same length, got {len(names)} '
                         f'and {len(values)}')
    out: dict[str, Any] = {}
    for name, value in zip(names, values, strict=True):
        node = out
        *parents, leaf = name.split('.')
        for part in parents:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                child = node[part] = {'': child}
            node = child
        node[leaf] = value
    return out
