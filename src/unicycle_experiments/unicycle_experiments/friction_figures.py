"""One scenario and one verdict per chapter-3 figure (fig 3.10, 3.12-3.18), with its plot.

Each :class:`Figure` names its scenario (``config/scenarios/fig3_*.yaml``: the plant's
conditions), the compensator variants it compares
(:data:`unicycle_experiments.friction_eval.VARIANTS`) and a judge that turns the runs into a
:class:`FigureVerdict`: numbers, bounds and whether the thesis's claim holds for ours. The
bounds bracket the thesis's claims (they do not pin our output); each is stated next to its
judge. :func:`run_figure` runs the variants in process; :func:`plot_figure` draws the time
histories the way the thesis's figure shows them (roll, roll rate, yaw rate, the friction
estimate).

Two figures are not the thesis's: ``adaptation_instability`` (the fig 3.13 run above the
discrete gain limit) and ``cold_start`` (each law from zero and from twice the plant's true
parameter).

Command: ``friction_figures [--figure 3.12 ...] --out DIR`` writes one PNG per figure and
``verdicts.md``; ``friction_figures --write-docs`` plots every figure into
docs/results/chapter3/ and rewrites the ``verdicts`` block of docs/results/chapter3.md
(:func:`check_block` re-derives it).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from unicycle_analysis.friction_metrics import (
    estimate_stats,
    fit_inverse_speed,
    recovery_time,
    window_mask,
)
from unicycle_model.friction_laws import NOMINAL_COEFFICIENT, lumped_sliding_level

from .friction_eval import VARIANTS, Case, available_variants, run_case

__all__ = ['Figure', 'FigureVerdict', 'FIGURES', 'figure_runs', 'run_figure', 'judge_figure',
           'plot_figure', 'plant_lumped_level', 'verdict_rows', 'check_block', 'main']

DEG = math.pi / 180.0


@dataclass(frozen=True)
class FigureVerdict:
    """The verdict of one figure.

    :param figure: e.g. ``'3.12'``
    :param claim: the thesis's claim, in a sentence
    :param passed: the claim holds for our runs
    :param numbers: the judged numbers by name (SI units unless the name says)
    :param checks: each judged condition and whether it held
    """

    figure: str
    claim: str
    passed: bool
    numbers: Mapping[str, float]
    checks: Mapping[str, bool]

    def text(self) -> str:
        """One Markdown paragraph."""
        nums = ', '.join(f'{k} {v:.3g}' for k, v in self.numbers.items())
        checks = '; '.join(f'{k}: {"yes" if ok else "NO"}' for k, ok in self.checks.items())
        return (f'**fig {self.figure}** — {"holds" if self.passed else "DOES NOT HOLD"}: '
                f'{self.claim}  \n{checks}  \n{nums}')


Judge = Callable[[Mapping[str, Case]], FigureVerdict]


@dataclass(frozen=True)
class Figure:
    """One thesis figure.

    :param number: ``'3.12'`` etc.
    :param title: caption (short)
    :param scenario: scenario name (``config/scenarios/<name>.yaml``)
    :param variants: compared variant labels, in plotting order
    :param judge: the verdict
    :param estimate: parameter-name prefix of the estimate to plot (``''``: the friction
        estimate F-hat of ``friction/state``)
    """

    number: str
    title: str
    scenario: str
    variants: tuple[str, ...]
    judge: Judge
    estimate: str = ''
    extra: Mapping[str, Mapping[str, object]] = field(default_factory=dict)
    #: several runs of the variants: label -> (variant, further node values); default one
    #: run per variant, labelled by it
    runs: Callable[[], Mapping[str, tuple[str, Mapping[str, Mapping[str, object]]]]] | None = None
    #: > 0: every run's ``friction.mrac.gain`` is this multiple of the law's discrete limit
    #: (:func:`unicycle_friction.mrac.coulomb_gain_limit`, computed, never copied)
    gain_over_limit: float = 0.0

    @property
    def file_name(self) -> str:
        """The PNG's name: ``fig3_12.png`` for a thesis figure, ``<name>.png`` else."""
        return (f'fig{self.number.replace(".", "_")}.png' if self.number[0].isdigit()
                else f'{self.number}.png')


def plant_lumped_level(wheel_speed: float, scale: float = 1.0) -> float:
    """The plant's lumped sliding yaw friction at ``wheel_speed`` [N*m, yaw axis]:
    ``scale * k/|Omega| + c_t`` with k, c_t from config/robot.yaml (tire share scaled by
    the surface, drive-train share not), what an MRAC Coulomb estimate should converge
    to (eq 3.107, fig 3.15a, 3.17)."""
    from unicycle_model.params import RobotParams
    from unicycle_scenario.locate import default_params_files
    from unicycle_sim.inprocess import node_paramset
    robot = node_paramset(default_params_files(), 'plant', RobotParams, 'robot')
    k = robot.tire.coulomb_coefficient * scale
    return lumped_sliding_level(k, robot.turntable_friction.coulomb, wheel_speed)


def _lost_balance(c: Case) -> bool:
    """Fell, or left the scenario's roll bounds."""
    return c.metrics.fell or any('roll' in r for r in c.verdict.reasons)


def _roll_numbers(prefix: str, c: Case) -> dict[str, float]:
    m = c.metrics
    return {f'{prefix} max|roll| [deg]': m.max_abs_roll / DEG,
            f'{prefix} roll RMS [deg]': m.rms_roll / DEG,
            f'{prefix} fall time [s]': m.fall_time if m.fall_time is not None else math.nan}


