"""ROS parameter descriptors from the parameter schema: description with unit, range,
choices, read-only; and a declaration that names what is accepted when a value is refused."""

from __future__ import annotations

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import ParameterException
from rclpy.node import Node

from rocking_monitor.io import params as table


def descriptor(p: table.Param) -> ParameterDescriptor:
    d = ParameterDescriptor(description=f'{p.description} [{p.unit}]' if p.unit else
                            p.description, read_only=p.read_only)
    if p.choices:
        d.additional_constraints = 'one of: ' + ', '.join(p.choices)
    if isinstance(p.default, float) and p.low is not None and p.high is not None:
        d.floating_point_range = [FloatingPointRange(from_value=float(p.low),
                                                     to_value=float(p.high), step=0.0)]
    if isinstance(p.default, int) and not isinstance(p.default, bool) and p.low is not None:
        d.integer_range = [IntegerRange(from_value=int(p.low), to_value=int(p.high), step=0)]
    return d


def declare(node: Node, name: str, p: table.Param) -> None:
    """Declare ``name`` on ``node`` from its schema entry; ConfigError (naming what is
    accepted) when the given value does not fit."""
    try:
        node.declare_parameter(name, p.default, descriptor(p))
    except (ParameterException, TypeError) as err:
        accepted = f'one of {", ".join(p.choices)}' if p.choices else (
            f'{type(p.default).__name__}' + (f' in [{p.low}, {p.high}] {p.unit}'
                                             if p.low is not None else ''))
        raise table.ConfigError(f'parameter {name}: {err} (accepted: {accepted})') from None
