"""Parameters of the plant emulator (``plant.*``), values in ``config/plant.yaml``.

The physical robot is :class:`unicycle_model.params.RobotParams` (``robot.*``,
``config/robot.yaml``); this set holds what belongs to the emulator: model fidelity,
integration sub-step, fall and over-speed limits, noise switch, surface, the environment
file (ground map, surface switches, events), initial condition and A/D quantization.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from unicycle_model.config import load_paramset
from unicycle_model.environment import SURFACES
from unicycle_model.paramset import ParameterError, ParamSet, param

from .dynamics import FIDELITIES

__all__ = ['PlantParams', 'TIRE_MODELS', 'STALL_MODELS', 'load_plant_params']

#: Tire yaw-friction models (:mod:`unicycle_plant.friction`).
TIRE_MODELS = ('coulomb', 'papadopoulos')
#: Turntable drive-train stall models (fig 3.6, :mod:`unicycle_plant.friction`).
STALL_MODELS = ('symmetric', 'asymmetric')


@dataclass(frozen=True)
class PlantParams(ParamSet):
    """The ``plant.`` parameters of the plant node and of in-process runs."""

    fidelity: str = param('', doc='rigid-body model: linear = linearized LPV '
                                  '(unicycle_plant.dynamics); nonlinear = three-body Kane '
                                  'model (unicycle_plant.nonlinear)',
                          source='design choice', choices=FIDELITIES)
    substep: float = param('s', 1e-4, 0.02,
                           doc='largest integration sub-step of the linear model; the '
                               '1/18.2 s period is split into ceil(period/substep) equal '
                               'sub-steps',
                           source='accuracy/speed: 2.5 ms gives RK4 errors vs expm of 6e-11 '
                                  '(free) and 1e-5 (torque through the 50 Hz filter), '
                                  '0.45 ms per period')
    substep_nonlinear: float = param(
        's', 1e-4, 0.02, doc='largest integration sub-step of the nonlinear model',
        source='accuracy/speed, measured against a 0.25 ms run over 10 s closed loop, '
               'friction off: 5.5 ms gives 7e-4 rad/s on yaw and turntable rates (below the '
               '2e-3 rad/s gyro noise) and <= 4e-6 rad on angles, ~0.5 ms per period; '
               '2.5 ms gives 3e-5 rad/s at ~1.1 ms per period')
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
    surface: str = param('', doc='floor surface preset (tire friction) outside the ground map '
                         'regions, until the first surface switch; a change while running '
                         'switches it at the next step',
                         source="'tile': robot.tire, tiled lab floor at 55 psi (eq 2.14); "
                                'other presets: unicycle_model.environment (assumed scales)',
                         choices=SURFACES, read_only=False, default='tile')
    tire_pressure: float = param('psi', 20.0, 120.0, doc='tire pressure; tire friction and '
                                 'rolling resistance scale as (55/p)^0.5',
                                 source='55 psi in every thesis experiment (eq 2.14); scaling: '
                                        'contact patch area N/p (assumption, '
                                        'docs/thesis.md'
                                        '#chapter-3-friction-and-its-compensation)',
                                 default=55.0)
    environment_file: str = param(
        '', doc="YAML file whose surface, ground_map and disturbances sections (a scenario "
        "file, or any file with them) give the ground map, the scripted surface switches and "
        "the events, read at start-up (unicycle_model.environment.load_environment); '' = "
        'the uniform plant.surface, no events; the default surface and the tire pressure are '
        'always plant.surface and plant.tire_pressure', source='scenario', default='')
    rolling_resistance: bool = param('', doc='rolling resistance C_rr*N*r_w on the wheel '
                                     '(surface preset C_rr)',
                                     source='assumption (docs/thesis.md'
                                            '#chapter-3-friction-and-its-compensation); '
                                            'the thesis lumps rolling losses in the viscous '
                                            'wheel term',
                                     default=False)
    tire_model: str = param('', doc="tire yaw friction: 'coulomb' (Coulomb + stiction, "
                            "c(Omega) = coulomb_coefficient/|Omega|) or 'papadopoulos' "
                            '(sideslip + scrubbing with a Coulomb plateau, eq 3.1-3.7)',
                            source='ch 3; coulomb preferred near zero yaw rate (eq 3.107)',
                            choices=TIRE_MODELS, default='coulomb')
    sideslip_coefficient: float = param(
        'N*m/rad', 0.0, 1e4, doc='Papadopoulos K1: torque per rad of sideslip psi(t)-psi(t-t1) '
        '(eq 3.5, 3.7)', source='assumption: linear range ends near 0.1 rad/s (friction.py)',
        default=133.0)
    scrub_coefficient: float = param(
        'N*m', 0.0, 1e4, doc='Papadopoulos K2: torque = K2 psidot/Omega (eq 3.2, 3.7)',
        source='assumption: linear range ends near 0.1 rad/s (friction.py)', default=21.5)
    footprint_length: float = param('m', 0.001, 0.5, doc='effective footprint length l_fp '
                                    '(eq 3.3), scaled with (55/p)^0.5',
                                    source='assumption: 2 x the 20 mm contact radius of '
                                           'robot.tire.coulomb_max', default=0.04)
    papadopoulos_min_speed: float = param(
        'rad/s', 0.05, 5.0, doc='|Omega| floor in K2/Omega and t1 = l_fp/(Omega r_w)',
        source='numerics: keeps the scrubbing damping explicit-stable at the sub-step',
        default=1.0)
    turntable_stall_model: str = param(
        '', doc="'symmetric': dead band both ways; 'asymmetric': fig 3.6 stall torques "
        '(8.75 N*m with, 13 N*m against a 10 N*m command)', source='fig 3.6',
        choices=STALL_MODELS, default='symmetric')
    turntable_high_spot_depth: float = param(
        '1', 0.0, 0.95, doc='drive-train friction away from the gear high spot is '
        '(1 - depth) times that at the high spot (0: angle independent)',
        source='ch 3 "significant high spot"; depth an assumption', default=0.0)
    turntable_high_spot_angle: float = param('rad', -math.pi, math.pi,
                                             doc='turntable angle of the high spot',
                                             source='assumption', default=0.0)
    turntable_high_spot_width: float = param('rad', 0.01, math.pi,
                                             doc='angular half-width (Gaussian sigma) of the '
                                                 'high spot', source='assumption',
                                             default=0.5)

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
    """The :class:`PlantParams` these params files give node ``node_fqn``
    (:func:`unicycle_model.config.load_paramset`).

    :raises ConfigError: naming the file(s) and the problem.
    """
    return load_paramset(files, node_fqn, PlantParams, 'plant')
