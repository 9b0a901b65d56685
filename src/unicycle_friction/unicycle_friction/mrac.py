"""Model reference adaptive friction compensation (MRAC, thesis ch 3, eq 3.37-3.124).

Three laws, registered as ``friction.method`` values:

* ``mrac_yaw`` (:class:`MracYaw`, eq 3.37-3.46): reference model = the yaw equation
  without friction (eq 3.38, discretized as eq 3.11) driven by Gamma_gs; tracking error
  ``e = psidot_p - psidot_m``; update ``xi_dot = -(gamma/I3) e dF/dxi`` (eq 3.45, 3.112,
  derived there from a Lyapunov function); command ``Gamma = Gamma_gs + F_hat/n_t``
  (eq 3.40).  With the reset of fix 1 the Lyapunov argument no longer applies: the
  implemented update is a one-step gradient on the eq 3.12 residual, and what holds is
  its discrete contraction, :func:`coulomb_contraction` (stable only below
  :func:`coulomb_gain_limit`, 23.9 at 18.2 Hz).
* ``mrac_lateral`` (:class:`MracLateral`, eq 3.48-3.69): reference model = the full
  lateral model (roll rate, roll, yaw rate; :class:`~unicycle_friction.reference.
  LateralReferenceModel`); update ``xi_dot = -Gamma L' B' P e`` (eq 3.61) with P and
  Gamma diagonal, which reduces to ``-Gamma_ii L_i B3 P33 e_3`` (eq 3.68): the yaw law with
  ``B3 P33`` in place of ``1/I3`` (the thesis's conclusion: the full lateral design gives
  the same update laws).  ``friction.mrac.lateral_p33 = 1/n_t`` makes the two equal.
* ``mrac_turntable`` (:class:`MracTurntable`, eq 3.70-3.88): reference model with the
  turntable speed as a second state (:class:`~unicycle_friction.reference.
  TurntableReferenceModel`, eq 3.71); the tire parameter adapts on the yaw-rate error
  (eq 3.86) and the drive-train sliding level c_t on the turntable-speed error (eq 3.87),
  command ``Gamma = Gamma_gs + (F_hat_f - F_hat_t)/n_t`` (eq 3.73) with F_hat_t the fig 3.7
  drive-train model (:mod:`unicycle_friction.turntable`) at the adapted level.  Sign: the
  printed eq 3.86-3.87 have ``+gamma dF/dxi e``; with eq 3.79's ``L = -dF/dxi`` and
  ``theta = xi - xi_hat`` the law ``theta_dot = gamma L' e`` of eq 3.85 gives
  ``xi_hat_dot = -gamma dF/dxi e``, the sign of eq 3.45/3.112 (and the only one that
  converges: ``test_mrac.py``).  Gains: ``gamma_1 = gain/(I3f + I3w)``,
  ``gamma_2 = turntable_gain/I3t`` (the scale of eq 3.112).

The five practical fixes of the thesis, each its own switch under ``friction.mrac.*``:

1. ``reset_every`` z (eq 3.97): the reference model is propagated from the measured state
   every z samples (z = 1: every sample); 0 = never reset (fig 3.12).
2. ``bound`` (fig 3.13-3.14): projection of the estimates on ``c_hat >= 0`` (K_hat >= 0).
3. ``structure`` (eq 3.107-3.109): ``coulomb`` ``F_hat = c_hat sgn(psidot)`` or
   ``papadopoulos`` ``F_hat = K1_hat alpha + K2_hat psidot/Omega`` (eq 3.7 with the
   sideslip alpha = psi(k) - psi(k - n) of eq 3.5-3.6, psi integrated from the yaw gyro;
   the regressors of :func:`unicycle_model.friction_laws.papadopoulos_regressor`).
4. ``dither`` (eq 3.114-3.117): ``Gamma = Gamma_gs + (c_hat/n_t)(a sgn(psidot) - beta
   sgn(e))``, refused at validation outside ``1 - beta <= a <= 1 + beta`` (eq 3.116);
   with ``papadopoulos`` the amplitude c_hat is ``|F_hat|`` (the thesis defines the
   dither for the Coulomb model only).
5. ``nominal`` (eq 3.120-3.124): ``c_hat = xi_nom(Omega) + delta_c_hat`` with
   ``xi_nom = nominal_coefficient/max(|Omega|, min_speed)`` (5.5/Omega, eq 3.124) and the
   update law on delta_c_hat only (eq 3.123); Coulomb structure only (validation refuses
   it with ``papadopoulos``).

Discrete implementation: at sample k the error ``e_k = psidot_k - psidot_ref,k`` against
the reference predicted at k-1 drives ``xi_k = xi_{k-1} - g e_k L_k dT`` with the
regressor at the same sample (eq 3.112 takes e and sgn(psidot) at the same instant; the
regressor of sample k-1, tried first, lags half a sample, and on the plant the dither then
grows c_hat into a period-2 yaw oscillation: 480 deg/s peak-to-peak on ``default``,
``docs/thesis.md#chapter-3-friction-and-its-compensation``), then the command uses ``L_k``
and ``e_k``, then the model predicts ``psidot_ref,k+1`` from Gamma_gs,k (eq 3.38: the
model is driven by the linear command, the plant by the compensated one).  The first
sample has no error and does not adapt.  Bumpless start (the default,
``start_from_nominal``): every law starts from the nominal model (c_hat = xi_nom(Omega)
at its first sample), so that a live switch of method does not jump; ``start_from_nominal:
false`` starts c_hat at ``initial_c`` instead (a cold start); a live change of
``nominal`` keeps c_hat continuous; a change of ``structure`` restarts the estimates.
``regressor_dead_band`` > 0 stops the Coulomb update while |psidot_meas| is within the
band (there the gyro's bias and noise, not the motion, decide sgn(psidot)); the command
keeps sgn(psidot).  ``mrac_lateral`` with ``lateral_p31``/``lateral_p32`` != 0 weighs
the roll-rate and roll errors by the third row of P (eq 3.61, full P of eq 3.59).
Estimates beyond ``max_estimate`` are clamped and reported as diverging;
an estimate held at its bound for ``pin_report_samples`` samples is reported as pinned
(both in :attr:`CompensatorOutput.status`, which the node puts on ``/diagnostics``).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from unicycle_model.friction_laws import (
    footprint_time,
    papadopoulos_regressor,
    sgn,
    sideslip_samples,
)
from unicycle_model.paramset import ParameterError, ParamSet, param
from unicycle_model.signals import Measurement

from .law import CompensatorOutput, YawDrive, register
from .reference import LateralReferenceModel, TurntableReferenceModel
from .turntable import TurntableModel
from .yaw_model import YawModel, YawReferenceModel

if TYPE_CHECKING:  # pragma: no cover
    from .compensator import CompensatorParams

__all__ = ['MracParams', 'MracYaw', 'MracLateral', 'MracTurntable', 'STRUCTURES',
           'coulomb_contraction', 'coulomb_gain_limit', 'turntable_contraction']

#: Friction structures of the MRAC (fix 3, eq 3.107-3.109).
STRUCTURES = ('coulomb', 'papadopoulos')

_HISTORY = 64  # heading samples kept for the sideslip estimate (eq 3.5)


def coulomb_contraction(gain: float, period: float, law_inertia: float,
                        plant_inertia: float) -> float:
    """Per-sample factor of the Coulomb estimate's error with the reset every sample.

    Derivation (the discrete law as implemented, module doc).  With z = 1 (eq 3.97) the
    reference at sample k is propagated one sample from the measured psidot_{k-1} by eq
    3.11, driven by Gamma_gs; over the same sample the plant, sliding with Coulomb friction
    ``F = c s`` (``s = sgn(psidot)``), received ``n_t Gamma_gs + c_hat_{k-1} s - c s``
    (eq 3.40 with the estimate of the previous sample).  Everything else cancels, so the
    error is ``e_k = dT (c_hat_{k-1} - c) s / I_p`` (eq 3.12 read backwards: a one-step
    residual), and the update ``c_hat_k = c_hat_{k-1} - gamma dT e_k s / I_law`` (eq 3.112
    as implemented) gives::

        c_hat_k - c = (1 - gamma dT^2 / (I_law I_p)) (c_hat_{k-1} - c)

    a one-step gradient on the eq 3.12 residual, not the Lyapunov law of eq 3.41-3.46
    (which assumes continuous time and a reference that is never reset).  With
    ``I_law = I_p = 0.1898`` kg*m^2 and dT = 1/18.2 s the factor is ``1 - 0.0838 gamma``.

    :param gain: gamma (``friction.mrac.gain``) [N*m*kg*m^2/rad].
    :param period: dT [s].
    :param law_inertia: I_law, the inverse of the law's gain scale (I3 = m22 for
        ``mrac_yaw``, ``1/(B3 P33)`` for ``mrac_lateral``, I3f + I3w for
        ``mrac_turntable``) [kg*m^2].
    :param plant_inertia: I_p, the plant's effective yaw inertia [kg*m^2].
    :returns: the factor lambda [1]; the error decays iff ``|lambda| < 1``.
    """
    return 1.0 - gain * period ** 2 / (law_inertia * plant_inertia)


def coulomb_gain_limit(period: float, law_inertia: float, plant_inertia: float) -> float:
    """Largest gain for which :func:`coulomb_contraction` is inside the unit circle,
    ``gamma < 2 I_law I_p / dT^2`` (23.9 for the yaw law at 18.2 Hz).  A necessary
    condition: it covers the sliding plant only, not stiction, the roll loop or the dither.
    Arguments as :func:`coulomb_contraction`.

    :raises ValueError: when an argument is not finite and > 0.
    """
    for name, value in (('period', period), ('law_inertia', law_inertia),
                        ('plant_inertia', plant_inertia)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f'coulomb_gain_limit: {name} = {value!r} must be finite and > 0')
    return 2.0 * law_inertia * plant_inertia / period ** 2


def turntable_contraction(gain: float, turntable_gain: float, period: float,
                          frame_inertia: float, turntable_inertia: float) -> float:
    """Per-sample contraction of ``mrac_turntable``'s two estimates with the reset every
    sample: the spectral radius of ``I - dT^2 G A`` [1].

    Derivation as :func:`coulomb_contraction`, on the two-body model of eq 3.71 (frame
    I_f = I3f + I3w, turntable I_t = I3t, the turntable sliding).  The command carries
    ``c_hat s`` (tire, eq 3.73) and ``-c_t_hat s_t`` (drive train, fig 3.7), so over one
    sample the frame's yaw-rate error is ``dT ((c_hat - c) s - (c_t_hat - c_t) s_t)/I_f``
    and the turntable-speed error (relative to the frame) is
    ``dT ((c_t_hat - c_t) s_t (1/I_t + 1/I_f) - (c_hat - c) s/I_f)``; the updates
    (eq 3.86-3.87 with the sign of eq 3.112) divide by I_f and I_t.  With ``x = (c_hat - c,
    c_t_hat - c_t)``, ``x_k = (I - dT^2 G A) x_{k-1}``, ``G = diag(gain/I_f,
    turntable_gain/I_t)``, ``A = [[1/I_f, -1/I_f], [-1/I_f, 1/I_t + 1/I_f]]`` (for
    ``s s_t = 1``; the other sign is a similar matrix, same eigenvalues).  GA is similar to
    a positive definite matrix, so its eigenvalues are real and positive.

    :param gain: ``friction.mrac.gain`` [N*m*kg*m^2/rad].
    :param turntable_gain: ``friction.mrac.turntable_gain`` [N*m*kg*m^2/rad].
    :param period: dT [s].
    :param frame_inertia: I_f [kg*m^2].
    :param turntable_inertia: I_t [kg*m^2].
    """
    dt2, i_f, i_t = period ** 2, frame_inertia, turntable_inertia
    g1, g2 = gain / i_f, turntable_gain / i_t
    k11, k12 = dt2 * g1 / i_f, -dt2 * g1 / i_f
    k21, k22 = -dt2 * g2 / i_f, dt2 * g2 * (1.0 / i_t + 1.0 / i_f)
    if g1 == 0.0 or g2 == 0.0:      # one estimate frozen: the other's own factor
        return abs(1.0 - (k22 if g1 == 0.0 else k11))
    half_trace = 0.5 * (k11 + k22)
    root = math.sqrt(max(half_trace ** 2 - (k11 * k22 - k12 * k21), 0.0))
    return max(abs(1.0 - (half_trace + root)), abs(1.0 - (half_trace - root)))


def _largest_stable(radius: Callable[[float], float], high: float = 1.0e4) -> float:
    """Largest x in (0, high) with ``radius(x) < 1`` (radius increasing past its minimum;
    bisection to 1e-9 relative)."""
    lo, hi = 0.0, high
    while hi - lo > 1e-9 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if radius(mid) < 1.0 else (lo, mid)
    return lo


def _p(unit: str, low: float | None, high: float | None, doc: str, source: str,
       choices: tuple[str, ...] = ()) -> Any:
    return param(unit, low, high, doc=doc, source=source, read_only=False, choices=choices)


@dataclass(frozen=True)
class MracParams(ParamSet):
    """``friction.mrac.*``: gains and the five fixes of the MRAC laws (all live)."""

    gain: float = _p('N*m*kg*m^2/rad', 0.0, 1.0e4,
                     'adaptation gain gamma of the Coulomb level (c_hat_dot = '
                     '-(gamma/I3) e sgn(psidot))',
                     'eq 3.45, 3.112; tuned (docs/results/chapter3.md#mrac-on-the-plant-tuning)')
    reset_every: int = _p('samples', 0, 100000,
                          'error reset: reference from the measurement every z samples; '
                          '0 = never', 'eq 3.97 (z = 1)')
    bound: bool = _p('', None, None, 'project the estimates on c_hat >= 0 (K_hat >= 0)',
                     'fig 3.13-3.14')
    structure: str = _p('', None, None, 'friction model of the estimate',
                        'eq 3.107-3.109', choices=STRUCTURES)
    dither: bool = _p('', None, None,
                      'adaptive switching Gamma_gs + (c_hat/n_t)(a sgn(psidot) - beta sgn(e))',
                      'eq 3.114')
    dither_a: float = _p('1', 0.0, 10.0, 'dither a (eq 3.114)', 'eq 3.117: a = 0')
    dither_beta: float = _p('1', 0.0, 10.0, 'dither beta (eq 3.114)', 'eq 3.117: beta = 1')
    nominal: bool = _p('', None, None,
                       'adapt only the deviation from xi_nom(Omega) = k/Omega',
                       'eq 3.120-3.123')
    nominal_coefficient: float = _p('N*m*rad/s', 0.0, 100.0, 'k of xi_nom = k/Omega',
                                    'eq 3.124: 5.5')
    min_speed: float = _p('rad/s', 0.05, 10.0,
                          '|Omega| floor in k/Omega, psidot/Omega and the footprint time',
                          'eq 3.124 needs Omega != 0; fig 3.17 covers 1-5.5 rad/s')
    gain_k1: float = _p('N*m*kg*m^2/rad^2', 0.0, 1.0e6, 'adaptation gain of K1_hat',
                        'eq 3.68 (Gamma_22)')
    gain_k2: float = _p('N*m*kg*m^2/rad', 0.0, 1.0e6, 'adaptation gain of K2_hat',
                        'eq 3.68 (Gamma_11)')
    initial_k1: float = _p('N*m/rad', 0.0, 1.0e4, 'initial K1_hat (sideslip)',
                           'eq 3.7; starting value')
    initial_k2: float = _p('N*m', 0.0, 1.0e3, 'initial K2_hat (scrubbing, x psidot/Omega)',
                           'eq 3.7; starting value')
    footprint_length: float = _p('m', 0.0, 1.0, 'effective footprint length l_fp',
                                 'eq 3.3, 3.6')
    lateral_p33: float = _p('1', 1.0e-6, 100.0,
                            'P33 of the full-lateral update law (P diagonal)',
                            'eq 3.65, 3.68; 1/n_t = the yaw law')
    lateral_p31: float = _p('1', -100.0, 100.0,
                            'P31 of the full-lateral update law: weight of the roll-rate '
                            'error (0: P diagonal)',
                            'eq 3.59, 3.61 (third row of P)')
    lateral_p32: float = _p('1/s', -1000.0, 1000.0,
                            'P32 of the full-lateral update law: weight of the roll error '
                            '(0: P diagonal)',
                            'eq 3.59, 3.61 (third row of P)')
    start_from_nominal: bool = _p('', None, None,
                                  'start the Coulomb c_hat at xi_nom(Omega) (bumpless); '
                                  'false: at initial_c', 'eq 3.124; starting value')
    initial_c: float = _p('N*m', 0.0, 1000.0,
                          'initial c_hat when start_from_nominal is false (cold start)',
                          'starting value; must not exceed max_estimate')
    regressor_dead_band: float = _p('rad/s', 0.0, 1.0,
                                    'no adaptation while |psidot_meas| <= this (the gyro '
                                    'bias and noise decide sgn(psidot) there); 0: off',
                                    'sgn(psidot) of eq 3.112 on a biased gyro')
    turntable_gain: float = _p('N*m*kg*m^2/rad', 0.0, 1.0e4,
                               'adaptation gain of the drive-train sliding level c_t_hat',
                               'eq 3.87')
    max_estimate: float = _p('N*m', 0.1, 1000.0,
                             'estimates clamped to +-this and reported as diverging',
                             'bad-input guard: a diverging adaptation is bounded, reported')
    pin_report_samples: int = _p('samples', 1, 100000,
                                 'report an estimate held at its bound this long',
                                 'bad-input guard: an estimate stuck at its bound is reported')

    def validate(self) -> None:
        """Eq 3.116 for the dither; the nominal model is a Coulomb level.

        :raises ParameterError: naming the bound that is violated.
        """
        a, b = self.dither_a, self.dither_beta
        if self.dither and not (1.0 - b <= a <= 1.0 + b):
            raise ParameterError(
                f'mrac.dither_a = {a!r} with mrac.dither_beta = {b!r} violates the '
                f'stability bound 1 - beta <= a <= 1 + beta (eq 3.116): allowed a in '
                f'[{1.0 - b:g}, {1.0 + b:g}]')
        if self.initial_c > self.max_estimate:
            raise ParameterError(
                f'mrac.initial_c = {self.initial_c!r} N*m exceeds mrac.max_estimate = '
                f'{self.max_estimate!r} N*m: allowed [0, {self.max_estimate:g}]')
        if self.nominal and self.structure != 'coulomb':
            raise ParameterError(
                f'mrac.nominal = true needs mrac.structure = \'coulomb\' (the nominal model '
                f'xi_nom(Omega) = k/Omega of eq 3.124 is a Coulomb level), got '
                f'{self.structure!r}; set mrac.nominal = false for the Papadopoulos model')

    def fixes(self) -> tuple[str, ...]:
        """The fixes in effect, for ``friction/state.fixes``."""
        out = []
        if self.reset_every > 0:
            out.append(f'error_reset(z={self.reset_every})')
        if self.bound:
            out.append('bound')
        out.append(self.structure)
        if self.dither:
            out.append(f'dither(a={self.dither_a:g},beta={self.dither_beta:g})')
        if self.nominal:
            out.append(f'nominal({self.nominal_coefficient:g}/Omega)')
        return tuple(out)


class _Mrac:
    """What the three MRAC laws share (estimates, fixes, command); subclasses supply the
    reference model, the error and the gain scale."""

    METHOD = ''
    #: the law applies its own drive-train term (the compensator skips its fixed layer)
    turntable_inside = False

    def __init__(self, params: CompensatorParams, drive: YawDrive) -> None:
        robot = drive.require_robot(self.METHOD)
        self._drive = drive
        self._robot = robot
        self._model = YawModel.from_robot(robot)
        self._dt = self._model.period
        self._n_t = drive.gear_ratio
        self._radius = robot.wheel.radius
        self._params = params
        self._started = False
        self._adapt = 0.0         # delta_c_hat (nominal) or c_hat [N*m, yaw axis]
        self._c_base = 0.0        # xi_nom(Omega) (nominal) or 0 [N*m, yaw axis]
        self._omega = math.nan    # last wheel speed [rad/s]
        self._build(params)
        self.reset()

    # ------------------------------------------------------------- subclass hooks
    def _build(self, params: CompensatorParams) -> None:
        raise NotImplementedError

    def _scale(self) -> float:
        """Factor g of the update ``xi -= gain * g * e * L * dT`` [1/(kg*m^2)]."""
        raise NotImplementedError

    def _error(self, m: Measurement) -> tuple[float, float]:
        """``(yaw-rate error, reference yaw rate)`` at this sample (NaN: none)."""
        raise NotImplementedError

    def _predict(self, m: Measurement, gamma_gs: float, gamma_a: float) -> None:
        raise NotImplementedError

    def _reset_model(self) -> None:
        raise NotImplementedError

    def _set_reset_every(self, z: int) -> None:
        raise NotImplementedError

    def _new_params(self, params: CompensatorParams) -> None:
        """New ``friction.*`` of the same method (after the common handling)."""

    def _adaptation_error(self, e: float) -> float:
        """The error the update multiplies, in units of the yaw-rate error [rad/s]
        (the yaw-rate error itself but for the full-P lateral law)."""
        return e

    @property
    def gain_limit(self) -> float:
        """Largest Coulomb ``gain`` for which the update with the reset every sample
        contracts on the plant the law models (:func:`coulomb_gain_limit`, I_p = m22)
        [N*m*kg*m^2/rad]."""
        return coulomb_gain_limit(self._dt, 1.0 / self._scale(), self._model.inertia)

    # ------------------------------------------------------------------ protocol
    @property
    def parameters(self) -> CompensatorParams:
        """The ``friction.*`` set in effect."""
        return self._params

    @parameters.setter
    def parameters(self, params: CompensatorParams) -> None:
        old, new = self._params.mrac, params.mrac
        self._params = params
        self._set_reset_every(new.reset_every)
        self._new_params(params)
        if new.structure != old.structure:
            self._started = False       # new structure: restart from the nominal model
        elif new.nominal != old.nominal and self._started and math.isfinite(self._omega):
            nom = self._nominal(self._omega, new)
            c = self._c_base + self._adapt
            self._c_base = nom if new.nominal else 0.0
            self._adapt = c - self._c_base  # keep c_hat continuous (bumpless)

    def reset(self) -> None:
        """Back to the initial state: estimates restart from the nominal model."""
        self._reset_model()
        self._started = False
        self._adapt = 0.0
        self._c_base = 0.0
        self._k1 = 0.0
        self._k2 = 0.0
        self._ct = 0.0
        self._heading = 0.0
        self._history: deque[float] = deque(maxlen=_HISTORY)
        self._pinned = 0
        self._omega = math.nan

    def on_refused(self) -> None:
        """A sample was refused: the next error would span two samples; restart the
        reference from the next measurement and skip that update (estimates kept)."""
        self._reset_model()

    @property
    def estimate_names(self) -> list[str]:
        """Names with units of :meth:`estimates`."""
        if self._params.mrac.structure == 'coulomb':
            names = ['c_hat [N*m yaw axis]', 'xi_nom [N*m yaw axis]']
        else:
            names = ['K1_hat [N*m/rad]', 'K2_hat [N*m]']
        if self.turntable_inside:
            names.append('c_t_hat [N*m turntable axis]')
        return names

    def estimates(self) -> list[float]:
        """Current estimates (:attr:`estimate_names`)."""
        return list(self._estimates())

    @property
    def fixes(self) -> tuple[str, ...]:
        """The MRAC fixes in effect."""
        return self._params.mrac.fixes()

    # ------------------------------------------------------------------- helpers
    def _nominal(self, omega: float, p: MracParams | None = None) -> float:
        p = p or self._params.mrac
        return p.nominal_coefficient / max(abs(omega), p.min_speed)

    def _estimates(self) -> tuple[float, ...]:
        p = self._params.mrac
        if p.structure == 'coulomb':
            nom = self._nominal(self._omega) if math.isfinite(self._omega) else math.nan
            out: tuple[float, ...] = (self._c_base + self._adapt, nom)
        else:
            out = (self._k1, self._k2)
        return out + (self._ct,) if self.turntable_inside else out

    def _start(self, omega: float) -> None:
        p = self._params.mrac
        nom = self._nominal(omega)
        start = nom if p.start_from_nominal else p.initial_c   # bumpless: xi_nom(Omega)
        self._c_base = nom if p.nominal else 0.0
        self._adapt = start - self._c_base
        self._k1, self._k2 = p.initial_k1, p.initial_k2
        self._ct = self._robot.turntable_friction.coulomb
        self._started = True

    def _limit(self, value: float, low: float | None) -> tuple[float, str]:
        cap = self._params.mrac.max_estimate
        if low is not None and value < low:
            return low, 'bound'
        if value > cap:
            return cap, 'diverging'
        if value < -cap:
            return -cap, 'diverging'
        return value, ''

    def _sideslip(self, m: Measurement) -> tuple[float, float]:
        p = self._params.mrac
        speed = max(abs(m.wheel_speed), p.min_speed)
        n = sideslip_samples(footprint_time(p.footprint_length, speed, self._radius), self._dt)
        h = self._history
        past = h[-n] if len(h) >= n else (h[0] if h else self._heading)
        return papadopoulos_regressor(self._heading - past, m.yaw_rate, speed)

    # ---------------------------------------------------------------------- step
    def step(self, measurement: Measurement, gamma_gs: float) -> CompensatorOutput:
        """One sample of the MRAC (module doc).

        :param measurement: sensors at t_k (finite: the compensator refuses others).
        :param gamma_gs: gain-scheduled command [N*m, motor shaft].
        """
        m = measurement
        p = self._params.mrac
        omega = m.wheel_speed
        self._omega = omega
        if not self._started:
            self._start(omega)
        coulomb = p.structure == 'coulomb'
        if coulomb and p.nominal:
            self._c_base = self._nominal(omega)   # c_hat = xi_nom(Omega) + delta (eq 3.121)
        e, ref = self._error(m)
        notes = []
        g = self._scale() * self._dt
        lo = 0.0 if p.bound else None
        # regressors at this sample (eq 3.112: e and sgn(psidot) at the same instant)
        if coulomb:
            r1, r2 = sgn(m.yaw_rate), math.nan
        else:
            self._heading += m.yaw_rate * self._dt
            self._history.append(self._heading)
            r1, r2 = self._sideslip(m)
        if math.isfinite(e):
            e_a = self._adaptation_error(e)
            if coulomb:
                r_a = 0.0 if abs(m.yaw_rate) <= p.regressor_dead_band else r1
                self._adapt -= p.gain * g * e_a * r_a                      # eq 3.112/3.123
            else:
                self._k1 -= p.gain_k1 * g * e_a * r1                        # eq 3.68
                self._k2 -= p.gain_k2 * g * e_a * r2
        if coulomb:
            c, why = self._limit(self._c_base + self._adapt, lo)
            self._adapt = c - self._c_base
            bounded = why == 'bound' or (lo is not None and c <= lo)
            if why == 'diverging':
                notes.append(f'c_hat diverging: clamped at {c:g} N*m '
                             f'(friction.mrac.max_estimate)')
        else:
            self._k1, why1 = self._limit(self._k1, lo)
            self._k2, why2 = self._limit(self._k2, lo)
            bounded = 'bound' in (why1, why2)
            if 'diverging' in (why1, why2):
                notes.append(f'K_hat diverging: clamped at +-{p.max_estimate:g} '
                             f'(friction.mrac.max_estimate)')
        # command: eq 3.40 / 3.114
        se = sgn(e) if math.isfinite(e) else 0.0
        if coulomb:
            s = r1
            amplitude = c
            f_model = c * s
        else:
            f_model = self._k1 * r1 + self._k2 * r2
            amplitude = abs(f_model)
            s = sgn(f_model)
        comp = (amplitude * (p.dither_a * s - p.dither_beta * se) if p.dither else f_model)
        gamma_a = gamma_gs + comp / self._n_t
        gamma = self._turntable(m, gamma_a, e)
        self._predict(m, gamma_gs, gamma_a)
        self._pinned = self._pinned + 1 if bounded else 0
        if self._pinned >= p.pin_report_samples:
            notes.append(f'estimate pinned at its bound 0 for >= {p.pin_report_samples} '
                         'samples (friction.mrac.bound)')
        gamma_out, saturated = self._drive.saturate(gamma)
        return CompensatorOutput(gamma_out, self._n_t * (gamma - gamma_gs), ref, e, saturated,
                                 '', self._estimates(), '; '.join(notes))

    def _turntable(self, m: Measurement, gamma_a: float, e: float) -> float:
        return gamma_a


@register('mrac_yaw')
class MracYaw(_Mrac):
    """MRAC on the yaw equation only (eq 3.37-3.46; module doc).

    :param params: ``friction.*``.
    :param drive: gear ratio, motor limit and the robot parameters.
    """

    METHOD = 'mrac_yaw'

    def _build(self, params: CompensatorParams) -> None:
        self._ref_model = YawReferenceModel(self._model, params.mrac.reset_every)

    def _scale(self) -> float:
        return 1.0 / self._model.inertia

    def _error(self, m: Measurement) -> tuple[float, float]:
        ref = self._ref_model.reference
        if math.isnan(ref):
            return math.nan, math.nan
        return m.yaw_rate - ref, ref

    def _predict(self, m: Measurement, gamma_gs: float, gamma_a: float) -> None:
        self._ref_model.step(m.yaw_rate, m.roll_rate, m.wheel_speed, gamma_gs)

    def _reset_model(self) -> None:
        self._ref_model.reset()

    def _set_reset_every(self, z: int) -> None:
        self._ref_model.reset_every = z


@register('mrac_lateral')
class MracLateral(_Mrac):
    """MRAC designed on the full lateral model (eq 3.48-3.69; module doc).

    :param params: ``friction.*``.
    :param drive: gear ratio, motor limit and the robot parameters.
    """

    METHOD = 'mrac_lateral'

    def _build(self, params: CompensatorParams) -> None:
        self._ref_model = LateralReferenceModel(self._robot, self._dt,
                                                params.mrac.reset_every)

    def _scale(self) -> float:
        return self._ref_model.b3 * self._params.mrac.lateral_p33    # B3 P33, eq 3.68

    def _error(self, m: Measurement) -> tuple[float, float]:
        ref = self._ref_model.reference
        if ref is None:
            self._e_roll = (math.nan, math.nan)
            return math.nan, math.nan
        self._e_roll = (m.roll_rate - ref[0], m.roll - ref[1])
        return m.yaw_rate - ref[2], ref[2]

    def _adaptation_error(self, e: float) -> float:
        # (P e)_3 / P33 of eq 3.61: the third row of P weighs all three errors
        p = self._params.mrac
        e1, e2 = self._e_roll
        return e + (p.lateral_p31 * e1 + p.lateral_p32 * e2) / p.lateral_p33

    def _predict(self, m: Measurement, gamma_gs: float, gamma_a: float) -> None:
        self._ref_model.step((m.roll_rate, m.roll, m.yaw_rate), m.wheel_speed, gamma_gs)

    def _reset_model(self) -> None:
        self._ref_model.reset()
        self._e_roll = (math.nan, math.nan)

    def _set_reset_every(self, z: int) -> None:
        self._ref_model.reset_every = z


@register('mrac_turntable')
class MracTurntable(_Mrac):
    """MRAC with the turntable dynamics (eq 3.70-3.88; module doc).

    :param params: ``friction.*`` (``turntable_model``: cancel the dead band while the
        turntable is stuck; ``turntable_stick_speed``).
    :param drive: gear ratio, motor limit and the robot parameters.
    """

    METHOD = 'mrac_turntable'
    turntable_inside = True

    def _build(self, params: CompensatorParams) -> None:
        self._ref_model = TurntableReferenceModel(self._robot, self._dt,
                                                  params.mrac.reset_every)
        self._tt = TurntableModel.from_robot(self._robot, params.turntable_stick_speed)

    def _new_params(self, params: CompensatorParams) -> None:
        self._tt = TurntableModel.from_robot(self._robot, params.turntable_stick_speed)

    @property
    def fixes(self) -> tuple[str, ...]:
        """The MRAC fixes plus the adaptive drive-train model."""
        extra = ('turntable_model(adaptive c_t)' if self._params.turntable_model
                 else 'turntable_sliding(adaptive c_t)')
        return self._params.mrac.fixes() + (extra,)

    def _scale(self) -> float:
        return 1.0 / self._ref_model.frame_inertia

    def _contraction(self, gain: float, turntable_gain: float) -> float:
        ref = self._ref_model
        return turntable_contraction(gain, turntable_gain, self._dt, ref.frame_inertia,
                                     ref.turntable_inertia)

    @property
    def gain_limit(self) -> float:
        """Largest Coulomb ``gain`` for which both estimates contract, at the configured
        ``turntable_gain`` (:func:`turntable_contraction`) [N*m*kg*m^2/rad]."""
        tg = self._params.mrac.turntable_gain
        return _largest_stable(lambda g: self._contraction(g, tg))

    @property
    def turntable_gain_limit(self) -> float:
        """Largest ``turntable_gain`` for which both estimates contract, at the
        configured ``gain`` (:func:`turntable_contraction`) [N*m*kg*m^2/rad]."""
        g = self._params.mrac.gain
        return _largest_stable(lambda tg: self._contraction(g, tg))

    def _error(self, m: Measurement) -> tuple[float, float]:
        ref = self._ref_model.reference
        if ref is None:
            self._e_eta = math.nan
            return math.nan, math.nan
        self._e_eta = m.turntable_speed - ref[1]
        return m.yaw_rate - ref[0], ref[0]

    def _predict(self, m: Measurement, gamma_gs: float, gamma_a: float) -> None:
        self._ref_model.step(m.yaw_rate, m.turntable_speed, m.roll_rate, m.wheel_speed,
                             gamma_gs, gamma_a)

    def _reset_model(self) -> None:
        self._ref_model.reset()
        self._e_eta = math.nan

    def _set_reset_every(self, z: int) -> None:
        self._ref_model.reset_every = z

    def _turntable(self, m: Measurement, gamma_a: float, e: float) -> float:
        p = self._params.mrac
        e_eta = self._e_eta
        eta = m.turntable_speed
        reg = 0.0 if self._tt.stuck(eta) else sgn(eta)   # adapt only while sliding
        if math.isfinite(e_eta) and reg != 0.0:                          # eq 3.87
            g = p.turntable_gain / self._ref_model.turntable_inertia * self._dt
            self._ct -= g * e_eta * reg
        self._ct, _ = self._limit(self._ct, 0.0 if p.bound else None)
        f_t = self._tt.torque(gamma_a, eta, sliding_level=self._ct,
                              breakaway=self._params.turntable_model)
        return gamma_a + f_t / self._n_t
