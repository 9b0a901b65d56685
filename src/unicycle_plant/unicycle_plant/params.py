"""Parameters of the plant emulator (``plant.*``), values in ``config/plant.yaml``.

The physical robot is :class:`unicycle_model.params.RobotParams` (``robot.*``,
``config/robot.yaml``); this set holds what belongs to the emulator: model fidelity,
integration sub-step, fall and over-speed limits, noise switch, surface, initial
condition and A/D quantization.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

from unicycle_model.config import ConfigError, node_parameters
from unicycle_model.paramset import ParamSet, ParameterError, param

from .dynamics import FIDELITIES

__all__ = ['PlantParams', 'SURFACES', 'load_plant_params']

#: Surface presets.  'tile': the laboratory's tiled floor, tire at 55 psi -- the conditions
#: of ``robot.tire`` (eq 2.14 tuning, eq 3.124 fit).
SURFACES = ('tile',)


@dataclass(frozen=True)
class PlantParams(ParamSet):
    """The ``plant.`` parameters of the plant node and of in-process runs."""

    fidelity: str = param('', doc='rigid-body model: linearized LPV (nonlinear: next issue)',
                          source='design choice', choices=FIDELITIES)
    substep: float = param('s', 1e-4, 0.02,
                           doc='largest integration sub-step; the 1/18.2 s period is split '
                               'into ceil(period/substep) equal sub-steps',
                           source='accuracy/speed: 2.5 ms gives RK4 errors vs expm of 6e-11 '
                                  '(free) and 1e-5 (torque through the 50 Hz filter), '
                                  '0.45 ms per period')
    fall_angle: float = param('rad', 0.05, 1.5, doc='|roll| or |pitch| beyond this is a fall',
                              source='assumption: ~20 deg, beyond any recovery (ch 5 recovers '
                                     'from 6-8 deg roll, 10 deg pitch)')
    turntable_overspeed_limit: float = param(
        'rad/s', 0.1, 1000.0, doc='turntable speed (relative to frame) flagged as over-speed',
        source='assumption: spin-up ended 6 of 16 runs (table 5.1); yaw-motor speed limit')
    noise: bool = param('', doc='sensor white noise and yaw-gyro bias random walk on',
                        source='design choice', read_only=False)
    initial_wheel_speed: float = param('rad/s', -20.0, 20.0,
                                       doc='wheel speed at reset (robot rolling, upright)',
                                       source='scenario', read_only=False)
    initial_heading: float = param('rad', -math.pi, math.pi, doc='heading at reset',
                                   source='scenario', read_only=False)
    initial_roll: float = param('rad', -1.5, 1.5, doc='roll at reset', source='scenario',
                                read_only=False)
    initial_pitch: float = param('rad', -1.5, 1.5, doc='pitch at reset', source='scenario',
                                 read_only=False)
    quantization_rate: float = param('rad/s', 0.0, 1.0,
                                     doc='A/D step of the rate-gyro channels (0 = off)',
                                     source='assumption')
    quantization_angle: float = param('rad', 0.0, 1.0,
                                      doc='A/D step of the vertical-gyro channels (0 = off)',
                                      source='assumption')
    quantization_speed: float = param('rad/s', 0.0, 1.0,
                                      doc='A/D step of the tachometer channels (0 = off)',
                                      source='assumption')
    surface: str = param('', doc='floor surface preset (tire friction)',
                         source="'tile': robot.tire, tiled lab floor at 55 psi (eq 2.14)",
                         choices=SURFACES, read_only=False, default='tile')

    def validate(self) -> None:
        """The initial attitude must be inside the fall limit."""
        for name in ('initial_roll', 'initial_pitch'):
            value = getattr(self, name)
            if abs(value) >= self.fall_angle:
                raise ParameterError(
                    f'{name} = {value!r} is out of range: |{name}| must be below '
                    f'fall_angle = {self.fall_angle!r} rad')


def load_plant_params(files: Iterable[str | Path],
                      node_fqn: str = '/unicycle/plant') -> PlantParams:
    """The :class:`PlantParams` these params files give node ``node_fqn``.

    :raises ConfigError: naming the file(s) and the problem.
    """
    files = [Path(f) for f in files]
    flat = node_parameters(files, node_fqn)
    values = {k[len('plant.'):]: v for k, v in flat.items() if k.startswith('plant.')}
    try:
        return PlantParams.from_mapping(values, 'plant')
    except ParameterError as err:
        names = ', '.join(str(f) for f in files)
        raise ConfigError(f'{names}: {err}') from None
