"""Campaigns: many runs of one base scenario with factors varied at random or on a grid.

A campaign is one YAML file in ``config/campaigns/<name>.yaml``.  Run ``i`` of a campaign is
a complete scenario (its YAML text, :attr:`RunSpec.scenario_text`) built from the base
scenario and the factor values of that run; those values and the run's scenario seed come
from ``numpy.random.SeedSequence(seed, spawn_key=(i,))`` -- the campaign seed and the
run's index alone, whatever the number of runs, the order they ran in or the machine
(:func:`run_spec`).  No ROS dependency.

File format (every key is checked; unknown keys are errors)::

    name: surface_transitions   # optional, defaults to the file stem; [A-Za-z0-9_-]+
    description: >              # optional free text
      Randomized surface transitions at 2.5-3.5 rad/s (ch 5: about 1 in 11 failed).
    base: surface_transition    # scenario name (config/scenarios) or a path relative to
                                # this file
    seed: 12                    # campaign seed, integer >= 0
    runs: 120                   # number of runs (with grid factors: a multiple of the
                                # number of grid cells; run i is in cell i mod cells)
    failure: [fall]             # outcomes counted as failures: fall, spinup, criteria
    stop_on_spinup: false       # true: a run ends at the turntable over-speed (the
                                # operator's stop of table 5.1), outcome ``spinup``
    metrics: [max_abs_roll_deg, max_abs_turntable_speed]   # reported (see METRICS)
    criteria:                   # optional: what a pass is for this campaign's question
      after: surface_switch     # the event judged: start | push | surface_switch
      recovered_roll_deg: 3.0   # recovered: |roll| back within this band for good ...
      recovered_within_s: 4.0   # ... no later than this after the event
      max_heading_error_deg: 30 # optional: max |heading error| from the event on
                                # (without criteria a run is judged by the base
                                # scenario's criteria)
    envelope: {x: speed, y: pair}   # optional: the envelope figure's axes and
                                # ``panels`` (factor names; default the first varied ones)
    thesis:                     # optional: the thesis's record of the same experiment
      source: ch 5, robot performance capabilities
      says: failure rate of approximately one in eleven attempts
      runs: 11                  # with outcomes: the thesis's counts (an interval is given)
      outcomes: {fall: 1}
      band: {factor: roll0_deg, range: [6.0, 8.0]}   # or a range of a factor it names
    factors:                    # in order; each sets one target of the run's scenario
      - name: speed             # column name of the results ([A-Za-z_][A-Za-z0-9_]*)
        target: initial.wheel_speed     # see below
        uniform: [2.5, 3.5]     # exactly one of: uniform [lo, hi] (random), choice [...]
                                # (random, equal odds), grid [...] (every value), value x
        bins: 4                 # optional: report bins of a uniform factor (default 5)
      - {name: pair, target: surface.pair, choice: [tile->rubber_mat, rubber_mat->tile]}
      - {name: t_switch, target: surface.transition_t, uniform: [6.0, 12.0]}
      - {name: law, target: parameters.lateral_controller.lateral.law,
         grid: [thesis_schedule, lqr_schedule]}

Targets: a dotted key path of the scenario document (``initial.roll_deg``, ``duration``,
``speed_profile.mean``; missing mappings are created), ``parameters.<node>.<param>`` (a node
parameter, e.g. ``friction.method``), ``surface.pair`` (``"from->to"``: the initial surface
and the one switched to at ``surface.transition_t`` [s]; the base's ground map is dropped)
and ``push.force`` [N] / ``push.direction_deg`` (0 = to the left, +y; 90 = forward) /
``push.t`` [s] / ``push.height`` [m] / ``push.duration`` [s] (one push event added to the
base's disturbances; defaults: direction 0, height 0.9 m, duration 0.15 s).  The run's
scenario seed is drawn for every run.  Every run's scenario is validated as a scenario
file; the campaign file is checked on load by building every grid cell's first run.
A malformed file raises :class:`unicycle_model.config.ConfigError` naming the file, the
key and the problem.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    StrictBool,
    StrictFloat,
    StrictInt,
    StrictStr,
    ValidationError,
    model_validator,
)

from unicycle_model.config import ConfigError, read_yaml
from unicycle_model.seeds import SEED_MAX
from unicycle_model.setpoints import SetpointLimits
from unicycle_model.validation_text import error_text

from .schema import NAME_RE, _fail, _num, _seed
from .spec import Scenario, default_setpoint_limits, parse_scenario

__all__ = ['Campaign', 'Factor', 'RunSpec', 'METRICS', 'OUTCOMES', 'FAILURE_KINDS',
           'CampaignCriteria', 'Envelope', 'ThesisRecord', 'EVENTS', 'TARGET_UNITS',
           'load_campaign', 'parse_campaign', 'run_spec', 'run_seed_sequence',
           'campaign_dir', 'find_campaign', 'scenario_of', 'factor_columns', 'MAX_RUNS',
           'level_specs']

#: Most runs a campaign may ask for (catches a typo; a cluster takes more in several files).
MAX_RUNS = 1_000_000
#: Outcomes of a run, in the order they are decided: the turntable over-speed (only with
#: ``stop_on_spinup``) or the fall, whichever comes first; then the scenario's criteria.
OUTCOMES = ('pass', 'criteria', 'fall', 'spinup')
#: Outcomes a campaign may count as failures.
FAILURE_KINDS = ('fall', 'spinup', 'criteria')
#: Metrics a campaign may report: name -> (unit, description).  Computed for every run
#: (:mod:`unicycle_analysis.metrics` on the in-process run).
METRICS: dict[str, tuple[str, str]] = {
    'end_time': ('s', 'time the run ended (fall, spin-up stop or the end)'),
    'max_abs_roll_deg': ('deg', 'max |roll|'),
    'rms_roll_deg': ('deg', 'RMS roll'),
    'max_abs_pitch_deg': ('deg', 'max |pitch|'),
    'max_abs_turntable_speed': ('rad/s', 'max |turntable speed| relative to the frame'),
    'wheel_speed_min': ('rad/s', 'lowest true wheel speed after the first 2 s'),
    'wheel_speed_max': ('rad/s', 'highest true wheel speed after the first 2 s'),
    'wheel_speed_error_max': ('rad/s', 'max |wheel-speed error| once settled'),
    'heading_error_max_deg': ('deg', 'max |heading error| once settled'),
    'distance': ('m', 'distance of the contact point from its start'),
    'turntable_saturation_time': ('s', 'time the yaw motor was saturated'),
    'turntable_overspeed_time': ('s', 'time over the turntable speed limit'),
    'recovery_time': ('s', "from the campaign's event until |roll| stays within its "
                      'recovered band to the end; nan: fell, not back by the end, or no band'),
    'peak_roll_deg': ('deg', "max |roll| from the campaign's event on"),
    'heading_error_after_deg': ('deg', "max |heading error| from the campaign's event on"),
}
#: Units of the factor targets that have one (for reports and figures).
TARGET_UNITS: dict[str, str] = {
    'initial.wheel_speed': 'rad/s', 'initial.roll_deg': 'deg', 'initial.heading_deg': 'deg',
    'duration': 's', 'push.force': 'N', 'push.height': 'm', 'push.t': 's',
    'push.duration': 's', 'push.direction_deg': 'deg', 'surface.transition_t': 's',
    'speed_profile.mean': 'rad/s', 'speed_profile.amplitude': 'rad/s',
    'speed_profile.frequency_hz': 'Hz', 'speed_profile.t': 's'}
#: Events a campaign's criteria judge the recovery from: the event -> the factor target
#: whose value is its time (``start``: t = 0).
EVENTS: dict[str, str | None] = {'start': None, 'push': 'push.t',
                                 'surface_switch': 'surface.transition_t'}
_SPECIAL = ('surface.pair', 'surface.transition_t', 'push.force', 'push.direction_deg',
            'push.t', 'push.height', 'push.duration')
_FACTOR_RE = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*$')
_RESERVED = ('index', 'seed', 'outcome', 'failed', 'worker', 'wall_time', 'error',
             *METRICS)
_PUSH_DEFAULTS = {'direction_deg': 0.0, 'height': 0.9, 'duration': 0.15}


class _Section(BaseModel):
    model_config = ConfigDict(extra='forbid', frozen=True)


_Scalar = StrictBool | StrictInt | StrictFloat | StrictStr


def _finite(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        raise _fail(f'{value!r} is not a finite number')
    return value


class FactorSection(_Section):
    """One entry of ``factors``."""

    name: Annotated[str, Field(strict=True)]
    target: Annotated[str, Field(strict=True)]
    uniform: tuple[Annotated[float, Field(strict=True, allow_inf_nan=False)],
                   Annotated[float, Field(strict=True, allow_inf_nan=False)]] | None = None
    choice: list[Annotated[_Scalar, BeforeValidator(_finite)]] | None = None
    grid: list[Annotated[_Scalar, BeforeValidator(_finite)]] | None = None
    value: Annotated[_Scalar, BeforeValidator(_finite)] | None = None
    bins: Annotated[int, Field(strict=True, ge=1, le=100)] = 5

    @model_validator(mode='after')
    def _check(self) -> FactorSection:
        if not _FACTOR_RE.match(self.name):
            raise _fail(f'{self.name!r} must be an identifier ([A-Za-z_][A-Za-z0-9_]*: it '
                        'names a results column)', 'name')
        if self.name in _RESERVED:
            raise _fail(f'{self.name!r} is a column of the results already; reserved: '
                        f'{", ".join(_RESERVED)}', 'name')
        given = [k for k in ('uniform', 'choice', 'grid', 'value') if getattr(self, k) is not None]
        if len(given) != 1:
            raise _fail('give exactly one of uniform [lo, hi], choice [...], grid [...], '
                        f'value x; got {", ".join(given) or "none"}')
        if self.uniform is not None and not self.uniform[0] < self.uniform[1]:
            raise _fail(f'[{self.uniform[0]:g}, {self.uniform[1]:g}]: lo must be below hi',
                        'uniform')
        for key in ('choice', 'grid'):
            values = getattr(self, key)
            if values is not None and not values:
                raise _fail('needs at least one value', key)
        _check_target(self.target)
        return self

    @property
    def sampling(self) -> str:
        """``uniform``, ``choice``, ``grid`` or ``value``."""
        return next(k for k in ('uniform', 'choice', 'grid', 'value')
                    if getattr(self, k) is not None)


def _check_target(target: str) -> None:
    parts = target.split('.')
    if not all(_FACTOR_RE.match(p) for p in parts):
        raise _fail(f'{target!r}: expected a dotted key path (e.g. initial.roll_deg)', 'target')
    if parts[0] in ('surface', 'push') and target not in _SPECIAL:
        allowed = ', '.join(t for t in _SPECIAL if t.startswith(parts[0]))
        raise _fail(f'{target!r}: the {parts[0]} targets are {allowed}', 'target')
    if parts[0] == 'parameters' and len(parts) < 4:
        raise _fail(f'{target!r}: expected parameters.<node>.<param> with a dotted parameter '
                    'name (e.g. parameters.friction_compensator.friction.method)', 'target')
    if parts[0] in ('name', 'seed', 'description'):
        raise _fail(f'{target!r} cannot be a factor (the run names and seeds itself)', 'target')


_PosDeg = Annotated[float, *_num('deg', gt=0.0)]
_PosTime = Annotated[float, *_num('s', gt=0.0)]


class CriteriaSection(_Section):
    """``criteria``: what a pass is (:class:`CampaignCriteria`)."""

    after: Annotated[str, Field(strict=True)] = 'start'
    recovered_roll_deg: _PosDeg | None = None
    recovered_within_s: _PosTime | None = None
    max_heading_error_deg: _PosDeg | None = None

    @model_validator(mode='after')
    def _check(self) -> CriteriaSection:
        if self.after not in EVENTS:
            raise _fail(f'{self.after!r}: expected one of {", ".join(EVENTS)}', 'after')
        if (self.recovered_roll_deg is None) != (self.recovered_within_s is None):
            raise _fail('recovered_roll_deg and recovered_within_s go together',
                        'recovered_within_s' if self.recovered_within_s is None
                        else 'recovered_roll_deg')
        return self


class EnvelopeSection(_Section):
    """``envelope``: the factors on the envelope figure's axes and panels."""

    x: Annotated[str, Field(strict=True)]
    y: Annotated[str, Field(strict=True)]
    panels: Annotated[str, Field(strict=True)] | None = None