# ------------------------------------------------------------------ judges

def judge_3_12(cases: Mapping[str, Case]) -> FigureVerdict:
    """Fig 3.12: without error reset the loop loses roll regulation -- it leaves the
    scenario's roll bounds (max 5 deg, RMS 1.5 deg) or falls (thesis: unstable after
    4-5 s) -- while with the reset (eq 3.97, z = 1) the run passes its criteria for the
    whole run.  Reported beside it: whether it fell, and the estimate's range (without
    reset the integrated error, not the friction, drives c-hat)."""
    off, on = cases['mrac_no_reset'], cases['mrac_coulomb']
    checks = {'no reset loses roll regulation': _lost_balance(off),
              'reset holds (criteria passed)': on.verdict.passed}
    c_off, c_on = _estimate_or_nan(off, 'c_hat'), _estimate_or_nan(on, 'c_hat')
    return FigureVerdict('3.12', 'with a drifting gyro bias, an MRAC that propagates its '
                         'reference model forever loses roll regulation; error reset holds',
                         all(checks.values()),
                         {**_roll_numbers('no reset', off),
                          'no reset fell': float(off.metrics.fell),
                          'no reset c-hat max [N*m]': _nanmax(c_off),
                          **_roll_numbers('reset', on),
                          'reset c-hat max [N*m]': _nanmax(c_on)},
                         checks)


def _estimate(c: Case, prefix: str) -> np.ndarray:
    return c.parameter(prefix) if prefix else c.series.friction['friction_estimate']


def _nanmax(x: np.ndarray) -> float:
    """Largest finite value, NaN when there is none."""
    v = np.asarray(x)[np.isfinite(x)]
    return float(np.max(v)) if v.size else math.nan


def _estimate_or_nan(c: Case, prefix: str) -> np.ndarray:
    """The parameter's series, all NaN when the law has no such parameter."""
    try:
        return _estimate(c, prefix)
    except KeyError:
        return np.full(c.series.steps, np.nan)


#: A slow drift (fig 3.13) keeps |c-hat| below this [N*m]: a quarter of the +-20 N*m clamp
#: (friction.mrac.max_estimate) that the unstable adaptation loop runs into.
DRIFT_BOUND = 5.0


def _gain_and_limit(c: Case) -> tuple[float, float]:
    """(``friction.mrac.gain`` of the run, the discrete limit of ``mrac_yaw`` for it)."""
    from .mrac_analysis import friction_params, gain_limits
    p = friction_params(dict(c.scenario.node_params.get('friction_compensator', {})))
    return p.mrac.gain, gain_limits(p)['mrac_yaw']


def _drift_numbers(c: Case) -> dict[str, float]:
    est = _estimate(c, 'c')
    gain, limit = _gain_and_limit(c)
    t = c.series.t
    ok = np.isfinite(est)
    dt = float(np.median(np.diff(t)))
    return {'gain': gain, 'discrete limit': limit, 'gain/limit': gain / limit,
            'min c-hat [N*m]': float(np.nanmin(est)),
            'time with c-hat < 0 [s]': float(np.sum(est[ok] < 0.0)) * dt,
            'c-hat trend [N*m/s]': float(np.polyfit(t[ok], est[ok], 1)[0]),
            'max |c-hat| [N*m]': float(np.nanmax(np.abs(est))),
            'max |yaw rate| [deg/s]': float(np.max(np.abs(c.series.truth['yaw_rate']))) / DEG,
            **_roll_numbers('unbounded', c)}


def judge_3_13(cases: Mapping[str, Case]) -> FigureVerdict:
    """Fig 3.13: unbounded, the estimate slowly drifts negative and balance is lost
    (thesis: at t ~ 12 s).  Judged: the estimate goes negative; it drifts (a negative
    linear trend over the run); it is not the adaptation loop going unstable -- the gain
    inside the discrete limit and |c-hat| below :data:`DRIFT_BOUND`
    (:func:`judge_instability`); balance lost."""
    c = cases['mrac_unbounded']
    n = _drift_numbers(c)
    checks = {'estimate goes negative': n['min c-hat [N*m]'] < 0.0,
              'drifts (negative trend)': n['c-hat trend [N*m/s]'] < 0.0,
              'not the instability (gain inside the limit, |c-hat| < 5 N*m)':
                  n['gain/limit'] < 1.0 and n['max |c-hat| [N*m]'] < DRIFT_BOUND,
              'balance lost': _lost_balance(c)}
    return FigureVerdict('3.13', 'without bounding the Coulomb estimate slowly drifts '
                         'negative and balance is lost', all(checks.values()), n, checks)


def judge_instability(cases: Mapping[str, Case]) -> FigureVerdict:
    """``adaptation_instability``, not a thesis figure: the fig 3.13 run with the gain
    above the discrete limit
    (:func:`unicycle_friction.mrac.coulomb_gain_limit`).  Judged: the estimate runs to the
    ``max_estimate`` clamp (reported as diverging) -- the adaptation loop unstable."""
    c = cases['mrac_unbounded']
    n = _drift_numbers(c)
    from .mrac_analysis import friction_params
    cap = friction_params().mrac.max_estimate
    checks = {'gain above the limit': n['gain/limit'] > 1.0,
              'estimate runs to the clamp': n['max |c-hat| [N*m]'] >= 0.999 * cap}
    return FigureVerdict('adaptation_instability', 'above the discrete limit the adaptation '
                         'loop is unstable: the estimate runs to its clamp',
                         all(checks.values()), n, checks)


