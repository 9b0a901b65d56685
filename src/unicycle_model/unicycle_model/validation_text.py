"""Pydantic validation errors in our phrasing: the one phraser of every schema here.

Every schema (the scenario file, campaign files, the scenario's ``surface`` section, the list
parameters ``ground_map``, ``surface_switches`` and ``disturbances``) reports its first
problem through :func:`error_text`, which finds the key path (list indices as ``[i]``, the
tag of a discriminated union skipped), the allowed keys of an unknown one, the field's
marker (:class:`Unit`, :class:`Number`, :class:`Choice`) and a problem our own validators
raised (a ``PydanticCustomError`` whose context carries ``problem`` and ``key``), the same way
for all.  Two forms, by what was validated:

``form='key'`` (a file section)
    ``<key path>: <problem>`` -- ``initial.wheel_speed: expected a number rad/s, got str 'x'``
``form='value'`` (a list of mappings, from a file or a node parameter)
    ``<root>[i].<key> = <value> <problem>`` -- ``ground_map[0].surface = 'ice' is not a
    surface; expected one of ...``, naming the value and the allowed range.

No ROS import.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Annotated, Any, Literal, get_args

from pydantic import Field, ValidationError

__all__ = ['Unit', 'Number', 'Choice', 'kind_of', 'error_text']


@dataclasses.dataclass(frozen=True)
class Unit:
    """Metadata of a number field: its unit, shown in error messages."""

    unit: str


@dataclasses.dataclass(frozen=True)
class Number:
    """Metadata of a number field: its allowed range and unit, for error messages.

    :param low: lowest value (``-inf``: none).
    :param high: highest value (``inf``: none).
    :param unit: unit shown after the range.
    :param low_open: ``low`` itself excluded.
    """

    low: float = -math.inf
    high: float = math.inf
    unit: str = ''
    low_open: bool = False

    def range_text(self) -> str:
        lo = '(-inf' if self.low == -math.inf else f'{"(" if self.low_open else "["}{self.low!r}'
        hi = 'inf)' if self.high == math.inf else f'{self.high!r}]'
        return f'{lo}, {hi} {self.unit}'.rstrip()

    def metadata(self) -> tuple[Any, Number]:
        """The metadata of ``Annotated[float, ...]``: strict (no strings, no bools), finite,
        in range (a pydantic ``Field``), then this marker."""
        bounds: dict[str, Any] = {}     # Any: Field's overloads take each bound by name
        if self.low != -math.inf:
            bounds['gt' if self.low_open else 'ge'] = self.low
        if self.high != math.inf:
            bounds['le'] = self.high
        return Field(strict=True, allow_inf_nan=False, **bounds), self


@dataclasses.dataclass(frozen=True)
class Choice:
    """Metadata of a name field: the allowed names and what they are (``'surface'``)."""

    names: tuple[str, ...]
    what: str = ''

    def annotated(self) -> Any:
        """``Annotated[Literal[*names], self]``: one of the names."""
        return Annotated[Literal[self.names], self]


_MARKERS = (Unit, Number, Choice)


def kind_of(value: Any) -> str:
    """``type value`` for error messages."""
    if value is None:
        return 'nothing (null)'
    return f'{type(value).__name__} {value!r}'


# ---------------------------------------------------------------- walking the schema
def _fields(cls: Any) -> Mapping[str, Any]:
    """The pydantic fields of a model or pydantic dataclass (``{}``: neither)."""
    return getattr(cls, '__pydantic_fields__', None) or getattr(cls, 'model_fields', None) or {}


def _keys(cls: Any) -> list[str]:
    """The keys of ``cls`` as the files write them (``kind`` second, after ``t``)."""
    out = list(_fields(cls))
    if 'kind' in out:
        out.remove('kind')
        out.insert(1, 'kind')
    return out


def _marker(info: Any) -> Any:
    for m in getattr(info, 'metadata', ()) or ():
        if isinstance(m, _MARKERS):
            return m
    return None


def _models(annotation: Any) -> list[Any]:
    """Every model class in ``annotation`` (unions, ``Annotated``, ``list[...]`` opened)."""
    found: list[Any] = []
    stack = [annotation]
    while stack:
        tp = stack.pop(0)
        if _fields(tp) and isinstance(tp, type):
            found.append(tp)
            continue
        stack.extend(get_args(tp))
    return found


def _annotation_marker(annotation: Any) -> Any:
    stack = [annotation]
    while stack:
        tp = stack.pop()
        for m in getattr(tp, '__metadata__', ()):
            if isinstance(m, _MARKERS):
                return m
        stack.extend(get_args(tp))
    return None


def _tag_of(cls: Any) -> tuple[str, ...]:
    """The values of a ``kind: Literal[...]`` field (a discriminated union's tag)."""
    info = _fields(cls).get('kind')
    return tuple(a for a in get_args(getattr(info, 'annotation', None)) if isinstance(a, str))


@dataclasses.dataclass
class _Place:
    """Where a location points: its key path, the model holding the last key, its marker,
    the models the value there may be (a mapping's)."""

    path: str
    parent: Any
    marker: Any
    inner: list[Any]


def _place(model: Any, loc: tuple[Any, ...]) -> _Place:
    """Walk ``loc`` from ``model``: tags of discriminated unions and pydantic's internal
    parts (``function-...``, ``tagged-union[...]``) are not keys of the file."""
    path = ''
    candidates = [model]
    parent: Any = model
    marker: Any = None
    for part in loc:
        if isinstance(part, int):
            path += f'[{part}]'
            continue
        tagged = [c for c in candidates if part in _tag_of(c)]
        if tagged:
            candidates = tagged
            continue
        if str(part).startswith(('function-', 'tagged-union')):
            continue
        path = f'{path}.{part}' if path else str(part)
        parent = next((c for c in candidates if part in _fields(c)), None)
        info = _fields(parent).get(part) if parent is not None else None
        marker = _marker(info) or (_annotation_marker(info.annotation) if info else None)
        candidates = _models(info.annotation) if info is not None else []
    return _Place(path, parent, marker, candidates)


def _custom(e: Mapping[str, Any]) -> bool:
    """A problem raised by our own validators (context: ``problem``, ``key``)."""
    return 'problem' in (e.get('ctx') or {})


# ------------------------------------------------------------------------- phrasing
_ORDER = {'union_tag_not_found': 0, 'union_tag_invalid': 0, 'model_attributes_type': 0,
          'dataclass_type': 0, 'model_type': 0, 'dict_type': 0,
          'unexpected_keyword_argument': 1, 'extra_forbidden': 1, 'missing': 2,
          'missing_argument': 2}
_MAPPING_KINDS = ('model_type', 'model_attributes_type', 'dict_type', 'dataclass_type')
_UNKNOWN_KINDS = ('extra_forbidden', 'unexpected_keyword_argument')
_MISSING_KINDS = ('missing', 'missing_argument')
#: pydantic's bound errors: the comparison and the context key of the bound
_BOUNDS = {'greater_than': ('>', 'gt'), 'greater_than_equal': ('>=', 'ge'),
           'less_than_equal': ('<=', 'le')}
#: pydantic's type errors of a key: what was expected
_EXPECTED = {'string_type': 'a string', 'bool_type': 'true or false'}


def error_text(err: ValidationError, model: Any, root: str = '', *, form: str = 'key',
               mapping_hint: str = '', unknown_hint: str = '') -> str:
    """Our phrasing of ``err``'s first problem (see the module docstring for the forms).

    :param err: pydantic's error.
    :param model: the validated model class; for a list in ``form='value'`` its item class,
        or ``{tag: class}`` for a discriminated union on ``kind``.
    :param root: the name of the validated value (``surface``, ``ground_map``); ``''``: the
        whole file.
    :param form: ``'key'`` or ``'value'``.
    :param mapping_hint: what the value must be, after "expected a mapping".
    :param unknown_hint: text after "unknown key" (``form='value'``).
    """
    if form == 'value':
        return _value_text(err, root, model, mapping_hint, unknown_hint)
    return _key_text(err, model, root, mapping_hint)


def _key_text(err: ValidationError, model: Any, root: str, mapping_hint: str) -> str:
    e = err.errors()[0]
    loc, kind, value, ctx = tuple(e['loc']), e['type'], e.get('input'), e.get('ctx') or {}
    place = _place(model, loc)
    key = '.'.join(p for p in (root, place.path) if p).replace('.[', '[')
    marker = place.marker
    unit = getattr(marker, 'unit', '')
    u = f' {unit}' if unit else ''

    def at(k: str, problem: str) -> str:
        return f'{k}: {problem}' if k else problem

    if _custom(e):
        rel = ctx.get('key') or ''
        full = key + rel if rel.startswith((' ', '[')) or not key else \
            (f'{key}.{rel}' if rel else key)
        return at(full, ctx.get('problem', ''))
    if kind in _UNKNOWN_KINDS:
        inner = _place(model, loc[:-1]).inner
        return at(key, f'unknown key; allowed: {", ".join(_fields(inner[0]) if inner else ())}')
    if kind in _MISSING_KINDS:
        return at(key, 'missing key')
    if kind in _MAPPING_KINDS:
        return at(key, f'expected a mapping{mapping_hint}, got {kind_of(value)}')
    if kind == 'list_type':
        return at(key, f'expected a list of changes, got {kind_of(value)}')
    if kind in ('union_tag_invalid', 'union_tag_not_found'):
        tag = ctx.get('tag') if kind == 'union_tag_invalid' else None
        tags = ', '.join(t for m in place.inner for t in _tag_of(m))
        return at(key + '.kind', f'{tag!r}: expected one of {tags}')
    if isinstance(marker, Choice):
        what = f'is not a {marker.what}' if marker.what else 'is not allowed'
        return at(key, f'{value!r} {what}; expected one of {", ".join(marker.names)}')
    if kind in ('float_type', 'float_parsing', 'int_type'):
        return at(key, f'expected a number{u}, got {kind_of(value)}')
    if kind == 'finite_number':
        return at(key, f'{value!r} is not a finite number')
    if kind in _BOUNDS:
        op, bound = _BOUNDS[kind]
        return at(key, f'{value:g}{u} must be {op} {ctx[bound]:g}')
    if kind in _EXPECTED:
        return at(key, f'expected {_EXPECTED[kind]}, got {kind_of(value)}')
    return at(key, f'{e["msg"]} (got {kind_of(value)})')


def _value_text(err: ValidationError, root: str, types: Mapping[str, Any] | Any,
                mapping_hint: str, unknown_hint: str) -> str:
    errors = err.errors()
    first_item = errors[0]['loc'][:1]
    same = [e for e in errors if e['loc'][:1] == first_item]
    e = min(same, key=lambda e: _ORDER.get(e['type'], 3))
    loc = list(e['loc'])
    where = root
    cls = types
    tag = None
    if loc and isinstance(loc[0], int):
        where = f'{root}[{loc.pop(0)}]'
    if isinstance(types, Mapping):
        cls = None
        if loc and loc[0] in types:
            tag = str(loc.pop(0))      # a key of types: a str already
            cls = types[tag]
    kinds = ', '.join(types) if isinstance(types, Mapping) else ''
    field = str(loc[0]) if loc else ''
    value, kind, ctx = e.get('input'), e['type'], e.get('ctx') or {}
    if kind == 'list_type':
        return f'{root} = {value!r}: expected a YAML list'
    if kind == 'union_tag_not_found':
        return f'{where}.kind: missing key (one of {kinds})'
    if kind == 'union_tag_invalid':
        return f'{where}.kind = {ctx.get("tag")!r} is not allowed; expected one of {kinds}'
    if not field and kind in _MAPPING_KINDS:
        return f'{where} = {value!r}: expected a mapping{mapping_hint}'
    if _custom(e):
        key = ctx.get('key') or ''
        return f'{where}{"." + key if key else ""}: {ctx.get("problem")}'
    path = f'{where}.{field}' if field else where
    kind_text = f' for kind {tag}' if tag else unknown_hint
    if kind in _UNKNOWN_KINDS:
        allowed = ', '.join(_keys(cls)) if cls is not None else ''
        return f'{path}: unknown key{kind_text}; allowed: {allowed}'
    if kind in _MISSING_KINDS:
        return f'{path}: missing key' + (f' (kind {tag})' if tag else '')
    marker = _marker(_fields(cls).get(field)) if cls is not None else None
    if isinstance(marker, Choice):
        if marker.what:
            return (f'{path} = {value!r} is not a {marker.what}; expected one of '
                    f'{", ".join(marker.names)}')
        return f'{path} = {value!r} is not allowed; expected one of {", ".join(marker.names)}'
    if isinstance(marker, Number):
        unbounded = marker.low == -math.inf and marker.high == math.inf
        if kind in ('float_type', 'float_parsing') or (kind == 'finite_number' and unbounded):
            return (f'{path} = {value!r}: expected a finite number' if unbounded else
                    f'{path} = {value!r}: expected a number in {marker.range_text()}')
        return f'{path} = {float(value)!r} is out of range {marker.range_text()}'
    if kind == 'string_type':
        return f'{path} = {value!r}: expected a string'
    return f'{path} = {value!r}: {e["msg"]}'
