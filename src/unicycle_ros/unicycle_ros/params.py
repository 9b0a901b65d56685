"""Declare a node's parameters from the model's :class:`~unicycle_model.paramset.ParamSet`.

Every scalar field becomes a ROS parameter named ``<prefix>.<field path>`` with a full
``ParameterDescriptor``: description (with unit and source), read-only flag and the
allowed range.  A string-list field (``tuple[str, ...]``) becomes a statically typed
``STRING_ARRAY`` parameter (a YAML list in the params file; an empty list or none leaves
the field's default).  Every parameter is statically typed (``dynamic_typing`` off): a float
parameter stays a float -- ``ros2 param set`` with an integer is refused by rclpy ("Wrong
parameter type") -- while an integer written for it in a params file (``fall_angle: 1``)
is read as the float it means.  Values come from the params files (``--params-file
config/*.yaml``); the declared parameter set is validated by the dataclass, and an error names the
parameter, the value and the allowed range.  Parameters that may change while running
(``read_only=False``) are re-validated on every set request and refused with a reason.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, Generic, TypeVar

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter

from unicycle_model.paramset import ParameterError, ParamSet, ParamSpec, is_string_list

__all__ = ['DeclaredParams', 'declare_params', 'descriptor_for']

P = TypeVar('P', bound=ParamSet)


def descriptor_for(name: str, ptype: Any, spec: ParamSpec) -> ParameterDescriptor:
    """The ``ParameterDescriptor`` of one parameter (description, unit, range, read-only)."""
    from rcl_interfaces.msg import ParameterType

    type_ids = {float: ParameterType.PARAMETER_DOUBLE, int: ParameterType.PARAMETER_INTEGER,
                bool: ParameterType.PARAMETER_BOOL, str: ParameterType.PARAMETER_STRING}
    text = spec.doc
    if spec.unit:
        text += f' [{spec.unit}]'
    text += f'; source: {spec.source}'
    if is_string_list(ptype):
        # Statically typed: a single string (a comma-separated list) is refused by rclpy.
        return ParameterDescriptor(
            name=name, type=ParameterType.PARAMETER_STRING_ARRAY, description=text,
            read_only=spec.read_only,
            additional_constraints='allowed: a list of strings'
                                   + (f', each {spec.range_text()}' if spec.choices else ''))
    allowed = 'true or false' if ptype is bool else spec.range_text()
    desc = ParameterDescriptor(
        name=name, type=type_ids[ptype], description=text, read_only=spec.read_only,
        additional_constraints=f'allowed: {allowed}')
    if ptype is float and spec.low is not None and spec.high is not None:
        desc.floating_point_range = [FloatingPointRange(
            from_value=float(spec.low), to_value=float(spec.high), step=0.0)]
    elif ptype is int and spec.low is not None and spec.high is not None:
        desc.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high),
                                           step=0)]
    return desc


_PTYPES = {float: Parameter.Type.DOUBLE, int: Parameter.Type.INTEGER,
           bool: Parameter.Type.BOOL, str: Parameter.Type.STRING}


def _as_float(value: Any) -> Any:
    """An integer default of a float field as a float (the declared type is DOUBLE)."""
    if isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def _float_override(node: Node, name: str) -> None:
    """A params-file integer for a float parameter (``fall_angle: 1``) as the float it
    means: rclpy keeps the overrides in ``_parameter_overrides`` (no public setter)."""
    overrides = getattr(node, '_parameter_overrides', None)
    if not isinstance(overrides, dict):
        return
    override = overrides.get(name)
    if override is not None and override.type_ == Parameter.Type.INTEGER:
        overrides[name] = Parameter(name, Parameter.Type.DOUBLE, float(override.value))


class DeclaredParams(Generic[P]):
    """A parameter set declared on a node, kept current when writable parameters change.

    :param node: the node that owns the parameters.
    :param cls: the parameter-set class.
    :param prefix: parameter name prefix, e.g. ``'robot'`` or ``'friction'``.
    :param on_change: called with the new validated set after an accepted change.
    :raises ParameterError: when a value is missing, mistyped or out of range (the
        message names the parameter, the value and the allowed range).
    """

    def __init__(self, node: Node, cls: type[P], prefix: str,
                 on_change: Callable[[P], None] | None = None) -> None:
        self._node = node
        self._cls = cls
        self._prefix = prefix
        self._on_change = on_change
        self._specs = {name: (ptype, spec) for name, ptype, spec, _ in cls.specs(prefix)}
        flat: dict[str, Any] = {}
        for name, ptype, spec, default in cls.specs(prefix):
            value: Any = None if default is dataclasses.MISSING else default
            if is_string_list(ptype):
                # [] would be inferred as a byte array: declare the type, keep the default
                # in the parameter set (an unset parameter gives the default).
                value = list(value) if value else Parameter.Type.STRING_ARRAY
            elif value is None:
                # no default: statically typed and uninitialized unless a file gives it
                # (a missing value is then named by the parameter set)
                value = _PTYPES[ptype]
            if ptype is float:
                value = _as_float(value)
                _float_override(node, name)
            try:
                declared = node.declare_parameter(name, value, descriptor_for(name, ptype, spec))
            except InvalidParameterTypeException:
                override = getattr(node, '_parameter_overrides', {}).get(name)
                shown = override.value if override is not None else '?'
                want = ('a list of strings (a YAML list, not a comma-separated string)'
                        if is_string_list(ptype) else
                        f'a {ptype.__name__} in {spec.range_text()}')
                raise ParameterError(f'{name} = {shown!r}: expected {want}') from None
            except InvalidParameterValueException as err:
                # rclpy keeps command-line/params-file overrides here (no public getter).
                override = getattr(node, '_parameter_overrides', {}).get(name)
                shown = override.value if override is not None else '?'
                raise ParameterError(f'{name} = {shown!r} is out of range '
                                     f'{spec.range_text()} ({err})') from None
            if declared.type_ != Parameter.Type.NOT_SET:
                flat[name[len(prefix) + 1:] if prefix else name] = declared.value
        self.value: P = cls.from_mapping(flat, prefix)
        node.add_on_set_parameters_callback(self._validate)
        node.add_post_set_parameters_callback(self._apply)

    def _candidate(self, params: list[Parameter]) -> P | None:
        mine = [p for p in params if p.name in self._specs]
        if not mine:
            return None
        flat = self.value.to_flat()
        for p in mine:
            flat[p.name[len(self._prefix) + 1:] if self._prefix else p.name] = p.value
        return self._cls.from_mapping(flat, self._prefix)

    def _validate(self, params: list[Parameter]) -> SetParametersResult:
        try:
            self._candidate(params)
        except ParameterError as err:
            self._node.get_logger().warning(f'parameter change refused: {err}')
            return SetParametersResult(successful=False, reason=str(err))
        return SetParametersResult(successful=True)

    def _apply(self, params: list[Parameter]) -> None:
        new = self._candidate(params)
        if new is None:
            return
        self.value = new
        changed = ', '.join(f'{p.name}={p.value!r}' for p in params if p.name in self._specs)
        self._node.get_logger().info(f'parameters changed (apply at next step): {changed}')
        if self._on_change is not None:
            self._on_change(new)


def declare_params(node: Node, cls: type[P], prefix: str,
                   on_change: Callable[[P], None] | None = None) -> DeclaredParams[P]:
    """Declare ``cls``'s parameters on ``node`` under ``prefix`` (see :class:`DeclaredParams`)."""
    return DeclaredParams(node, cls, prefix, on_change)
