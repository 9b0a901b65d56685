"""Lateral controller core: a roll-stabilizing inner law wrapped by the heading servo.

All laws share the structure (eq 2.15)::

    Gamma_gs = -G(Omega, Omegadot) . x  -  K_h(Omega) wrap(psi - psi_ref)  -  K_i(Omega) iota

with ``x = [phidot, phi, psidot]`` and the inner gains G chosen by ``lateral.law``:

``thesis_schedule``
    eq 2.6-2.8 polynomials (ch 2), measured x.
``lqr_schedule``
    the slowly-varying design of fig 4.8: continuous LQR on eq 4.85 at ``design_points``
    speeds over ``[design_min_speed, design_max_speed]``, torque penalty linear in Omega,
    fitted by polynomials of ``Omega*G(Omega)`` (degree ``inner_fit_degree``; the factor
    Omega captures the ``1/Omega`` of eq 4.102, where the thesis fits G directly with
    degree 7, eq 2.6-2.8).  No Omegadot term (fig 4.14b).
``feedback_lti``
    the correct law, eq 4.101-4.102: constant z-space gains ``K_z`` placed at the
    eigenvalues of a system-space design at ``z_design_speed`` (eq 4.104-4.105; design
    ``z_design_source``: the inner LQR, or the eq 2.6-2.8 loop), mapped by Phi(Omega),
    with the Omegadot term ``(m22/n_t) Omegadot/Omega`` on the yaw rate.
    Its default eigenvalues (``config/control.yaml``): see
    ``docs/results/chapter4.md#on-the-plant``.
``feedback_linearized``
    the same without the Omegadot term (eq 4.115).
``lti_lqg``
    output feedback (eq 4.135-4.144): measures roll and ``Omega*psidot`` only; a discrete
    z-space Kalman filter (:mod:`unicycle_control.lti_observer`) estimates z, mapped to
    ``x_hat = Phi^-1 z_hat`` (eq 4.143); the feedback_lti gains act on ``x_hat``
    (eq 4.144).  The observer is driven by the z-space input that the *applied* (clipped)
    torque produces, ``nu = L_f^3 lambda(x_hat) + (k2/m11) Omegadot psidot_hat +
    (k2 Omega n_t/(m11 m22)) Gamma`` (equal to ``-K_z z_hat`` of eq 4.141 when the output
    is not saturated and the heading loop is idle).

The heading and integrator gains are designed per law by
:func:`unicycle_control.lateral_design.design_outer_gains` on that law's inner loop
(at Omegadot = 0).

Both directions, and Omega -> 0 (Phi singular, roll uncontrollable at Omega = 0, eq 4.88).
Reversing the wheel mirrors the lateral model: with ``S = diag(-1, -1, 1)`` (roll rate and
roll flip, yaw rate does not), ``A(-Omega) = S A(Omega) S`` and ``S B = B`` (the coupling
terms ``k2 Omega/m11`` and ``-I2w Omega/m22`` are odd in Omega, everything else even; the
nonlinear three-body model's linearization has the same parity, the tests check both).
So ``G(-Omega) = G(Omega) S``: the roll-rate and roll gains are odd in Omega, the yaw-rate
gain even, and the heading and integrator gains even (heading and its integral do not flip);
the Omegadot term ``Omegadot/Omega`` is even.  Every law therefore evaluates its gains at
``|Omega|`` clamped to ``[schedule_min_speed, schedule_max_speed]`` and multiplies the
roll-rate and roll gains by ``sign(Omega)``.  Inside the floor, ``|Omega| <
schedule_min_speed``, the roll gains are faded linearly, ``G_roll(floor) * Omega/floor``
(continuous and odd through Omega = 0, zero at standstill, where a roll torque would only
spin the frame), the yaw-rate, heading and integrator gains are held at the floor's values
and the Omegadot term is zero (the scheduling parameter is frozen there); all gains stay
finite.  The robot cannot recover roll inside the floor: that is the validity region of
the lateral loop, ``|Omega| >= schedule_min_speed`` (its number, and what passing through
zero periodically costs: :mod:`unicycle_control.periodic_stability`).

Omegadot (``omega_rate_source``): ``measured`` differentiates the tachometer wheel speed,
``setpoint`` the commanded speed profile, both through ``s/(tau s + 1)`` (backward
difference + first-order filter, ``tau = omega_rate_filter_tau``), clamped to
``+-omega_rate_limit``.  Effect: the measured source follows the true Omega (what eq
4.102c needs) but amplifies tachometer noise by ~1/(tau) and lags by tau; the setpoint
source is noise-free but ignores the speed loop's own lag (a step in the setpoint is a
pulse of Omegadot that the wheel has not yet made).  Only ``feedback_lti`` and
``lti_lqg`` use it.  Default: measured, tau 0 (the
measurements behind it: ``docs/results/chapter4.md#on-the-plant``).

Turntable spin-up management (``turntable_speed_gain`` k [rad per rad/s], beyond the
thesis; default 0 = off, the thesis controller bit for bit): the heading reference
becomes ``psi_ref + k omega_t`` with ``omega_t`` the measured turntable speed relative to the
frame.  Why: about the yaw axis the only external torque is the floor's on the tire, so the
total yaw momentum ``H = (J_f + J_t) psidot + J_t omega_t`` (frame + turntable, ch 2) obeys
``Hdot = tau_floor``; on a straight run (``psidot`` ~ 0 on average) ``J_t omega_t`` is the
integral of the floor's torque -- the spin-up of table 5.1 is momentum that tire friction
pushed in while the heading servo fought yaw creep (gyro-bias drift of the estimate,
friction-limit cycles).  The floor's torque opposes the frame's yaw rate, so momentum only
leaves while the frame turns *with* the turntable's sense (``psidot omega_t > 0``): the
offset asks the heading servo for exactly that slow turn, in proportion to the stored
momentum.  It acts through the heading loop only (``K_h(Omega)``, the slow outer loop of
eq 2.15, with ``omega_t`` changing at ``n_t Gamma / J_t``, far below the roll loop's
bandwidth); the inner gains ``G(Omega)`` -- the roll stiffness -- are unchanged.  Cost: a
heading offset of ``k omega_t``.  Measured (nonlinear plant, campaigns parking_lot /
parking_lot_managed, ``docs/results/chapter5.md#turntable-spin-up-management``): k = 0.1
keeps the turntable under ~7 rad/s.

Over ten minutes a proportional offset only slows a spin-up ramp: ``turntable_management``
(off by default) adds the designed integral term of
:mod:`unicycle_control.turntable_management` (the reference turns at ``k_i (omega_t -
omega_0)``); both go through the same hook, ``psi_ref + offset``.

:meth:`LateralController.step` costs a few tens of floating-point operations (plus a
3x3/3x2 product for lti_lqg) and never returns NaN: on a non-finite input or result it
holds its previous output and says why in :attr:`LateralController.fault`.
"""

