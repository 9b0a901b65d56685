"""The ground map as the plant simulates it: which surface is under the contact point when.

The data (surface presets, tire pressure factor, regions, switches) and its validation are
:mod:`unicycle_model.environment`; the surface-scale reasoning is in
``docs/thesis.md#chapter-3-friction-and-its-compensation`` (Surfaces).  This module
answers, per sub-step, which preset applies at the contact point ``(x, y)`` [m] at time
``t`` [s]: the first region containing the point, else the default surface
(``plant.surface``, switched at scripted times).
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Sequence
from typing import Any

from unicycle_model.environment import SURFACE_PRESETS, SURFACES, Region, SurfaceSwitch
from unicycle_model.paramset import ParameterError

__all__ = ['GroundMap']


def _surface_name(value: Any, where: str) -> str:
    if not isinstance(value, str) or value not in SURFACE_PRESETS:
        raise ParameterError(f'{where} = {value!r} is not a surface; expected one of '
                             f'{", ".join(SURFACES)}')
    return value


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

    def with_switch(self, t: float, surface: str) -> GroundMap:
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
