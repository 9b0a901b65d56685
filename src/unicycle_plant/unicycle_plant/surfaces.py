"""Floor surfaces, tire pressure and the ground map (ch 2, ch 3, ch 5).

The thesis ran the robot on five surfaces (ch 5, "Unicycle robot performance
capabilities"): the polished tiled laboratory floor, a 1/4 inch rubber mat, dry asphalt,
wet asphalt and pebbled paving (3/4 inch pebbles in a concrete matrix); it crossed
tile <-> rubber mat and pebbled paving <-> rubber mat at about 3 rad/s with roughly one
failure in eleven, "the friction adaptation not achieving suitable friction compensation
timeously".  It measured friction numbers only on tile at 55 psi (eq 2.14: C = 1.25 N*m
at Omega = 4 rad/s; eq 3.124 / fig 3.17: xi_nom = 5.5/Omega N*m); for the other surfaces
and for tire pressure it gives only the qualitative statement that the yaw friction
depends on them (ch 1, ch 2, ch 3 introduction).

**What is assumed** (the scale factors below are ours, not the thesis's).  The tire's
yaw (pivot) friction of a contact patch of radius ``a`` under normal load ``N`` is
``(2/3) mu N a`` (uniform pressure; ``robot.tire.coulomb_max``), so at a given load it
scales with the friction coefficient ``mu`` and with the patch size.  Per surface we
therefore scale the tiled-floor tire levels (``robot.tire.coulomb_coefficient`` and
``coulomb_max``, and the Papadopoulos coefficients) by ``mu_surface / mu_tile`` times a
patch factor, with ``mu`` from textbook rubber-on-surface values (tire engineering
handbooks: dry asphalt/concrete 0.8-1.0, wet asphalt 0.5-0.7, polished tile 0.5-0.7 --
the lab floor is "polished", ch 5; ``robot.yaml`` assumes 0.8 for the pivot cap, the ratio
is what matters here):

===============  ======  ====================================================  =========
preset           scale   reasoning                                             C_rr
===============  ======  ====================================================  =========
tile             1.00    the conditions of every thesis number (eq 2.14,        0.004
                         eq 3.124): ``robot.tire`` unchanged
rubber_mat       1.60    rubber on rubber, mu ~1.0-1.2 vs ~0.65 on polished      0.020
                         tile, and the 1/4 inch mat yields, enlarging the
                         patch; the largest change the thesis names (its
                         hardest transition, ch 5)
dry_asphalt      1.35    mu ~0.9 on a rough, hard surface                       0.008
wet_asphalt      0.90    water film: mu ~0.5-0.6, a little below tile            0.009
pebbled_paving   1.25    pebble tops interlock with the tread; mu ~0.8, but     0.012
                         the patch touches fewer points
===============  ======  ====================================================  =========

``C_rr`` is the rolling-resistance coefficient (torque ``C_rr * N * r_w`` opposing the
wheel's rolling, :mod:`unicycle_plant.plant`): typical pneumatic-tire values on hard floors
0.003-0.008, soft/compliant surfaces several times more (assumption; the thesis lumps all
longitudinal losses into the viscous wheel-joint term of eq 2.3, so tile's value is small).

**Tire pressure** (``plant.tire_pressure`` [psi], 55 psi in every thesis experiment,
eq 2.14): the patch area is ``N/p``, so ``a ~ p^-1/2`` and the pivot friction, the
footprint length ``l_fp`` of eq 3.3 and the scrubbing torque all scale with
``(55/p)^0.5``; rolling resistance of a pneumatic tire also grows roughly as ``p^-0.5``
(assumption, the usual empirical exponent).  Both factors multiply the surface factors.

**Ground map**: a list of axis-aligned regions in world x/y of the contact point (half
planes or strips when some bounds are omitted, rectangles when all four are given), each
with a surface preset; the first region containing the point wins, the *default surface*
applies elsewhere.  The default surface is ``plant.surface`` and may be switched at
scripted times (``plant.surface_switches``); regions keep their surfaces.

YAML encodings (ROS parameters are flat, so the lists travel as YAML strings)::

    plant.ground_map: "[{surface: rubber_mat, x_min: 8.0}, {surface: dry_asphalt,
                        x_min: 0, x_max: 2, y_min: -1, y_max: 1}]"
    plant.surface_switches: "[{t: 12.0, surface: wet_asphalt}]"
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass
from typing import Any, Sequence

import yaml

from unicycle_model.paramset import ParameterError

__all__ = ['SurfacePreset', 'SURFACE_PRESETS', 'SURFACES', 'NOMINAL_TIRE_PRESSURE',
           'pressure_factor', 'Region', 'SurfaceSwitch', 'GroundMap', 'parse_ground_map',
           'parse_surface_switches', 'parse_yaml_list']

#: Tire pressure of every thesis experiment [psi] (eq 2.14, ch 2).
NOMINAL_TIRE_PRESSURE = 55.0


@dataclass(frozen=True)
class SurfacePreset:
    """One floor surface (see the module docstring for the reasoning behind the numbers).

    :param name: preset name.
    :param friction_scale: factor on the tiled-floor tire yaw friction levels [1].
    :param rolling_resistance: rolling-resistance coefficient C_rr at 55 psi [1].
    :param description: one line.
    """

    name: str
    friction_scale: float
    rolling_resistance: float
    description: str


#: The surfaces of ch 5, by name.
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


def pressure_factor(pressure_psi: float) -> float:
    """Factor on tire friction and rolling resistance for a tire pressure: ``(55/p)^0.5``.

    :param pressure_psi: tire pressure [psi], > 0.
    """
    if not (math.isfinite(pressure_psi) and pressure_psi > 0.0):
        raise ParameterError(f'tire pressure = {pressure_psi!r} psi must be > 0')
    return math.sqrt(NOMINAL_TIRE_PRESSURE / pressure_psi)


def _surface_name(value: Any, where: str) -> str:
    if not isinstance(value, str) or value not in SURFACE_PRESETS:
        raise ParameterError(f'{where} = {value!r} is not a surface; expected one of '
                             f'{", ".join(SURFACES)}')
    return value


def _number(value: Any, where: str, low: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(float(value)):
        raise ParameterError(f'{where} = {value!r}: expected a finite number')
    value = float(value)
    if low is not None and value < low:
        raise ParameterError(f'{where} = {value!r} is out of range [{low!r}, inf)')
    return value


@dataclass(frozen=True)
class Region:
    """An axis-aligned region of the floor, ``x_min <= x < x_max``, ``y_min <= y < y_max``.

    Omitted bounds are infinite (half planes, strips).

    :param surface: surface preset inside.
    :param x_min: [m, world x]
    :param x_max: [m]
    :param y_min: [m, world y]
    :param y_max: [m]
    """

    surface: str
    x_min: float = -math.inf
    x_max: float = math.inf
    y_min: float = -math.inf
    y_max: float = math.inf

    def contains(self, x: float, y: float) -> bool:
        """``True`` when the point (x, y) [m] is inside."""
        return self.x_min <= x < self.x_max and self.y_min <= y < self.y_max


@dataclass(frozen=True)
class SurfaceSwitch:
    """The default surface becomes ``surface`` at time ``t`` [s]."""

    t: float
    surface: str


def parse_yaml_list(text: Any, name: str) -> list[Any]:
    """A YAML list from a string parameter ('' or 'null' give an empty list).

    :param text: the parameter value, or an already parsed list.
    :param name: parameter name for error messages.
    :raises ParameterError: naming the parameter and the problem.
    """
    if isinstance(text, (list, tuple)):
        return list(text)
    if not isinstance(text, str):
        raise ParameterError(f'{name} = {text!r}: expected a YAML list (string)')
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


def parse_ground_map(text: Any, name: str = 'plant.ground_map') -> tuple[Region, ...]:
    """The regions of a ground map (YAML string or list of mappings).

    :raises ParameterError: on an unknown key, surface, a non-finite or empty bound.
    """
    out: list[Region] = []
    allowed = ('surface', 'x_min', 'x_max', 'y_min', 'y_max')
    for i, item in enumerate(parse_yaml_list(text, name)):
        where = f'{name}[{i}]'
        if not isinstance(item, dict):
            raise ParameterError(f'{where} = {item!r}: expected a mapping with keys '
                                 f'{", ".join(allowed)}')
        unknown = [k for k in item if k not in allowed]
        if unknown:
            raise ParameterError(f'{where}.{unknown[0]}: unknown key; allowed: '
                                 f'{", ".join(allowed)}')
        if 'surface' not in item:
            raise ParameterError(f'{where}.surface: missing key')
        bounds = {k: _number(item[k], f'{where}.{k}') for k in allowed[1:] if k in item}
        region = Region(_surface_name(item['surface'], f'{where}.surface'), **bounds)
        for lo, hi in (('x_min', 'x_max'), ('y_min', 'y_max')):
            if not getattr(region, lo) < getattr(region, hi):
                raise ParameterError(f'{where}: {lo} = {getattr(region, lo)!r} must be below '
                                     f'{hi} = {getattr(region, hi)!r} m')
        out.append(region)
    return tuple(out)


def parse_surface_switches(text: Any, name: str = 'plant.surface_switches'
                           ) -> tuple[SurfaceSwitch, ...]:
    """Scripted switches of the default surface, times strictly increasing.

    :raises ParameterError: naming the entry and the problem.
    """
    out: list[SurfaceSwitch] = []
    for i, item in enumerate(parse_yaml_list(text, name)):
        where = f'{name}[{i}]'
        if not isinstance(item, dict):
            raise ParameterError(f'{where} = {item!r}: expected a mapping {{t, surface}}')
        unknown = [k for k in item if k not in ('t', 'surface')]
        if unknown:
            raise ParameterError(f'{where}.{unknown[0]}: unknown key; allowed: t, surface')
        for key in ('t', 'surface'):
            if key not in item:
                raise ParameterError(f'{where}.{key}: missing key')
        t = _number(item['t'], f'{where}.t', low=0.0)
        if out and not t > out[-1].t:
            raise ParameterError(f'{where}.t = {t!r} s: times must increase (previous '
                                 f'{out[-1].t!r} s)')
        out.append(SurfaceSwitch(t, _surface_name(item['surface'], f'{where}.surface')))
    return tuple(out)


class GroundMap:
    """Which surface is under the contact point at a time.

    :param default: default surface at t = 0 (``plant.surface``).
    :param regions: regions, first match wins.
    :param switches: scripted switches of the default surface.
    """

    __slots__ = ('default', 'regions', 'switches', '_times', '_names', '_uniform')

    def __init__(self, default: str, regions: Sequence[Region] = (),
                 switches: Sequence[SurfaceSwitch] = ()) -> None:
        self.default = _surface_name(default, 'plant.surface')
        self.regions = tuple(regions)
        self.switches = tuple(switches)
        self._times = [s.t for s in self.switches]
        self._names = [self.default] + [s.surface for s in self.switches]
        self._uniform = not self.regions and not self.switches

    def with_switch(self, t: float, surface: str) -> 'GroundMap':
        """A copy whose default surface becomes ``surface`` at ``t`` [s] (a switch made
        while running; scripted switches after ``t`` are kept)."""
        _surface_name(surface, 'plant.surface')
        kept = [s for s in self.switches if s.t < t]
        later = [s for s in self.switches if s.t > t]
        return GroundMap(self.default, self.regions, kept + [SurfaceSwitch(t, surface)] + later)

    def default_at(self, t: float) -> str:
        """Default surface (outside every region) at time ``t`` [s]."""
        if not self._times:
            return self.default
        return self._names[bisect_right(self._times, t)]

    def surface_at(self, x: float, y: float, t: float) -> str:
        """Surface under the contact point ``(x, y)`` [m] at time ``t`` [s]."""
        if self._uniform:
            return self.default
        for region in self.regions:
            if region.contains(x, y):
                return region.surface
        return self.default_at(t)