class BandSection(_Section):
    factor: Annotated[str, Field(strict=True)]
    range: tuple[Annotated[float, Field(strict=True, allow_inf_nan=False)],
                 Annotated[float, Field(strict=True, allow_inf_nan=False)]]


class ThesisSection(_Section):
    """``thesis``: the thesis's record of the experiment (:class:`ThesisRecord`)."""

    source: Annotated[str, Field(strict=True, min_length=1)]
    says: Annotated[str, Field(strict=True, min_length=1)]
    runs: Annotated[int, Field(strict=True, ge=1)] | None = None
    outcomes: dict[str, Annotated[int, Field(strict=True, ge=0)]] | None = None
    band: BandSection | None = None

    @model_validator(mode='after')
    def _check(self) -> ThesisSection:
        if (self.runs is None) != (self.outcomes is None):
            raise _fail('runs and outcomes go together', 'outcomes')
        if self.outcomes is not None:
            for k in self.outcomes:
                if k not in OUTCOMES:
                    raise _fail(f'{k!r}: expected one of {", ".join(OUTCOMES)}', 'outcomes')
            if sum(self.outcomes.values()) > (self.runs or 0):
                raise _fail(f'{sum(self.outcomes.values())} outcomes of {self.runs} runs',
                            'outcomes')
        if self.band is not None and not self.band.range[0] <= self.band.range[1]:
            raise _fail(f'{list(self.band.range)}: lo must not be above hi', 'band.range')
        return self


