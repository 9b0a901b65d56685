"""Scripted scenarios: a setpoint timeline, the initial condition and the pass criteria.

A scenario is one YAML file in ``config/scenarios/<name>.yaml``.  The commander node plays
its setpoint timeline (answering ``/clock`` with :meth:`SetpointTimeline.at`), the plant
starts from its initial condition, and the analysis judges the run by its pass criteria.
No ROS dependency.

File format (every key is checked; unknown keys are errors)::

    name: default            # optional, defaults to the file stem; [A-Za-z0-9_-]+
    description: >           # optional free text
      Upright at 3.3 rad/s, heading step +20 deg at 10 s, speed step to 4.5 rad/s at 25 s.
    duration: 40.0           # [s], > 0
    seed: 1                  # integer >= 0 (noise, bias walk: numpy PCG64)
    initial:                 # the plant's initial condition and the first setpoint
      wheel_speed: 3.3       # [rad/s], in the controllable range setpoint_limits.*
      heading_deg: 0.0       # heading [rad] or heading_deg [deg]; default 0
      roll_deg: 0.0          # roll [rad] or roll_deg [deg]; default 0 (upright)
      pitch_deg: 0.0         # pitch [rad] or pitch_deg [deg]; default 0
    setpoints:               # changes, in increasing time; between them the setpoint holds
      - t: 10.0              # start of the change [s], 0 <= t < duration
        heading_deg: 20.0    # new heading setpoint: heading [rad] or heading_deg [deg]
        label: heading step +20 deg    # optional, shown in plots
      - t: 25.0
        wheel_speed: 4.5     # new wheel-speed setpoint [rad/s]
        ramp: 0.0            # optional [s]: 0 = step, > 0 = linear ramp from t to t + ramp
    criteria:                # pass criteria; every bound is optional
      no_fall: true                  # default true
      settling_time: 6.0             # [s] not judged after start and after each change
      max_abs_roll_deg: 5.0          # max |roll| over the whole run (or max_abs_roll [rad])
      max_rms_roll_deg: 2.0          # RMS roll over the whole run (or max_rms_roll [rad])
      max_wheel_speed_error: 0.5     # [rad/s] max |true - setpoint| once settled
      max_rms_wheel_speed_error: 0.2 # [rad/s] RMS once settled
      max_heading_error_deg: 5.0     # max |true - setpoint| once settled (or ..._error [rad])
      max_rms_heading_error_deg: 2.0 # RMS once settled (or max_rms_heading_error [rad])
      max_abs_turntable_speed: 30.0  # [rad/s] turntable speed relative to the frame
      max_saturation_time: 1.0       # [s] per actuator (pitch motor, yaw motor)
    surface: tile            # optional: a preset name, or a mapping
    #   initial: tile            # default surface (plant.surface)
    #   tire_pressure_psi: 55    # plant.tire_pressure [psi]
    #   switches:                # scripted switches of the default surface
    #     - {t: 12.0, surface: rubber_mat}
    ground_map:              # optional: regions of the floor (contact point x, y [m])
      - {surface: rubber_mat, x_min: 30.0}       # omitted bounds are infinite
    disturbances:            # optional: events (unicycle_model.environment)
      - {t: 8.0, kind: push, lateral_force: 60.0, height: 0.9, duration: 0.2}
    speed_profile:           # optional: continuous wheel-speed setpoint from t on (ch 4)
      {kind: sinusoid, t: 5.0, mean: 2.6, amplitude: 2.0, frequency_hz: 0.5}
      # or {kind: first_order, t: 5.0, target: 5.0, tau: 0.33}; it takes over the wheel
      # speed (no wheel-speed change after t); tracking is not judged while it runs
    parameters:              # optional: per-node parameter overrides for this scenario
      lateral_controller:
        lateral.law: feedback_lti    # flat dotted names, values as in the params files

The ``surface``, ``ground_map`` and ``disturbances`` sections are
:attr:`Scenario.environment` (:func:`unicycle_model.environment.parse_environment`); the
plant gets the surface and tire pressure as ``plant.*`` parameters
(:attr:`Scenario.plant_params`) and reads the lists from the scenario file itself
(``plant.environment_file``).  Wheel-speed setpoints must lie in ``setpoint_limits.*``
(``config/graph.yaml``, :class:`unicycle_model.setpoints.SetpointLimits`).
``parameters`` (:attr:`Scenario.node_params`) is applied by both runners after the params
files, so a scenario can select, e.g., the lateral law it exercises.

Angles may be given in radians (``heading``) or degrees (``heading_deg``), never both; they
are held in radians.  A malformed file raises :class:`unicycle_model.config.ConfigError`
naming the file, the key and the problem.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import yaml

from unicycle_model.config import ConfigError, load_paramset, read_yaml
from unicycle_model.environment import Environment, parse_environment
from unicycle_model.paramset import ParameterError
from unicycle_model.seeds import check_seed
from unicycle_model.setpoints import SetpointLimits
from unicycle_model.signals import Setpoint

from .criteria import PassCriteria
from .timeline import (SPEED_PROFILE_KINDS, InitialSetup, SetpointChange, SetpointTimeline,
                       SpeedProfile)

__all__ = ['Scenario', 'load_scenario', 'parse_scenario', 'default_setpoint_limits']

#: Longest scenario accepted [s] (catches durations typed in milliseconds).
DURATION_MAX = 24 * 3600.0

_PARAM_RE = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$')
_NAME_RE = re.compile(r'^[A-Za-z0-9_-]+$')


@dataclass(frozen=True)
class Scenario:
    """A scenario file, parsed and validated.

    :param name: scenario name (file stem unless the file says otherwise)
    :param description: free text
    :param duration: run length [s]
    :param seed: random seed of the run (plant noise, gyro bias walk)
    :param initial: initial condition of the plant
    :param timeline: setpoint timeline
    :param criteria: pass criteria
    :param source_path: the file it came from (``None`` when parsed from text)
    :param raw_text: the file's exact text (recorded in the bag's metadata)
    :param plant_params: the scalar ``plant.*`` values of the ``surface`` section
        (``surface``, ``tire_pressure``; names without the prefix); empty when the file
        has none
    :param environment: the ``surface``, ``ground_map`` and ``disturbances`` sections
        (:class:`unicycle_model.environment.Environment`); the plant reads the lists from
        the scenario file (``plant.environment_file``)
    :param node_params: the optional ``parameters`` section: per node name, flat dotted
        parameter names and values that override the params files for this scenario (e.g.
        ``{'lateral_controller': {'lateral.law': 'feedback_lti'}}``); the runners check
        node names and values
    """

    name: str
    description: str
    duration: float
    seed: int
    initial: InitialSetup
    timeline: SetpointTimeline
    criteria: PassCriteria
    source_path: Path | None
    raw_text: str
    plant_params: Mapping[str, Any] = field(default_factory=dict, hash=False)
    node_params: Mapping[str, Mapping[str, Any]] = field(default_factory=dict, hash=False)
    environment: Environment = field(default_factory=Environment)


# ------------------------------------------------------------------------ parsing
class _Parser:
    """Checks one scenario document; every error names the file, the key and the problem."""

    def __init__(self, source: str, limits: SetpointLimits) -> None:
        self.source = source
        self.limits = limits

    def error(self, key: str, problem: str) -> ConfigError:
        return ConfigError(f'{self.source}: {key}: {problem}' if key else
                           f'{self.source}: {problem}')

    def mapping(self, value: Any, key: str) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.error(key, f'expected a mapping, got {_kind(value)}')
        return value

    def keys(self, mapping: Mapping[str, Any], key: str, allowed: Sequence[str],
             required: Sequence[str] = ()) -> None:
        unknown = [k for k in mapping if k not in allowed]
        if unknown:
            raise self.error(_join(key, str(unknown[0])),
                             f'unknown key; allowed: {", ".join(allowed)}')
        for k in required:
            if k not in mapping:
                raise self.error(_join(key, k), 'missing key')

    def number(self, value: Any, key: str, *, low: float | None = None,
               high: float | None = None, low_open: bool = False, unit: str = '') -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f'expected a number{_unit(unit)}, got {_kind(value)}')
        value = float(value)
        if not math.isfinite(value):
            raise self.error(key, f'{value!r} is not a finite number')
        if low is not None and (value <= low if low_open else value < low):
            raise self.error(key, f'{value:g}{_unit(unit)} must be '
                                  f'{">" if low_open else ">="} {low:g}')
        if high is not None and value > high:
            raise self.error(key, f'{value:g}{_unit(unit)} must be <= {high:g}')
        return value

    def angle(self, mapping: Mapping[str, Any], base: str, key: str,
              default: float | None, *, low: float | None = None) -> float | None:
        """``base`` [rad] or ``base_deg`` [deg] (exclusive), returned in radians."""
        deg_key = base + '_deg'
        if base in mapping and deg_key in mapping:
            raise self.error(_join(key, deg_key), f'give either {base} [rad] or {deg_key} '
                                                  '[deg], not both')
        if base in mapping:
            return self.number(mapping[base], _join(key, base), low=low, unit='rad')
        if deg_key in mapping:
            deg_low = None if low is None else math.degrees(low)
            return math.radians(self.number(mapping[deg_key], _join(key, deg_key),
                                            low=deg_low, unit='deg'))
        return default

    def wheel_speed(self, value: Any, key: str) -> float:
        speed = self.number(value, key, unit='rad/s')
        lo, hi = self.limits.min_wheel_speed, self.limits.max_wheel_speed
        if not lo <= speed <= hi:
            raise self.error(key, f'{speed:g} rad/s is outside the controllable range '
                                  f'[{lo}, {hi}] rad/s (setpoint_limits)')
        return speed

    def text(self, value: Any, key: str) -> str:
        if not isinstance(value, str):
            raise self.error(key, f'expected a string, got {_kind(value)}')
        return value

    # ------------------------------------------------------------------ sections
    def scenario(self, doc: Any, default_name: str, source_path: Path | None,
                 raw_text: str) -> Scenario:
        doc = self.mapping(doc, '')
        self.keys(doc, '', ('name', 'description', 'duration', 'seed', 'initial', 'setpoints',
                            'criteria', 'surface', 'ground_map', 'disturbances',
                            'parameters', 'speed_profile'),
                  ('duration', 'seed', 'initial', 'setpoints', 'criteria'))
        name = self.text(doc.get('name', default_name), 'name')
        if not _NAME_RE.match(name):
            raise self.error('name', f'{name!r} must match [A-Za-z0-9_-]+ (it names run '
                                     'directories)')
        description = self.text(doc.get('description', ''), 'description').strip()
        duration = self.number(doc['duration'], 'duration', low=0.0, low_open=True,
                               high=DURATION_MAX, unit='s')
        try:
            seed = check_seed(doc['seed'])
        except ParameterError as err:
            raise self.error('', str(err)) from None
        initial = self.initial(doc['initial'])
        changes = self.changes(doc['setpoints'], duration)
        criteria = self.criteria(doc['criteria'])
        profile = (self.speed_profile(doc['speed_profile'], duration)
                   if 'speed_profile' in doc else None)
        try:
            timeline = SetpointTimeline(Setpoint(initial.wheel_speed, initial.heading), changes,
                                        profile)
        except ValueError as err:
            raise self.error('speed_profile', str(err)) from None
        environment = self.environment(doc, duration)
        plant: dict[str, Any] = {}
        if environment.surface is not None:
            plant['surface'] = environment.surface
        if environment.tire_pressure is not None:
            plant['tire_pressure'] = environment.tire_pressure
        node_params = self.parameters(doc.get('parameters', {}))
        return Scenario(name, description, duration, seed, initial, timeline, criteria,
                        source_path, raw_text, plant, node_params, environment)

    def speed_profile(self, value: Any, duration: float) -> SpeedProfile:
        """The ``speed_profile`` section; its setpoints stay in the controllable range."""
        key = 'speed_profile'
        m = self.mapping(value, key)
        kind = m.get('kind')
        if kind not in SPEED_PROFILE_KINDS:
            raise self.error(key + '.kind', f'{kind!r}: expected one of '
                                            f'{", ".join(SPEED_PROFILE_KINDS)}')
        if kind == 'sinusoid':
            self.keys(m, key, ('kind', 't', 'mean', 'amplitude', 'frequency_hz'),
                      ('kind', 'mean', 'amplitude', 'frequency_hz'))
        else:
            self.keys(m, key, ('kind', 't', 'target', 'tau'), ('kind', 'target', 'tau'))
        start = self.number(m.get('t', 0.0), key + '.t', low=0.0, unit='s')
        if start >= duration:
            raise self.error(key + '.t', f'{start:g} s is not before the end ({duration:g} s)')
        if kind == 'sinusoid':
            mean = self.number(m['mean'], key + '.mean', unit='rad/s')
            amp = self.number(m['amplitude'], key + '.amplitude', low=0.0, unit='rad/s')
            freq = self.number(m['frequency_hz'], key + '.frequency_hz', low=0.0, unit='Hz')
            for name, v in (('mean - amplitude', mean - amp), ('mean + amplitude', mean + amp)):
                self.wheel_speed(v, f'{key} ({name})')
            return SpeedProfile(kind, start, mean=mean, amplitude=amp, frequency=freq)
        target = self.wheel_speed(m['target'], key + '.target')
        tau = self.number(m['tau'], key + '.tau', low=0.0, low_open=True, unit='s')
        return SpeedProfile(kind, start, target=target, tau=tau)

    def parameters(self, value: Any) -> dict[str, dict[str, Any]]:
        """The ``parameters`` section: ``{node: {dotted.name: scalar or list}}``."""
        out: dict[str, dict[str, Any]] = {}
        for node, params in self.mapping(value, 'parameters').items():
            key = f'parameters.{node}'
            if not isinstance(node, str) or not _NAME_RE.match(node):
                raise self.error(key, 'node names must match [A-Za-z0-9_-]+')
            flat: dict[str, Any] = {}
            for name, v in self.mapping(params, key).items():
                pkey = f'{key}.{name}'
                if not isinstance(name, str) or not _PARAM_RE.match(name):
                    raise self.error(pkey, 'parameter names are dotted identifiers '
                                           '(e.g. lateral.law)')
                scalars = v if isinstance(v, list) else [v]
                if not all(isinstance(x, (bool, int, float, str)) for x in scalars) or \
                        any(isinstance(x, float) and not math.isfinite(x) for x in scalars):
                    raise self.error(pkey, f'expected a finite number, bool, string or a list '
                                           f'of them, got {_kind(v)}')
                flat[name] = v
            out[node] = flat
        return out

    def environment(self, doc: Mapping[str, Any], duration: float) -> Environment:
        """The surface, ground_map and disturbances sections; their times within the run."""
        env = parse_environment(doc, self.source)
        for key, items in (('surface.switches', env.switches), ('disturbances', env.events)):
            for i, item in enumerate(items):
                if item.t >= duration:
                    raise self.error(f'{key}[{i}].t', f'{item.t:g} s is not before the end '
                                     f'of the scenario ({duration:g} s)')
        return env

    def initial(self, value: Any) -> InitialSetup:
        key = 'initial'
        m = self.mapping(value, key)
        self.keys(m, key, ('wheel_speed', 'heading', 'heading_deg', 'roll', 'roll_deg',
                           'pitch', 'pitch_deg'), ('wheel_speed',))
        return InitialSetup(
            wheel_speed=self.wheel_speed(m['wheel_speed'], 'initial.wheel_speed'),
            heading=self.angle(m, 'heading', key, 0.0),  # type: ignore[arg-type]
            roll=self.angle(m, 'roll', key, 0.0),  # type: ignore[arg-type]
            pitch=self.angle(m, 'pitch', key, 0.0),  # type: ignore[arg-type]
        )

    def changes(self, value: Any, duration: float) -> tuple[SetpointChange, ...]:
        if value is None:
            value = []
        if not isinstance(value, list):
            raise self.error('setpoints', f'expected a list of changes, got {_kind(value)}')
        out: list[SetpointChange] = []
        channel_end = {'wheel_speed': 0.0, 'heading': 0.0}
        for i, item in enumerate(value):
            key = f'setpoints[{i}]'
            m = self.mapping(item, key)
            self.keys(m, key, ('t', 'ramp', 'wheel_speed', 'heading', 'heading_deg', 'label'),
                      ('t',))
            t = self.number(m['t'], key + '.t', low=0.0, unit='s')
            if t >= duration:
                raise self.error(key + '.t', f'{t:g} s is not before the end of the scenario '
                                             f'(duration {duration:g} s)')
            if out and t <= out[-1].time:
                raise self.error(key + '.t', f'times must increase: {t:g} s is not after '
                                             f'{out[-1].time:g} s (setpoints[{i - 1}].t)')
            ramp = self.number(m.get('ramp', 0.0), key + '.ramp', low=0.0, unit='s')
            if t + ramp > duration:
                raise self.error(key + '.ramp', f'the ramp ends at {t + ramp:g} s, after the end '
                                                f'of the scenario ({duration:g} s)')
            speed = (self.wheel_speed(m['wheel_speed'], key + '.wheel_speed')
                     if 'wheel_speed' in m else None)
            heading = self.angle(m, 'heading', key, None)
            if speed is None and heading is None:
                raise self.error(key, 'a change needs wheel_speed and/or heading '
                                      '(or heading_deg)')
            for channel, target in (('wheel_speed', speed), ('heading', heading)):
                if target is None:
                    continue
                if t < channel_end[channel]:
                    raise self.error(key + '.t', f'{t:g} s is before the previous {channel} '
                                                 f'ramp ends ({channel_end[channel]:g} s)')
                channel_end[channel] = t + ramp
            label = self.text(m.get('label', ''), key + '.label')
            out.append(SetpointChange(t, ramp, speed, heading, label))
        return tuple(out)

    def criteria(self, value: Any) -> PassCriteria:
        key = 'criteria'
        m = self.mapping(value, key)
        angles = ('max_abs_roll', 'max_rms_roll', 'max_heading_error', 'max_rms_heading_error')
        plain = {'settling_time': 's', 'max_wheel_speed_error': 'rad/s',
                 'max_rms_wheel_speed_error': 'rad/s', 'max_abs_turntable_speed': 'rad/s',
                 'max_saturation_time': 's'}
        allowed = ['no_fall', *plain, *angles, *(a + '_deg' for a in angles)]
        self.keys(m, key, allowed)
        kwargs: dict[str, Any] = {}
        no_fall = m.get('no_fall', True)
        if not isinstance(no_fall, bool):
            raise self.error('criteria.no_fall', f'expected true or false, got {_kind(no_fall)}')
        kwargs['no_fall'] = no_fall
        for name, unit in plain.items():
            if name in m:
                kwargs[name] = self.number(m[name], _join(key, name), low=0.0, unit=unit)
        for name in angles:
            bound = self.angle(m, name, key, None, low=0.0)
            if bound is not None:
                kwargs[name] = bound
        tracking = [n for n in ('max_wheel_speed_error', 'max_rms_wheel_speed_error',
                                'max_heading_error', 'max_rms_heading_error') if n in kwargs]
        if tracking and 'settling_time' not in kwargs:
            raise self.error('criteria.settling_time',
                             f'missing key (required with {tracking[0]})')
        return PassCriteria(**kwargs)


def _join(prefix: str, key: str) -> str:
    return f'{prefix}.{key}' if prefix else key


def _unit(unit: str) -> str:
    return f' {unit}' if unit else ''


def _kind(value: Any) -> str:
    if value is None:
        return 'nothing (null)'
    return f'{type(value).__name__} {value!r}'


# ------------------------------------------------------------------------- public
def default_setpoint_limits() -> SetpointLimits:
    """The wheel-speed range every scenario setpoint must lie in: ``setpoint_limits.*`` of
    the commander in the default params files (``config/graph.yaml``)."""
    from .locate import default_params_files
    return load_paramset(default_params_files(), '/unicycle/commander', SetpointLimits,
                         'setpoint_limits')


def parse_scenario(text: str, source: str = '<scenario>', default_name: str = 'scenario',
                   source_path: Path | None = None,
                   limits: SetpointLimits | None = None) -> Scenario:
    """Parse a scenario from its YAML text (e.g. the copy embedded in a bag).

    :param text: the YAML text
    :param source: what to call it in error messages (usually the file name)
    :param default_name: scenario name when the text has no ``name`` key
    :param source_path: the file it came from, if any
    :param limits: accepted wheel-speed range; ``None``: :func:`default_setpoint_limits`
    :raises ConfigError: naming ``source``, the key and the problem
    """
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        where = f' line {mark.line + 1} column {mark.column + 1}' if mark else ''
        problem = getattr(err, 'problem', None) or str(err)
        raise ConfigError(f'{source}:{where}: not valid YAML: {problem}') from None
    return _Parser(source, limits or default_setpoint_limits()).scenario(
        doc, default_name, source_path, text)


def load_scenario(path: str | Path, limits: SetpointLimits | None = None) -> Scenario:
    """Load and validate one scenario file.

    :param path: the YAML file
    :param limits: accepted wheel-speed range; ``None``: :func:`default_setpoint_limits`
    :raises ConfigError: naming the file, the key and the problem (unknown or missing key,
        wrong type, non-finite number, times not increasing, wheel speed outside
        ``setpoint_limits``, duration <= 0, ...)
    """
    path = Path(path)
    doc = read_yaml(path)
    raw_text = path.read_text(encoding='utf-8')
    return _Parser(str(path), limits or default_setpoint_limits()).scenario(
        doc, path.stem, path, raw_text)
