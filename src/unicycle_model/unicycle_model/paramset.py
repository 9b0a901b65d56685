"""Validated parameter sets: dataclasses whose fields carry unit, range and source.

A parameter set is a frozen dataclass deriving from :class:`ParamSet`.  Each scalar field
(``float``, ``int``, ``bool``, ``str``, or a list of strings typed ``tuple[str, ...]``) is
declared with :func:`param`, which records its unit, allowed range, description and
where the value comes from (thesis equation, derivation, assumption).  Nested parameter
sets are fields whose type is another :class:`ParamSet`.  A string list comes as a YAML
list (a list or tuple of strings; a single comma-separated string is refused) and is held
as a tuple; ``choices`` then applies to each item.

The same metadata drives

* validation on construction (type, finiteness, range; errors name the parameter, the
  value and the allowed range),
* building a set from a flat ``{"robot.wheel.radius": 0.2477, ...}`` mapping, as ROS 2
  delivers parameters, or from the nested mapping of a params YAML file,
* declaring the parameters on a ROS node with full descriptors (done by
  ``unicycle_ros.params``; this module has no ROS dependency).

Values live in ``config/*.yaml`` only; the dataclasses hold no defaults for physical
values, so there is one source of truth per value.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, TypeVar

__all__ = ['ParamSet', 'ParamSpec', 'ParameterError', 'param', 'flatten', 'unflatten',
           'STRING_LIST', 'is_string_list']

T = TypeVar('T', bound='ParamSet')


class ParameterError(ValueError):
    """A parameter value is missing, of the wrong type, or out of its allowed range."""


@dataclass(frozen=True)
class ParamSpec:
    """Metadata of one scalar parameter.

    :param unit: SI unit, e.g. ``'m'``, ``'kg*m^2'``, ``'N*m (motor shaft)'``; ``''`` if none.
    :param low: smallest allowed value (inclusive), ``None`` for unbounded.
    :param high: largest allowed value (inclusive), ``None`` for unbounded.
    :param doc: one-line description.
    :param source: where the value comes from (thesis equation, derivation, assumption).
    :param read_only: ``True`` when the value cannot change while a node runs.
    :param choices: allowed values for string parameters.
    """

    unit: str
    low: float | None
    high: float | None
    doc: str
    source: str
    read_only: bool = True
    choices: tuple[str, ...] = ()

    def range_text(self) -> str:
        """Human-readable allowed range, e.g. ``'[0.05, 1.0] m'``."""
        if self.choices:
            return 'one of ' + ', '.join(repr(c) for c in self.choices)
        lo = '-inf' if self.low is None else repr(self.low)
        hi = 'inf' if self.high is None else repr(self.high)
        return f'[{lo}, {hi}] {self.unit}'.rstrip()


def param(unit: str, low: float | None = None, high: float | None = None, *, doc: str,
          source: str, read_only: bool = True, choices: Sequence[str] = (),
          default: Any = dataclasses.MISSING) -> Any:
    """Declare a scalar parameter field with its metadata (see :class:`ParamSpec`)."""
    spec = ParamSpec(unit, low, high, doc, source, read_only, tuple(choices))
    if default is dataclasses.MISSING:
        return field(metadata={'spec': spec})
    return field(default=default, metadata={'spec': spec})


#: The type of a string-list parameter field.
STRING_LIST = tuple[str, ...]


def is_string_list(ftype: Any) -> bool:
    """``True`` for a ``tuple[str, ...]`` field type (a list-of-strings parameter)."""
    return typing.get_origin(ftype) is tuple and typing.get_args(ftype) == (str, ...)


def _is_paramset(ftype: Any) -> bool:
    return isinstance(ftype, type) and not typing.get_args(ftype) and issubclass(ftype, ParamSet)


def _field_types(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


@dataclass(frozen=True)
class ParamSet:
    """Base class of validated, frozen parameter sets."""

    def __post_init__(self) -> None:
        types = _field_types(type(self))
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            ftype = types[f.name]
            if _is_paramset(ftype):
                if not isinstance(value, ftype):
                    raise ParameterError(f'{f.name}: expected a {ftype.__name__} parameter set')
                continue
            spec: ParamSpec = f.metadata['spec']
            object.__setattr__(self, f.name, _check_scalar(f.name, value, ftype, spec))
        self.validate()

    def validate(self) -> None:
        """Cross-field checks; override in subclasses (raise :class:`ParameterError`)."""

    # ----------------------------------------------------------------- construction
    @classmethod
    def from_mapping(cls: type[T], values: Mapping[str, Any], prefix: str = '') -> T:
        """Build from a nested mapping (a params-YAML subtree) or a flat dotted one.

        :param values: ``{'wheel': {'radius': 0.25, ...}, ...}`` or
            ``{'wheel.radius': 0.25, ...}`` (keys relative to ``prefix``).
        :param prefix: dotted name of this set, used in error messages.
        :raises ParameterError: on a missing, unknown, mistyped or out-of-range value.
        """
        nested = unflatten(values)
        return cls._from_nested(nested, prefix)

    @classmethod
    def _from_nested(cls: type[T], nested: Mapping[str, Any], prefix: str) -> T:
        if not isinstance(nested, Mapping):
            raise ParameterError(f'{prefix or cls.__name__}: expected a mapping of parameters,'
                                 f' got {nested!r}')
        types = _field_types(cls)
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(nested) - known)
        if unknown:
            names = ', '.join(_join(prefix, k) for k in unknown)
            raise ParameterError(f'unknown parameter(s) {names}; known: {", ".join(sorted(known))}')
        kwargs: dict[str, Any] = {}
        for f in dataclasses.fields(cls):
            name = _join(prefix, f.name)
            ftype = types[f.name]
            if _is_paramset(ftype):
                kwargs[f.name] = ftype._from_nested(nested.get(f.name, {}), name)
                continue
            spec: ParamSpec = f.metadata['spec']
            if f.name in nested:
                kwargs[f.name] = _check_scalar(name, nested[f.name], ftype, spec)
            elif f.default is dataclasses.MISSING:
                raise ParameterError(f'missing parameter {name} ({spec.doc}; '
                                     f'{spec.range_text()})')
        try:
            return cls(**kwargs)
        except ParameterError as err:
            raise ParameterError(f'{prefix}: {err}' if prefix else str(err)) from None

    # ------------------------------------------------------------------ inspection
    @classmethod
    def specs(cls, prefix: str = '') -> Iterator[tuple[str, type, ParamSpec, Any]]:
        """Yield ``(dotted_name, python_type, spec, default)`` of every scalar parameter.

        ``python_type`` is ``float``, ``int``, ``bool``, ``str`` or :data:`STRING_LIST`;
        ``default`` is :data:`dataclasses.MISSING` when the field has none (a string
        list's default is a tuple).
        """
        types = _field_types(cls)
        for f in dataclasses.fields(cls):
            ftype = types[f.name]
            name = _join(prefix, f.name)
            if _is_paramset(ftype):
                yield from ftype.specs(name)
            else:
                yield name, ftype, f.metadata['spec'], f.default

    def to_flat(self, prefix: str = '') -> dict[str, Any]:
        """Flat ``{dotted_name: value}`` of every scalar parameter."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            name = _join(prefix, f.name)
            if isinstance(value, ParamSet):
                out.update(value.to_flat(name))
            else:
                out[name] = value
        return out

    def replace(self: T, **changes: Any) -> T:
        """Copy with some fields changed (validated like construction)."""
        return dataclasses.replace(self, **changes)


def _join(prefix: str, name: str) -> str:
    return f'{prefix}.{name}' if prefix else name


def _check_scalar(name: str, value: Any, ftype: Any, spec: ParamSpec) -> Any:
    """Type-, finiteness- and range-check one value; return it converted to ``ftype``."""
    if ftype is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(f'{name} = {value!r}: expected a number in '
                                 f'{spec.range_text()}')
        value = float(value)
        if not math.isfinite(value):
            raise ParameterError(f'{name} = {value!r} is not finite; allowed '
                                 f'{spec.range_text()}')
    elif ftype is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(f'{name} = {value!r}: expected an integer in '
                                 f'{spec.range_text()}')
    elif ftype is bool:
        if not isinstance(value, bool):
            raise ParameterError(f'{name} = {value!r}: expected true or false')
        return value
    elif ftype is str:
        if not isinstance(value, str):
            raise ParameterError(f'{name} = {value!r}: expected a string '
                                 f'({spec.range_text()})')
        if spec.choices and value not in spec.choices:
            raise ParameterError(f'{name} = {value!r} is not allowed; expected '
                                 f'{spec.range_text()}')
        return value
    elif is_string_list(ftype):
        return _check_string_list(name, value, spec)
    else:  # pragma: no cover - programming error in a ParamSet definition
        raise TypeError(f'{name}: unsupported parameter type {ftype!r}')
    if (spec.low is not None and value < spec.low) or (spec.high is not None and value > spec.high):
        raise ParameterError(f'{name} = {value!r} is out of range {spec.range_text()}')
    return value


def _check_string_list(name: str, value: Any, spec: ParamSpec) -> tuple[str, ...]:
    """A list or tuple of strings (each one of ``spec.choices`` if given) as a tuple."""
    allowed = f'a list of strings, each {spec.range_text()}' if spec.choices \
        else 'a list of strings'
    if isinstance(value, str) or not isinstance(value, (list, tuple)):
        raise ParameterError(f'{name} = {value!r}: expected {allowed} (a YAML list)')
    for i, item in enumerate(value):
        if not isinstance(item, str):
            raise ParameterError(f'{name}[{i}] = {item!r}: expected a string '
                                 f'({name} is {allowed})')
        if spec.choices and item not in spec.choices:
            raise ParameterError(f'{name}[{i}] = {item!r} is not allowed; expected '
                                 f'{spec.range_text()}')
    return tuple(value)


def flatten(nested: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    """``{'a': {'b': 1}}`` → ``{'a.b': 1}``."""
    out: dict[str, Any] = {}
    for key, value in nested.items():
        name = _join(prefix, str(key))
        if isinstance(value, Mapping):
            out.update(flatten(value, name))
        else:
            out[name] = value
    return out


def unflatten(values: Mapping[str, Any]) -> dict[str, Any]:
    """``{'a.b': 1}`` (or already nested) → ``{'a': {'b': 1}}``."""
    out: dict[str, Any] = {}
    for key, value in flatten(values).items():
        node = out
        parts = key.split('.')
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ParameterError(f'parameter {key!r} conflicts with a scalar at {part!r}')
        node[parts[-1]] = value
    return out