class CampaignFile(_Section):
    """A whole campaign document (see the module docstring)."""

    name: Annotated[str, Field(strict=True)]
    description: Annotated[str, Field(strict=True)] = ''
    base: Annotated[str, Field(strict=True)]
    seed: Annotated[int, BeforeValidator(_seed)]
    runs: Annotated[int, Field(strict=True, ge=1, le=MAX_RUNS)]
    failure: list[Annotated[str, Field(strict=True)]] = ['fall']
    stop_on_spinup: Annotated[bool, Field(strict=True)] = False
    metrics: list[Annotated[str, Field(strict=True)]] = ['max_abs_roll_deg']
    criteria: CriteriaSection | None = None
    envelope: EnvelopeSection | None = None
    thesis: ThesisSection | None = None
    factors: list[FactorSection]

    @model_validator(mode='after')
    def _check(self) -> CampaignFile:
        if not NAME_RE.match(self.name):
            raise _fail(f'{self.name!r} must match [A-Za-z0-9_-]+ (it names the campaign '
                        'directory)', 'name')
        for i, kind in enumerate(self.failure):
            if kind not in FAILURE_KINDS:
                raise _fail(f'{kind!r}: expected one of {", ".join(FAILURE_KINDS)}',
                            f'failure[{i}]')
        if 'spinup' in self.failure and not self.stop_on_spinup:
            raise _fail('spinup failures need stop_on_spinup: true', 'failure')
        for i, m in enumerate(self.metrics):
            if m not in METRICS:
                raise _fail(f'{m!r}: expected one of {", ".join(METRICS)}', f'metrics[{i}]')
        names = [f.name for f in self.factors]
        for i, n in enumerate(names):
            if n in names[:i]:
                raise _fail(f'{n!r} is given twice', f'factors[{i}].name')
        targets = [f.target for f in self.factors]
        for i, t in enumerate(targets):
            if t in targets[:i]:
                raise _fail(f'{t!r} is set by two factors', f'factors[{i}].target')
        if ('surface.pair' in targets) != ('surface.transition_t' in targets):
            raise _fail('surface.pair and surface.transition_t go together', 'factors')
        if any(t.startswith('push.') for t in targets) and 'push.force' not in targets:
            raise _fail('a push needs a push.force factor (and push.t)', 'factors')
        if 'push.force' in targets and 'push.t' not in targets:
            raise _fail('a push needs a push.t factor', 'factors')
        varied = {f.name: f for f in self.factors if f.value is None}
        if self.criteria is not None:
            event = EVENTS[self.criteria.after]
            if event is not None and event not in targets:
                raise _fail(f'{self.criteria.after!r} needs a factor with target {event}',
                            'criteria.after')
        if self.envelope is not None:
            for key in ('x', 'y', 'panels'):
                name = getattr(self.envelope, key)
                if name is not None and name not in varied:
                    raise _fail(f'{name!r}: expected a varied factor ({", ".join(varied)})',
                                f'envelope.{key}')
        if self.thesis is not None and self.thesis.band is not None \
                and self.thesis.band.factor not in names:
            raise _fail(f'{self.thesis.band.factor!r}: expected a factor ({", ".join(names)})',
                        'thesis.band.factor')
        cells = math.prod(len(f.grid) for f in self.factors if f.grid is not None)
        if self.runs % cells:
            raise _fail(f'{self.runs} runs is not a multiple of the {cells} grid cells',
                        'runs')
        return self


