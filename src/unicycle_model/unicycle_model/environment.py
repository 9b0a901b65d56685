"""The plant's environment as data: floor surfaces, tire pressure, ground map, scripted events.

What the emulator simulates (:mod:`unicycle_plant.surfaces`, :mod:`unicycle_plant.disturbances`)
is described here, with its validation (pydantic v2; events are a discriminated union on
``kind``).  No ROS dependency, no simulation.

* **Surfaces** (ch 5): the five floors the thesis ran on, each a factor on the tiled-floor
  tire yaw friction levels (eq 2.14, eq 3.124 were measured on tile at 55 psi) and a
  rolling-resistance coefficient ``C_rr`` [1].  The factors are assumptions, not thesis
  numbers; their reasoning is the surface-scale table of
  ``docs/thesis.md#chapter-3-friction-and-its-compensation`` (Surfaces).
* **Tire pressure** [psi]: 55 psi in every thesis experiment (eq 2.14); the contact patch
  radius goes as ``p^-1/2``, so friction and rolling resistance scale with
  ``(55/p)^0.5`` (:func:`pressure_factor`).
* **Ground map**: axis-aligned regions of the floor in world x/y [m] of the contact point
  (omitted bounds are infinite), first match wins; the default surface applies elsewhere
  and may be switched at scripted times (:class:`SurfaceSwitch`).
* **Events** (disturbances scriptable from scenarios): ``push`` (external load on the
  frame for ``duration`` [s]), ``bias_step`` (an offset added to a sensor line from ``t``
  on), ``stuck_sensor`` (a line holds its last sample), ``torque_loss`` (a motor delivers
  ``1 - fraction`` of its torque).
  A lateral force ``F`` at height ``z`` is the roll torque ``-z F`` about the contact
  point; a longitudinal force is ``Q_alpha = F r_w``, ``Q_theta = F z``
  (:mod:`unicycle_model.longitudinal`).

A scenario file carries them in its ``surface``, ``ground_map`` and ``disturbances``
sections (:func:`parse_environment`, :func:`load_environment`)::

    surface: {initial: tile, tire_pressure_psi: 55, switches: [{t: 12.0, surface: wet_asphalt}]}
    ground_map:
      - {surface: rubber_mat, x_min: 8.0}
    disturbances:
      - {t: 8.0, kind: push, lateral_force: 60.0, height: 0.9, duration: 0.2}
      - {t: 15.0, kind: bias_step, line: yaw_rate, step: 0.01}
      - {t: 20.0, kind: stuck_sensor, line: roll_rate, duration: 0.5}
      - {t: 25.0, kind: torque_loss, motor: yaw, fraction: 0.3, duration: 5.0}

Errors are :class:`unicycle_model.paramset.ParameterError` (the list parsers) or
:class:`unicycle_model.config.ConfigError` (a file), naming the entry, the field, the value
and the allowed range.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal, TypeAlias, TypeVar

import yaml
from pydantic import ConfigDict, Field, TypeAdapter, ValidationError, model_validator
from pydantic.dataclasses import dataclass as pydantic_dataclass
from pydantic_core import PydanticCustomError

from .config import ConfigError, read_yaml
from .paramset import ParameterError
from .validation_text import Choice, Number, error_text, kind_of

__all__ = ['SurfacePreset', 'SURFACE_PRESETS', 'SURFACES', 'NOMINAL_TIRE_PRESSURE',
           'TIRE_PRESSURE_MIN', 'TIRE_PRESSURE_MAX', 'pressure_factor', 'Region',
           'SurfaceSwitch', 'LINES', 'MOTORS', 'KINDS', 'DEFAULT_PUSH_HEIGHT',
           'MAX_PUSH_TORQUE', 'MAX_PUSH_FORCE', 'MAX_PUSH_DURATION', 'MAX_TIME',
           'Push', 'BiasStep', 'StuckSensor', 'TorqueLoss', 'Event', 'Environment',
           'parse_yaml_list', 'parse_ground_map', 'parse_surface_switches',
           'parse_disturbances', 'parse_environment', 'load_environment']

# ------------------------------------------------------------------------- numbers
#: Tire pressure of every thesis experiment [psi] (eq 2.14, ch 2).
NOMINAL_TIRE_PRESSURE = 55.0
#: Tire pressures a scenario may set [psi] (catches bar or kPa typed as psi).
TIRE_PRESSURE_MIN = 20.0
TIRE_PRESSURE_MAX = 120.0


@dataclasses.dataclass(frozen=True)
class SurfacePreset:
    """One floor surface (reasoning: the surface-scale table of ``docs/thesis.md``, ch 3).

    :param name: preset name.
    :param friction_scale: factor on the tiled-floor tire yaw friction levels [1].
    :param rolling_resistance: rolling-resistance coefficient C_rr at 55 psi [1].
    :param description: one line.
    """

    name: str
    friction_scale: float
    rolling_resistance: float
    description: str


#: The surfaces of ch 5, by name (tile = thesis conditions; the scales are assumed, see
#: docs/thesis.md#chapter-3-friction-and-its-compensation).
SURFACE_PRESETS: dict[str, SurfacePreset] = {p.name: p for p in (
    SurfacePreset('tile', 1.00, 0.004, 'polished tiled laboratory floor (thesis conditions)'),
    SurfacePreset('rubber_mat', 1.60, 0.020, '1/4 inch rubber mat (assumed scale)'),
    SurfacePreset('dry_asphalt', 1.35, 0.008, 'dry asphalt paving (assumed scale)'),
    SurfacePreset('wet_asphalt', 0.90, 0.009, 'wet asphalt paving (assumed scale)'),
    SurfacePreset('pebbled_paving', 1.25, 0.012,
                  '3/4 inch pebbles in a concrete matrix (assumed scale)'),
)}

#: Names of the surface presets (the allowed values of ``plant.surface``).
SURFACES = tuple(SURFACE_PRESETS)

#: Sensor lines in the order of the plant's sensor sample and noise draw (ch 2).
LINES = ('roll_rate', 'pitch_rate', 'yaw_rate', 'roll', 'pitch', 'wheel_speed',
         'turntable_speed')
#: Motors a torque-loss fault can hit.
MOTORS = ('pitch', 'yaw')
#: Event kinds.
KINDS = ('push', 'bias_step', 'stuck_sensor', 'torque_loss')
#: Height of a push force when the event gives none [m]: the nominal centre of mass (ch 5).
DEFAULT_PUSH_HEIGHT = 0.9
#: Largest push torque [N*m] / force [N] / duration [s] accepted (catches unit slips).
MAX_PUSH_TORQUE = 1000.0
MAX_PUSH_FORCE = 2000.0
MAX_PUSH_DURATION = 10.0
#: Latest event time [s].
MAX_TIME = 24 * 3600.0
#: Largest sensor bias step [rad/s or rad].
MAX_LINE_STEP = 1.0
#: Largest push height [m].
MAX_PUSH_HEIGHT = 2.0


def pressure_factor(pressure_psi: float) -> float:
    """Factor on tire friction and rolling resistance for a tire pressure: ``(55/p)^0.5``.

    :param pressure_psi: tire pressure [psi], > 0.
    """
    if not (math.isfinite(pressure_psi) and pressure_psi > 0.0):
        raise ParameterError(f'tire pressure = {pressure_psi!r} psi must be > 0')
    return math.sqrt(NOMINAL_TIRE_PRESSURE / pressure_psi)


# ------------------------------------------------------------- schema annotations
def _num(low: float = -math.inf, high: float = math.inf, unit: str = '',
         low_open: bool = False) -> tuple[Any, Number]:
    """The metadata of a number field (``Annotated[float, *_num(...)]``)."""
    return Number(low, high, unit, low_open).metadata()


if TYPE_CHECKING:
    # The allowed names are only known at run time (the tuples above); mypy sees a str.
    _SurfaceName: TypeAlias = str
    _Line: TypeAlias = str
    _Motor: TypeAlias = str
else:
    _SurfaceName = Choice(SURFACES, 'surface').annotated()
    _Line = Choice(LINES).annotated()
    _Motor = Choice(MOTORS).annotated()
_Label: TypeAlias = Annotated[str, Field(strict=True)]
_Bound: TypeAlias = Annotated[float, *_num()]
_Time: TypeAlias = Annotated[float, *_num(0.0, MAX_TIME, 's')]
_SwitchTime: TypeAlias = Annotated[float, *_num(0.0, unit='s')]
_Duration: TypeAlias = Annotated[float, *_num(0.0, MAX_TIME, 's', low_open=True)]
_PushDuration: TypeAlias = Annotated[float, *_num(0.0, MAX_PUSH_DURATION, 's', low_open=True)]
_Torque: TypeAlias = Annotated[float, *_num(-MAX_PUSH_TORQUE, MAX_PUSH_TORQUE, 'N*m')]
_Force: TypeAlias = Annotated[float, *_num(-MAX_PUSH_FORCE, MAX_PUSH_FORCE, 'N')]
_Height: TypeAlias = Annotated[float, *_num(0.0, MAX_PUSH_HEIGHT, 'm', low_open=True)]
_Step: TypeAlias = Annotated[float, *_num(-MAX_LINE_STEP, MAX_LINE_STEP, 'rad/s or rad')]
_Fraction: TypeAlias = Annotated[float, *_num(0.0, 1.0)]
_Pressure: TypeAlias = Annotated[float, *_num(TIRE_PRESSURE_MIN, TIRE_PRESSURE_MAX, 'psi')]
_CONFIG = ConfigDict(extra='forbid')


def _fail(problem: str, key: str = '') -> PydanticCustomError:
    """A model-level error in our phrasing (``key``: the field it concerns, if any)."""
    return PydanticCustomError('environment', '{problem}', {'problem': problem, 'key': key})


# ------------------------------------------------------------------ the data types
@pydantic_dataclass(frozen=True, config=_CONFIG)
class Region:
    """An axis-aligned region of the floor, ``x_min <= x < x_max``, ``y_min <= y < y_max``.

    Omitted bounds are infinite (half planes, strips).

    :param surface: surface preset inside.
    :param x_min: [m, world x]
    :param x_max: [m]
    :param y_min: [m, world y]
    :param y_max: [m]
    """

    surface: _SurfaceName
    x_min: _Bound = -math.inf
    x_max: _Bound = math.inf
    y_min: _Bound = -math.inf
    y_max: _Bound = math.inf

    @model_validator(mode='after')
    def _nonempty(self) -> Region:
        for lo, hi in (('x_min', 'x_max'), ('y_min', 'y_max')):
            if not getattr(self, lo) < getattr(self, hi):
                raise _fail(f'{lo} = {getattr(self, lo)!r} must be below '
                            f'{hi} = {getattr(self, hi)!r} m')
        return self

    def contains(self, x: float, y: float) -> bool:
        """``True`` when the point (x, y) [m] is inside."""
        return self.x_min <= x < self.x_max and self.y_min <= y < self.y_max


@pydantic_dataclass(frozen=True, config=_CONFIG)
class SurfaceSwitch:
    """The default surface becomes ``surface`` at time ``t`` [s]."""

    t: _SwitchTime
    surface: _SurfaceName


@pydantic_dataclass(frozen=True, config=_CONFIG)
class Push:
    """External load on the frame over ``[t, t + duration)`` [s]: torques [N*m] about +x
    (roll), +y (pitch), +z (yaw) on the frame; forces [N] along +y (lateral) and along the
    heading (longitudinal) at ``height`` [m] above the ground."""

    t: _Time
    duration: _PushDuration
    roll_torque: _Torque = 0.0
    pitch_torque: _Torque = 0.0
    yaw_torque: _Torque = 0.0
    lateral_force: _Force = 0.0
    longitudinal_force: _Force = 0.0
    height: _Height = DEFAULT_PUSH_HEIGHT
    kind: Literal['push'] = 'push'
    label: _Label = dataclasses.field(default='', compare=False)

    @model_validator(mode='wrap')
    @classmethod
    def _loads(cls, data: Any, handler: Any) -> Push:
        push: Push = handler(data)
        if not any((push.roll_torque, push.pitch_torque, push.yaw_torque, push.lateral_force,
                    push.longitudinal_force)):
            raise _fail('a push needs a non-zero roll_torque, pitch_torque, yaw_torque, '
                        'lateral_force or longitudinal_force')
        if isinstance(data, Mapping) and 'height' in data and not (
                push.lateral_force or push.longitudinal_force):
            raise _fail('only meaningful with a force', 'height')
        return push

    @property
    def end(self) -> float:
        """End of the push [s]."""
        return self.t + self.duration


@pydantic_dataclass(frozen=True, config=_CONFIG)
class BiasStep:
    """From ``t`` [s] on, ``step`` [line unit: rad/s or rad] is added to sensor line ``line``."""

    t: _Time
    line: _Line
    step: _Step
    kind: Literal['bias_step'] = 'bias_step'
    label: _Label = dataclasses.field(default='', compare=False)


@pydantic_dataclass(frozen=True, config=_CONFIG)
class StuckSensor:
    """Sensor ``line`` holds its last value over ``[t, t + duration)`` [s]."""

    t: _Time
    line: _Line
    duration: _Duration = math.inf
    kind: Literal['stuck_sensor'] = 'stuck_sensor'
    label: _Label = dataclasses.field(default='', compare=False)

    @property
    def end(self) -> float:
        """End of the fault [s]."""
        return self.t + self.duration


@pydantic_dataclass(frozen=True, config=_CONFIG)
class TorqueLoss:
    """Motor ``motor`` delivers ``1 - fraction`` of its torque over ``[t, t + duration)``."""

    t: _Time
    motor: _Motor
    fraction: _Fraction
    duration: _Duration = math.inf
    kind: Literal['torque_loss'] = 'torque_loss'
    label: _Label = dataclasses.field(default='', compare=False)

    @property
    def end(self) -> float:
        """End of the fault [s]."""
        return self.t + self.duration


Event: TypeAlias = Push | BiasStep | StuckSensor | TorqueLoss
_EVENT_TYPES = {'push': Push, 'bias_step': BiasStep, 'stuck_sensor': StuckSensor,
                'torque_loss': TorqueLoss}

_REGIONS = TypeAdapter(list[Region])
_SWITCHES = TypeAdapter(list[SurfaceSwitch])
_EVENTS = TypeAdapter(list[Annotated[Event, Field(discriminator='kind')]])


# ------------------------------------------------------------------ the list parsers
def parse_yaml_list(text: Any, name: str) -> list[Any]:
    """A YAML list from a string ('' or 'null' give an empty list), or a list as it is.

    :param text: a YAML text, or an already parsed list.
    :param name: what to call it in error messages.
    :raises ParameterError: naming ``name`` and the problem.
    """
    if isinstance(text, (list, tuple)):
        return list(text)
    if text is None:
        return []
    if not isinstance(text, str):
        raise ParameterError(f'{name} = {text!r}: expected a YAML list')
    if not text.strip():
        return []
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise ParameterError(f'{name}: not valid YAML: {err}') from None
    if value is None:
        return []
    if not isinstance(value, list):
        raise ParameterError(f'{name} = {text!r}: expected a YAML list, got '
                             f'{type(value).__name__}')
    return value


_T = TypeVar('_T')


def _validate(adapter: TypeAdapter[list[_T]], items: list[Any], name: str, types: Any,
              mapping_hint: str, unknown_hint: str = '') -> list[_T]:
    try:
        return adapter.validate_python(items)
    except ValidationError as err:
        raise ParameterError(error_text(err, types, name, form='value', mapping_hint=mapping_hint,
                                         unknown_hint=unknown_hint)) from None


def parse_ground_map(text: Any, name: str = 'ground_map') -> tuple[Region, ...]:
    """The regions of a ground map (YAML text or list of mappings).

    :raises ParameterError: on an unknown key, surface, a non-finite or empty bound.
    """
    return tuple(_validate(_REGIONS, parse_yaml_list(text, name), name, Region,
                           ' with keys surface, x_min, x_max, y_min, y_max'))


def parse_surface_switches(text: Any, name: str = 'surface_switches'
                           ) -> tuple[SurfaceSwitch, ...]:
    """Scripted switches of the default surface, times strictly increasing.

    :raises ParameterError: naming the entry and the problem.
    """
    out = _validate(_SWITCHES, parse_yaml_list(text, name), name, SurfaceSwitch,
                    ' {t, surface}')
    for i in range(1, len(out)):
        if not out[i].t > out[i - 1].t:
            raise ParameterError(f'{name}[{i}].t = {out[i].t!r} s: times must increase '
                                 f'(previous {out[i - 1].t!r} s)')
    return tuple(out)


def parse_disturbances(text: Any, name: str = 'disturbances') -> tuple[Event, ...]:
    """Validate an event list (YAML text or list of mappings).

    :raises ParameterError: naming the entry, the field, the value and the allowed range.
    """
    return tuple(_validate(_EVENTS, parse_yaml_list(text, name), name, _EVENT_TYPES,
                           ' with t and kind'))


# ------------------------------------------------------------------ the environment
@dataclasses.dataclass(frozen=True)
class Environment:
    """What a run's plant meets: the floor and the scripted events.

    :param switches: scripted switches of the default surface.
    :param ground_map: regions of the floor, first match wins.
    :param events: pushes and faults.
    :param surface: default surface at t = 0 (``None``: the plant's ``plant.surface``).
    :param tire_pressure: [psi] (``None``: the plant's ``plant.tire_pressure``).
    """

    switches: tuple[SurfaceSwitch, ...] = ()
    ground_map: tuple[Region, ...] = ()
    events: tuple[Event, ...] = ()
    surface: str | None = None
    tire_pressure: float | None = None

    @property
    def has_lists(self) -> bool:
        """Any switch, region or event (the plant needs the file)."""
        return bool(self.switches or self.ground_map or self.events)


def _section_list(doc: Mapping[str, Any], key: str, source: str) -> list[Any]:
    value = doc.get(key)
    if value is None:
        return []
    if not isinstance(value, list):
        raise ConfigError(f'{source}: {key}: expected a list, got {kind_of(value)}')
    return value


def parse_environment(doc: Any, source: str = '<environment>') -> Environment:
    """The ``surface``, ``ground_map`` and ``disturbances`` sections of a document (a
    scenario's, or any mapping with them); other keys are ignored.

    ``surface`` is a preset name or ``{initial, tire_pressure_psi [psi], switches}``.

    :param doc: the parsed YAML document.
    :param source: what to call it in error messages (the file name).
    :raises ConfigError: naming ``source``, the key and the problem.
    """
    if doc is None:
        doc = {}
    if not isinstance(doc, Mapping):
        raise ConfigError(f'{source}: expected a mapping, got {kind_of(doc)}')
    surface: str | None = None
    pressure: float | None = None
    switches: tuple[SurfaceSwitch, ...] = ()
    try:
        if 'surface' in doc:
            section = doc['surface']
            if isinstance(section, str):
                section = {'initial': section}
            try:
                s = _SURFACE_SECTION.validate_python(section)
            except ValidationError as err:
                raise ConfigError(f'{source}: ' + error_text(
                    err, _SurfaceSection, 'surface',
                    mapping_hint=' (or a surface name)')) from None
            surface, pressure = s.initial, s.tire_pressure_psi
            if s.switches is not None:
                if not isinstance(s.switches, list):
                    raise ConfigError(f'{source}: surface.switches: expected a list, got '
                                      f'{kind_of(s.switches)}')
                switches = parse_surface_switches(s.switches, 'surface.switches')
        ground_map = parse_ground_map(_section_list(doc, 'ground_map', source), 'ground_map')
        events = parse_disturbances(_section_list(doc, 'disturbances', source), 'disturbances')
    except ParameterError as err:
        raise ConfigError(f'{source}: {err}') from None
    return Environment(switches, ground_map, events, surface, pressure)


def load_environment(path: str | Path) -> Environment:
    """The environment sections of one YAML file (a scenario file, or any file with them).

    :raises ConfigError: naming the file, the key and the problem.
    """
    return parse_environment(read_yaml(path), str(path))


@pydantic_dataclass(frozen=True, config=_CONFIG)
class _SurfaceSection:
    initial: _SurfaceName | None = None
    tire_pressure_psi: _Pressure | None = None
    switches: Any = None


_SURFACE_SECTION = TypeAdapter(_SurfaceSection)
