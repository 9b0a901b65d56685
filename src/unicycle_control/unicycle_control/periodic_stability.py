"""Floquet analysis of the lateral loop along a periodic wheel-speed schedule.

Station keeping the way chapter 5 ends ("fore-aft periodic oscillation of the unicycle in
order to maintain lateral controllability for part of the fore-aft cycle"): the wheel
speed follows ``Omega(t) = offset + A sin(2 pi f t)``, so it passes through zero, where
roll is uncontrollable (eq 4.88), twice a period; the lateral loop must recover while
``|Omega|`` is large what it loses near zero.  Along that schedule the closed-loop lateral
dynamics (eq 4.85 with the scheduled law of :class:`~unicycle_control.lateral.LateralController`,
both signs of Omega and its behaviour inside the floor included) form a periodic linear
system; its monodromy matrix ``M`` (the state transition over one period) gives exact
local stability: stable iff every Floquet multiplier ``eig(M)`` is inside the unit circle.

Which monodromy, and why: the *discrete* product of the per-sample closed-loop transition
matrices at 18.2 Hz, ``M = prod_k (A_d(k) - B_d(k) K(k))`` over ``N = round(1/(f T))``
samples (the frequency is rounded to ``1/(N T)`` so that the sampled loop is exactly
periodic).  The controller is discrete -- gains switched and torque held at the samples --
so the sampled-data loop *is* a discrete periodic system; a continuous state-transition
matrix (``solve_ivp``) would need the same sample-and-hold and only re-derive the ZOH.
Within a sample the plant's ``A(Omega(t))`` varies; ``A_d(k), B_d(k)`` come from the
fourth-order Magnus expansion of the held-input system ``[[A(t), B], [0, 0]]`` at the two
Gauss points of the sample (``exp(T/2 (M1 + M2) + sqrt(3) T^2/12 [M2, M1])``; freezing A
at mid-sample instead errs by ~2e-4 per sample at 3 rad/s, 0.2 Hz, 3 % over the period;
the tests compare the product with ``solve_ivp`` of the time-varying plant under the same
held torque).  The controller's gains are those of sample k at the measured
``Omega(kT)`` and its Omegadot estimate (:class:`~unicycle_control.lateral.OmegaRateEstimator`
run over the periodic samples).  State ``[phidot, phi, psidot, psi, iota]``
(:func:`~unicycle_control.lateral_design.lateral_discrete_model`).

Not modelled (the nonlinear plant has them; :func:`unicycle_sim`-level runs check the map):
torque saturation and anti-windup, friction, the turntable speed, sensor noise and the
wheel-speed loop's tracking error (here Omega(t) is the wheel's actual speed).  The
observer law ``lti_lqg`` is refused (its estimator is not part of this state).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from unicycle_model.lateral import lateral_matrices
from unicycle_model.params import RobotParams

from .lateral import LateralController, OmegaRateEstimator
from .params import LateralParams

__all__ = ['FloquetResult', 'samples_per_period', 'schedule_samples', 'monodromy',
           'stability_map', 'StabilityMap', 'fore_aft_excursion', 'low_speed_time',
           'format_stability_table', 'DEFAULT_AMPLITUDES', 'DEFAULT_FREQUENCIES']

#: Amplitudes of the default map [rad/s]: from the schedule floor's neighbourhood to the
#: wheel-speed A/D limit 5.7 rad/s (ch 5).
DEFAULT_AMPLITUDES = (0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 5.7)
#: Frequencies of the default map [Hz]: what the wheel-speed loop can follow (its
#: closed-loop gain stays within 0.8-1.05 up to 0.5 Hz, phase -38 deg at 0.1 Hz and -125
#: deg at 0.5 Hz on the linear model); 1 Hz shows the loss of stability beyond.
DEFAULT_FREQUENCIES = (0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 1.0)


@dataclass(frozen=True)
class FloquetResult:
    """Monodromy of one periodic schedule.

    :param amplitude: A [rad/s]; :param frequency: f actually analysed [Hz] (``1/(N T)``);
    :param offset: mean wheel speed [rad/s]; :param samples: N samples per period;
    :param monodromy: 5x5 transition over one period, from the crest of the schedule
        (``Omega = offset + A``); :param multipliers: its eigenvalues (the same from any
        phase), largest modulus first
    :param peak_roll_gain: largest ``|phi(k)/phi(k0)|`` over the half period after ``k0``,
        the first sample with ``|Omega| < schedule_min_speed`` (where the loop loses roll
        authority), for a roll error alone at ``k0`` [1] (1 when |Omega| never gets that
        small): the transient growth that the multipliers do not show -- a stable loop
        can first amplify a roll error past the recoverable 6-8 deg of ch 5
    """

    amplitude: float
    frequency: float
    offset: float
    samples: int
    monodromy: np.ndarray
    multipliers: np.ndarray
    peak_roll_gain: float

    @property
    def spectral_radius(self) -> float:
        """Largest ``|multiplier|`` (stable iff < 1)."""
        return float(np.abs(self.multipliers[0]))

    @property
    def stable(self) -> bool:
        """All Floquet multipliers inside the unit circle."""
        return self.spectral_radius < 1.0

    @property
    def growth_rate(self) -> float:
        """Mean exponential growth of the slowest mode, ``f ln(rho)`` [1/s] (< 0: decay)."""
        return self.frequency * math.log(self.spectral_radius)


def samples_per_period(frequency: float, period: float) -> int:
    """``N = round(1/(f T))`` samples per schedule period (at least 2).

    :raises ValueError: for a non-positive or non-finite frequency [Hz] or period [s].
    """
    if not (math.isfinite(frequency) and frequency > 0.0):
        raise ValueError(f'frequency = {frequency!r} Hz must be a positive finite number')
    if not (math.isfinite(period) and period > 0.0):
        raise ValueError(f'period = {period!r} s must be a positive finite number')
    return max(2, int(round(1.0 / (frequency * period))))


def schedule_samples(amplitude: float, samples: int, offset: float = 0.0,
                     shift: float = 0.0) -> np.ndarray:
    """``offset + A sin(2 pi (k + shift)/N)``, k = 0..N-1 [rad/s] (shift in samples)."""
    k = np.arange(samples, dtype=float) + shift
    return offset + amplitude * np.sin(2.0 * math.pi * k / samples)


def _affine_model(robot: RobotParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``A(Omega) = A0 + Omega A1`` and B of eq 4.85 (checked affine), 4 states + psi."""
    a0, b = lateral_matrices(robot, 0.0)
    a1 = lateral_matrices(robot, 1.0)[0] - a0
    if not np.allclose(lateral_matrices(robot, 2.0)[0], a0 + 2.0 * a1, rtol=1e-12, atol=1e-12):
        raise ValueError('lateral_matrices is not affine in Omega')  # pragma: no cover
    def four(a: np.ndarray) -> np.ndarray:
        out = np.zeros((4, 4))
        out[:3, :3] = a
        return out
    a0_4, a1_4 = four(a0), four(a1)
    a0_4[3, 2] = 1.0                                        # psi' = psidot
    b4 = np.zeros((4, 1))
    b4[:3] = b
    return a0_4, a1_4, b4


