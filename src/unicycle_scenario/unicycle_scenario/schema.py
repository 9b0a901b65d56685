"""The schema of a scenario file (pydantic v2 models) and its errors in our phrasing.

Every mapping forbids unknown keys; numbers are strict (no strings, no booleans) and
finite; angles are given in radians (``heading``) or degrees (``heading_deg``), never both;
``speed_profile`` is a discriminated union on ``kind``.  Wheel-speed setpoints must lie in
the :class:`unicycle_model.setpoints.SetpointLimits` passed as validation context
(``{'limits': ...}``).  Checks that need the run's duration (times before the end,
increasing times, ramps) are made on the whole document (:class:`ScenarioFile`).

:func:`unicycle_model.validation_text.error_text` turns pydantic's first error (its
location and type) into ``<key path>: <problem>``, naming the value and the allowed range.
The ``surface``, ``ground_map`` and ``disturbances`` sections are left to
:func:`unicycle_model.environment.parse_environment`.
"""

from __future__ import annotations

import math
import re
from typing import Annotated, Any, Literal, TypeAlias

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationInfo,
    model_validator,
)
from pydantic_core import PydanticCustomError

from unicycle_model.paramset import ParameterError
from unicycle_model.seeds import check_seed
from unicycle_model.setpoints import SetpointLimits
from unicycle_model.validation_text import Unit, kind_of

__all__ = ['ScenarioFile', 'InitialSection', 'SetpointSection', 'CriteriaSection',
           'SinusoidProfile', 'FirstOrderProfile', 'DURATION_MAX', 'NAME_RE',
           'PARAM_RE']

#: Longest scenario accepted [s] (catches durations typed in milliseconds).
DURATION_MAX = 24 * 3600.0
#: Scenario and node names (they name run directories and ROS nodes).
NAME_RE = re.compile(r'^[A-Za-z0-9_-]+$')
#: Flat dotted parameter names.
PARAM_RE = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$')


def _num(unit: str, **bounds: Any) -> tuple[Any, Unit]:
    """The metadata of a strict, finite number [unit] with pydantic bounds (``ge``, ``gt``,
    ``le``): ``Annotated[float, *_num(...)]``.  (``bounds: Any``: ``Field``'s overloads take
    each bound by name.)"""
    return Field(strict=True, allow_inf_nan=False, **bounds), Unit(unit)


def _fail(problem: str, key: str = '') -> PydanticCustomError:
    """An error in our phrasing; ``key`` is relative to where it is raised."""
    return PydanticCustomError('scenario', '{problem}', {'problem': problem, 'key': key})


def _limits(info: ValidationInfo) -> SetpointLimits:
    limits: SetpointLimits = (info.context or {})['limits']
    return limits


def check_wheel_speed(speed: float, key: str, limits: SetpointLimits) -> None:
    """Refuse a wheel-speed setpoint [rad/s] outside ``setpoint_limits``."""
    lo, hi = limits.min_wheel_speed, limits.max_wheel_speed
    if not lo <= speed <= hi:
        raise _fail(f'{speed:g} rad/s is outside the controllable range [{lo}, {hi}] rad/s '
                    '(setpoint_limits)', key)


def _angle(model: BaseModel, base: str) -> float | None:
    """``base`` [rad] or ``base_deg`` [deg] in radians; both given is an error."""
    rad, deg = getattr(model, base), getattr(model, base + '_deg')
    if rad is not None and deg is not None:
        raise _fail(f'give either {base} [rad] or {base}_deg [deg], not both', base + '_deg')
    return rad if rad is not None else (None if deg is None else math.radians(deg))


class _Section(BaseModel):
    model_config = ConfigDict(extra='forbid', frozen=True)


_Rad: TypeAlias = Annotated[float, *_num('rad')]
_Deg: TypeAlias = Annotated[float, *_num('deg')]
_Speed: TypeAlias = Annotated[float, *_num('rad/s')]
_Time: TypeAlias = Annotated[float, *_num('s', ge=0.0)]
_Text: TypeAlias = Annotated[str, Field(strict=True)]
# bounds of the criteria and profile parameters: >= 0, or > 0
_RadBound: TypeAlias = Annotated[float, *_num('rad', ge=0.0)]
_DegBound: TypeAlias = Annotated[float, *_num('deg', ge=0.0)]
_SpeedBound: TypeAlias = Annotated[float, *_num('rad/s', ge=0.0)]
_Hz: TypeAlias = Annotated[float, *_num('Hz', ge=0.0)]
_TimeConstant: TypeAlias = Annotated[float, *_num('s', gt=0.0)]
_Duration: TypeAlias = Annotated[float, *_num('s', gt=0.0, le=DURATION_MAX)]


