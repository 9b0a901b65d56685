"""Physical parameters of the unicycle robot, as validated dataclasses.

Values are in ``config/robot.yaml`` under the ``robot.`` prefix (ROS 2 params format,
applied to every node with ``/**``).  Each field names its unit and its source.  The
rigid-body set is docs/thesis.md's "One consistent parameter set": it reproduces
the lateral model of eq 4.100 and the pitch poles of eq 2.3 (+3.53, -3.70 rad/s).

Heights are above the ground contact point; the frame and turntable centres of mass lie
on the frame's vertical axis.  Actuator, friction and sensor properties not printed in
the thesis are engineering assumptions, marked ``assumption`` in their source.
"""

from __future__ import annotations

from dataclasses import dataclass

from .paramset import ParameterError, ParamSet, param

__all__ = ['WheelParams', 'FrameParams', 'TurntableParams', 'DriveParams', 'ActuatorParams',
           'TireFrictionParams', 'TurntableFrictionParams', 'SensorParams', 'RobotParams']

CONSISTENT_SET = 'consistent set of docs/thesis.md (reproduces eq 4.100 and eq 2.3 poles)'


@dataclass(frozen=True)
class WheelParams(ParamSet):
    """The wheel (tire and hub)."""

    radius: float = param('m', 0.05, 1.0, doc='rolling radius r_w',
                          source='k2 of eq 4.100; 0.5 rad/s = 0.12 m/s (ch 2)')
    mass: float = param('kg', 0.1, 50.0, doc='wheel mass m_w', source=CONSISTENT_SET)
    spin_inertia: float = param('kg*m^2', 1e-4, 10.0, doc='inertia about the axle, I2w',
                                source='I2w = 0.0893, eq 4.100')
    diametral_inertia: float = param('kg*m^2', 1e-4, 10.0,
                                     doc='inertia about a diameter through the centre',
                                     source=CONSISTENT_SET)


@dataclass(frozen=True)
class FrameParams(ParamSet):
    """The frame: fork, pitch motor, electronics (everything but wheel and turntable)."""

    mass: float = param('kg', 0.1, 200.0, doc='frame mass m_f', source=CONSISTENT_SET)
    com_height: float = param('m', 0.0, 3.0, doc='centre of mass above the ground',
                              source=CONSISTENT_SET)
    inertia_x: float = param('kg*m^2', 1e-4, 50.0, doc='roll inertia about own centre of mass',
                             source=CONSISTENT_SET)
    inertia_y: float = param('kg*m^2', 1e-4, 50.0, doc='pitch inertia about own centre of mass',
                             source=CONSISTENT_SET)
    inertia_z: float = param('kg*m^2', 1e-4, 50.0, doc='yaw inertia about own centre of mass',
                             source=CONSISTENT_SET)


@dataclass(frozen=True)
class TurntableParams(ParamSet):
    """The turntable reaction mass (batteries), spinning about the frame's vertical axis."""

    mass: float = param('kg', 0.1, 200.0, doc='turntable mass m_t',
                        source='23 kg (ch 5); ' + CONSISTENT_SET)
    com_height: float = param('m', 0.0, 3.0, doc='centre of mass above the ground',
                              source=CONSISTENT_SET)
    inertia_xy: float = param('kg*m^2', 1e-4, 50.0,
                              doc='inertia about a horizontal axis through its centre of mass',
                              source=CONSISTENT_SET)
    inertia_z: float = param('kg*m^2', 1e-4, 50.0, doc='spin inertia about the vertical axis',
                             source='disc R = 0.30 m; ' + CONSISTENT_SET)