def _held_input_transition(a0: np.ndarray, a1: np.ndarray, b: np.ndarray,
                           omega_gauss: tuple[np.ndarray, np.ndarray],
                           period: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample transition of ``xdot = (A0 + Omega(t) A1) x + B u``, u held, from the
    fourth-order Magnus expansion at the two Gauss points (batched ``expm``), with the
    integrator ``iota(k+1) = iota(k) + T psi(k)`` appended: (n, 5, 5), (n, 5)."""
    def augmented(w: np.ndarray) -> np.ndarray:
        m = np.zeros((w.size, 5, 5))
        m[:, :4, :4] = a0[None] + w[:, None, None] * a1[None]
        m[:, :4, 4] = b[:, 0]
        return m
    m1, m2 = augmented(omega_gauss[0]), augmented(omega_gauss[1])
    n = m1.shape[0]
    ex = expm(0.5 * period * (m1 + m2)
              + (math.sqrt(3.0) / 12.0) * period ** 2 * (m2 @ m1 - m1 @ m2))
    ad = np.zeros((n, 5, 5))
    ad[:, :4, :4] = ex[:, :4, :4]
    ad[:, 4, 3] = period
    ad[:, 4, 4] = 1.0
    bd = np.zeros((n, 5))
    bd[:, :4] = ex[:, :4, 4]
    return ad, bd


def _rates(omega: np.ndarray, params: LateralParams, period: float) -> np.ndarray:
    """The controller's Omegadot estimate at each sample of the periodic schedule
    (:class:`OmegaRateEstimator` run over three periods; the last one returned)."""
    est = OmegaRateEstimator(period, params.omega_rate_filter_tau, params.omega_rate_limit)
    out = np.empty(omega.size)
    for _ in range(3):
        for k, w in enumerate(omega):
            out[k] = est.update(float(w))
    return out


def monodromy(robot: RobotParams, controller: LateralController, params: LateralParams,
              amplitude: float, frequency: float, offset: float = 0.0) -> FloquetResult:
    """Monodromy matrix and Floquet multipliers of the sampled lateral loop along
    ``Omega(t) = offset + A sin(2 pi f t)``.

    :param controller: the lateral controller (its :meth:`~LateralController.gains_at`);
        built from ``params``, law not ``lti_lqg``.
    :param params: the controller's parameters (Omegadot estimator settings).
    :param amplitude: A [rad/s], >= 0; :param frequency: f [Hz], > 0 (rounded to
        ``1/(N T)``); :param offset: mean wheel speed [rad/s].
    :raises ValueError: on a bad argument, naming it.
    """
    if controller.inner_law.uses_observer:
        raise ValueError(f'monodromy: law {controller.law!r} has an observer; the Floquet '
                         'analysis covers the state-feedback laws')
    if not (math.isfinite(amplitude) and amplitude >= 0.0):
        raise ValueError(f'amplitude = {amplitude!r} rad/s must be finite and >= 0')
    if not math.isfinite(offset):
        raise ValueError(f'offset = {offset!r} rad/s must be finite')
    period = robot.sample_period_s
    n = samples_per_period(frequency, period)
    crest = 0.25 * n                                         # start where |Omega| = A
    omega = schedule_samples(amplitude, n, offset, crest)    # measured at the samples
    gauss = tuple(schedule_samples(amplitude, n, offset, crest + 0.5 + d)   # plant
                  for d in (-math.sqrt(3.0) / 6.0, math.sqrt(3.0) / 6.0))
    rates = _rates(omega, params, period) if controller.inner_law.uses_rate else np.zeros(n)
    gains = np.array([controller.gains_at(float(w), float(r)) for w, r in zip(omega, rates)])
    ad, bd = _held_input_transition(*_affine_model(robot), (gauss[0], gauss[1]), period)
    steps = ad - bd[:, :, None] * gains[:, None, :]          # per-sample closed loop
    m = np.eye(5)
    for k in range(n):
        m = steps[k] @ m
    peak = 1.0
    inside = np.nonzero(np.abs(omega) < controller.scheduling_speed(0.0))[0]
    if inside.size:
        x = np.zeros(5)
        x[1] = 1.0
        for k in range(inside[0], inside[0] + n // 2):
            x = steps[k % n] @ x
            peak = max(peak, abs(float(x[1])))
    mult = np.linalg.eigvals(m)
    mult = mult[np.argsort(-np.abs(mult))]
    m.setflags(write=False)
    mult.setflags(write=False)
    return FloquetResult(amplitude=float(amplitude), frequency=1.0 / (n * period),
                         offset=float(offset), samples=n, monodromy=m, multipliers=mult,
                         peak_roll_gain=peak)


@dataclass(frozen=True)
class StabilityMap:
    """Spectral radius of the monodromy over a grid of amplitudes and frequencies.

    :param amplitudes: A [rad/s] (rows); :param frequencies: analysed f [Hz] (columns);
    :param offset: mean wheel speed [rad/s]; :param radius: (rows, cols) spectral radius
    :param peak_roll_gain: (rows, cols) :attr:`FloquetResult.peak_roll_gain`
    """

    amplitudes: np.ndarray
    frequencies: np.ndarray
    offset: float
    radius: np.ndarray
    peak_roll_gain: np.ndarray

    @property
    def stable(self) -> np.ndarray:
        """Boolean grid, ``radius < 1``."""
        return np.asarray(self.radius < 1.0)


def stability_map(robot: RobotParams, params: LateralParams, amplitudes: np.ndarray,
                  frequencies: np.ndarray, offset: float = 0.0) -> StabilityMap:
    """:func:`monodromy` over ``amplitudes`` x ``frequencies`` (one controller)."""
    controller = LateralController(robot, params)
    amps = np.asarray(amplitudes, dtype=float)
    radius = np.empty((amps.size, len(frequencies)))
    peak = np.empty_like(radius)
    used = np.empty(len(frequencies))
    for j, f in enumerate(frequencies):
        for i, a in enumerate(amps):
            r = monodromy(robot, controller, params, float(a), float(f), offset)
            radius[i, j] = r.spectral_radius
            peak[i, j] = r.peak_roll_gain
            used[j] = r.frequency
    for arr in (amps, used, radius, peak):
        arr.setflags(write=False)
    return StabilityMap(amplitudes=amps, frequencies=used, offset=float(offset), radius=radius,
                        peak_roll_gain=peak)


def fore_aft_excursion(robot: RobotParams, amplitude: float, frequency: float) -> float:
    """Peak-to-peak fore-aft travel of the contact point over one period of
    ``A sin(2 pi f t)`` [m]: ``2 r_w A/(2 pi f)`` (the station radius it implies is half
    of it; an offset adds a drift of ``r_w offset/f`` per period)."""
    return 2.0 * robot.wheel.radius * amplitude / (2.0 * math.pi * frequency)


def low_speed_time(amplitude: float, frequency: float, floor: float) -> float:
    """Time per period [s] the schedule ``A sin(2 pi f t)`` spends with ``|Omega| < floor``
    (two crossings), where the lateral loop has no roll authority."""
    if amplitude <= floor:
        return 1.0 / frequency
    return 2.0 * 2.0 * math.asin(floor / amplitude) / (2.0 * math.pi * frequency)


def format_stability_table(smap: StabilityMap) -> str:
    """The map as a Markdown table: one row per amplitude, one column per frequency, each
    cell ``rho / g`` (spectral radius of the monodromy / peak roll gain), ``rho`` in bold
    where the loop is unstable (``rho >= 1``)."""
    head = ['A [rad/s] \\ f [Hz]'] + [f'{f:.3g}' for f in smap.frequencies]
    lines = ['| ' + ' | '.join(head) + ' |', '|' + '---|' * len(head)]
    for i, a in enumerate(smap.amplitudes):
        cells = []
        for j in range(smap.frequencies.size):
            rho, g = float(smap.radius[i, j]), float(smap.peak_roll_gain[i, j])
            text = f'{rho:.2g} / {g:.2g}'
            cells.append(f'**{text}**' if rho >= 1.0 else text)
        lines.append(f'| {a:g} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)
