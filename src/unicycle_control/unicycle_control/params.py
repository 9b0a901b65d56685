"""Parameter sets of the controllers (values in ``config/control.yaml``).

* :class:`LongitudinalParams`: the ``longitudinal.`` parameters of node
  ``longitudinal_controller``;
* :class:`LateralParams`: the ``lateral.`` parameters of node ``lateral_controller``.

Both are design parameters (LQR weights, lead network, schedule range, anti-windup); they
are read-only while a node runs because the design is computed at construction.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from unicycle_model.config import load_paramset
from unicycle_model.paramset import ParameterError, ParamSet, param

__all__ = ['LongitudinalParams', 'LateralParams', 'LATERAL_LAWS', 'OMEGA_RATE_SOURCES',
           'Z_DESIGN_SOURCES', 'load_longitudinal_params',
           'load_lateral_params']

#: Lateral control laws available (see :mod:`unicycle_control.lateral`).
LATERAL_LAWS = ('thesis_schedule', 'lqr_schedule', 'feedback_lti', 'feedback_linearized',
                'lti_lqg')
#: Designs whose eigenvalues the z-space laws place (``z_design_source``).
Z_DESIGN_SOURCES = ('lqr', 'thesis_schedule')
#: Sources of the wheel-acceleration estimate Omegadot.
OMEGA_RATE_SOURCES = ('measured', 'setpoint')
_CH4 = 'ch 4 design (see unicycle_control.lateral and unicycle_control.lti_analysis)'

_WEIGHT = 'LQR weight (design choice, see unicycle_control.longitudinal_design)'
_LAT_WEIGHT = 'LQR weight (design choice, see unicycle_control.lateral_design)'


@dataclass(frozen=True)
class LongitudinalParams(ParamSet):
    """Design of the longitudinal LQ servo (structure of eq 2.3-2.4).

    Discrete LQR cost ``sum x' Q x + r u^2`` on ``x = [v, Omega, thetadot, theta, e]``
    (lead state, wheel speed, pitch rate, pitch, wheel-speed error integral).
    """

    q_lead: float = param('1/(N*m)^2', 0.0, 1e6, doc='weight on the lead-network state v',
                          source=_WEIGHT)
    q_wheel_speed: float = param('1/(rad/s)^2', 0.0, 1e6, doc='weight on the wheel speed error',
                                 source=_WEIGHT)
    q_pitch_rate: float = param('1/(rad/s)^2', 0.0, 1e6, doc='weight on the pitch rate',
                                source=_WEIGHT)
    q_pitch: float = param('1/rad^2', 0.0, 1e6, doc='weight on the pitch angle', source=_WEIGHT)
    q_integrator: float = param('1/rad^2', 0.0, 1e6,
                                doc='weight on the wheel-speed error integral e', source=_WEIGHT)
    r_torque: float = param('1/(N*m)^2', 1e-9, 1e6,
                            doc='weight on the pitch-motor torque (motor shaft)', source=_WEIGHT)
    lead_pole: float = param('1 (z-plane)', 0.0, 0.999,
                             doc='lead network pole in z at the sample rate',
                             source='0.64 (eq 2.3), i.e. -8.12 rad/s at 18.2 Hz')
    lead_zero: float = param('1 (z-plane)', 0.0, 0.999,
                             doc='lead network zero in z at the sample rate',
                             source='0.8625 = 0.64 + 5 * 0.0445: v column / input of eq 2.3')
    reference_feedforward: bool = param(
        '', doc='add the steady-state feedforward N*Omega_ref (integrator then only corrects '
        'model error; without it the integrator drives a speed overshoot)',
        source='design choice (standard LQ-servo reference feedforward)')
    integrator_limit: float = param('rad', 0.0, 1e4,
                                    doc='anti-windup clamp on |e| = |integral(Omega - Omega_ref)|',
                                    source='assumption')
    speed_setpoint_min: float = param('rad/s', -20.0, 20.0,
                                      doc='wheel-speed setpoint lower clamp',
                                      source='-5.7 rad/s: wheel-speed A/D limit, backward (ch 5)')
    speed_setpoint_max: float = param('rad/s', -20.0, 20.0,
                                      doc='wheel-speed setpoint upper clamp',
                                      source='5.7 rad/s wheel-speed A/D saturation (ch 5)')

    def validate(self) -> None:
        """Lead network must lead (pole < zero) and the setpoint range must be non-empty."""
        if not self.lead_pole < self.lead_zero:
            raise ParameterError(f'lead_pole = {self.lead_pole} must be below lead_zero = '
                                 f'{self.lead_zero} (a lead network in z)')
        if not self.speed_setpoint_min < self.speed_setpoint_max:
            raise ParameterError(f'speed_setpoint_min = {self.speed_setpoint_min} must be below '
                                 f'speed_setpoint_max = {self.speed_setpoint_max}')


@dataclass(frozen=True)
class LateralParams(ParamSet):
    """Design of the gain-scheduled lateral LQ servo (eq 2.6-2.10, 2.15).

    The inner gains are the thesis polynomials eq 2.6-2.8; the heading and integrator gains
    are designed by LQR at ``design_points`` speeds over ``[design_min_speed,
    design_max_speed]`` with control penalty falling linearly from ``r_at_design_min`` to
    ``r_at_design_max`` (ch 4, fig 4.8 text) and fitted by polynomials of ``fit_degree``.
    """

    law: str = param('', doc='lateral control law', source='eq 2.15 gain schedule',
                     choices=LATERAL_LAWS)
    schedule_min_speed: float = param('rad/s', 0.05, 20.0,
                                      doc='measured wheel speed is clamped to at least this',
                                      source='eq 2.6-2.8 inner loop checked stable from 0.4')
    schedule_max_speed: float = param('rad/s', 0.05, 20.0,
                                      doc='measured wheel speed is clamped to at most this',
                                      source='5.7 rad/s wheel-speed A/D saturation (ch 5)')
    design_min_speed: float = param('rad/s', 0.05, 20.0, doc='lowest LQR design speed',
                                    source='0.5 rad/s (ch 2, eq 2.6-2.10)')
    design_max_speed: float = param('rad/s', 0.05, 20.0, doc='highest LQR design speed',
                                    source='10 rad/s (ch 2, eq 2.6-2.10)')
    design_points: int = param('1', 2, 200, doc='number of LQR design speeds (equally spaced)',
                               source='design choice')
    fit_degree: int = param('1', 0, 8, doc='degree of the outer-gain polynomial fits',
                            source='2, as eq 2.9-2.10')
    q_heading: float = param('1/rad^2', 0.0, 1e6, doc='weight on the heading error',
                             source=_LAT_WEIGHT)
    q_integrator: float = param('1/(rad*s)^2', 0.0, 1e6,
                                doc='weight on the heading-error integral', source=_LAT_WEIGHT)
    r_at_design_min: float = param('1/(N*m)^2', 1e-9, 1e9,
                                   doc='yaw-torque penalty at design_min_speed',
                                   source=_LAT_WEIGHT)
    r_at_design_max: float = param('1/(N*m)^2', 1e-9, 1e9,
                                   doc='yaw-torque penalty at design_max_speed',
                                   source=_LAT_WEIGHT + '; decreasing with speed (ch 4)')
    integrator_limit: float = param('rad*s', 0.0, 1e4,
                                    doc='anti-windup clamp on |integral(psi - psi_ref)|',
                                    source='assumption')
    heading_servo: bool = param('', doc='wrap the inner law in the heading servo (false: the '
                                'roll regulator alone, the ch 4 simulation setting)',
                                source='eq 2.15 (true); fig 4.13-4.15 regulator (false)')
    turntable_speed_gain: float = param(
        'rad/(rad/s)', -1.0, 1.0,
        doc='turntable spin-up management: the heading reference is offset by this gain '
            'times the measured turntable speed (0: off, the thesis controller)',
        source='beyond the thesis: bleeds off the turntable spin-up of table 5.1 '
               '(unicycle_control.lateral, "Turntable spin-up management")')
    turntable_management: bool = param(
        '', doc='turntable spin-up management: the heading reference turns at k_i times the '
        'turntable speed, k_i designed (unicycle_control.turntable_management)',
        source='beyond the thesis: the spin-up of table 5.1 over ten-minute runs')
    turntable_management_allowed_speed: float = param(
        'rad/s', 0.1, 1e3, doc='turntable spin-up management design: largest turntable '
        'speed allowed', source='the over-speed limit plant.turntable_overspeed_limit')
    turntable_management_fraction: float = param(
        '1', 0.01, 1.0, doc='turntable spin-up management design: fraction of the allowed '
        'speed the equilibrium at the design gyro bias may use', source='design choice')
    turntable_management_horizon: float = param(
        's', 1.0, 1e6, doc='turntable spin-up management design: run length whose gyro-bias '
        'walk is designed for', source='ten-minute runs (design choice)')
    turntable_management_hold_speed: float = param(
        'rad/s', -100.0, 100.0, doc='turntable spin-up management: the turntable speed the '
        'law drives towards (off zero: the turntable joint friction keeps one sign)',
        source='design choice (unicycle_control.turntable_management)')
    turntable_management_bias_quantile: float = param(
        '1', 0.5, 0.999999, doc='turntable spin-up management design: two-sided quantile of '
        'the gyro bias at the horizon', source='design choice')
    # ---- chapter 4 inner-loop design (laws lqr_schedule, feedback_lti,
    #      feedback_linearized, lti_lqg)
    q_roll_rate: float = param('1/(rad/s)^2', 0.0, 1e6,
                               doc='inner LQR weight on the roll rate', source=_CH4)
    q_roll: float = param('1/rad^2', 0.0, 1e6, doc='inner LQR weight on the roll angle',
                          source=_CH4)
    q_yaw_rate: float = param('1/(rad/s)^2', 0.0, 1e6,
                              doc='inner LQR weight on the yaw rate', source=_CH4)
    inner_r_at_design_min: float = param(
        '1/(N*m)^2', 1e-9, 1e9, doc='inner LQR torque penalty at design_min_speed',
        source=_CH4)
    inner_r_at_design_max: float = param(
        '1/(N*m)^2', 1e-9, 1e9, doc='inner LQR torque penalty at design_max_speed',
        source=_CH4 + '; linear in Omega in between (fig 4.8)')
    inner_fit_degree: int = param('1', 0, 10,
                                  doc='degree of the lqr_schedule fits of Omega*G(Omega)',
                                  source=_CH4)
    z_design_source: str = param(
        '', doc='design whose closed-loop eigenvalues at z_design_speed are placed in '
        'z-space: the inner LQR (eq 4.104) or the eq 2.6-2.8 loop', source=_CH4,
        choices=Z_DESIGN_SOURCES)
    z_design_penalty: float = param(
        '1/(N*m)^2', 1e-9, 1e9, doc='torque penalty of the inner LQR when z_design_source '
        'is lqr (with the q_* weights)', source=_CH4 + '; 1.0 gives eq 4.104 at 0.5 rad/s')
    z_design_speed: float = param(
        'rad/s', 0.05, 20.0,
        doc='speed whose inner-LQR closed-loop eigenvalues are placed in z-space',
        source='0.5 rad/s (eq 4.104)')
    omega_rate_source: str = param('', doc='Omegadot from the measured wheel speed or from the '
                                   'setpoint speed profile', source=_CH4,
                                   choices=OMEGA_RATE_SOURCES)
    omega_rate_filter_tau: float = param(
        's', 0.0, 10.0, doc='time constant of the first-order filter on the Omegadot '
        'difference (0: raw backward difference)', source=_CH4)
    omega_rate_limit: float = param('rad/s^2', 0.0, 1e4, doc='clamp on |Omegadot|',
                                    source=_CH4)
    observer_process_noise: float = param('1', 1e-12, 1e12, doc="E(ww') of the z-space Kalman"
                                          ' filter', source='eq 4.139: 1')
    observer_roll_noise: float = param('rad^2', 1e-12, 1e12, doc="E(vv') on the roll angle",
                                       source='eq 4.139: 1e-4')
    observer_yaw_noise: float = param('(rad/s)^2*(rad/s)^2', 1e-12, 1e12,
                                      doc="E(vv') on Omega*psidot", source='eq 4.139: 1e-3')

    def validate(self) -> None:
        """Non-empty schedule and design ranges, and at least fit_degree + 1 design points."""
        if not self.schedule_min_speed < self.schedule_max_speed:
            raise ParameterError(f'schedule_min_speed = {self.schedule_min_speed} must be below '
                                 f'schedule_max_speed = {self.schedule_max_speed}')
        if not self.design_min_speed < self.design_max_speed:
            raise ParameterError(f'design_min_speed = {self.design_min_speed} must be below '
                                 f'design_max_speed = {self.design_max_speed}')
        if self.design_points <= max(self.fit_degree, self.inner_fit_degree):
            raise ParameterError(f'design_points = {self.design_points} must exceed fit_degree = '
                                 f'{self.fit_degree} and inner_fit_degree = '
                                 f'{self.inner_fit_degree}')


def load_longitudinal_params(files: Iterable[str | Path],
                             node_fqn: str = '/unicycle/longitudinal_controller'
                             ) -> LongitudinalParams:
    """The ``longitudinal.`` parameters node ``node_fqn`` gets from these params files.

    :raises ConfigError: naming the file(s) and the parameter when a value is missing or bad.
    """
    return load_paramset(files, node_fqn, LongitudinalParams, 'longitudinal')


def load_lateral_params(files: Iterable[str | Path],
                        node_fqn: str = '/unicycle/lateral_controller') -> LateralParams:
    """The ``lateral.`` parameters node ``node_fqn`` gets from these params files.

    :raises ConfigError: naming the file(s) and the parameter when a value is missing or bad.
    """
    return load_paramset(files, node_fqn, LateralParams, 'lateral')
