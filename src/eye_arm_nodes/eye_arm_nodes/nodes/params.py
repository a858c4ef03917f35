"""Declaring typed, described, ranged parameters in one line each."""
from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)


def declare(node, name: str, default, description: str,
            value_range: tuple[float, float] | None = None,
            choices: Sequence[str] | None = None, read_only: bool = False):
    """Declare a parameter with a description (and a range or choices) and return its value.

    Parameters
    ----------
    node : rclpy.node.Node
    name : str
    default : bool, int, float, str or list
        The typed default; the parameter keeps this type.
    description : str
        What the parameter does, with its unit.
    value_range : (low, high), optional
        Inclusive range for int and float parameters.
    choices : sequence of str, optional
        The accepted values of a string parameter (named in the description, and enforced by
        :func:`enforce_choices`).
    read_only : bool
        Whether the parameter may change after start-up.
    """
    text = description
    if choices:
        text += ' One of: ' + ', '.join(choices) + '.'
    descriptor = ParameterDescriptor(description=text, read_only=read_only)
    if value_range is not None:
        low, high = value_range
        if isinstance(default, bool):
            raise TypeError(f'parameter {name}: a range needs an int or float default')
        if isinstance(default, int):
            descriptor.integer_range = [IntegerRange(from_value=int(low), to_value=int(high),
                                                     step=0)]
        else:
            descriptor.floating_point_range = [FloatingPointRange(
                from_value=float(low), to_value=float(high), step=0.0)]
    value = node.declare_parameter(name, default, descriptor).value
    if choices and value not in choices:
        raise ValueError(f'parameter {name}={value!r} is not accepted; one of: '
                         + ', '.join(choices))
    return value


def enforce_choices(node, choices: dict[str, Sequence[str]]) -> None:
    """Refuse later ``ros2 param set`` calls that give a string parameter an unknown value."""

    def check(parameters):
        for parameter in parameters:
            allowed = choices.get(parameter.name)
            if allowed is not None and parameter.value not in allowed:
                return SetParametersResult(
                    successful=False,
                    reason=f'{parameter.name}={parameter.value!r} is not accepted; one of: '
                           + ', '.join(allowed))
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(check)


def apply_changes(node, targets: dict[str, str | Callable[[Any], None]]) -> None:
    """Make later ``ros2 param set`` calls of these parameters take effect.

    Parameters
    ----------
    node : rclpy.node.Node
        The node that declared the parameters.
    targets : dict
        Parameter name -> the node attribute that holds its value (set to the new value), or
        a function called with the new value.

    Notes
    -----
    The values were read once at start-up; without this a changeable parameter would accept
    a new value and go on acting on the old one. Ranges and choices are checked before
    (by the descriptors and :func:`enforce_choices`), so only accepted values arrive here.
    """
    unknown = [name for name in targets if not node.has_parameter(name)]
    if unknown:
        raise ValueError(f'parameters {unknown} are not declared by {node.get_name()}')

    def apply(parameters) -> None:
        for parameter in parameters:
            target = targets.get(parameter.name)
            if target is None:
                continue
            if callable(target):
                target(parameter.value)
            else:
                setattr(node, target, parameter.value)
            node.get_logger().info(f'parameter {parameter.name} is now {parameter.value!r}')

    node.add_post_set_parameters_callback(apply)