from __future__ import annotations

import math
from typing import cast

import numpy as np

from unicycle_model.heading import HeadingEstimator
from unicycle_model.params import RobotParams
from unicycle_model.signals import Measurement, Setpoint

from .feedback_lti import LateralLTIModel
from .lateral_design import (
    ROLL_GAIN_EQ_2_7,
    ROLL_RATE_GAIN_EQ_2_6,
    YAW_RATE_GAIN_EQ_2_8,
    OuterGainSchedule,
    design_outer_gains,
    thesis_inner_gains,
)
from .lti_analysis import lqr_gains, place_z_gains, slowly_varying_design
from .lti_observer import KalmanDesign, ZSpaceObserver, discrete_kalman
from .params import LateralParams
from .turntable_management import (
    TurntableManagement,
    TurntableManagementDesign,
    design_turntable_management,
)

__all__ = ['LateralController', 'OmegaRateEstimator', 'InnerLaw', 'make_inner_law',
           'design_z_gains']

_TWO_PI = 2.0 * math.pi


def _horner(coeffs: tuple[float, ...], x: float) -> float:
    acc = 0.0
    for c in coeffs:
        acc = acc * x + c
    return acc


#: Largest wheel-speed sample taken as a measurement [rad/s]: the tachometer's A/D channel
#: saturates at 5.7 rad/s (ch 5); anything beyond 100 rad/s is a corrupt sample (held, and
#: kept out of the Omegadot estimate), not a speed.
_SPEED_SANE = 100.0