# ------------------------------------------------------------------------ the model
@dataclass(frozen=True)
class Factor:
    """One factor of a campaign.

    :param name: results column
    :param target: what it sets (module docstring)
    :param sampling: ``uniform``, ``choice``, ``grid`` or ``value``
    :param values: ``(lo, hi)`` for uniform, the values for choice and grid, ``(x,)`` for value
    :param bins: number of report bins (uniform factors)
    """

    name: str
    target: str
    sampling: str
    values: tuple[Any, ...]
    bins: int = 5

    @property
    def label(self) -> str:
        """``name [unit]`` (the target's unit, :data:`TARGET_UNITS`), or the name."""
        unit = TARGET_UNITS.get(self.target)
        return f'{self.name} [{unit}]' if unit else self.name

    @property
    def levels(self) -> tuple[Any, ...] | None:
        """The discrete levels of a choice, grid or value factor; ``None`` for uniform."""
        return None if self.sampling == 'uniform' else self.values


@dataclass(frozen=True)
class CampaignCriteria:
    """What a pass is for a campaign: the question it studies, judged after an event.

    Without a recovered band and time the criteria are only: no fall (and no spin-up stop).

    :param after: the event (:data:`EVENTS`): ``start``, ``push``, ``surface_switch``
    :param recovered_roll_deg: recovered: |roll| within this band [deg] from some time on
        to the end of the run
    :param recovered_within_s: that time no later than this after the event [s]
    :param max_heading_error_deg: max |heading error| from the event on [deg], or ``None``
    """

    after: str = 'start'
    recovered_roll_deg: float | None = None
    recovered_within_s: float | None = None
    max_heading_error_deg: float | None = None

    def text(self) -> str:
        """The criteria in words."""
        event = {'start': 'the start', 'push': 'the push',
                 'surface_switch': 'the surface switch'}[self.after]
        parts = ['no fall']
        if self.recovered_within_s is not None:
            parts.append(f'|roll| back within {self.recovered_roll_deg:g}° for good no later '
                         f'than {self.recovered_within_s:g} s after {event}')
        if self.max_heading_error_deg is not None:
            parts.append(f'|heading error| at most {self.max_heading_error_deg:g}° from '
                         f'{event} on')
        return ', '.join(parts)