# ------------------------------------------------------------------ cold start
#: Cold start, Coulomb law on the Coulomb plant: converged once the median of c-hat over
#: every 10 s window to the end of the run lies within this fraction of the plant's lumped
#: sliding level (:func:`plant_lumped_level`) ...
COLD_COULOMB_BAND = 0.30
#: Papadopoulos law on the Papadopoulos plant: converged once every 10 s window's relative
#: residual RMS(F-hat - F)/RMS(F) (F the plant's true tire torque; F-hat = 0 gives 1) to the
#: end of the run is below this ...
COLD_RESIDUAL = 0.65
#: Either law: converged from this time on [s] at the latest (half the run).
COLD_TIME = 60.0
#: The cold-start scenario's wheel speed [rad/s] (config/scenarios/cold_start.yaml).
COLD_SPEED = 4.0


def plant_scrub_coefficient() -> float:
    """K2 of the plant's Papadopoulos tire model [N*m] (config/plant.yaml)."""
    from unicycle_plant.params import PlantParams
    from unicycle_scenario.locate import default_params_files
    from unicycle_sim.inprocess import node_paramset
    return node_paramset(default_params_files(), 'plant', PlantParams, 'plant').scrub_coefficient


def cold_start_runs() -> dict[str, tuple[str, dict[str, dict[str, object]]]]:
    """The cold-start runs: each law from its bumpless start, from zero and from twice the
    true parameter of the plant model it assumes (the Papadopoulos law on the plant's
    Papadopoulos tire model; ``max_estimate`` raised to 50 N*m so that 2 K2 is not clamped)."""
    level = plant_lumped_level(COLD_SPEED)
    k2 = plant_scrub_coefficient()
    cold = {'friction.mrac.start_from_nominal': False}
    pap: dict[str, dict[str, object]] = {'plant': {'plant.tire_model': 'papadopoulos'}}
    return {
        'Coulomb, bumpless': ('mrac_coulomb', {}),
        'Coulomb, c-hat = 0': ('mrac_coulomb', {'friction_compensator': cold
                                                | {'friction.mrac.initial_c': 0.0}}),
        'Coulomb, c-hat = 2x': ('mrac_coulomb', {'friction_compensator': cold | {
            'friction.mrac.initial_c': 2.0 * level}}),
        'Papadopoulos, bumpless': ('mrac_papadopoulos', pap),
        'Papadopoulos, K2-hat = 0': ('mrac_papadopoulos', pap | {'friction_compensator': {
            'friction.mrac.initial_k2': 0.0}}),
        'Papadopoulos, K2-hat = 2x': ('mrac_papadopoulos', pap | {'friction_compensator': {
            'friction.mrac.initial_k2': 2.0 * k2, 'friction.mrac.max_estimate': 50.0}}),
    }


def _windows(t: np.ndarray, width: float) -> list[tuple[float, np.ndarray]]:
    edges = np.arange(0.0, float(t[-1]) - width + 1e-9, width)
    return [(float(a), (t >= a) & (t < a + width)) for a in edges]


def _settled_from(t: np.ndarray, ok: list[tuple[float, bool]]) -> float:
    """Start of the first window from which every window to the end is ok (NaN: none)."""
    start = math.nan
    for a, good in reversed(ok):
        if not good:
            break
        start = a
    return start


def coulomb_convergence(c: Case) -> tuple[float, np.ndarray]:
    """(time from which c-hat stays within :data:`COLD_COULOMB_BAND` of the plant's level
    [s] (NaN: never, or it fell), the 10 s medians of c-hat / level)."""
    t, est = c.series.t, _estimate(c, 'c')
    level = plant_lumped_level(c.scenario.initial.wheel_speed)
    ratios = np.array([np.nanmedian(est[w]) / level for _, w in _windows(t, 10.0)])
    ok = [(a, bool(abs(r - 1.0) <= COLD_COULOMB_BAND))
          for (a, _), r in zip(_windows(t, 10.0), ratios)]
    return (math.nan if c.metrics.fell else _settled_from(t, ok)), ratios


def papadopoulos_residuals(c: Case) -> tuple[float, np.ndarray]:
    """(time from which the relative residual stays below :data:`COLD_RESIDUAL` [s] (NaN:
    never, or it fell), the residual per 10 s window)."""
    t = c.series.t
    f_hat = c.series.friction['friction_estimate']
    f = -c.series.truth['yaw_friction_torque']      # the torque the estimate cancels
    res = []
    for _, w in _windows(t, 10.0):
        ref = float(np.sqrt(np.nanmean(f[w] ** 2)))
        res.append(float(np.sqrt(np.nanmean((f_hat[w] - f[w]) ** 2))) / ref
                   if ref > 0.0 else math.nan)
    ok = [(a, bool(r <= COLD_RESIDUAL)) for (a, _), r in zip(_windows(t, 10.0), res)]
    return (math.nan if c.metrics.fell else _settled_from(t, ok)), np.array(res)


