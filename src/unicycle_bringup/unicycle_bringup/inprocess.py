"""In-process runner: the graph's cores in one loop, no DDS (sweeps, campaigns, tests).

Step k runs exactly what the graph runs, in the same order and with the same data: the
plant's measurement at t_k (roll and pitch through the same quaternion encoding the
``Imu`` message applies), the commander's setpoint for t_k, the controllers, the
compensator, then the plant integrates to t_{k+1}.  Parameters come from the same params
files, resolved for each node the way rcl resolves them, so a graph run and an
in-process run of a scenario give the same trajectory (a graph test checks it).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence, TypeVar

from unicycle_control.lateral import LateralController, LateralParams
from unicycle_control.longitudinal import LongitudinalController, LongitudinalParams
from unicycle_friction.compensator import CompensatorParams, FrictionCompensator
from unicycle_model.attitude import roll_pitch_roundtrip
from unicycle_model.config import ConfigError, node_parameters
from unicycle_model.paramset import ParameterError, ParamSet, unflatten
from unicycle_model.params import RobotParams
from unicycle_model.setpoints import SetpointLimits, validate_setpoint
from unicycle_model.signals import Measurement, Setpoint, TruthState
from unicycle_model.timebase import period_ns
from unicycle_plant.params import PlantParams
from unicycle_plant.plant import InitialCondition, Plant
from unicycle_scenario.run_params import scenario_node_overrides, scenario_plant_params
from unicycle_scenario.spec import Scenario
from unicycle_scenario.topics import NAMESPACE

__all__ = ['InProcessRun', 'run_inprocess', 'node_paramset', 'scenario_node_overrides',
           'scenario_plant_params']

P = TypeVar('P', bound=ParamSet)


def node_paramset(files: Sequence[str | Path], node: str, cls: type[P], prefix: str,
                  overrides: Mapping[str, Any] | None = None) -> P:
    """The parameter set ``prefix.*`` that node ``node`` gets from these params files.

    :param overrides: flat ``{name: value}`` applied last (as the runner's run_params).
    :raises ConfigError: naming the files and the problem.
    """
    flat = node_parameters(files, f'{NAMESPACE}/{node}')
    flat.update(overrides or {})
    mine = {k[len(prefix) + 1:]: v for k, v in flat.items() if k.startswith(prefix + '.')}
    try:
        return cls.from_mapping(unflatten(mine), prefix)
    except ParameterError as err:
        raise ConfigError(f'{", ".join(str(f) for f in files)}: node {node}: {err}') from None


@dataclass
class InProcessRun:
    """Samples of one in-process run, one entry per step k = 0 … n−1."""

    stamps_ns: list[int] = field(default_factory=list)
    truth: list[TruthState] = field(default_factory=list)
    measurements: list[Measurement] = field(default_factory=list)
    setpoints: list[Setpoint] = field(default_factory=list)
    wheel_torque: list[float] = field(default_factory=list)
    gamma_gs: list[float] = field(default_factory=list)
    turntable_torque: list[float] = field(default_factory=list)
    wall_time: float = 0.0
    fell: bool = False

    @property
    def sim_time(self) -> float:
        """Simulated time covered [s]."""
        return self.stamps_ns[-1] * 1e-9 if self.stamps_ns else 0.0

    @property
    def real_time_factor(self) -> float:
        """Simulated time / wall time."""
        return self.sim_time / self.wall_time if self.wall_time > 0 else math.nan


def run_inprocess(files: Sequence[str | Path], scenario: Scenario,
                  plant_overrides: Mapping[str, Any] | None = None,
                  end_on_fall: bool = True) -> InProcessRun:
    """Run ``scenario`` with the cores configured by ``files``.

    :param files: params files, as given to the nodes.
    :param scenario: the scenario (duration, seed, initial condition, timeline).
    :param plant_overrides: flat ``plant.*`` overrides (e.g. a sweep's parameter).
    :param end_on_fall: stop at a fall, as the plant node does.
    """
    over = scenario_node_overrides(scenario, files)

    def params(node: str, cls: type[P], prefix: str):
        return node_paramset(files, node, cls, prefix, over.get(node, {}))

    # precedence as in the graph (run_cli.graph_node_params): params files < the scenario's
    # sections (initial, surface, ...) < its ``parameters`` section < ``plant_overrides``
    over['plant'] = {**{f'plant.{k}': v for k, v in scenario_plant_params(scenario).items()},
                     **over.get('plant', {}), **(plant_overrides or {})}
    robot = params('plant', RobotParams, 'robot')
    plant_params = params('plant', PlantParams, 'plant')
    lon = LongitudinalController(
        params('longitudinal_controller', RobotParams, 'robot'),
        params('longitudinal_controller', LongitudinalParams, 'longitudinal'))
    lat = LateralController(
        params('lateral_controller', RobotParams, 'robot'),
        params('lateral_controller', LateralParams, 'lateral'))
    comp_robot = params('friction_compensator', RobotParams, 'robot')
    comp = FrictionCompensator(
        params('friction_compensator', CompensatorParams, 'friction'),
        comp_robot.drive.yaw_gear_ratio, comp_robot.actuators.yaw_torque_limit)
    limits = params('lateral_controller', SetpointLimits, 'setpoint_limits')

    plant = Plant(robot, plant_params, scenario.seed)
    plant.reset(InitialCondition(wheel_speed=plant_params.initial_wheel_speed,
                                 heading=plant_params.initial_heading,
                                 roll=plant_params.initial_roll, pitch=plant_params.initial_pitch))
    period = period_ns(robot.sensors.sample_rate)
    end_k = math.ceil(scenario.duration * 1e9 / period)
    timeline = scenario.timeline
    run = InProcessRun()
    setpoint = Setpoint(limits.min_wheel_speed, 0.0)
    start = time.perf_counter()
    for k in range(end_k + 1):
        stamp = k * period
        m = plant.measure()
        roll, pitch = roll_pitch_roundtrip(m.roll, m.pitch)
        m = dataclasses.replace(m, roll=roll, pitch=pitch)
        setpoint, _ = validate_setpoint(timeline.at(stamp * 1e-9), limits, setpoint)
        truth = plant.truth()
        wheel = lon.step(m, setpoint)
        gamma_gs = lat.step(m, setpoint)
        gamma = comp.step(m, gamma_gs).gamma
        run.stamps_ns.append(stamp)
        run.truth.append(truth)
        run.measurements.append(m)
        run.setpoints.append(setpoint)
        run.wheel_torque.append(wheel)
        run.gamma_gs.append(gamma_gs)
        run.turntable_torque.append(gamma)
        if (truth.fallen and end_on_fall) or k == end_k:
            run.fell = truth.fallen
            break
        plant.step(wheel, gamma)
    run.wall_time = time.perf_counter() - start
    return run