class InitialSection(_Section):
    """``initial``: the plant's initial condition and the first setpoint."""

    wheel_speed: _Speed
    heading: _Rad | None = None
    heading_deg: _Deg | None = None
    roll: _Rad | None = None
    roll_deg: _Deg | None = None
    pitch: _Rad | None = None
    pitch_deg: _Deg | None = None

    @model_validator(mode='after')
    def _check(self, info: ValidationInfo) -> InitialSection:
        check_wheel_speed(self.wheel_speed, 'wheel_speed', _limits(info))
        for base in ('heading', 'roll', 'pitch'):
            _angle(self, base)
        return self

    def radians(self, base: str) -> float:
        """``heading``, ``roll`` or ``pitch`` [rad], 0 when not given."""
        value = _angle(self, base)
        return 0.0 if value is None else value


class SetpointSection(_Section):
    """One entry of ``setpoints``: a step or ramp of the wheel speed and/or heading."""

    t: _Time
    ramp: _Time = 0.0
    wheel_speed: _Speed | None = None
    heading: _Rad | None = None
    heading_deg: _Deg | None = None
    label: _Text = ''

    @model_validator(mode='after')
    def _check(self, info: ValidationInfo) -> SetpointSection:
        if self.wheel_speed is not None:
            check_wheel_speed(self.wheel_speed, 'wheel_speed', _limits(info))
        if self.wheel_speed is None and _angle(self, 'heading') is None:
            raise _fail('a change needs wheel_speed and/or heading (or heading_deg)')
        return self


_ANGLE_BOUNDS = ('max_abs_roll', 'max_rms_roll', 'max_heading_error', 'max_rms_heading_error',
                 'max_estimate_heading_error', 'max_rms_estimate_heading_error')
_TRACKING = ('max_wheel_speed_error', 'max_rms_wheel_speed_error', 'max_heading_error',
             'max_rms_heading_error', 'max_estimate_heading_error',
             'max_rms_estimate_heading_error')
_Bound = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0.0)]