class OmegaRateEstimator:
    """Filtered derivative ``s/(tau s + 1)`` of a speed signal, clamped.

    ``d(k) = a d(k-1) + (1 - a) (x(k) - x(k-1))/T``, ``a = exp(-T/tau)`` (``a = 0`` for
    ``tau = 0``); the first sample after :meth:`reset` gives 0.

    :param period: sample period T [s]; :param tau: filter time constant [s];
    :param limit: clamp on |rate| [rad/s^2].
    """

    def __init__(self, period: float, tau: float, limit: float) -> None:
        if not (math.isfinite(period) and period > 0.0):
            raise ValueError(f'period = {period!r} must be a positive finite number [s]')
        if not (math.isfinite(tau) and tau >= 0.0):
            raise ValueError(f'omega_rate_filter_tau = {tau!r} must be >= 0 [s]')
        if not (math.isfinite(limit) and limit >= 0.0):
            raise ValueError(f'omega_rate_limit = {limit!r} must be >= 0 [rad/s^2]')
        self._inv_t = 1.0 / period
        self._a = math.exp(-period / tau) if tau > 0.0 else 0.0
        self._limit = limit
        self.reset()

    @property
    def rate(self) -> float:
        """Last estimate [rad/s^2]."""
        return self._rate

    def reset(self) -> None:
        """Forget the history (next sample gives 0)."""
        self._last: float | None = None
        self._rate = 0.0

    def update(self, x: float) -> float:
        """One sample of the speed [rad/s]; returns the rate [rad/s^2].  Non-finite samples
        are skipped (rate held, differencing restarts)."""
        if not math.isfinite(x):
            self._last = None
            return self._rate
        last = self._last
        self._last = x
        if last is None:
            return self._rate
        d = self._a * self._rate + (1.0 - self._a) * (x - last) * self._inv_t
        lim = self._limit
        self._rate = lim if d > lim else (-lim if d < -lim else d)
        return self._rate


def design_z_gains(robot_or_model: RobotParams | LateralLTIModel,
                   params: LateralParams) -> np.ndarray:
    """z-space gains of feedback_lti / feedback_linearized / lti_lqg (eq 4.104-4.105): the
    closed-loop eigenvalues of a system-space design at ``z_design_speed``, placed in
    z-space.  ``z_design_source = lqr``: the inner LQR with the q_* weights and penalty
    ``z_design_penalty`` (the configured values give eq 4.104 at 0.5 rad/s);
    ``thesis_schedule``: the
    eq 2.6-2.8 loop (about -4.46 +- 5.5j, -2.98 rad/s at every speed)."""
    model = (robot_or_model if isinstance(robot_or_model, LateralLTIModel)
             else LateralLTIModel.from_robot(robot_or_model))
    w = params.z_design_speed
    if params.z_design_source == 'thesis_schedule':
        g = thesis_inner_gains(w)
    else:
        q = (params.q_roll_rate, params.q_roll, params.q_yaw_rate)
        g = lqr_gains(model, w, q, params.z_design_penalty)
    eig = np.linalg.eigvals(model.a_matrix(w) - model.b_matrix() @ g[None, :])
    return place_z_gains(eig)


class InnerLaw:
    """Inner (roll-stabilizing) gains of one law; :meth:`gains` is the per-step fast path.

    :param name: the ``lateral.law`` value.
    """

    uses_rate = False
    uses_observer = False

    def __init__(self, name: str) -> None:
        self.name = name

    def gains(self, w: float, wdot: float) -> tuple[float, float, float]:
        """``(G_phidot, G_phi, G_psidot)`` at scheduling speed w [rad/s], Omegadot [rad/s^2]."""
        raise NotImplementedError

    def static_gains(self, omega: float) -> np.ndarray:
        """Gains at Omegadot = 0 as an array (for design and analysis)."""
        return np.array(self.gains(float(omega), 0.0))


class _ThesisLaw(InnerLaw):
    def __init__(self) -> None:
        super().__init__('thesis_schedule')
        self._c = tuple(tuple(float(c) for c in p) for p in
                        (ROLL_RATE_GAIN_EQ_2_6, ROLL_GAIN_EQ_2_7, YAW_RATE_GAIN_EQ_2_8))

    def gains(self, w: float, wdot: float) -> tuple[float, float, float]:
        c0, c1, c2 = self._c
        return _horner(c0, w), _horner(c1, w), _horner(c2, w)


class _LqrScheduleLaw(InnerLaw):
    def __init__(self, model: LateralLTIModel, params: LateralParams) -> None:
        super().__init__('lqr_schedule')
        speeds = np.linspace(params.design_min_speed, params.design_max_speed,
                             params.design_points)
        q = (params.q_roll_rate, params.q_roll, params.q_yaw_rate)
        self.design = slowly_varying_design(model, speeds, q, params.inner_r_at_design_min,
                                            params.inner_r_at_design_max)
        scaled = self.design.gains * speeds[:, None]
        self._c = tuple(tuple(float(c) for c in np.polyfit(speeds, scaled[:, i],
                                                            params.inner_fit_degree))
                        for i in range(3))

    def gains(self, w: float, wdot: float) -> tuple[float, float, float]:
        c0, c1, c2 = self._c
        inv = 1.0 / w
        return _horner(c0, w) * inv, _horner(c1, w) * inv, _horner(c2, w) * inv