@dataclass(frozen=True)
class Envelope:
    """The envelope figure: factor names on its x and y axes, one panel per level of
    ``panels`` (``None``: one panel)."""

    x: str
    y: str
    panels: str | None = None


@dataclass(frozen=True)
class ThesisRecord:
    """The thesis's record of a campaign's experiment.

    :param source: where in the thesis
    :param says: what it says (quoted or closely paraphrased)
    :param runs: the thesis's number of runs, or ``None``
    :param outcomes: its count per outcome (:data:`OUTCOMES`)
    :param band: ``(factor, lo, hi)``: a range of a factor the thesis names, or ``None``
    """

    source: str
    says: str
    runs: int | None = None
    outcomes: Mapping[str, int] | None = None
    band: tuple[str, float, float] | None = None


@dataclass(frozen=True)
class Campaign:
    """A campaign file, parsed and validated.

    :param name: campaign name
    :param description: free text
    :param base_path: the base scenario's file
    :param base_doc: the base scenario's document (a mapping, as read from YAML)
    :param seed: campaign seed
    :param runs: number of runs
    :param failure: outcomes counted as failures (:data:`FAILURE_KINDS`)
    :param stop_on_spinup: a run ends at the turntable over-speed
    :param metrics: metrics to report (:data:`METRICS`)
    :param factors: the factors, in order
    :param source_path: the campaign file (``None`` when parsed from text)
    :param raw_text: the campaign file's exact text
    :param criteria: what a pass is, or ``None``: the base scenario's criteria
    :param envelope: the envelope figure's factors, or ``None`` (no figure)
    :param thesis: the thesis's record of the experiment, or ``None``
    """

    name: str
    description: str
    base_path: Path
    base_doc: Mapping[str, Any]
    seed: int
    runs: int
    failure: tuple[str, ...]
    stop_on_spinup: bool
    metrics: tuple[str, ...]
    factors: tuple[Factor, ...]
    source_path: Path | None
    raw_text: str
    criteria: CampaignCriteria | None = None
    envelope: Envelope | None = None
    thesis: ThesisRecord | None = None

    @property
    def grid_factors(self) -> tuple[Factor, ...]:
        """The grid factors, in order."""
        return tuple(f for f in self.factors if f.sampling == 'grid')

    @property
    def cells(self) -> int:
        """Number of grid cells (1 without grid factors)."""
        return math.prod(len(f.values) for f in self.grid_factors)