@dataclass(frozen=True)
class DriveParams(ParamSet):
    """Gear ratios, motor rotor inertias and drive-train viscous friction."""

    pitch_gear_ratio: float = param('1', 1.0, 500.0, doc='pitch motor to wheel belt reduction',
                                    source='72:1 (ch 2)')
    yaw_gear_ratio: float = param('1', 1.0, 500.0, doc='yaw motor to turntable reduction n_t',
                                  source='n_t = 25, eq 4.100')
    pitch_rotor_inertia: float = param('kg*m^2', 0.0, 1e-2,
                                       doc='pitch motor rotor inertia (motor side)',
                                       source='fitted to eq 2.3 pitch poles (docs/thesis.md)')
    yaw_rotor_inertia: float = param('kg*m^2', 0.0, 1e-2,
                                     doc='yaw motor rotor inertia (motor side)',
                                     source=CONSISTENT_SET)
    wheel_joint_damping: float = param('N*m*s/rad', 0.0, 50.0,
                                       doc='viscous friction between wheel and frame',
                                       source='fitted to the unequal eq 2.3 pitch poles')
    turntable_joint_damping: float = param(
        'N*m*s/rad', 0.0, 50.0,
        doc='viscous friction between turntable and frame (part of the lumped yaw friction '
            'while the turntable turns)',
        source='fig 3.7 small viscous term, no number printed; assumption: yaw-motor '
               'no-load loss (~1 % of rated torque at ~400 rad/s) reflected by n_t^2')
    yaw_viscous_friction: float = param('N*m*s/rad', 0.0, 10.0,
                                        doc='viscous yaw friction f on heading rate',
                                        source='f = 0.0245, eq 4.100')


@dataclass(frozen=True)
class ActuatorParams(ParamSet):
    """DC motors driven by current amplifiers (torque sources) with output filters."""

    pitch_torque_limit: float = param('N*m (motor shaft)', 0.01, 100.0,
                                      doc='pitch motor amplifier torque limit',
                                      source='assumption: MO301 316 W peak torque (ch 2)')
    yaw_torque_limit: float = param('N*m (motor shaft)', 0.01, 100.0,
                                    doc='yaw motor amplifier torque limit',
                                    source='assumption: MO80 155 W; >10 N*m at turntable (fig 3.6)')
    output_filter_hz: float = param('Hz', 1.0, 1000.0,
                                    doc='2nd-order Butterworth torque output filter cut-off',
                                    source='50 Hz (ch 2, experimental set-up)')


@dataclass(frozen=True)
class TireFrictionParams(ParamSet):
    """Tire-floor yaw friction (chapter 3): Coulomb with stiction, falling with wheel speed.

    Coulomb level c(Omega) = min(coulomb_max, coulomb_coefficient / |Omega|) [N*m about the
    vertical axis].  This is the TIRE's share only: the MRAC estimates of fig 3.17
    (xi_nom = 5.5/Omega, eq 3.124) lump every friction opposing the commanded yaw torque
    in the yaw equation (eq 3.8/3.12), tire plus turntable drive train, so
    ``coulomb_coefficient/Omega + turntable_friction.coulomb`` (plus the drive train's
    viscous term) is what follows 5.5/Omega; the baseline C = 1.25 N*m at Omega = 4
    (eq 2.14) covers both (ch 2).
    """

    coulomb_coefficient: float = param(
        'N*m*rad/s', 0.0, 100.0, doc='tire Coulomb level times wheel speed (tire share of '
        'the lumped yaw friction)',
        source='fit of coulomb_coefficient/Omega + turntable_friction.coulomb to the lumped '
               'xi_nom = 5.5/Omega (eq 3.124, fig 3.17, tiled floor) over 1-5.7 rad/s',
        read_only=False)
    coulomb_max: float = param(
        'N*m', 0.0, 100.0, doc='Coulomb level cap at low wheel speed (pivot friction at rest)',
        source='estimate (2/3) mu N a: 50 kg, contact radius from 55 psi, mu = 0.8 (assumed)',
        read_only=False)
    stiction_ratio: float = param(
        '1', 1.0, 5.0, doc='break-away torque / Coulomb level',
        source='1: a rolling tire has no extra break-away (Papadopoulos model, eq 3.1-3.7; '
               'MRAC Coulomb model eq 3.107); ch 3 puts stiction in the gear train',
        read_only=False)


