"""The plant emulator core: rigid body + friction + actuators + sensors, one period a step.

``Plant.step(wheel_torque_cmd, turntable_torque_cmd)`` integrates from t_k to t_{k+1}
(period T = 1/``robot.sensors.sample_rate`` rounded to integer nanoseconds, 54 945 055 ns at
18.2 Hz: lockstep time, docs/design.md) with both commands held (zero-order hold).  The
period is split into
N = ceil(T/``plant.substep``) equal sub-steps (``plant.substep_nonlinear`` for the nonlinear
model);
per sub-step:

1. each motor's output filter advances exactly (:mod:`unicycle_plant.actuators`), giving
   the shaft torque at the sub-step's start, middle and end;
2. the stick-slip logic (:mod:`unicycle_plant.friction`) picks the contact modes (tire
   and turntable locked or sliding) and the sliding friction torques;
3. the rigid body (:mod:`unicycle_plant.dynamics`, behind its interface) integrates the
   sub-step (RK4).  When a sliding contact's slip velocity crosses zero inside the
   sub-step, the crossing is located by linear interpolation, the segment is
   re-integrated up to it (motor torques interpolated quadratically through the three
   exact values), the slip velocity is set to exactly zero and the rest of the sub-step
   runs in the new mode (at most :data:`MAX_EVENTS` such events per sub-step);
4. the anti-aliasing filters advance on the continuous sensor signals
   (:mod:`unicycle_plant.sensors`).

Environment and faults, evaluated at every sub-step start ``tau``: the surface under the
contact point (:mod:`unicycle_plant.surfaces`: ground map, scripted switches, tire
pressure) sets the tire friction scale; the pushes of :mod:`unicycle_plant.disturbances`
(the data of both: :mod:`unicycle_model.environment`, the run's ``environment``)
act as an external yaw torque through the tire channel and as roll / longitudinal
generalized impulses; torque-loss faults scale the motors' torques; rolling resistance
(``plant.rolling_resistance``) is a generalized impulse on the wheel.  Sensor bias steps
apply from the sub-step in which they start (ahead of the anti-aliasing filter), stuck
sensors at the sample instants.

At t_{k+1} the sensors are sampled (noise, A/D), and the fall (``|roll|`` or ``|pitch|``
beyond ``plant.fall_angle``, latched) and turntable over-speed (current) checks run.
:meth:`Plant.verdicts` accumulates the plant-side verdicts: fall time, over-speed time,
actuator saturation time per motor, A/D saturation time per channel.
After a fall the rigid body is frozen where it fell -- the linear model means nothing
there and would otherwise grow without bound; sensors and motors keep running.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from unicycle_model.environment import (
    SURFACE_PRESETS,
    Environment,
    load_environment,
    pressure_factor,
)
from unicycle_model.params import RobotParams
from unicycle_model.paramset import ParameterError
from unicycle_model.seeds import check_seed
from unicycle_model.signals import Measurement, TruthState
from unicycle_model.timebase import period_ns

from .actuators import Motor
from .disturbances import DisturbanceSchedule, GeneralizedLoads
from .dynamics import RigidBodyDynamics, RigidBodyState, make_dynamics
from .friction import PapadopoulosTire, TireYawFriction, TurntableDriveFriction, YawAxisFriction
from .params import PlantParams
from .sensors import Quantization, SensorSuite
from .surfaces import GroundMap

__all__ = ['Plant', 'InitialCondition', 'PlantOptions', 'PlantVerdicts', 'MAX_EVENTS',
           'ROLLING_SIGN_SPEED']

#: Absolute wheel spin [rad/s] over which the rolling-resistance torque changes sign
#: (``tanh(v/ROLLING_SIGN_SPEED)``: no chatter at standstill; the robot always rolls).
ROLLING_SIGN_SPEED = 0.1

#: Largest number of stick events handled inside one sub-step (guards against Zeno loops).
MAX_EVENTS = 4


@dataclass(frozen=True)
class InitialCondition:
    """State at reset; the robot starts rolling at ``wheel_speed``, upright unless given.

    :param wheel_speed: wheel speed Omega relative to the frame [rad/s]
    :param heading: heading psi [rad]
    :param roll: roll phi [rad]
    :param pitch: pitch theta [rad]
    :param roll_rate: [rad/s]
    :param pitch_rate: [rad/s]
    :param yaw_rate: [rad/s] (exactly 0: the tire starts stuck)
    :param turntable_speed: relative to the frame [rad/s] (exactly 0: starts stuck)
    """

    wheel_speed: float = 0.0
    heading: float = 0.0
    roll: float = 0.0
    pitch: float = 0.0
    roll_rate: float = 0.0
    pitch_rate: float = 0.0
    yaw_rate: float = 0.0
    turntable_speed: float = 0.0


@dataclass(frozen=True)
class PlantVerdicts:
    """Plant-side verdicts accumulated since reset (the scenario criteria the plant judges).

    :param fall_time: time of the fall [s], ``None`` when none
    :param overspeed_time: time the turntable spent over ``plant.turntable_overspeed_limit`` [s]
    :param wheel_saturation_time: time the pitch-motor command was beyond its limit [s]
    :param turntable_saturation_time: same for the yaw motor [s]
    :param adc_wheel_saturation_time: time the wheel-speed A/D channel was saturated [s]
    :param adc_turntable_saturation_time: same for the turntable-speed channel [s]
    """

    fall_time: float | None = None
    overspeed_time: float = 0.0
    wheel_saturation_time: float = 0.0
    turntable_saturation_time: float = 0.0
    adc_wheel_saturation_time: float = 0.0
    adc_turntable_saturation_time: float = 0.0


@dataclass(frozen=True)
class PlantOptions:
    """Switches that remove parts of the plant (tests, studies); all on by default.

    :param tire_friction: tire-floor Coulomb/stiction yaw friction (the viscous ``f`` of
        the lateral model stays: it is part of eq 4.85).
    :param turntable_friction: turntable drive-train dead band, sliding and viscous friction.
    :param output_filter: 50 Hz torque output filters.
    :param antialias_filter: 8 Hz anti-aliasing filters.
    :param prescribed_wheel_speed: freeze the longitudinal states at their reset values
        (wheel speed as an exogenous parameter, as in the thesis's lateral analysis).
    """

    tire_friction: bool = True
    turntable_friction: bool = True
    output_filter: bool = True
    antialias_filter: bool = True
    prescribed_wheel_speed: bool = False


def _quadratic_at(values: tuple[float, float, float], s: float) -> float:
    """Value at normalized time ``s`` of the parabola through ``values`` at 0, 1/2, 1."""
    y0, ym, y1 = values
    return (y0 * (2.0 * s - 1.0) * (s - 1.0) + ym * 4.0 * s * (1.0 - s)
            + y1 * s * (2.0 * s - 1.0))


def _quadratic(values: tuple[float, float, float], a: float,
               b: float) -> tuple[float, float, float]:
    """Values at normalized times ``a``, ``(a+b)/2``, ``b`` of the parabola through
    ``values`` at 0, 1/2, 1."""
    return (_quadratic_at(values, a), _quadratic_at(values, 0.5 * (a + b)),
            _quadratic_at(values, b))


class Plant:
    """Emulated unicycle robot: physics, friction, actuators and sensors.

    :param robot: physical parameters (``config/robot.yaml``).
    :param params: plant parameters (``config/plant.yaml``).
    :param seed: seed of the one random generator (PCG64) behind all noise
        (:func:`unicycle_model.seeds.check_seed`).
    :param environment: ground map, surface switches and events
        (:class:`unicycle_model.environment.Environment`); ``None``: loaded from
        ``plant.environment_file`` (none when it is ``''``).  The default surface and the
        tire pressure are always ``plant.surface`` and ``plant.tire_pressure``.
    :param options: parts to switch off (tests); ``None``: everything on.
    :raises ParameterError: on a bad seed or an inconsistent parameter.
    :raises ConfigError: when ``plant.environment_file`` is malformed.
    """

    def __init__(self, robot: RobotParams, params: PlantParams, seed: int, *,
                 environment: Environment | None = None,
                 options: PlantOptions | None = None) -> None:
        self.robot = robot
        self.params = params
        self.options = options or PlantOptions()
        self._seed = check_seed(seed)
        if environment is None:
            environment = (load_environment(params.environment_file)
                           if params.environment_file else Environment())
        #: the run's ground map, surface switches and events
        self.environment = environment
        opt = self.options
        #: sample period [ns] and [s]: the integer-nanosecond grid of lockstep time
        #: (54 945 055 ns at 18.2 Hz; 1e-9 relative from 1/18.2 s), so that plant time and
        #: message stamps are the same numbers
        self.period_ns = period_ns(robot.sensors.sample_rate)
        self.period_s = self.period_ns / 1e9
        name, largest = (('substep_nonlinear', params.substep_nonlinear)
                         if params.fidelity == 'nonlinear' else ('substep', params.substep))
        if largest > self.period_s:
            raise ParameterError(f'plant.{name} = {largest!r} is out of range: must '
                                 f'not exceed the sample period {self.period_s!r} s')
        self.substeps = max(1, math.ceil(self.period_s / largest - 1e-9))
        self.substep = self.period_s / self.substeps
        # surfaces (ground map, scripted switches, tire pressure)
        self._map = GroundMap(params.surface, environment.ground_map, environment.switches)
        self._pressure = pressure_factor(params.tire_pressure)
        self._surface = self._map.surface_at(0.0, 0.0, 0.0)
        self._tire_law = TireYawFriction(robot.tire, self._surface_scale(self._surface))
        papadopoulos = None
        tire: TireYawFriction | None = None
        if opt.tire_friction:
            if params.tire_model == 'papadopoulos':
                papadopoulos = PapadopoulosTire(
                    self._tire_law, params.sideslip_coefficient, params.scrub_coefficient,
                    params.footprint_length * self._pressure, robot.wheel.radius,
                    params.papadopoulos_min_speed, self.substep)
            else:
                tire = self._tire_law
        turntable = (TurntableDriveFriction(
            robot.turntable_friction, asymmetric=params.turntable_stall_model == 'asymmetric',
            gear_ratio=robot.drive.yaw_gear_ratio,
            high_spot_depth=params.turntable_high_spot_depth,
            high_spot_angle=params.turntable_high_spot_angle,
            high_spot_width=params.turntable_high_spot_width)
            if opt.turntable_friction else None)
        self._friction = YawAxisFriction(tire, turntable, papadopoulos)
        self._papadopoulos = papadopoulos
        self._angle_dependent = turntable is not None and turntable.angle_dependent
        # disturbances and rolling resistance
        self._schedule = DisturbanceSchedule(environment.events, robot.wheel.radius)
        self._loads = GeneralizedLoads(robot)
        total_mass = robot.wheel.mass + robot.frame.mass + robot.turntable.mass
        #: rolling-resistance torque per unit C_rr: N r_w [N*m]
        self._rolling_unit = total_mass * robot.gravity * robot.wheel.radius
        self._rolling = params.rolling_resistance
        self._rolling_torque = 0.0
        self._map0 = self._map          # reset() returns to it (runtime switches are per run)
        self._env_static = self._static_environment()
        self._dynamics: RigidBodyDynamics = make_dynamics(
            params.fidelity, robot,
            turntable_joint_damping=None if opt.turntable_friction else 0.0,
            prescribed_wheel_speed=opt.prescribed_wheel_speed)
        self._turntable_damping = (robot.drive.turntable_joint_damping
                                   if opt.turntable_friction else 0.0)
        act = robot.actuators
        self._wheel_motor = Motor('pitch', act.pitch_torque_limit, robot.drive.pitch_gear_ratio,
                                  act.output_filter_hz if opt.output_filter else None,
                                  self.substep)
        self._yaw_motor = Motor('yaw', act.yaw_torque_limit, robot.drive.yaw_gear_ratio,
                                act.output_filter_hz if opt.output_filter else None,
                                self.substep)
        self._sensors = SensorSuite(
            robot.sensors, self.substep, noise=params.noise, antialias=opt.antialias_filter,
            quantization=Quantization(params.quantization_rate, params.quantization_angle,
                                      params.quantization_speed))
        self._k = 0
        self._fallen = False
        self._overspeed = False
        self._measurement: Measurement | None = None
        self.stick_events = 0          #: stick events located inside sub-steps, since reset
        self._verdicts = PlantVerdicts()
        self._counts = [0, 0, 0, 0, 0]  # periods: overspeed, wheel sat, tt sat, adc w, adc t
        self._external_yaw = 0.0
        self.reset()

    def _surface_scale(self, name: str) -> float:
        """Tire friction factor of a surface preset at ``plant.tire_pressure`` [1]."""
        return SURFACE_PRESETS[name].friction_scale * self._pressure

    @property
    def surface(self) -> str:
        """Surface under the contact point at the last sub-step."""
        return self._surface

    @property
    def rolling_resistance_torque(self) -> float:
        """Rolling-resistance torque magnitude of the current surface [N*m, at the wheel]."""
        return self._rolling_torque

    @property
    def schedule(self) -> DisturbanceSchedule:
        """The run's disturbance events."""
        return self._schedule

    @property
    def adc_saturated(self) -> tuple[bool, bool]:
        """``(wheel speed, turntable speed)`` A/D channel saturated at the last sample."""
        return self._sensors.adc_saturated

    def switch_surface(self, surface: str) -> None:
        """Make ``surface`` the default surface from the current time t_k on (a parameter
        change while running); ground-map regions keep theirs.

        :raises ParameterError: for an unknown surface.
        """
        self._map = self._map.with_switch(self.t, surface)
        self._env_static = self._static_environment()
        self._update_surface(self.t)

    def verdicts(self) -> PlantVerdicts:
        """Plant-side verdicts since reset (times counted in whole periods)."""
        c, T = self._counts, self.period_s
        return PlantVerdicts(self._verdicts.fall_time, c[0] * T, c[1] * T, c[2] * T,
                             c[3] * T, c[4] * T)

    # ------------------------------------------------------------------ time
    @property
    def k(self) -> int:
        """Step index: the plant is at t_k."""
        return self._k

    @property
    def t(self) -> float:
        """Simulated time t_k = k * period [s]."""
        return self._k * self.period_ns / 1e9

    @property
    def stamp_ns(self) -> int:
        """Stamp of t_k [ns], ``k * period_ns`` (the lockstep grid, docs/design.md)."""
        return self._k * self.period_ns

    @property
    def fallen(self) -> bool:
        """Roll or pitch went beyond ``plant.fall_angle`` (latched until reset)."""
        return self._fallen

    @property
    def command_nonfinite(self) -> tuple[bool, bool]:
        """``(wheel, turntable)``: the last command was non-finite and replaced by 0."""
        return self._wheel_motor.nonfinite, self._yaw_motor.nonfinite

    @property
    def seed(self) -> int:
        """Seed of the random generator used at the last reset."""
        return self._seed

    # ------------------------------------------------------------------ run control
    def _static_environment(self) -> bool:
        return (not self._map.regions and not self._map.switches and not self._schedule
                and not self._rolling)

    def reset(self, initial: InitialCondition | None = None, *, seed: int | None = None) -> None:
        """Start a run at t_0 = 0 (the noise sequence restarts from the seed).

        :param initial: initial state; ``None``: ``plant.initial_*`` parameters.
        :param seed: new seed; ``None`` keeps the current one.
        :raises ParameterError: on a non-finite initial value or an initial attitude beyond
            the fall limit.
        """
        p = self.params
        self._map = self._map0
        self._env_static = self._static_environment()
        if initial is None:
            initial = InitialCondition(wheel_speed=p.initial_wheel_speed,
                                       heading=p.initial_heading, roll=p.initial_roll,
                                       pitch=p.initial_pitch)
        for f in fields(initial):
            value = getattr(initial, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise ParameterError(f'initial condition {f.name} = {value!r}: expected a '
                                     f'finite number')
        for name in ('roll', 'pitch'):
            value = getattr(initial, name)
            if abs(value) >= p.fall_angle:
                raise ParameterError(f'initial condition {name} = {value!r} is out of range '
                                     f'(-{p.fall_angle!r}, {p.fall_angle!r}) rad '
                                     f'(plant.fall_angle)')
        if seed is not None:
            self._seed = check_seed(seed)
        rng = np.random.Generator(np.random.PCG64(self._seed))
        ic = initial
        self._dynamics.reset(RigidBodyState(
            roll=float(ic.roll), pitch=float(ic.pitch), heading=float(ic.heading),
            roll_rate=float(ic.roll_rate), pitch_rate=float(ic.pitch_rate),
            yaw_rate=float(ic.yaw_rate), wheel_speed=float(ic.wheel_speed),
            turntable_speed=float(ic.turntable_speed)))
        self._wheel_motor.reset()
        self._yaw_motor.reset()
        self._friction.reset(self._dynamics.yaw_rate, self._dynamics.turntable_speed)
        if self._papadopoulos is not None:
            self._papadopoulos.reset(float(ic.heading))
        self._sensors.reset(self._dynamics.sensor_signals(), rng)
        self._k = 0
        self._fallen = False
        self._overspeed = False
        self.stick_events = 0
        self._verdicts = PlantVerdicts()
        self._counts = [0, 0, 0, 0, 0]
        self._external_yaw = 0.0
        self._update_surface(0.0)
        self._check_limits()
        if self._schedule:
            self._sensors.set_offsets(self._schedule.sensor_offsets(0.0))
            self._sensors.stuck = list(self._schedule.stuck_lines(0.0))
        self._measurement = self._sensors.sample()

    def step(self, wheel_torque_cmd: float, turntable_torque_cmd: float) -> None:
        """Integrate from t_k to t_{k+1} with the commands held (zero-order hold).

        :param wheel_torque_cmd: pitch-motor torque command [N*m, motor shaft]; positive
            accelerates the wheel forward relative to the frame.
        :param turntable_torque_cmd: yaw-motor torque command Gamma [N*m, motor shaft];
            ``n_t*Gamma`` acts on the frame about +z, the turntable gets the opposite.
            Non-finite commands are applied as 0 and flagged, commands beyond the
            amplifier limits are saturated and flagged (see :meth:`truth`).
        """
        wheel, yaw, dyn, sensors = self._wheel_motor, self._yaw_motor, self._dynamics, \
            self._sensors
        wheel.command(wheel_torque_cmd)
        yaw.command(turntable_torque_cmd)
        frozen = self._fallen
        substep = self._substep
        schedule = self._schedule
        t0 = self._k * self.period_ns * 1e-9
        static = self._env_static
        if static:
            # no surface, fault or load changes inside the period: both motors' filter
            # trajectories in one call each (the same numbers as advance() per sub-step)
            n = self.substeps
            if frozen:
                wheel.advance_many(n)
                yaw.advance_many(n)
                for _ in range(n):
                    sensors.substep(dyn.sensor_signals())
            else:
                for w, g in zip(wheel.advance_many(n), yaw.advance_many(n)):
                    substep(w, g)
                    sensors.substep(dyn.sensor_signals())
        else:
            for i in range(self.substeps):
                self._environment(t0 + i * self.substep, frozen)
                w = wheel.advance()
                g = yaw.advance()
                if not frozen:
                    substep(w, g)
                sensors.substep(dyn.sensor_signals())
        self._k += 1
        if not static:
            self._update_surface(self._k * self.period_ns * 1e-9)   # truth: surface at t_k+1
        self._check_limits()
        if schedule:
            sensors.stuck = list(schedule.stuck_lines(self._k * self.period_ns * 1e-9))
        self._measurement = sensors.sample()
        self._count()

    def _count(self) -> None:
        """Accumulate the verdict times of the period just integrated."""
        c = self._counts
        sat_w, sat_t = self._sensors.adc_saturated
        for i, flag in enumerate((self._overspeed, self._wheel_motor.saturated,
                                  self._yaw_motor.saturated, sat_w, sat_t)):
            if flag:
                c[i] += 1
        if self._fallen and self._verdicts.fall_time is None:
            self._verdicts = PlantVerdicts(fall_time=self.t)

    def _update_surface(self, tau: float) -> None:
        m = self._map
        if m.regions:
            name = m.surface_at(self._dynamics.x, self._dynamics.y, tau)
        else:
            name = m.default_at(tau)
        if name != self._surface or tau == 0.0:
            self._surface = name
            self._tire_law.scale = self._surface_scale(name)
            self._rolling_torque = (SURFACE_PRESETS[name].rolling_resistance * self._pressure
                                    * self._rolling_unit if self._rolling else 0.0)

    def _environment(self, tau: float, frozen: bool) -> None:
        """Surface, sensor bias steps, pushes, torque loss and rolling resistance at the
        sub-step start ``tau``."""
        self._update_surface(tau)
        schedule = self._schedule
        roll = pitch = q_alpha = yaw = 0.0
        if schedule:
            offsets = schedule.sensor_offsets(tau)   # bias steps: from their sub-step on
            if list(offsets) != self._sensors.offsets:
                self._sensors.set_offsets(offsets)
            gw, gy = schedule.torque_gains(tau)
            self._wheel_motor.gain, self._yaw_motor.gain = gw, gy
            if tau < schedule.push_end:
                roll, pitch, q_alpha, yaw = schedule.loads(tau, self.substep)
        self._external_yaw = yaw
        if frozen:
            return
        if self._rolling_torque > 0.0:
            dyn = self._dynamics
            v = dyn.wheel_speed + dyn.sensor_signals()[1]     # absolute wheel spin
            t_rr = self._rolling_torque * math.tanh(v / ROLLING_SIGN_SPEED)
            pitch -= t_rr
            q_alpha -= t_rr
        if roll or pitch or q_alpha:
            self._kick(*self._loads.increments(roll, pitch, q_alpha, self.substep))

    def _kick(self, d_roll_rate: float, d_wheel_speed: float, d_pitch_rate: float) -> None:
        """Add velocity increments to the rigid body (generalized impulses)."""
        if self.options.prescribed_wheel_speed:
            d_wheel_speed = d_pitch_rate = 0.0
        self._dynamics.apply_velocity_increments(d_roll_rate, d_pitch_rate, d_wheel_speed)

    def _substep(self, wheel_torque: tuple[float, float, float],
                 turntable_torque: tuple[float, float, float]) -> None:
        """One sub-step of the rigid body with the stick-slip events inside it."""
        dyn, friction, h = self._dynamics, self._friction, self.substep
        tau = 0.0
        events = 0
        w, g = wheel_torque, turntable_torque
        ext = self._external_yaw
        papadopoulos = self._papadopoulos
        angle = heading = 0.0
        track = papadopoulos is not None or self._angle_dependent
        if track:
            st = dyn.state()
            angle, heading = st.turntable_angle, st.heading
            if papadopoulos is not None:
                papadopoulos.record(heading)
        while True:
            duration = h - tau
            if tau > 0.0 and track:
                st = dyn.state()
                angle, heading = st.turntable_angle, st.heading
            yaw_locked, tt_locked, fy, ft = friction.select(dyn, g[0], ext, angle, heading)
            if yaw_locked and tt_locked:     # nothing can cross zero slip: no snapshot
                dyn.advance(duration, w, g, True, True, fy, ft)
                return
            snapshot = dyn.save()
            vy0, vt0 = dyn.yaw_rate, dyn.turntable_speed
            dyn.advance(duration, w, g, yaw_locked, tt_locked, fy, ft)
            if events >= MAX_EVENTS:
                return
            crossing = friction.crossing(vy0, vt0, dyn.yaw_rate, dyn.turntable_speed)
            if crossing is None:
                return
            fraction, contact = crossing
            a, b = tau / h, (tau + fraction * duration) / h
            dyn.restore(snapshot)
            if fraction > 0.0:
                dyn.advance(fraction * duration, _quadratic(wheel_torque, a, b),
                            _quadratic(turntable_torque, a, b), yaw_locked, tt_locked, fy, ft)
            dyn.stop_slip(contact)
            friction.capture(contact)
            events += 1
            self.stick_events += 1
            tau += fraction * duration
            if tau >= h * (1.0 - 1e-12):
                return
            # the remaining part of the sub-step, inputs interpolated
            w = _quadratic(wheel_torque, tau / h, 1.0)
            g = _quadratic(turntable_torque, tau / h, 1.0)

    def _check_limits(self) -> None:
        roll, pitch = self._dynamics.tilt()
        limit = self.params.fall_angle
        if not (abs(roll) <= limit and abs(pitch) <= limit):   # also catches NaN
            self._fallen = True
        speed = self._dynamics.turntable_speed
        self._overspeed = not abs(speed) <= self.params.turntable_overspeed_limit

    # ------------------------------------------------------------------ outputs
    def measure(self) -> Measurement:
        """Sensor outputs at t_k (filtered, noisy, A/D converted); the same object until the
        next :meth:`step` or :meth:`reset`."""
        assert self._measurement is not None
        return self._measurement

    def truth(self) -> TruthState:
        """True state at t_k, with the friction torques of the last sub-step segment and the
        actuator flags of the last step."""
        s = self._dynamics.state()
        fr = self._friction
        return TruthState(
            roll=s.roll, pitch=s.pitch, heading=s.heading, roll_rate=s.roll_rate,
            pitch_rate=s.pitch_rate, yaw_rate=s.yaw_rate, wheel_angle=s.wheel_angle,
            wheel_speed=s.wheel_speed, turntable_angle=s.turntable_angle,
            turntable_speed=s.turntable_speed, x=s.x, y=s.y,
            wheel_torque=self._wheel_motor.torque, turntable_torque=self._yaw_motor.torque,
            yaw_friction_torque=fr.yaw.torque,
            turntable_friction_torque=fr.turntable.torque
            - self._turntable_damping * s.turntable_speed,
            yaw_gyro_bias=self._sensors.sampled_bias, yaw_stuck=fr.yaw.stuck,
            surface=self._surface, wheel_saturated=self._wheel_motor.saturated,
            turntable_saturated=self._yaw_motor.saturated, fallen=self._fallen,
            turntable_overspeed=self._overspeed,
            adc_wheel_saturated=self._sensors.adc_saturated[0],
            adc_turntable_saturated=self._sensors.adc_saturated[1])