class _FeedbackLaw(InnerLaw):
    def __init__(self, name: str, model: LateralLTIModel, kz: np.ndarray,
                 rate_term: bool) -> None:
        super().__init__(name)
        self.uses_rate = rate_term
        self.model = model
        self.kz = np.asarray(kz, dtype=float).copy()
        k0, k1, k2 = (float(v) for v in kz)
        m = model
        self._c2b = m.c2 * m.b
        self._rr0 = m.a1 + k1
        self._rr2 = m.c2 * m.c3
        self._r = k0 + k2 * m.a1
        self._yr = (m.a4 + k2) / m.b
        self._inv_b = 1.0 / m.b

    def gains(self, w: float, wdot: float) -> tuple[float, float, float]:
        inv = 1.0 / (self._c2b * w)
        g_yr = self._yr
        if self.uses_rate:
            g_yr += wdot * self._inv_b / w
        return (self._rr0 + self._rr2 * w * w) * inv, self._r * inv, g_yr


def make_inner_law(robot: RobotParams, params: LateralParams) -> InnerLaw:
    """The inner law selected by ``params.law``."""
    law = params.law
    if law == 'thesis_schedule':
        return _ThesisLaw()
    model = LateralLTIModel.from_robot(robot)
    if law == 'lqr_schedule':
        return _LqrScheduleLaw(model, params)
    kz = design_z_gains(model, params)
    if law == 'feedback_linearized':
        return _FeedbackLaw(law, model, kz, rate_term=False)
    if law in ('feedback_lti', 'lti_lqg'):
        inner = _FeedbackLaw(law, model, kz, rate_term=True)
        inner.uses_observer = law == 'lti_lqg'
        return inner
    raise ValueError(f'lateral.law = {law!r}: not one of thesis_schedule, lqr_schedule, '
                     'feedback_lti, feedback_linearized, lti_lqg')


