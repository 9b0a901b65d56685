"""In-process runner: the graph's cores in one loop, no DDS (sweeps, campaigns, tests).

Step k runs exactly what the graph runs, in the same order and with the same data: the
time source's outputs at t_k (the plant's measurement, roll and pitch through the same
quaternion encoding the ``Imu`` message applies, and its truth), then each computing node
of :meth:`unicycle_scenario.graph.Graph.compute_order` (commander, controllers,
compensator), then the time source integrates to t_{k+1} with its step inputs
(:meth:`~unicycle_scenario.graph.Graph.step_inputs`).  The nodes exchange values keyed by
topic name (:mod:`unicycle_scenario.topics`), as the graph exchanges messages; each
computing node's core is wrapped by a small adapter registered by node name in
:data:`ADAPTERS`.  Parameters come from the same params files, resolved for each node the
way rcl resolves them (:func:`unicycle_model.config.load_paramset`), so a graph run and an
in-process run of a scenario give the same trajectory (a graph test checks it).  Stamps are
integer ns on the lockstep grid (:func:`unicycle_model.timebase.period_ns`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol, TypeVar

from unicycle_bag.run_series import RunSeries
from unicycle_control.lateral import LateralController
from unicycle_control.longitudinal import LongitudinalController
from unicycle_control.params import LateralParams, LongitudinalParams
from unicycle_friction.compensator import CompensatorParams, FrictionCompensator
from unicycle_model.attitude import roll_pitch_roundtrip
from unicycle_model.config import load_paramset
from unicycle_model.params import RobotParams
from unicycle_model.paramset import ParamSet
from unicycle_model.setpoints import SetpointLimits, validate_setpoint
from unicycle_model.signals import Measurement, Setpoint, TruthState
from unicycle_model.timebase import period_ns
from unicycle_plant.params import PlantParams
from unicycle_plant.plant import InitialCondition, Plant
from unicycle_scenario import topics as T
from unicycle_scenario.graph import DEFAULT_GRAPH, Graph
from unicycle_scenario.run_params import scenario_node_overrides, scenario_plant_params
from unicycle_scenario.spec import Scenario
from unicycle_scenario.topics import NAMESPACE
from unicycle_teleop.operator_commander import OperatorCommander
from unicycle_teleop.teleop_params import TeleopParams

__all__ = ['InProcessRun', 'run_inprocess', 'node_paramset', 'core_measurement', 'CoreAdapter',
           'StepObserver', 'ADAPTERS', 'FRICTION_PARAMETERS']

P = TypeVar('P', bound=ParamSet)


def core_measurement(m: Measurement) -> Measurement:
    """The plant's raw measurement as the cores get it over the graph: roll and pitch
    through the quaternion of the ``Imu`` message (the other fields pass unchanged)."""
    roll, pitch = roll_pitch_roundtrip(m.roll, m.pitch)
    return Measurement(m.roll_rate, m.pitch_rate, m.yaw_rate, roll, pitch, m.wheel_speed,
                       m.turntable_speed)


def node_paramset(files: Sequence[str | Path], node: str, cls: type[P], prefix: str,
                  overrides: Mapping[str, Any] | None = None) -> P:
    """The parameter set ``prefix.*`` that node ``node`` (in the graph's namespace) gets
    from these params files: :func:`unicycle_model.config.load_paramset` by node name.

    :param overrides: flat ``{name: value}`` applied last (as the runner's run_params).
    :raises ConfigError: naming the files and the problem.
    """
    return load_paramset(files, f'{NAMESPACE}/{node}', cls, prefix, overrides)


#: ``params(node, cls, prefix)``: a node's parameter set (the run's overrides applied).
ParamsOf = Callable[[str, type, str], Any]


class CoreAdapter(Protocol):
    """One computing node of the graph in-process: its core behind the node's topics."""

    def step(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """Outputs of step k by topic, from the values of step k published so far (by
        topic: ``/clock`` is the stamp [ns], ``imu`` and ``joint_states`` the
        :class:`~unicycle_model.signals.Measurement`, ``truth`` the
        :class:`~unicycle_model.signals.TruthState`, torque topics in N·m)."""


class _Commander:
    """``commander``: the scenario's timeline at t_k, accepted by ``validate_setpoint``
    with the ``setpoint_limits`` the lateral controller applies (last good setpoint held).

    With ``teleop.station_keeping.hold_at_start`` the commander's core holds station
    (:class:`~unicycle_teleop.operator_commander.OperatorCommander`) as the node runs it:
    the setpoint of t_{k+1} from the sensors up to t_k."""

    def __init__(self, params: ParamsOf, scenario: Scenario) -> None:
        self.timeline = scenario.timeline
        self.limits = params('lateral_controller', SetpointLimits, 'setpoint_limits')
        self.setpoint = Setpoint(self.limits.rest_wheel_speed, 0.0)
        teleop = params('commander', TeleopParams, 'teleop')
        self.core: OperatorCommander | None = None
        if teleop.station_keeping.hold_at_start:
            robot = params('commander', RobotParams, 'robot')
            self.period = period_ns(robot.sensors.sample_rate)
            self.core = OperatorCommander(
                teleop, params('commander', SetpointLimits, 'setpoint_limits'),
                self.timeline.at(0.0), self.period * 1e-9, robot.wheel.radius)
            self.next = self.core.step(0.0, self.period * 1e-9, self.timeline.at(0.0)).setpoint

    def step(self, values: Mapping[str, Any]) -> dict[str, Any]:
        if self.core is None:
            wanted = self.timeline.at(values[T.CLOCK] * 1e-9)
        else:
            wanted, dt = self.next, self.period * 1e-9
            k = values[T.CLOCK] // self.period
            self.core.observe(values[T.IMU])
            self.next = self.core.step(k * dt, dt,
                                       self.timeline.at(((k + 1) * self.period) * 1e-9)).setpoint
        self.setpoint, _ = validate_setpoint(wanted, self.limits, self.setpoint)
        return {T.SETPOINT: self.setpoint}


class _Longitudinal:
    """``longitudinal_controller``: measurement and setpoint → wheel torque [N·m]."""

    def __init__(self, params: ParamsOf, scenario: Scenario) -> None:
        self.core = LongitudinalController(
            params('longitudinal_controller', RobotParams, 'robot'),
            params('longitudinal_controller', LongitudinalParams, 'longitudinal'))

    def step(self, values: Mapping[str, Any]) -> dict[str, Any]:
        return {T.WHEEL_TORQUE_CMD: self.core.step(values[T.IMU], values[T.SETPOINT])}


class _Lateral:
    """``lateral_controller``: measurement and setpoint → linear yaw command [N·m]."""

    def __init__(self, params: ParamsOf, scenario: Scenario) -> None:
        self.core = LateralController(
            params('lateral_controller', RobotParams, 'robot'),
            params('lateral_controller', LateralParams, 'lateral'))

    def step(self, values: Mapping[str, Any]) -> dict[str, Any]:
        return {T.LATERAL_TORQUE_GS: self.core.step(values[T.IMU], values[T.SETPOINT])}


class _Compensator:
    """``friction_compensator``: measurement and linear yaw command → turntable torque
    [N·m] and the compensator's state."""

    def __init__(self, params: ParamsOf, scenario: Scenario) -> None:
        robot = params('friction_compensator', RobotParams, 'robot')
        self.core = FrictionCompensator(
            params('friction_compensator', CompensatorParams, 'friction'),
            robot.drive.yaw_gear_ratio, robot.actuators.yaw_torque_limit, robot)

    def step(self, values: Mapping[str, Any]) -> dict[str, Any]:
        out = self.core.step(values[T.IMU], values[T.LATERAL_TORQUE_GS])
        return {T.TURNTABLE_TORQUE_CMD: out.gamma, T.FRICTION_STATE: out,
                FRICTION_PARAMETERS: (tuple(self.core.law.estimate_names),
                                      tuple(self.core.law.estimates()))}


#: Key of the compensator's adapted parameters in a step's values (``friction/state``'s
#: ``parameter_names`` and ``parameters``): ``(names, values)``.
FRICTION_PARAMETERS = 'friction/state.parameters'

#: Core adapter of each computing node, by node name: ``factory(params, scenario)``.
ADAPTERS: dict[str, Callable[[ParamsOf, Scenario], CoreAdapter]] = {
    'commander': _Commander,
    'longitudinal_controller': _Longitudinal,
    'lateral_controller': _Lateral,
    'friction_compensator': _Compensator,
}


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
    #: the compensator's output (``friction/state``) and adapted parameters per step
    friction: list[Any] = field(default_factory=list)
    friction_parameters: list[tuple[float, ...]] = field(default_factory=list)
    friction_parameter_names: tuple[str, ...] = ()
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

    def series(self) -> RunSeries:
        """The run as a :class:`~unicycle_bag.run_series.RunSeries` (what the bag
        of a graph run reads back as), ``friction/state`` included."""
        t = [s * 1e-9 for s in self.stamps_ns]
        outs = self.friction
        nan = math.nan
        friction = {
            'gamma_gs': self.gamma_gs,
            'gamma_out': [o.gamma if o is not None else nan for o in outs],
            'friction_estimate': [o.friction_estimate if o is not None else nan for o in outs],
            'reference_yaw_rate': [o.reference_yaw_rate if o is not None else nan
                                   for o in outs],
            'tracking_error': [o.tracking_error if o is not None else nan for o in outs],
        }
        ms = self.measurements
        return RunSeries.from_samples(
            t, self.truth, self.setpoints, self.wheel_torque, self.turntable_torque,
            lateral_torque_gs=self.gamma_gs, friction=friction,
            start_stamp_ns=self.stamps_ns[0] if self.stamps_ns else 0,
            imu={'roll_rate': [m.roll_rate for m in ms],
                 'pitch_rate': [m.pitch_rate for m in ms],
                 'yaw_rate': [m.yaw_rate for m in ms]},
            joints={'wheel_speed': [m.wheel_speed for m in ms],
                    'turntable_speed': [m.turntable_speed for m in ms]})


class StepObserver(Protocol):
    """Sees every step of :func:`run_inprocess` (a bag recorder: :mod:`unicycle_sim.recording`)."""

    def start(self, robot: RobotParams, period_ns: int, scenario: Scenario) -> None:
        """Before step 0: the time source's robot parameters, the step period [ns] and
        the scenario."""

    def step(self, stamp_ns: int, raw: Measurement, truth: TruthState,
             values: Mapping[str, Any], cores: Mapping[str, CoreAdapter], last: bool) -> None:
        """Step k computed: the plant's raw measurement (what its ``imu`` carries), its
        truth, every value of the step by topic, the adapters by node name, and whether
        the run ends after this step."""


def run_inprocess(files: Sequence[str | Path], scenario: Scenario,
                  plant_overrides: Mapping[str, Any] | None = None,
                  end_on_fall: bool = True, graph: Graph = DEFAULT_GRAPH,
                  adapters: Mapping[str, Callable[[ParamsOf, Scenario], CoreAdapter]]
                  | None = None, observer: StepObserver | None = None) -> InProcessRun:
    """Run ``scenario`` with the cores configured by ``files``.

    :param files: params files, as given to the nodes.
    :param scenario: the scenario (duration, seed, initial condition, timeline).
    :param plant_overrides: flat ``plant.*`` overrides (e.g. a sweep's parameter).
    :param end_on_fall: stop at a fall, as the plant node does.
    :param graph: the graph whose computing nodes run (each needs an entry in
        :data:`ADAPTERS`); its time source is the plant.
    :param adapters: adapters by node name used instead of :data:`ADAPTERS`' (a commander
        that plays recorded setpoints)
    :param observer: called before the first step and after each one (a bag recorder)
    :raises ValueError: for a computing node without an adapter, naming it.
    """
    factories = {**ADAPTERS, **(adapters or {})}
    over = scenario_node_overrides(scenario, files, graph)

    def params(node: str, cls: type[P], prefix: str) -> P:
        return node_paramset(files, node, cls, prefix, over.get(node, {}))

    order = graph.compute_order()
    missing = [n.name for n in order if n.name not in factories]
    if missing:
        raise ValueError(f'in-process runner: no core adapter for node(s) '
                         f'{", ".join(missing)}; adapters: {", ".join(factories)}')
    source = graph.time_source.name
    # precedence as in the graph (graph_node_params): params files < the scenario's
    # sections (initial, surface, ...) < its ``parameters`` section < ``plant_overrides``
    over[source] = {**{f'plant.{k}': v for k, v in scenario_plant_params(scenario).items()},
                    **over.get(source, {}), **(plant_overrides or {})}
    robot = params(source, RobotParams, 'robot')
    plant_params = params(source, PlantParams, 'plant')
    cores = [factories[spec.name](params, scenario) for spec in order]
    by_name = {spec.name: core for spec, core in zip(order, cores)}

    plant = Plant(robot, plant_params, scenario.seed)
    plant.reset(InitialCondition(wheel_speed=plant_params.initial_wheel_speed,
                                 heading=plant_params.initial_heading,
                                 roll=plant_params.initial_roll, pitch=plant_params.initial_pitch))
    period = period_ns(robot.sensors.sample_rate)
    end_k = math.ceil(scenario.duration * 1e9 / period)
    step_inputs = tuple(graph.step_inputs())
    run = InProcessRun()
    # per step: no new containers beyond the cores' outputs (one values dict, refilled;
    # bound appends; the measurement rebuilt positionally instead of dataclasses.replace)
    stamps, truths, measurements = run.stamps_ns.append, run.truth.append, \
        run.measurements.append
    setpoints, wheel, gamma_gs, turntable = run.setpoints.append, run.wheel_torque.append, \
        run.gamma_gs.append, run.turntable_torque.append
    friction, friction_parameters = run.friction.append, run.friction_parameters.append
    steps = [core.step for core in cores]
    measure, truth_of, plant_step = plant.measure, plant.truth, plant.step
    values: dict[str, Any] = {}
    names: tuple[str, ...] = ()
    if observer is not None:
        observer.start(robot, period, scenario)
    start = time.perf_counter()
    for k in range(end_k + 1):
        stamp = k * period
        raw = measure()
        m = core_measurement(raw)
        truth = truth_of()
        values.clear()
        values[T.CLOCK] = stamp
        values[T.IMU] = values[T.JOINT_STATES] = m
        values[T.TRUTH] = truth
        for core_step in steps:
            values.update(core_step(values))
        stamps(stamp)
        truths(truth)
        measurements(m)
        setpoints(values[T.SETPOINT])
        wheel(values[T.WHEEL_TORQUE_CMD])
        gamma_gs(values[T.LATERAL_TORQUE_GS])
        turntable(values[T.TURNTABLE_TORQUE_CMD])
        friction(values.get(T.FRICTION_STATE))
        names, estimates = values.get(FRICTION_PARAMETERS, ((), ()))
        friction_parameters(estimates)
        last = (truth.fallen and end_on_fall) or k == end_k
        if observer is not None:
            observer.step(stamp, raw, truth, values, by_name, last)
        if last:
            run.fell = truth.fallen
            break
        plant_step(*[values[t] for t in step_inputs])
    run.wall_time = time.perf_counter() - start
    run.friction_parameter_names = names
    return run