@dataclass(frozen=True)
class RunSpec:
    """One run of a campaign.

    :param index: run index, 0 ... runs - 1
    :param seed: the run's scenario seed (plant noise, gyro bias walk)
    :param factors: factor values by factor name
    :param scenario_text: the run's complete scenario file (YAML)
    :param event_time: time of the event the campaign's criteria judge [s] (0: the start)
    """

    index: int
    seed: int
    factors: Mapping[str, Any]
    scenario_text: str
    event_time: float = 0.0

    @property
    def scenario_name(self) -> str:
        """The run's scenario name, ``<campaign>-<index:05d>``."""
        return str(yaml.safe_load(self.scenario_text)['name'])


def run_seed_sequence(campaign_seed: int, index: int) -> np.random.SeedSequence:
    """The seed sequence of run ``index``: the ``index``-th child that
    ``SeedSequence(campaign_seed).spawn(n)`` gives for any ``n > index``."""
    return np.random.SeedSequence(campaign_seed, spawn_key=(index,))


def run_spec(campaign: Campaign, index: int, limits: SetpointLimits | None = None,
             check: bool = True) -> RunSpec:
    """Run ``index`` of ``campaign``: from the campaign seed and the index alone.

    Draws, from ``default_rng(run_seed_sequence(seed, index))``: the scenario seed first,
    then one value per random factor in file order; grid factors take their values in
    cell ``index mod cells`` (the last grid factor varies fastest).

    :param check: validate the run's scenario (:func:`~unicycle_scenario.spec.parse_scenario`)
    :raises IndexError: for an index outside ``[0, runs)``
    :raises ConfigError: naming the campaign, the run and the problem of its scenario
    """
    if not 0 <= index < campaign.runs:
        raise IndexError(f'campaign {campaign.name!r}: run {index} outside [0, {campaign.runs})')
    rng = np.random.default_rng(run_seed_sequence(campaign.seed, index))
    seed = int(rng.integers(0, SEED_MAX, endpoint=True))
    cell = index % campaign.cells
    grid_values = list(itertools.product(*(f.values for f in campaign.grid_factors)))[cell] \
        if campaign.grid_factors else ()
    grid_iter = iter(grid_values)
    values: dict[str, Any] = {}
    for f in campaign.factors:
        if f.sampling == 'uniform':
            values[f.name] = float(rng.uniform(f.values[0], f.values[1]))
        elif f.sampling == 'choice':
            values[f.name] = f.values[int(rng.integers(len(f.values)))]
        elif f.sampling == 'grid':
            values[f.name] = next(grid_iter)
        else:
            values[f.name] = f.values[0]
    name = f'{campaign.name}-{index:05d}'
    doc = _apply(campaign, values, name, seed)
    text = (f'# run {index} of campaign {campaign.name} (seed {campaign.seed}): '
            + ', '.join(f'{k}={v!r}' for k, v in values.items()) + '\n'
            + yaml.safe_dump(doc, sort_keys=False))
    if check:
        try:
            parse_scenario(text, f'{campaign.source_path or campaign.name} run {index}', name,
                           limits=limits or default_setpoint_limits())
        except ConfigError as err:
            raise ConfigError(f'{campaign.source_path or campaign.name}: factors: run {index} '
                              f'({", ".join(f"{k}={v!r}" for k, v in values.items())}) gives '
                              f'a bad scenario: {str(err).split(": ", 1)[-1]}') from None
    return RunSpec(index, seed, values, text, event_time(campaign, values))


def event_time(campaign: Campaign, values: Mapping[str, Any]) -> float:
    """Time [s] of the event a run is judged after: the value of the factor with the
    event's target (:data:`EVENTS`), 0 for ``start`` or a campaign without criteria."""
    target = EVENTS[campaign.criteria.after] if campaign.criteria is not None else None
    if target is None:
        return 0.0
    return float(next(values[f.name] for f in campaign.factors if f.target == target))


