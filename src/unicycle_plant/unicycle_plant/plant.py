"""The plant emulator core: rigid body + friction + actuators + sensors, one period a step.

``Plant.step(wheel_torque_cmd, turntable_torque_cmd)`` integrates from t_k to t_{k+1}
(period T = 1/``robot.sensors.sample_rate`` rounded to integer nanoseconds, 54 945 055 ns at
18.2 Hz, DESIGN §3) with both commands held (zero-order hold).  The period is split into
N = ceil(T/``plant.substep``) equal sub-steps;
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

At t_{k+1} the sensors are sampled (noise, A/D), and the fall (``|roll|`` or ``|pitch|``
beyond ``plant.fall_angle``, latched) and turntable over-speed (current) checks run.
After a fall the rigid body is frozen where it fell -- the linear model means nothing
there and would otherwise grow without bound; sensors and motors keep running.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from unicycle_model.params import RobotParams
from unicycle_model.paramset import ParameterError
from unicycle_model.signals import Measurement, TruthState
from unicycle_model.timebase import period_ns

from .actuators import Motor
from .dynamics import RigidBodyDynamics, RigidBodyState, make_dynamics
from .friction import TireYawFriction, TurntableDriveFriction, YawAxisFriction
from .params import PlantParams
from .sensors import Quantization, SensorSuite

__all__ = ['Plant', 'InitialCondition', 'PlantOptions', 'MAX_EVENTS']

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


def _quadratic(values: tuple[float, float, float], a: float,
               b: float) -> tuple[float, float, float]:
    """Values at normalized times ``a``, ``(a+b)/2``, ``b`` of the parabola through
    ``values`` at 0, 1/2, 1."""
    y0, ym, y1 = values

    def at(s: float) -> float:
        return (y0 * (2.0 * s - 1.0) * (s - 1.0) + ym * 4.0 * s * (1.0 - s)
                + y1 * s * (2.0 * s - 1.0))

    return at(a), at(0.5 * (a + b)), at(b)


class Plant:
    """Emulated unicycle robot: physics, friction, actuators and sensors.

    :param robot: physical parameters (``config/robot.yaml``).
    :param params: plant parameters (``config/plant.yaml``).
    :param seed: seed of the one random generator (PCG64) behind all noise, >= 0.
    :param options: parts to switch off (tests); ``None``: everything on.
    :raises ParameterError: on a bad seed or an inconsistent parameter.
    """

    def __init__(self, robot: RobotParams, params: PlantParams, seed: int, *,
                 options: PlantOptions | None = None) -> None:
        self.robot = robot
        self.params = params
        self.options = options or PlantOptions()
        self._seed = _check_seed(seed)
        opt = self.options
        #: sample period [ns] and [s]: the integer-nanosecond grid of DESIGN §3
        #: (54 945 055 ns at 18.2 Hz; 1e-9 relative from 1/18.2 s), so that plant time and
        #: message stamps are the same numbers
        self.period_ns = period_ns(robot.sensors.sample_rate)
        self.period = self.period_ns / 1e9
        if params.substep > self.period:
            raise ParameterError(f'plant.substep = {params.substep!r} is out of range: must '
                                 f'not exceed the sample period {self.period!r} s')
        self.substeps = max(1, math.ceil(self.period / params.substep - 1e-9))
        self.substep = self.period / self.substeps
        if params.surface != 'tile':  # pragma: no cover - guarded by choices
            raise ParameterError(f'plant.surface = {params.surface!r}: unknown surface')
        tire = TireYawFriction(robot.tire) if opt.tire_friction else None
        turntable = (TurntableDriveFriction(robot.turntable_friction)
                     if opt.turntable_friction else None)
        self._friction = YawAxisFriction(tire, turntable)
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
        self.reset()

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
        """Stamp of t_k [ns], ``k * period_ns`` (DESIGN §3)."""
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
    def reset(self, initial: InitialCondition | None = None, *, seed: int | None = None) -> None:
        """Start a run at t_0 = 0 (the noise sequence restarts from the seed).

        :param initial: initial state; ``None``: ``plant.initial_*`` parameters.
        :param seed: new seed; ``None`` keeps the current one.
        :raises ParameterError: on a non-finite initial value or an initial attitude beyond
            the fall limit.
        """
        p = self.params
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
            self._seed = _check_seed(seed)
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
        self._sensors.reset(self._dynamics.sensor_signals(), rng)
        self._k = 0
        self._fallen = False
        self._overspeed = False
        self.stick_events = 0
        self._check_limits()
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
        for _ in range(self.substeps):
            w = wheel.advance()
            g = yaw.advance()
            if not frozen:
                substep(w, g)
            sensors.substep(dyn.sensor_signals())
        self._k += 1
        self._check_limits()
        self._measurement = sensors.sample()

    def _substep(self, wheel_torque: tuple[float, float, float],
                 turntable_torque: tuple[float, float, float]) -> None:
        """One sub-step of the rigid body with the stick-slip events inside it."""
        dyn, friction, h = self._dynamics, self._friction, self.substep
        tau = 0.0
        events = 0
        w, g = wheel_torque, turntable_torque
        while True:
            duration = h - tau
            yaw_locked, tt_locked, fy, ft = friction.select(dyn, g[0])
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
            surface=self.params.surface, wheel_saturated=self._wheel_motor.saturated,
            turntable_saturated=self._yaw_motor.saturated, fallen=self._fallen,
            turntable_overspeed=self._overspeed)


def _check_seed(seed: object) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f'seed = {seed!r}: expected an integer >= 0')
    return int(seed)