class CriteriaSection(_Section):
    """``criteria``: the pass criteria; every bound is optional."""

    no_fall: Annotated[bool, Field(strict=True)] = True
    settling_time: _Time | None = None
    max_wheel_speed_error: _SpeedBound | None = None
    max_rms_wheel_speed_error: _SpeedBound | None = None
    max_abs_turntable_speed: _SpeedBound | None = None
    max_saturation_time: _Time | None = None
    max_overspeed_time: _Time | None = None
    max_distance_from_start: _Bound | None = None
    max_abs_roll: _RadBound | None = None
    max_rms_roll: _RadBound | None = None
    max_heading_error: _RadBound | None = None
    max_rms_heading_error: _RadBound | None = None
    max_estimate_heading_error: _RadBound | None = None
    max_rms_estimate_heading_error: _RadBound | None = None
    max_abs_roll_deg: _DegBound | None = None
    max_rms_roll_deg: _DegBound | None = None
    max_heading_error_deg: _DegBound | None = None
    max_rms_heading_error_deg: _DegBound | None = None
    max_estimate_heading_error_deg: _DegBound | None = None
    max_rms_estimate_heading_error_deg: _DegBound | None = None

    @model_validator(mode='after')
    def _check(self) -> CriteriaSection:
        given = self.kwargs()
        tracking = [n for n in _TRACKING if n in given]
        if tracking and 'settling_time' not in given:
            raise _fail(f'missing key (required with {tracking[0]})', 'settling_time')
        return self

    def kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :class:`~unicycle_scenario.criteria.PassCriteria` (radians)."""
        out: dict[str, Any] = {'no_fall': self.no_fall}
        for name in ('settling_time', 'max_wheel_speed_error', 'max_rms_wheel_speed_error',
                     'max_abs_turntable_speed', 'max_saturation_time', 'max_overspeed_time',
                     'max_distance_from_start'):
            if getattr(self, name) is not None:
                out[name] = getattr(self, name)
        for name in _ANGLE_BOUNDS:
            value = _angle(self, name)
            if value is not None:
                out[name] = value
        return out


class SinusoidProfile(_Section):
    """``speed_profile`` of kind ``sinusoid``: mean + amplitude sin(2 pi f (t - t0) + phase)."""

    kind: Literal['sinusoid']
    t: _Time = 0.0
    mean: _Speed
    amplitude: _SpeedBound
    frequency_hz: _Hz
    phase_deg: _Deg = 0.0

    @model_validator(mode='after')
    def _check(self, info: ValidationInfo) -> SinusoidProfile:
        for name, v in (('mean - amplitude', self.mean - self.amplitude),
                        ('mean + amplitude', self.mean + self.amplitude)):
            check_wheel_speed(v, f' ({name})', _limits(info))
        return self


class FirstOrderProfile(_Section):
    """``speed_profile`` of kind ``first_order``: towards ``target`` with time constant tau."""

    kind: Literal['first_order']
    t: _Time = 0.0
    target: _Speed
    tau: _TimeConstant

    @model_validator(mode='after')
    def _check(self, info: ValidationInfo) -> FirstOrderProfile:
        check_wheel_speed(self.target, 'target', _limits(info))
        return self


def _seed(value: Any) -> int:
    try:
        return check_seed(value)
    except ParameterError as err:
        raise _fail(f"{value!r}: {str(err).split(': ', 1)[-1]}") from None


def _parameters(value: Any) -> dict[str, dict[str, Any]]:
    """``parameters``: ``{node: {dotted.name: scalar or list}}``."""
    if not isinstance(value, dict):
        raise _fail(f'expected a mapping, got {kind_of(value)}')
    out: dict[str, dict[str, Any]] = {}
    for node, params in value.items():
        if not isinstance(node, str) or not NAME_RE.match(node):
            raise _fail('node names must match [A-Za-z0-9_-]+', f'{node}')
        if not isinstance(params, dict):
            raise _fail(f'expected a mapping, got {kind_of(params)}', f'{node}')
        flat: dict[str, Any] = {}
        for name, v in params.items():
            key = f'{node}.{name}'
            if not isinstance(name, str) or not PARAM_RE.match(name):
                raise _fail('parameter names are dotted identifiers (e.g. lateral.law)', key)
            scalars = v if isinstance(v, list) else [v]
            if not all(isinstance(x, (bool, int, float, str)) for x in scalars) or \
                    any(isinstance(x, float) and not math.isfinite(x) for x in scalars):
                raise _fail('expected a finite number, bool, string or a list of them, got '
                            f'{kind_of(v)}', key)
            flat[name] = v
        out[node] = flat
    return out


class ScenarioFile(_Section):
    """A whole scenario document (see :mod:`unicycle_scenario.spec` for the format)."""

    name: Annotated[str, Field(strict=True)]
    description: _Text = ''
    duration: _Duration
    seed: Annotated[int, BeforeValidator(_seed)]
    initial: InitialSection
    setpoints: list[SetpointSection] | None
    criteria: CriteriaSection
    speed_profile: Annotated[SinusoidProfile | FirstOrderProfile,
                             Field(discriminator='kind')] | None = None
    parameters: Annotated[dict[str, dict[str, Any]], BeforeValidator(_parameters)] = {}
    # the plant environment: unicycle_model.environment.parse_environment
    surface: Any = None
    ground_map: Any = None
    disturbances: Any = None

    @model_validator(mode='after')
    def _check(self) -> ScenarioFile:
        if not NAME_RE.match(self.name):
            raise _fail(f'{self.name!r} must match [A-Za-z0-9_-]+ (it names run directories)',
                        'name')
        duration = self.duration
        channel_end = {'wheel_speed': 0.0, 'heading': 0.0}
        changes = self.setpoints or []
        for i, sp in enumerate(changes):
            key = f'setpoints[{i}]'
            if sp.t >= duration:
                raise _fail(f'{sp.t:g} s is not before the end of the scenario (duration '
                            f'{duration:g} s)', key + '.t')
            if i and sp.t <= changes[i - 1].t:
                raise _fail(f'times must increase: {sp.t:g} s is not after '
                            f'{changes[i - 1].t:g} s (setpoints[{i - 1}].t)', key + '.t')
            if sp.t + sp.ramp > duration:
                raise _fail(f'the ramp ends at {sp.t + sp.ramp:g} s, after the end of the '
                            f'scenario ({duration:g} s)', key + '.ramp')
            for channel, given in (('wheel_speed', sp.wheel_speed is not None),
                                   ('heading', _angle(sp, 'heading') is not None)):
                if not given:
                    continue
                if sp.t < channel_end[channel]:
                    raise _fail(f'{sp.t:g} s is before the previous {channel} ramp ends '
                                f'({channel_end[channel]:g} s)', key + '.t')
                channel_end[channel] = sp.t + sp.ramp
        profile = self.speed_profile
        if profile is not None and profile.t >= duration:
            raise _fail(f'{profile.t:g} s is not before the end ({duration:g} s)',
                        'speed_profile.t')
        return self