def judge_cold_start(cases: Mapping[str, Case]) -> FigureVerdict:
    """``cold_start``, not a thesis figure: convergence from a cold start.  Coulomb law
    (``mrac_coulomb``) on the Coulomb plant: from each start the 10 s medians of c-hat stay
    within
    :data:`COLD_COULOMB_BAND` of the plant's lumped sliding level from
    :data:`COLD_TIME` at the latest.  Papadopoulos law (``mrac_papadopoulos``) on
    the Papadopoulos plant: the relative residual of the predicted tire friction stays below
    :data:`COLD_RESIDUAL` from :data:`COLD_TIME` at the latest."""
    numbers: dict[str, float] = {'plant lumped level [N*m]': plant_lumped_level(COLD_SPEED),
                                 'Coulomb band (fraction of the level)': COLD_COULOMB_BAND,
                                 'plant K2 [N*m]': plant_scrub_coefficient(),
                                 'Papadopoulos residual bound': COLD_RESIDUAL}
    checks = {}
    for label, c in cases.items():
        if label.startswith('Coulomb'):
            when, ratios = coulomb_convergence(c)
            numbers[f'{label}: c-hat / level, first 10 s'] = float(ratios[0])
            numbers[f'{label}: c-hat / level, 10-20 s'] = float(ratios[1])
            numbers[f'{label}: c-hat / level, last 10 s'] = float(ratios[-1])
        else:
            when, res = papadopoulos_residuals(c)
            numbers[f'{label}: K2-hat at the end [N*m]'] = float(_estimate(c, 'K2')[-1])
            numbers[f'{label}: final residual'] = float(res[-1]) if res.size else math.nan
        numbers[f'{label}: converged from [s]'] = when
        numbers[f'{label}: fell at [s]'] = (c.metrics.fall_time if c.metrics.fall_time
                                            is not None else math.nan)
        checks[f'{label} converges by {COLD_TIME:g} s'] = bool(when <= COLD_TIME)
    return FigureVerdict('cold_start', 'from a cold start (zero, twice the true parameter) '
                         'the Coulomb and Papadopoulos laws converge', all(checks.values()),
                         numbers, checks)


def judge_3_14(cases: Mapping[str, Case]) -> FigureVerdict:
    """Fig 3.14: bounded (c-hat >= 0 by projection), the same run holds."""
    c = cases['mrac_coulomb']
    est = _estimate(c, 'c')
    lo = float(np.nanmin(est))
    checks = {'c-hat >= 0 throughout': lo >= 0.0, 'holds (criteria passed)': c.verdict.passed}
    return FigureVerdict('3.14', 'with the bound c-hat >= 0 the same run holds',
                         all(checks.values()),
                         {'min c-hat [N*m]': lo, **_roll_numbers('bounded', c)}, checks)


#: Window over which the fig 3.15 estimates are judged: after start-up to the end, the
#: push at 20 s included (a converged estimate survives it) [s].
STEADY = (10.0, 40.0)
#: "Physically reasonable" (fig 3.15): within this factor of the plant's friction.
REASONABLE_FACTOR = 2.0
#: "Converged": over :data:`STEADY`, std and linear trend (slope x window) each below
#: this fraction of the mean (a steady band, not a ramp).
CONVERGED_FRACTION = 0.25


def _converged(t: np.ndarray, est: np.ndarray) -> tuple[bool, float, float]:
    """(converged, std/mean, trend/mean) of ``est`` over :data:`STEADY`."""
    w = window_mask(t, *STEADY) & np.isfinite(est)
    x, y = np.asarray(t)[w], np.asarray(est)[w]
    mean = float(np.mean(y))
    if x.size < 3 or mean == 0.0:
        return False, math.inf, math.inf
    slope = float(np.polyfit(x, y, 1)[0])
    cv = float(np.std(y)) / abs(mean)
    trend = abs(slope) * (STEADY[1] - STEADY[0]) / abs(mean)
    return cv < CONVERGED_FRACTION and trend < CONVERGED_FRACTION, cv, trend


def _realized(c: Case, field: str) -> float:
    """RMS over :data:`STEADY` of a true friction torque of the plant [N*m]."""
    w = window_mask(c.series.t, *STEADY)
    return float(np.sqrt(np.nanmean(c.series.truth[field][w] ** 2)))


def judge_3_15a(cases: Mapping[str, Case]) -> FigureVerdict:
    """Fig 3.15a: the Coulomb estimate converges (over 10-40 s its std and its linear trend
    are each < 25 % of its mean) to a
    physically reasonable value: within a factor 2 of the plant's true lumped sliding
    friction at 4 rad/s (4.3/4 + 0.35 = 1.425 N*m, config/robot.yaml).  The friction that
    actually acted (RMS of the plant's tire and drive-train torques, mostly stiction
    below the sliding level) is reported beside it."""
    c = cases['mrac_coulomb']
    s = estimate_stats(c.series.t, _estimate(c, 'c'), *STEADY)
    truth = plant_lumped_level(c.scenario.initial.wheel_speed)
    ratio = s.mean / truth
    ok, cv, drift = _converged(c.series.t, _estimate(c, 'c'))
    checks = {'converged': ok,
              'within x2 of the plant': 1 / REASONABLE_FACTOR <= ratio <= REASONABLE_FACTOR}
    return FigureVerdict('3.15a', 'the Coulomb estimate converges to a physically reasonable '
                         'value', all(checks.values()),
                         {'c-hat mean [N*m]': s.mean, 'c-hat std [N*m]': s.std,
                          'c-hat std/mean': cv, 'c-hat trend/mean': drift,
                          'plant lumped level [N*m]': truth, 'ratio': ratio,
                          'nominal 5.5/Omega [N*m]': NOMINAL_COEFFICIENT
                          / c.scenario.initial.wheel_speed,
                          'acting tire friction RMS [N*m]': _realized(c, 'yaw_friction_torque'),
                          'acting drive-train friction RMS [N*m]':
                              _realized(c, 'turntable_friction_torque'),
                          **_roll_numbers('Coulomb', c)}, checks)


