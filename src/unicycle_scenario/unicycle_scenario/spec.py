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
      max_estimate_heading_error_deg: 3.0   # max |own estimate - setpoint| once settled
      max_rms_estimate_heading_error_deg: 1.0  # its RMS (the heading the robot can know)
      max_abs_turntable_speed: 30.0  # [rad/s] turntable speed relative to the frame
      max_saturation_time: 1.0       # [s] per actuator (pitch motor, yaw motor)
      max_distance_from_start: 2.0   # [m] true contact point from its start (station keeping)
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
      # (phase_deg: optional phase at t, default 0; 90 starts at the crest)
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

The file's schema is :mod:`unicycle_scenario.schema` (pydantic v2 models).  Angles may be
given in radians (``heading``) or degrees (``heading_deg``), never both; they are held in
radians.  A malformed file raises :class:`unicycle_model.config.ConfigError`
naming the file, the key and the problem.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from unicycle_model.config import ConfigError, load_paramset, read_yaml
from unicycle_model.environment import Environment, parse_environment
from unicycle_model.setpoints import SetpointLimits
from unicycle_model.signals import Setpoint
from unicycle_model.validation_text import error_text

from .criteria import PassCriteria
from .schema import ScenarioFile, SetpointSection, SinusoidProfile
from .timeline import InitialSetup, SetpointChange, SetpointTimeline, SpeedProfile
from .topics import resolve

__all__ = ['Scenario', 'load_scenario', 'resolve_scenario', 'parse_scenario',
           'default_setpoint_limits']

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
def _scenario(doc: Any, source: str, default_name: str, source_path: Path | None,
              raw_text: str, limits: SetpointLimits) -> Scenario:
    """Validate one document (:class:`unicycle_scenario.schema.ScenarioFile`)."""
    if isinstance(doc, Mapping) and 'name' not in doc:
        doc = {'name': default_name, **doc}
    try:
        f = ScenarioFile.model_validate(doc, context={'limits': limits})
    except ValidationError as err:
        raise ConfigError(f'{source}: {error_text(err, ScenarioFile)}') from None
    ini = f.initial
    initial = InitialSetup(wheel_speed=ini.wheel_speed, heading=ini.radians('heading'),
                           roll=ini.radians('roll'), pitch=ini.radians('pitch'))
    changes = tuple(SetpointChange(sp.t, sp.ramp, sp.wheel_speed, _heading(sp), sp.label)
                    for sp in (f.setpoints or []))
    profile = None
    if isinstance(f.speed_profile, SinusoidProfile):
        p = f.speed_profile
        profile = SpeedProfile(p.kind, p.t, mean=p.mean, amplitude=p.amplitude,
                               frequency=p.frequency_hz, phase=math.radians(p.phase_deg))
    elif f.speed_profile is not None:
        q = f.speed_profile
        profile = SpeedProfile(q.kind, q.t, target=q.target, tau=q.tau)
    try:
        timeline = SetpointTimeline(Setpoint(initial.wheel_speed, initial.heading), changes,
                                    profile)
    except ValueError as err:
        raise ConfigError(f'{source}: speed_profile: {err}') from None
    environment = parse_environment(doc, source)
    for key, items in (('surface.switches', environment.switches),
                       ('disturbances', environment.events)):
        for i, item in enumerate(items):
            if item.t >= f.duration:
                raise ConfigError(f'{source}: {key}[{i}].t: {item.t:g} s is not before the '
                                  f'end of the scenario ({f.duration:g} s)')
    plant: dict[str, Any] = {}
    if environment.surface is not None:
        plant['surface'] = environment.surface
    if environment.tire_pressure is not None:
        plant['tire_pressure'] = environment.tire_pressure
    return Scenario(f.name, f.description.strip(), f.duration, f.seed, initial, timeline,
                    PassCriteria(**f.criteria.kwargs()), source_path, raw_text, plant,
                    f.parameters, environment)


# ------------------------------------------------------------------------- public
def default_setpoint_limits() -> SetpointLimits:
    """The wheel-speed range every scenario setpoint must lie in: ``setpoint_limits.*`` of
    the commander in the default params files (``config/graph.yaml``)."""
    from .graph import DEFAULT_GRAPH
    from .locate import default_params_files
    return load_paramset(default_params_files(), resolve(DEFAULT_GRAPH.commander.name),
                         SetpointLimits, 'setpoint_limits')


def _heading(sp: SetpointSection) -> float | None:
    """The heading of a setpoint change [rad]: ``heading``, else ``heading_deg`` in radians,
    else ``None`` (the schema refuses both given)."""
    if sp.heading is not None:
        return sp.heading
    if sp.heading_deg is not None:
        return math.radians(sp.heading_deg)
    return None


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
    return _scenario(doc, source, default_name, source_path, text,
                     limits or default_setpoint_limits())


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
    return _scenario(doc, str(path), path.stem, path, raw_text,
                     limits or default_setpoint_limits())


def resolve_scenario(name_or_path: str | Path) -> Scenario:
    """Load a scenario by name (``<config>/scenarios/<name>.yaml``) or path."""
    from .locate import find_scenario
    return load_scenario(find_scenario(name_or_path))