@dataclass(frozen=True)
class TurntableFrictionParams(ParamSet):
    """Turntable drive-train friction (fig 3.6-3.7), at the turntable axis."""

    deadband: float = param('N*m (turntable)', 0.0, 50.0,
                            doc='stiction: torque needed to start the turntable moving',
                            source='+-2.5 N*m dead band, fig 3.6')
    coulomb: float = param('N*m (turntable)', 0.0, 50.0,
                           doc='sliding friction once the turntable moves (drive-train share '
                               'of the lumped yaw friction, see TireFrictionParams)',
                           source='fig 3.6 mesh loss 12.5 % (stall 8.75 N*m at 10 N*m '
                                  'command) at the 2.5-3 N*m that moves the turntable; '
                                  'fig 3.7 "essentially stiction plus small viscous"')


@dataclass(frozen=True)
class SensorParams(ParamSet):
    """Rate gyros, vertical gyro, tachometers and their sampling (ch 2, ch 3)."""

    sample_rate: float = param('Hz', 1.0, 1000.0, doc='controller sample rate',
                               source='18.2 Hz (ch 2)')
    antialias_hz: float = param('Hz', 0.5, 500.0,
                                doc='2nd-order Butterworth anti-aliasing cut-off',
                                source='8 Hz (ch 2)')
    rate_gyro_noise: float = param('rad/s', 0.0, 1.0, doc='rate gyro white noise std per sample',
                                   source='assumption')
    yaw_gyro_bias_initial: float = param('rad/s', -1.0, 1.0, doc='initial yaw-rate gyro bias',
                                         source='assumption (drifting bias, ch 3)')
    yaw_gyro_bias_walk: float = param('rad/s/sqrt(s)', 0.0, 1.0,
                                      doc='yaw-rate gyro bias random-walk intensity',
                                      source='assumption (slowly drifting bias, ch 3)')
    vertical_gyro_noise: float = param('rad', 0.0, 1.0,
                                       doc='vertical gyro (roll, pitch) white noise std',
                                       source='assumption')
    tachometer_noise: float = param('rad/s', 0.0, 10.0, doc='tachometer white noise std',
                                    source='assumption')
    wheel_speed_limit: float = param('rad/s', 0.1, 100.0,
                                     doc='wheel-speed A/D saturation',
                                     source='5.7 rad/s (ch 5)')
    turntable_speed_limit: float = param('rad/s', 0.1, 1000.0,
                                         doc='turntable-speed A/D saturation',
                                         source='assumption')


@dataclass(frozen=True)
class RobotParams(ParamSet):
    """Every physical parameter of the robot (the ``robot.`` parameters)."""

    gravity: float = param('m/s^2', 9.0, 10.5, doc='gravitational acceleration g',
                           source='9.81; k1g = g*sum(m_i h_i) = 429.96, eq 4.100')
    wheel: WheelParams = None  # type: ignore[assignment]
    frame: FrameParams = None  # type: ignore[assignment]
    turntable: TurntableParams = None  # type: ignore[assignment]
    drive: DriveParams = None  # type: ignore[assignment]
    actuators: ActuatorParams = None  # type: ignore[assignment]
    tire: TireFrictionParams = None  # type: ignore[assignment]
    turntable_friction: TurntableFrictionParams = None  # type: ignore[assignment]
    sensors: SensorParams = None  # type: ignore[assignment]

    def validate(self) -> None:
        """Geometry: frame and turntable above the axle, turntable above the frame."""
        if self.frame.com_height <= self.wheel.radius:
            raise ParameterError(
                f'frame.com_height = {self.frame.com_height} must exceed wheel.radius = '
                f'{self.wheel.radius} (frame above the axle)')
        if self.turntable.com_height <= self.frame.com_height:
            raise ParameterError(
                f'turntable.com_height = {self.turntable.com_height} must exceed '
                f'frame.com_height = {self.frame.com_height}')

    @property
    def sample_period_s(self) -> float:
        """Controller sample period T [s] = 1 / ``sensors.sample_rate`` (1/18.2 Hz), as the
        control design (discretization, z-plane poles, Kalman filter) uses it.

        The graph's stamps are on the integer-ns grid
        :func:`unicycle_model.timebase.period_ns` = round(1e9 · T); the two differ by less
        than 0.5 ns (relative < 1e-8).  The design keeps exactly 1/f_s (runs stay
        bit-identical to the designs computed so far).
        """
        return 1.0 / self.sensors.sample_rate