def judge_3_15b(cases: Mapping[str, Case]) -> FigureVerdict:
    """Fig 3.15b: the Papadopoulos estimates converge to physically reasonable values:
    K-hat_2 (scrubbing, the term that matters near psi-dot = 0, eq 3.108-3.109) positive
    and converged over 10-40 s (std and trend < 25 % of the mean), and the friction the
    model predicts, F-hat = K1 dpsi + K2 psi-dot/Omega, of the size of the tire friction
    that acted (RMS within a factor 2 of the RMS of the plant's true tire torque over the
    same window)."""
    c = cases['mrac_papadopoulos']
    t = c.series.t
    k2 = estimate_stats(t, _estimate(c, 'K2'), *STEADY)
    k1 = estimate_stats(t, _estimate(c, 'K1'), *STEADY)
    win = window_mask(t, *STEADY)
    fhat = c.series.friction['friction_estimate'][win]
    f_rms = float(np.sqrt(np.nanmean(fhat ** 2)))
    acting = _realized(c, 'yaw_friction_torque')
    ratio = f_rms / acting
    ok, cv, drift = _converged(t, _estimate(c, 'K2'))
    checks = {'K2-hat > 0': k2.mean > 0.0, 'K2-hat converged': ok,
              'RMS F-hat within x2 of the acting tire friction':
                  1 / REASONABLE_FACTOR <= ratio <= REASONABLE_FACTOR}
    return FigureVerdict('3.15b', 'the Papadopoulos estimates converge to physically '
                         'reasonable values', all(checks.values()),
                         {'K1-hat mean': k1.mean, 'K2-hat mean': k2.mean, 'K2-hat std': k2.std,
                          'K2-hat std/mean': cv, 'K2-hat trend/mean': drift,
                          'RMS F-hat [N*m]': f_rms, 'acting tire friction RMS [N*m]': acting,
                          'ratio': ratio, 'plant lumped level [N*m]':
                              plant_lumped_level(c.scenario.initial.wheel_speed),
                          **_roll_numbers('Papadopoulos', c)}, checks)


#: Push of the fig 3.15/3.16 scenario [s] and the recovered roll band [rad].
PUSH_T = 20.0
RECOVERED_BAND = 1.0 * DEG


def judge_3_16(cases: Mapping[str, Case]) -> FigureVerdict:
    """Fig 3.16: dither (eq 3.114, a = 0, beta = 1) stiffens roll: lower roll RMS than
    fig 3.15a's law over the run, and a faster recovery into |roll| <= 1 deg (held 1 s)
    after the same push."""
    a, d = cases['mrac_coulomb'], cases['mrac_dither']
    ra = recovery_time(a.series.t, a.series.truth['roll'], PUSH_T, RECOVERED_BAND)
    rd = recovery_time(d.series.t, d.series.truth['roll'], PUSH_T, RECOVERED_BAND)
    checks = {'lower roll RMS': d.metrics.rms_roll < a.metrics.rms_roll,
              'faster push recovery': rd < ra}
    return FigureVerdict('3.16', 'dither stiffens roll: lower roll RMS, faster recovery from '
                         'the push', all(checks.values()),
                         {'recovery without dither [s]': ra, 'recovery with dither [s]': rd,
                          **_roll_numbers('3.15a', a), **_roll_numbers('dither', d)}, checks)


#: Fig 3.17 scenario: hold length [s] and the averaged tail of each hold [s].
SWEEP_HOLD, SWEEP_TAIL = 8.0, 4.0
#: c of the fit must lie within this fraction of the plant law's own c/Omega fit.
FIT_TOLERANCE = 0.35


def sweep_points(c: Case, prefix: str = 'c') -> tuple[np.ndarray, np.ndarray]:
    """(wheel speed [rad/s], mean estimate [N*m]) over the last :data:`SWEEP_TAIL` of each
    hold of the fig 3.17 scenario."""
    t = c.series.t
    est = _estimate(c, prefix)
    ws = c.series.truth['wheel_speed']
    speeds, levels = [], []
    k = 0
    while (k + 1) * SWEEP_HOLD <= c.scenario.duration + 1e-9:
        win = window_mask(t, (k + 1) * SWEEP_HOLD - SWEEP_TAIL, (k + 1) * SWEEP_HOLD)
        if np.any(win):
            speeds.append(float(np.nanmean(ws[win])))
            levels.append(float(np.nanmean(est[win])))
        k += 1
    return np.array(speeds), np.array(levels)


def judge_3_17(cases: Mapping[str, Case]) -> FigureVerdict:
    """Fig 3.17: the Coulomb estimate over 1-5.5 rad/s fits c-hat = c/Omega; c compared with
    the thesis's 5.5 N*m (eq 3.124) and with the same fit of the plant's lumped law at the
    same speeds.  Holds when the estimate falls with speed (highest-speed mean below the
    lowest) and c is within 35 % of the plant law's fit."""
    c = cases['mrac_coulomb']
    w, lv = sweep_points(c)
    fit = fit_inverse_speed(w, lv)
    plant = fit_inverse_speed(w, [plant_lumped_level(x) for x in w])
    checks = {'estimate falls with speed': bool(lv[-1] < lv[0]),
              'c within 35 % of the plant law': abs(fit.c - plant.c) <= FIT_TOLERANCE * plant.c}
    return FigureVerdict('3.17', 'the estimate over the speed range fits c/Omega (thesis '
                         'c = 5.5 N*m)', all(checks.values()),
                         {'fitted c [N*m]': fit.c, 'relative RMS of the fit': fit.relative_rms,
                          'plant law fit c [N*m]': plant.c, 'thesis c [N*m]': NOMINAL_COEFFICIENT,
                          'lowest-speed c-hat [N*m]': float(lv[0]),
                          'highest-speed c-hat [N*m]': float(lv[-1])}, checks)