class LateralController:
    """Yaw-motor torque Gamma_gs from the lateral measurements, law ``params.law``.

    The heading error ``psi - psi_ref`` is wrapped to ``[-pi, pi)`` (shortest turn).
    Anti-windup: ``|iota|`` is clamped to ``params.integrator_limit`` and does not integrate
    while the output saturates in the direction the error would push it.

    :param robot: physical parameters.
    :param params: design parameters (``lateral.`` in ``config/control.yaml``).
    """

    def __init__(self, robot: RobotParams, params: LateralParams) -> None:
        self._params = params
        self._inner = make_inner_law(robot, params)
        self._schedule = design_outer_gains(robot, params, self._inner.static_gains)
        if params.heading_servo:
            self._c_h = self._schedule.heading_coeffs
            self._c_i = self._schedule.integrator_coeffs
        else:                       # roll regulator alone (ch 4 simulation setting)
            self._c_h = (0.0,)
            self._c_i = (0.0,)
        self._w_min = params.schedule_min_speed
        self._w_max = params.schedule_max_speed
        self._period = robot.sample_period_s
        self._limit = robot.actuators.yaw_torque_limit
        self._int_limit = params.integrator_limit
        self._estimator = HeadingEstimator(self._period)
        self._management: TurntableManagement | None = None
        self._management_design: TurntableManagementDesign | None = None
        if params.turntable_management or params.turntable_speed_gain != 0.0:
            k_i = 0.0
            if params.turntable_management:
                self._management_design = design_turntable_management(
                    robot, self._schedule,
                    allowed_speed=params.turntable_management_allowed_speed,
                    speed_fraction=params.turntable_management_fraction,
                    horizon=params.turntable_management_horizon,
                    bias_quantile=params.turntable_management_bias_quantile,
                    hold_speed=params.turntable_management_hold_speed)
                k_i = self._management_design.integral_gain
            self._management = TurntableManagement(
                self._period, params.turntable_speed_gain, k_i,
                params.turntable_management_hold_speed if params.turntable_management else 0.0)
        self._rate_from_setpoint = params.omega_rate_source == 'setpoint'
        self._rate = OmegaRateEstimator(self._period, params.omega_rate_filter_tau,
                                        params.omega_rate_limit)
        self._observer: ZSpaceObserver | None = None
        self._kalman: KalmanDesign | None = None
        if self._inner.uses_observer:
            model = cast(_FeedbackLaw, self._inner).model    # only that law uses an observer
            self._kalman = discrete_kalman(model, self._period, params.observer_process_noise,
                                           (params.observer_roll_noise,
                                            params.observer_yaw_noise))
            self._observer = ZSpaceObserver(self._kalman)
            self._m = model
        self.reset()

    # ----------------------------------------------------------------- design
    @property
    def law(self) -> str:
        """The active ``lateral.law``."""
        return self._inner.name

    @property
    def inner_law(self) -> InnerLaw:
        """The inner law object (gains, and for the ch 4 laws the model and ``kz``)."""
        return self._inner

    @property
    def schedule(self) -> OuterGainSchedule:
        """The outer-gain LQR design points and fits."""
        return self._schedule

    @property
    def turntable_management(self) -> TurntableManagementDesign | None:
        """The spin-up management design (``None`` when ``turntable_management`` is off)."""
        return self._management_design

    @property
    def kalman(self) -> KalmanDesign | None:
        """The z-space Kalman design (law lti_lqg only)."""
        return self._kalman

    def scheduling_speed(self, omega: float) -> float:
        """Signed scheduling speed [rad/s]: ``sign(omega) * clamp(|omega|, floor, top)`` of
        the schedule range (what :meth:`step` evaluates the law at; ``+floor`` at 0)."""
        return self._schedule_point(omega, 0.0)[0]

    def _schedule_point(self, speed: float, rate: float) -> tuple[float, float, float, float]:
        """``(w, mag, wdot_even, roll_factor)``: signed scheduling speed, its magnitude,
        ``sign(Omega) * Omegadot`` for the law (zero outside the schedule range) and the
        factor on the roll gains (``sign(Omega)``, faded inside the floor)."""
        sign = -1.0 if speed < 0.0 else 1.0
        mag = speed * sign
        w_min = self._w_min
        if mag < w_min:
            return sign * w_min, w_min, 0.0, speed / w_min
        if mag > self._w_max:
            return sign * self._w_max, self._w_max, 0.0, sign
        return speed, mag, sign * rate, sign

    def gains_at(self, omega: float, omega_rate: float = 0.0) -> np.ndarray:
        """Scheduled gains at wheel speed ``omega`` [rad/s] (either sign, as in :meth:`step`).

        :param omega_rate: Omegadot [rad/s^2] (used by feedback_lti and lti_lqg; zero when
            ``|omega|`` is outside the schedule range, as in :meth:`step`).
        :returns: ``[K_roll_rate, K_roll, K_yaw_rate, K_heading, K_integrator]`` (5,)
            [N*m per rad/s, rad, rad/s, rad, rad*s] (motor shaft).
        """
        omega = float(omega)
        if not math.isfinite(omega) or not math.isfinite(float(omega_rate)):
            raise ValueError(f'gains_at: omega = {omega!r}, omega_rate = {omega_rate!r} must '
                             'be finite')
        _, mag, wdot, roll_factor = self._schedule_point(omega, float(omega_rate))
        g = self._inner.gains(mag, wdot)
        return np.array([g[0] * roll_factor, g[1] * roll_factor, g[2],
                         _horner(self._c_h, mag), _horner(self._c_i, mag)])

    # ----------------------------------------------------------------- state
    @property
    def heading_estimate(self) -> float:
        """Heading estimate psi [rad] (integrated yaw-rate gyro, not wrapped)."""
        return self._estimator.heading

    @property
    def heading_error(self) -> float:
        """Last wrapped heading error ``psi - psi_ref`` [rad]."""
        return self._heading_error

    @property
    def integrator(self) -> float:
        """Heading-error integral iota [rad*s]."""
        return self._integrator

    @property
    def omega_rate(self) -> float:
        """Last Omegadot estimate [rad/s^2] (before the schedule-range rule)."""
        return self._rate.rate

    @property
    def state_estimate(self) -> np.ndarray:
        """``[phidot, phi, psidot]`` the inner law used last step (x_hat for lti_lqg)."""
        return self._x_used.copy()

    @property
    def saturated(self) -> bool:
        """``True`` when the last output was clipped to the torque limit."""
        return self._saturated

    @property
    def fault(self) -> str:
        """Why the last step held its previous output (``''`` when it did not)."""
        return self._fault

    @property
    def fault_count(self) -> int:
        """Number of steps that held their output since :meth:`reset`."""
        return self._fault_count

    def reset(self, heading: float = 0.0) -> None:
        """Restart at heading estimate ``heading`` [rad]; zero integrator, held output,
        Omegadot filter and observer."""
        self._estimator.reset(heading)
        self._rate.reset()
        if self._observer is not None:
            self._observer.reset()
        if self._management is not None:
            self._management.reset()
        self._integrator = 0.0
        self._heading_error = 0.0
        self._last = 0.0
        self._x_used = np.zeros(3)
        self._saturated = False
        self._fault = ''
        self._fault_count = 0

    # ----------------------------------------------------------------- step
    def step(self, meas: Measurement, setpoint: Setpoint) -> float:
        """One control period.

        :param meas: measurement (uses roll_rate, roll, yaw_rate, wheel_speed; lti_lqg
            does not use roll_rate).
        :param setpoint: heading [rad]; its wheel_speed only feeds Omegadot when
            ``omega_rate_source = setpoint`` (the schedule follows the measured speed).
        :returns: Gamma_gs [N*m, yaw-motor shaft] within ``+-yaw_torque_limit``; on a
            non-finite input the previous output is held and :attr:`fault` says why.
        """
        rr = meas.roll_rate
        roll = meas.roll
        yr = meas.yaw_rate
        speed = meas.wheel_speed
        ref = setpoint.heading
        inner = self._inner
        if not ((math.isfinite(rr) or inner.uses_observer) and math.isfinite(roll)
                and math.isfinite(yr) and abs(speed) <= _SPEED_SANE and math.isfinite(ref)):
            if math.isfinite(yr):
                self._estimator.update(yr)     # keep integrating a good yaw rate
            if self._observer is not None:     # its prediction would go stale: restart it
                self._observer.reset()
            return self._hold(f'non-finite or out-of-range input: roll_rate={rr!r}, '
                              f'roll={roll!r}, yaw_rate={yr!r}, wheel_speed={speed!r}, '
                              f'setpoint.heading={ref!r}')
        management = self._management
        if management is not None:          # spin-up management (turntable_management)
            tt = meas.turntable_speed
            if not math.isfinite(tt):
                self._estimator.update(yr)
                if self._observer is not None:
                    self._observer.reset()
                return self._hold(f'non-finite turntable_speed={tt!r} (turntable spin-up '
                                  'management is on)')
            ref = ref + management.offset(tt)
        if inner.uses_rate:
            self._rate.update(setpoint.wheel_speed if self._rate_from_setpoint else speed)
        w, mag, wdot_even, roll_factor = self._schedule_point(speed, self._rate.rate)
        wdot = wdot_even * roll_factor      # signed Omegadot (0 outside the schedule range)
        g_rr, g_r, g_yr = inner.gains(mag, wdot_even)
        g_rr *= roll_factor
        g_r *= roll_factor
        obs = self._observer
        if obs is not None:
            m = self._m
            z = obs.correct(np.array([roll, w * yr]))
            x_rr = float(z[1])
            x_r = float(z[0])
            x_yr = (float(z[2]) - m.a1 * x_r) / (m.c2 * w)
        else:
            x_rr, x_r, x_yr = rr, roll, yr
        heading = self._estimator.update(yr)
        err = (heading - ref + math.pi) % _TWO_PI - math.pi
        k_i = _horner(self._c_i, mag)
        u = -(g_rr * x_rr + g_r * x_r + g_yr * x_yr + _horner(self._c_h, mag) * err
              + k_i * self._integrator)
        if not math.isfinite(u):
            if obs is not None:
                obs.reset()
            return self._hold('non-finite torque computed')
        limit = self._limit
        saturated = u > limit or u < -limit
        out = limit if u > limit else (-limit if u < -limit else u)
        if obs is not None:
            m = self._m
            nu = ((m.a1 + m.c2 * m.c3 * w * w) * x_rr + m.c2 * (m.a4 * w + wdot) * x_yr
                  + m.c2 * w * m.b * out)
            obs.predict(nu)
        di = self._period * err
        if not (saturated and -k_i * di * u > 0.0):
            i = self._integrator + di
            lim = self._int_limit
            self._integrator = lim if i > lim else (-lim if i < -lim else i)
        self._x_used[0] = x_rr
        self._x_used[1] = x_r
        self._x_used[2] = x_yr
        self._heading_error = err
        self._saturated = saturated
        self._fault = ''
        self._last = out
        return out

    def _hold(self, reason: str) -> float:
        self._fault = reason
        self._fault_count += 1
        return self._last