def scenario_of(spec: RunSpec, path: Path | None = None,
                limits: SetpointLimits | None = None) -> Scenario:
    """The run's :class:`~unicycle_scenario.spec.Scenario`; ``path``: write it there first
    (the plant reads a scenario's ground map, switches and events from its file)."""
    if path is not None:
        path.write_text(spec.scenario_text, encoding='utf-8')
    name = f'run {spec.index}'
    return parse_scenario(spec.scenario_text, str(path or name), name, path, limits)


def _apply(campaign: Campaign, values: Mapping[str, Any], name: str, seed: int) -> dict[str, Any]:
    """The base document with the factor values set."""
    doc: dict[str, Any] = yaml.safe_load(yaml.safe_dump(dict(campaign.base_doc)))
    doc['name'] = name
    doc['seed'] = seed
    special: dict[str, Any] = {}
    for f in campaign.factors:
        v = values[f.name]
        if f.target in _SPECIAL:
            special[f.target] = v
            continue
        parts = f.target.split('.')
        if parts[0] == 'parameters':
            section = doc.setdefault('parameters', {}) or {}
            doc['parameters'] = section
            section.setdefault(parts[1], {})[('.'.join(parts[2:]))] = v
            continue
        node = doc
        for p in parts[:-1]:
            if not isinstance(node.get(p), dict):
                node[p] = {}
            node = node[p]
        node[parts[-1]] = v
    if 'surface.pair' in special:
        pair = str(special['surface.pair'])
        a, sep, b = pair.partition('->')
        surface = doc.get('surface')
        pressure = surface.get('tire_pressure_psi') if isinstance(surface, dict) else None
        new: dict[str, Any] = {'initial': a.strip() if sep else pair}
        if pressure is not None:
            new['tire_pressure_psi'] = pressure
        new['switches'] = [{'t': special['surface.transition_t'],
                            'surface': b.strip() if sep else ''}]
        doc['surface'] = new
        doc.pop('ground_map', None)
    if 'push.force' in special:
        pv = {**_PUSH_DEFAULTS, **{k.split('.', 1)[1]: v for k, v in special.items()
                                  if k.startswith('push.')}}
        d = math.radians(float(pv['direction_deg']))
        lateral, longitudinal = float(pv['force']) * math.cos(d), float(pv['force']) * math.sin(d)
        push: dict[str, Any] = {'t': pv['t'], 'kind': 'push', 'lateral_force': lateral,
                                'height': pv['height'], 'duration': pv['duration'],
                                'label': 'campaign push'}
        if abs(longitudinal) > 1e-9 * max(1.0, abs(float(pv['force']))):
            push['longitudinal_force'] = longitudinal
        doc['disturbances'] = [*(doc.get('disturbances') or []), push]
    return doc


# ------------------------------------------------------------------------- loading
def campaign_dir() -> Path:
    """``<config>/campaigns`` (the config directory of
    :func:`unicycle_scenario.locate.config_dir`)."""
    from .locate import config_dir
    return config_dir() / 'campaigns'


def find_campaign(name_or_path: str | Path) -> Path:
    """A campaign file by path, or by name in :func:`campaign_dir`.

    :raises ConfigError: naming what was looked for and the campaigns there are.
    """
    p = Path(name_or_path)
    if p.suffix in ('.yaml', '.yml') or p.exists():
        if not p.is_file():
            raise ConfigError(f'{p}: no such campaign file')
        return p
    d = campaign_dir()
    cand = d / f'{name_or_path}.yaml'
    if cand.is_file():
        return cand
    names = sorted(x.stem for x in d.glob('*.yaml')) if d.is_dir() else []
    raise ConfigError(f'no campaign {name_or_path!r} in {d}; campaigns: '
                      f'{", ".join(names) or "none"}')