def judge_3_18(cases: Mapping[str, Case]) -> FigureVerdict:
    """Fig 3.18: under fast speed changes the original law (eq 3.112) degrades -- larger
    max |roll| than the nominal-plus-error law (eq 3.123), or a fall -- and eq 3.123 keeps
    roll within the scenario's bound (criteria passed)."""
    a, b = cases['mrac_coulomb'], cases['mrac_nominal']
    checks = {'eq 3.112 worse (max roll or fall)': a.metrics.fell
              or a.metrics.max_abs_roll > b.metrics.max_abs_roll,
              'eq 3.123 keeps roll bounded': b.verdict.passed}
    return FigureVerdict('3.18', 'fast operating-condition changes: eq 3.112 degrades, '
                         'eq 3.123 keeps roll bounded', all(checks.values()),
                         {**_roll_numbers('eq 3.112', a), **_roll_numbers('eq 3.123', b)},
                         checks)


def judge_3_10(cases: Mapping[str, Case]) -> FigureVerdict:
    """Fig 3.10: the network with the thesis's inputs (fig 3.9: yaw rate, wheel speed)
    tracks its teacher -- its training error (the law's running RMS of F-hat - F against
    the eq 3.12 teacher) over the last 10 s is below the teacher's own RMS, i.e. it
    explains part of F (it starts pre-trained, so the error need not fall; the first 5 s
    are reported) -- but regulates roll worse (higher roll RMS) than MRAC with dither."""
    n, d = cases['nn_fig3_9'], cases['mrac_dither']
    t = n.series.t
    err = np.abs(n.parameter('NN error RMS'))
    early = float(np.nanmean(err[window_mask(t, 0.0, 5.0)]))
    late = float(np.nanmean(err[window_mask(t, t[-1] - 10.0)]))
    teacher = float(np.sqrt(np.nanmean(n.parameter('teacher') ** 2)))
    checks = {'tracks its teacher (error < teacher RMS)': late < teacher,
              'roll worse than MRAC + dither': n.metrics.rms_roll > d.metrics.rms_roll}
    return FigureVerdict('3.10', 'the network tracks its teacher but regulates roll worse '
                         'than MRAC with dither', all(checks.values()),
                         {'training error RMS, first 5 s [N*m]': early,
                          'training error RMS, last 10 s [N*m]': late,
                          'teacher RMS [N*m]': teacher,
                          **_roll_numbers('nn', n), **_roll_numbers('MRAC dither', d)}, checks)


#: The figures, by number.
FIGURES: dict[str, Figure] = {f.number: f for f in (
    Figure('3.10', 'neural network vs MRAC with dither', 'fig3_10_neural_network',
           ('nn_fig3_9', 'mrac_dither'), judge_3_10),
    Figure('3.12', 'error reset vs propagating the reference model', 'fig3_12_gyro_bias_drift',
           ('mrac_no_reset', 'mrac_coulomb'), judge_3_12, 'c'),
    Figure('3.13', 'parameter drift without bounding', 'fig3_13_parameter_drift',
           ('mrac_unbounded',), judge_3_13, 'c'),
    Figure('3.14', 'bounded parameter', 'fig3_13_parameter_drift', ('mrac_coulomb',),
           judge_3_14, 'c'),
    Figure('3.15a', 'MRAC, Coulomb model', 'fig3_15_16_friction_models', ('mrac_coulomb',),
           judge_3_15a, 'c'),
    Figure('3.15b', 'MRAC, Papadopoulos model', 'fig3_15_16_friction_models',
           ('mrac_papadopoulos',), judge_3_15b, 'K2'),
    Figure('3.16', 'adaptive dither', 'fig3_15_16_friction_models',
           ('mrac_coulomb', 'mrac_dither'), judge_3_16, 'c'),
    Figure('3.17', 'estimate over wheel speed, c/Omega fit', 'fig3_17_wheel_speed_sweep',
           ('mrac_coulomb',), judge_3_17, 'c'),
    Figure('3.18', 'fast condition changes: eq 3.112 vs eq 3.123', 'fig3_18_fast_speed_changes',
           ('mrac_coulomb', 'mrac_nominal'), judge_3_18, ''),
    Figure('adaptation_instability', 'the fig 3.13 run above the discrete gain limit '
           '(1.25 x), not a thesis figure', 'fig3_13_parameter_drift', ('mrac_unbounded',),
           judge_instability, 'c', gain_over_limit=1.25),
    Figure('cold_start', 'convergence from a cold start, not a thesis figure', 'cold_start',
           ('mrac_coulomb', 'mrac_papadopoulos'), judge_cold_start, runs=cold_start_runs),
)}


def _merge(*extras: Mapping[str, Mapping[str, object]]) -> dict[str, dict[str, object]]:
    out: dict[str, dict[str, object]] = {}
    for extra in extras:
        for node, values in extra.items():
            out.setdefault(node, {}).update(values)
    return out


def instability_gain(factor: float, scenario: str) -> float:
    """``factor`` times the discrete limit of ``mrac_yaw`` with the scenario's
    ``friction.*`` values [N*m*kg*m^2/rad]."""
    from unicycle_scenario.spec import resolve_scenario

    from .mrac_analysis import friction_params, gain_limits
    values = resolve_scenario(scenario).node_params.get('friction_compensator', {})
    return factor * gain_limits(friction_params(dict(values)))['mrac_yaw']


def figure_runs(number: str) -> dict[str, tuple[str, dict[str, dict[str, object]]]]:
    """The runs of figure ``number``: label -> (variant label, node values
    ``{node: {name: value}}``).

    :raises KeyError: for an unknown figure or a variant whose law is not registered.
    """
    fig = FIGURES[number]
    have = {v.label for v in available_variants([x for x in fig.variants if x in VARIANTS])}
    missing = [x for x in fig.variants if x not in have]
    if missing:
        raise KeyError(f'fig {number}: variant(s) {", ".join(missing)} not available (law not '
                       f'registered or not in VARIANTS)')
    runs = fig.runs() if fig.runs is not None else {x: (x, {}) for x in fig.variants}
    gain: dict[str, dict[str, object]] = {}
    if fig.gain_over_limit > 0.0:
        gain = {'friction_compensator': {
            'friction.mrac.gain': instability_gain(fig.gain_over_limit, fig.scenario)}}
    return {label: (variant, _merge(fig.extra, extra, gain))
            for label, (variant, extra) in runs.items()}


def run_figure(number: str, seed: int | None = None) -> dict[str, Case]:
    """Run a figure's runs (:func:`figure_runs`) on its scenario, in process.

    :raises KeyError: for an unknown figure or a variant whose law is not registered.
    """
    fig = FIGURES[number]
    return {label: run_case(fig.scenario, variant, seed, extra=extra)
            for label, (variant, extra) in figure_runs(number).items()}


def judge_figure(number: str, cases: Mapping[str, Case]) -> FigureVerdict:
    """The verdict of figure ``number`` on its runs."""
    return FIGURES[number].judge(cases)