def parse_campaign(text: str, source: str = '<campaign>', default_name: str = 'campaign',
                   source_path: Path | None = None,
                   limits: SetpointLimits | None = None) -> Campaign:
    """Parse and validate a campaign from its YAML text.

    :param source: name used in error messages
    :param source_path: the file (relative ``base`` paths are relative to its directory)
    :raises ConfigError: naming ``source``, the key and the problem
    """
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        where = f' line {mark.line + 1} column {mark.column + 1}' if mark else ''
        raise ConfigError(f'{source}:{where}: not valid YAML: '
                          f'{getattr(err, "problem", None) or err}') from None
    if isinstance(doc, Mapping) and 'name' not in doc:
        doc = {'name': default_name, **doc}
    try:
        f = CampaignFile.model_validate(doc)
    except ValidationError as err:
        raise ConfigError(f'{source}: {error_text(err, CampaignFile)}') from None
    base_path = _base_path(f.base, source_path, source)
    base_doc = read_yaml(base_path)
    if not isinstance(base_doc, Mapping):
        raise ConfigError(f'{source}: base: {base_path} is not a scenario mapping')
    factors = tuple(Factor(s.name, s.target, s.sampling,
                           tuple(s.uniform if s.uniform is not None else
                                 s.choice if s.choice is not None else
                                 s.grid if s.grid is not None else [s.value]),
                           s.bins) for s in f.factors)
    crit = None if f.criteria is None else CampaignCriteria(
        f.criteria.after, f.criteria.recovered_roll_deg, f.criteria.recovered_within_s,
        f.criteria.max_heading_error_deg)
    envelope = None if f.envelope is None else Envelope(f.envelope.x, f.envelope.y,
                                                        f.envelope.panels)
    thesis = None if f.thesis is None else ThesisRecord(
        f.thesis.source, f.thesis.says, f.thesis.runs,
        None if f.thesis.outcomes is None else dict(f.thesis.outcomes),
        None if f.thesis.band is None else (f.thesis.band.factor, *f.thesis.band.range))
    campaign = Campaign(f.name, f.description.strip(), base_path, base_doc, f.seed, f.runs,
                        tuple(f.failure), f.stop_on_spinup, tuple(f.metrics), factors,
                        source_path, text, crit, envelope, thesis)
    limits = limits or default_setpoint_limits()
    for i in range(min(campaign.runs, campaign.cells)):     # every grid cell's first run
        run_spec(campaign, i, limits)
    _check_levels(campaign, limits)
    return campaign


def level_specs(campaign: Campaign, limits: SetpointLimits | None = None
                ) -> Iterator[tuple[int, Any, RunSpec]]:
    """Every value a factor can take (each choice and grid value, both ends of a uniform
    range, a ``value``), each in run 0's scenario with only that factor changed:
    ``(factor index, value, run)`` -- what a check of every level runs on.
    """
    base = run_spec(campaign, 0, limits, check=False)
    for i, f in enumerate(campaign.factors):
        for v in f.values:
            values = {**base.factors, f.name: v}
            doc = _apply(campaign, values, f'{campaign.name}-check', base.seed)
            yield i, v, RunSpec(0, base.seed, values, yaml.safe_dump(doc, sort_keys=False))


def _check_levels(campaign: Campaign, limits: SetpointLimits) -> None:
    """Every value a factor can take (:func:`level_specs`) in run 0's scenario, so that no
    run fails later on a worker for a bad value (node parameters: the node and the
    parameter name must exist in the default params files; their values are checked
    against each node's parameter ranges by the campaign runner before any run starts).

    :raises ConfigError: naming the factor, the value and the scenario's problem
    """
    for i, v, spec in level_specs(campaign, limits):
        f = campaign.factors[i]
        try:
            sc = parse_scenario(spec.scenario_text, 'check', 'check', limits=limits)
            if f.target.startswith('parameters.'):    # the node and the name exist
                from .locate import default_params_files
                from .run_params import scenario_node_overrides
                scenario_node_overrides(sc, default_params_files())
        except ConfigError as err:
            raise ConfigError(f'{campaign.source_path or campaign.name}: factors[{i}] '
                              f'({f.name}): the value {v!r} gives a bad scenario: '
                              f'{str(err).split(": ", 1)[-1]}') from None


def _base_path(base: str, source_path: Path | None, source: str) -> Path:
    from .locate import find_scenario
    if source_path is not None and base.endswith(('.yaml', '.yml')):
        p = (source_path.parent / base).resolve()
        if p.is_file():
            return p
    try:
        return find_scenario(base)
    except (ConfigError, FileNotFoundError) as err:
        raise ConfigError(f'{source}: base: {base!r}: {err}') from None


def load_campaign(path: str | Path, limits: SetpointLimits | None = None) -> Campaign:
    """Load and validate one campaign file (see :func:`parse_campaign`)."""
    path = Path(path)
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as err:
        raise ConfigError(f'{path}: cannot read: {err.strerror or err}') from None
    return parse_campaign(text, str(path), path.stem, path.resolve(), limits)


def factor_columns(campaign: Campaign) -> list[str]:
    """The factor columns of the results, in order."""
    return [f.name for f in campaign.factors]