def plot_figure(number: str, cases: Mapping[str, Case], path: Path,
                verdict: FigureVerdict | None = None) -> Path:
    """Time histories like the thesis figure: roll [deg], roll rate [deg/s], yaw rate
    [deg/s] and the estimate [N*m] of each variant (fig 3.17: estimate vs wheel speed with
    the fits).  Writes a PNG and returns its path."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig_def = FIGURES[number]
    if number == '3.17':
        c = cases['mrac_coulomb']
        w, lv = sweep_points(c)
        fit = fit_inverse_speed(w, lv)
        grid = np.linspace(0.9, 5.7, 100)
        f, ax = plt.subplots(figsize=(7, 4.5))
        ax.plot(w, lv, 'o', label='MRAC estimate (eq 3.112), mean of each hold')
        ax.plot(grid, fit.c / grid, '-', label=f'fit c/Ω, c = {fit.c:.2f} N·m')
        ax.plot(grid, NOMINAL_COEFFICIENT / grid, '--', label='thesis 5.5/Ω (eq 3.124)')
        ax.plot(grid, [plant_lumped_level(x) for x in grid], ':',
                label='plant lumped 4.3/Ω + 0.35')
        ax.set_xlabel('wheel speed Ω [rad/s]')
        ax.set_ylabel('friction parameter ĉ [N·m]')
        ax.legend()
        ax.grid(True, alpha=0.3)
    elif number == 'cold_start':
        f, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
        level = plant_lumped_level(COLD_SPEED)
        for label, c in cases.items():
            t = c.series.t
            if label.startswith('Coulomb'):
                axes[0].plot(t, _estimate(c, 'c'), lw=0.8, label=label)
            else:
                axes[1].plot(t, _estimate(c, 'K2'), lw=0.8, label=label)
                _, res = papadopoulos_residuals(c)
                axes[2].step(10.0 * np.arange(len(res)), res, where='post', label=label)
        axes[0].axhline(level, color='k', ls='--', label=f'plant lumped level {level:.3g} N·m')
        axes[0].axhspan(level * (1 - COLD_COULOMB_BAND), level * (1 + COLD_COULOMB_BAND),
                        color='k', alpha=0.08, label=f'±{COLD_COULOMB_BAND:.0%}')
        axes[0].axvline(COLD_TIME, color='k', ls=':')
        axes[0].set_ylabel('Coulomb ĉ [N·m]')
        axes[1].axhline(plant_scrub_coefficient(), color='k', ls='--',
                        label='plant K2 (Papadopoulos tire)')
        axes[1].set_ylabel('Papadopoulos K̂2 [N·m]')
        axes[2].axhline(COLD_RESIDUAL, color='k', ls='--', label='converged below')
        axes[2].axvline(COLD_TIME, color='k', ls=':')
        axes[2].set_ylabel('RMS(F̂ − F)/RMS(F), 10 s')
        axes[2].set_ylim(0.0, 1.5)
        for ax in axes:
            ax.grid(True, alpha=0.3)
            ax.legend(loc='upper right', fontsize=7)
        axes[-1].set_xlabel('time [s]')
    else:
        f, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
        for label, c in cases.items():
            t = c.series.t
            axes[0].plot(t, c.series.truth['roll'] / DEG, label=label)
            axes[1].plot(t, c.series.truth['roll_rate'] / DEG, label=label)
            axes[2].plot(t, c.series.truth['yaw_rate'] / DEG, label=label)
            try:
                est = _estimate(c, fig_def.estimate)
            except KeyError:
                est = c.series.friction['friction_estimate']
            axes[3].plot(t, est, label=label)
        for ax, name in zip(axes, ('roll [deg]', 'roll rate [deg/s]', 'yaw rate [deg/s]',
                                   f'estimate {fig_def.estimate or "F̂"} [N·m]')):
            ax.set_ylabel(name)
            ax.grid(True, alpha=0.3)
        axes[0].legend(loc='upper right', fontsize=8)
        axes[-1].set_xlabel('time [s]')
    title = (f'fig {number}: ' if number[0].isdigit() else '') + fig_def.title
    if verdict is not None:
        title += f' — {"holds" if verdict.passed else "does not hold"}'
    f.suptitle(title)
    f.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    f.savefig(path, dpi=90)
    plt.close(f)
    return path


#: Where ``--write-docs`` writes: the page with the verdicts block and the plots' folder.
DOC_PAGE = Path('docs') / 'results' / 'chapter3.md'
DOC_FIGURES = Path('docs') / 'results' / 'chapter3'
#: The figures :func:`check_block` re-runs with ``fast=True`` (the ones whose scenario
#: this module pins itself: the drift, its instability, the bound).
FAST_FIGURES = ('3.13', '3.14', 'adaptation_instability')


def verdict_row(verdict: FigureVerdict, plot: str) -> str:
    """One row of the verdicts table (Markdown)."""
    checks = '; '.join(f'{k}: {"yes" if ok else "NO"}' for k, ok in verdict.checks.items())
    nums = '; '.join(f'{k} {v:.3g}' for k, v in verdict.numbers.items())
    name = f'fig {verdict.figure}' if verdict.figure[0].isdigit() else verdict.figure
    return (f'| {name} | {verdict.claim} | {"holds" if verdict.passed else "does not hold"} '
            f'| {checks} | {nums} | [{Path(plot).name}]({plot}) |')


_HEADER = ('| figure | claim | verdict | checks | numbers (SI unless named) | plot |\n'
           '|---|---|---|---|---|---|\n')


def verdict_rows(numbers: Sequence[str], out: Path | None = None) -> dict[str, str]:
    """Run, judge (and with ``out``, plot into it) the figures: number -> table row."""
    rows = {}
    for number in numbers:
        cases = run_figure(number)
        verdict = judge_figure(number, cases)
        if out is not None:
            plot_figure(number, cases, out / FIGURES[number].file_name, verdict)
        rows[number] = verdict_row(verdict, f'chapter3/{FIGURES[number].file_name}')
    return rows


def check_block(name: str, body: str, *, fast: bool) -> list[str]:
    """Re-derive block ``verdicts`` and compare it with the documented ``body``.

    The runs are deterministic, so each re-derived row must equal the documented one.
    ``fast=True`` re-runs :data:`FAST_FIGURES` only; ``fast=False`` every figure (and the
    rows must be exactly the documented ones).
    """
    where = f'{DOC_PAGE}: block unicycle_experiments.friction_figures:{name}'
    if name != 'verdicts':
        return [f'{where}: unknown block']
    documented = {}
    for line in body.splitlines():
        for number in FIGURES:
            label = f'fig {number}' if number[0].isdigit() else number
            if line.startswith(f'| {label} |'):
                documented[number] = line
    numbers = FAST_FIGURES if fast else tuple(FIGURES)
    problems = []
    if not fast and set(documented) != set(FIGURES):
        problems.append(f'{where}: documented figures {sorted(documented)}, expected '
                        f'{sorted(FIGURES)}')
    for number, row in verdict_rows(numbers).items():
        doc = documented.get(number)
        if doc is None:
            problems.append(f'{where}: fig {number} not documented')
        elif doc != row:
            problems.append(f'{where}: fig {number}: documented {doc!r}, derived {row!r}')
    return problems


def main(argv: Sequence[str] | None = None) -> int:
    """``friction_figures``: run, judge and plot the chapter-3 figures."""
    ap = argparse.ArgumentParser(prog='friction_figures',
                                 description='Chapter-3 figures: scenario, verdict, plot.')
    ap.add_argument('--figure', nargs='+', default=list(FIGURES), choices=list(FIGURES))
    ap.add_argument('--seed', type=int, default=None)
    ap.add_argument('--out', type=Path, default=Path('friction_figures'))
    ap.add_argument('--write-docs', action='store_true',
                    help="run every figure with its scenario's seed, plot into "
                    f'{DOC_FIGURES}/ and rewrite the verdicts block of {DOC_PAGE}')
    ap.add_argument('--root', type=Path, default=Path('.'), help='repository root')
    args = ap.parse_args(argv)
    if args.write_docs:
        from .doc_blocks import write_block
        rows = verdict_rows(list(FIGURES), args.root / DOC_FIGURES)
        write_block(args.root / DOC_PAGE, 'unicycle_experiments.friction_figures:verdicts',
                    _HEADER + '\n'.join(rows[n] for n in FIGURES) + '\n')
        print('\n'.join(rows.values()))
        return 0
    lines, failed = [], 0
    for number in args.figure:
        try:
            cases = run_figure(number, args.seed)
        except KeyError as err:
            lines.append(f'**fig {number}** — not run: {err.args[0]}')
            failed += 1
            continue
        verdict = judge_figure(number, cases)
        png = plot_figure(number, cases, args.out / FIGURES[number].file_name,
                          verdict)
        lines.append(verdict.text() + f'  \n![fig {number}]({png.name})')
        failed += not verdict.passed
        print(verdict.text(), flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / 'verdicts.md').write_text('\n\n'.join(lines) + '\n', encoding='utf-8')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
