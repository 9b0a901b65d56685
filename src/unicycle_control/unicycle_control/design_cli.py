"""``design``: the chapter-4 analysis as a table, and its figures as PNG.

Usage::

    ros2 run unicycle_control design [--out DIR] [--robot robot.yaml] [--control control.yaml]
                                     [--no-figures] [--sweep]

Prints, for each quantity, the thesis's value, ours, the difference and, where they differ
by more than the printed rounding, why.  Writes (``--out``, default ``design_out``):
``fig2_3_4_7_open_loop_root_locus.png``, ``fig2_6_thesis_schedule_root_locus.png``,
``fig4_8_lqr_schedule.png``, ``fig4_10_z_gains.png``, ``fig4_9_nyquist_gain_margin.png``,
``fig4_11_nyquist_rate_sector.png``, ``fig4_12_nyquist_rate_sector_fast.png``.
``--sweep`` adds the fig 4.14a stability-loss frequencies (LPV simulation, ~3 s).

Subcommand ``floquet`` -- station keeping by fore-aft oscillation (end of ch 5)::

    ros2 run unicycle_control design floquet [--out DIR] [--amplitudes A1,A2,...]
        [--frequencies F1,F2,...] [--offset W] [--law LAW] [--no-figures]

prints the Floquet stability map of the lateral loop along ``Omega(t) = offset + A
sin(2 pi f t)`` (:mod:`unicycle_control.periodic_stability`): per (A, f) the spectral
radius of the monodromy matrix and the peak roll gain through a zero crossing, and writes
``floquet_stability_map.png``.
"""

from __future__ import annotations

import os

# small matrices only: BLAS threads just contend on a loaded 2-core machine (measured
# 13.3 s -> 10.5 s wall for the whole command); only effective before numpy is imported
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402

from unicycle_model.config import ConfigError, load_robot_params  # noqa: E402
from unicycle_model.lateral import lateral_matrices  # noqa: E402
from unicycle_model.params import RobotParams  # noqa: E402
from unicycle_scenario.locate import config_dir  # noqa: E402

from .feedback_lti import B_Z, LateralLTIModel, controllability_rank
from .lateral import LateralController, design_z_gains
from .lateral_design import closed_loop_matrix, thesis_inner_gains
from .lti_analysis import (
    CircleDisk,
    enclosing_disk,
    first_order_rate_ratio,
    gain_margin_circle,
    lipschitz_bound,
    nyquist,
    place_z_gains,
    rate_sector,
    rate_sector_system,
    sinusoid_frequency_bound,
    slowly_varying_design,
    z_closed_loop,
)
from .lti_observer import continuous_kalman, discrete_kalman
from .params import LateralParams, load_lateral_params
from .periodic_stability import (
    DEFAULT_AMPLITUDES,
    DEFAULT_FREQUENCIES,
    StabilityMap,
    format_stability_table,
    stability_map,
)

__all__ = ['main', 'analysis_rows', 'fig_4_14_stability_limit', 'floquet_figure']

KZ_4_105 = np.array([37.4233, 33.9111, 10.1465])
KZ_4_125 = np.array([68.8, 53.8, 13.3])

#: One row of the table: quantity, thesis, ours, diff, why.
Row = tuple[str, str, str, str, str]


def _row(rows: list[Row], name: str, thesis: float | str, ours: float | str, why: str = '',
         tol: float | None = None) -> None:
    if isinstance(thesis, (int, float)) and isinstance(ours, (int, float)) and \
            math.isfinite(thesis) and math.isfinite(ours):
        diff = ours - thesis
        rel = abs(diff) / abs(thesis) if thesis else abs(diff)
        big = rel > (tol if tol is not None else 5e-3)
        rows.append((name, f'{thesis:.6g}', f'{ours:.6g}', f'{diff:+.3g}',
                     why if big else (why if why.startswith('(') else '')))
    else:
        rows.append((name, str(thesis), str(ours), '', why))


def analysis_rows(robot: RobotParams, lat: LateralParams, sweep: bool = False
                  ) -> tuple[list[Row], dict[str, Any]]:
    """Compute the chapter-4 table rows ``(quantity, thesis, ours, diff, why)`` and the data
    the figures need."""
    model = LateralLTIModel.from_robot(robot)
    rows: list[Row] = []
    a = model.a_matrix(1.0)
    for name, th, ours in (('eq 4.100 k1g/m11 [1/s^2]', 8.9085, a[0, 1]),
                           ('eq 4.100 k2/m11 [per rad/s]', 0.22674, a[0, 2]),
                           ('eq 4.100 -I2w/m22 [per rad/s]', -0.4705, a[2, 0]),
                           ('eq 4.100 -f/m22 [1/s]', -0.12908, a[2, 2]),
                           ('eq 4.100 n_t/m22 [rad/s^2/(N m)]', 131.72, model.b)):
        _row(rows, name, th, float(ours), tol=5e-4)
    # eq 4.88-4.89 numerically (the tests check the symbolic version; importing sympy
    # would cost seconds here).  f = A x is linear
    # and g = B constant, so [g, ad_f g] = d(-AB)/dx g - dg/dx (-AB) = 0 exactly.
    r0, r5 = controllability_rank(model, 0.0), controllability_rank(model, 0.5)
    rows.append(('eq 4.88 rank[g, ad_f g, ad_f^2 g] at Omega=0 / 0.5', '<3 / 3',
                 f'{r0} / {r5}', '', 'controllable iff Omega != 0 (det ~ Omega^2)'))
    rows.append(('eq 4.89 [g, ad_f g]', '0', '[0, 0, 0]', '',
                 'involutive (constant fields); sympy check in the tests'))
    kz = place_z_gains([-3.01 + 0.088j, -3.01 - 0.088j, -4.125])
    for i in range(3):
        _row(rows, f'eq 4.105 K{i} from eq 4.104', KZ_4_105[i], float(kz[i]),
             'eq 4.104 eigenvalues printed to 3 digits', tol=1e-3)
    # our inner LQR at 0.5 rad/s (weights fitted to eq 4.104)
    kz_ours = design_z_gains(model, dataclasses.replace(lat, z_design_source='lqr',
                                                        z_design_speed=0.5))
    eig_ours = np.sort_complex(np.linalg.eigvals(z_closed_loop(kz_ours)))
    rows.append(('eq 4.104 inner-LQR eigenvalues at 0.5 rad/s', '-3.01+-0.088j, -4.125',
                 ', '.join(f'{e:.4g}' for e in eig_ours), '',
                 '(q weights fitted: the thesis does not print them)'))
    gm = gain_margin_circle(KZ_4_105)
    _row(rows, 'fig 4.9 max|g(jw)| (1/rho)', 0.034232, gm.max_gain, tol=2e-5)
    for i, th in enumerate((29.2, 26.5, 7.9)):
        _row(rows, f'eq 4.110-4.111 |dK{i}|', th, float(gm.delta[i]), tol=3e-3)
    _row(rows, 'eq 4.112 epsilon', 7.9, gm.epsilon, tol=3e-3)
    tmax, tp, dp = 1.0 / 3.0, 2.0, 5.0
    kl = [lipschitz_bound(float(d), dp, tmax, tp) for d in gm.delta]
    _row(rows, 'eq 4.113 K_l (all gains)', 10.3, lipschitz_bound(gm.epsilon, dp, tmax, tp),
         tol=5e-3)
    for i, th in enumerate((38.0, 34.5, 10.3)):
        _row(rows, f'eq 4.114{"abc"[i]} K_l{i}', th, kl[i], tol=5e-3)
    speeds = np.linspace(lat.design_min_speed, lat.design_max_speed, 39)
    q = (lat.q_roll_rate, lat.q_roll, lat.q_yaw_rate)
    svd = slowly_varying_design(model, speeds, q, lat.inner_r_at_design_min,
                                lat.inner_r_at_design_max)
    grad = svd.z_gain_gradient()
    ok = np.all(np.abs(grad) <= np.array(kl)[None, :], axis=1)
    upto = float(speeds[np.argmin(ok)] if not ok.all() else speeds[-1])
    rows.append(('fig 4.10 Lipschitz (eq 4.114) met for Omega up to [rad/s]', '2.0',
                 f'{upto:.2f}', '', '(our lqr_schedule: r(Omega) 0.1 -> 0.03; thesis r unknown)'))
    disk = rate_sector(model, KZ_4_105)
    why = ('thesis sector is mirrored: with its eq 4.116 a constant Omegadot/Omega < -K0/a1 '
           '= -4.20 is unstable; its disk fits -g')
    _row(rows, 'eq 4.120 lower bound on Omegadot/Omega', -5.6657, disk.lower, why)
    _row(rows, 'eq 4.120 upper bound on Omegadot/Omega', 3.8536, disk.upper, why)
    _row(rows, 'fig 4.11 disk radius', 0.218, disk.radius, tol=4e-3)
    _row(rows, 'eq 4.124 (Omegadot/Omega)max, 0.5->5 rad/s, tau 2 s', 5.0,
         first_order_rate_ratio(0.0, 2.0, 0.5, 5.0))
    rows.append(('eq 4.124 verdict: inside the sector?', 'no (5.0 > 3.8536)',
                 f'{"yes" if disk.upper > 5.0 else "no"} (5.0 vs {disk.upper:.4g})', '',
                 'follows from the mirrored sector'))
    eig125 = np.sort(np.linalg.eigvals(z_closed_loop(KZ_4_125)).real)
    _row(rows, 'eq 4.125 fast eigenvalue', -7.07, float(eig125[0]),
         '(K_z printed to 3 digits)', tol=3e-3)
    d126 = rate_sector(model, KZ_4_125)
    _row(rows, 'eq 4.126 lower bound', -8.0, d126.lower, why + ' (same mirror: ours -7.55)')
    _row(rows, 'eq 4.126 upper bound', 7.576, d126.upper, why + ' (same mirror: ours 8.17)')
    for name, th, t, tau, how in (
            ('eq 4.128 Omegadot/Omega at tau_max, tau_p = tau_max/10', 1.2e-3, tmax, tmax / 10,
             ''),
            ('eq 4.129 ... tau_p = tau_max', 1.51, tmax, tmax, ''),
            ('eq 4.130 ... tau_p = 10 tau_max', 1.35, tmax, 10 * tmax,
             'thesis used the approximate row of eq 4.127; exact eq 4.123 gives 1.39')):
        _row(rows, name, th, first_order_rate_ratio(t, tau, 0.5, 5.0), how, tol=0.04)
    sym = rate_sector(model, KZ_4_105, symmetric=True)
    _row(rows, 'eq 4.132 |Omegadot/Omega| bound (periodic)', 3.854, sym.upper,
         'periodic sector needs the origin-centred disk: rho = 1/max|g| (thesis reused '
         'the smaller asymmetric bound)')
    w134 = sinusoid_frequency_bound(3.854, 2.5, 2.0)
    _row(rows, 'eq 4.134 omega bound, 2.5+2 sin [rad/s] (rho 3.854)', 0.964, w134)
    _row(rows, 'eq 4.134 ... with our rho [Hz]', 0.153,
         sinusoid_frequency_bound(sym.upper, 2.5, 2.0) / (2 * math.pi),
         'our rho = 4.20')
    _row(rows, 'fig 4.14 circle bound, 2.1+2 sin [Hz]', 0.031,
         sinusoid_frequency_bound(sym.upper, 2.1, 2.0) / (2 * math.pi), 'our rho = 4.20')
    pair = eig_ours[np.abs(eig_ours.imag) > 1e-9]
    _row(rows, 'roll-mode natural frequency [Hz]', 0.479,
         float(np.abs(pair[0]) / (2 * math.pi)) if pair.size else math.nan, tol=5e-3)
    kf = continuous_kalman(model, lat.observer_process_noise,
                           (lat.observer_roll_noise, lat.observer_yaw_noise))
    h_th = np.array([[5.5953, -0.4595], [16.709, -1.1526], [48.804, 27.601]])
    for i in range(3):
        for j in range(2):
            _row(rows, f'eq 4.140 H[{i},{j}]', float(h_th[i, j]), float(kf.gain[i, j]),
                 tol=2e-4)
    e142 = np.sort(np.linalg.eigvals(z_closed_loop(KZ_4_105) - kf.gain @ kf.c_z).real)
    for th, ours in zip((-146.33, -6.1911, -3.0038), e142):
        _row(rows, 'eq 4.142 eigenvalue', th, float(ours), tol=1e-4)
    kd = discrete_kalman(model, robot.sample_period_s, lat.observer_process_noise,
                         (lat.observer_roll_noise, lat.observer_yaw_noise))
    rows.append(('18.2 Hz z-space Kalman error eigenvalues (ours)', '-',
                 ', '.join(f'{e:.4g}' for e in kd.error_eigenvalues), '',
                 '(continuous -139 rad/s pole is beyond the 57 rad/s Nyquist rate)'))
    # eq 2.5 with the thesis_schedule controller
    ctrl = LateralController(robot, dataclasses.replace(lat, law='thesis_schedule'))
    frozen = np.linalg.eigvals(closed_loop_matrix(robot, 0.4, ctrl.gains_at(0.6)))
    s = np.sort_complex(np.log(frozen.astype(complex)) / robot.sample_period_s)
    rows.append(('eq 2.5 eigenvalues, 0.6 rad/s gains at 0.4 rad/s',
                 '-13.5, -2.98, -0.26, 0.136+-2.3j', ', '.join(f'{e:.3g}' for e in s), '',
                 '(our heading/integrator design; printed eq 2.9-2.10 unusable)'))
    if sweep:
        for law, th_text in (('feedback_linearized', '0.8'), ('lqr_schedule', 'stable'),
                             ('feedback_lti', 'stable')):
            limit = fig_4_14_stability_limit(robot, lat, law)
            rows.append((f'fig 4.14 loss of stability, {law} [Hz]', th_text,
                         f'> {limit[1]}' if limit[0] is None else f'{limit[0]:.2f}', '', ''))
    data = {'model': model, 'svd': svd, 'kl': kl, 'lat': lat, 'robot': robot}
    return rows, data


def fig_4_14_stability_limit(robot: RobotParams, lat: LateralParams, law: str,
                             omega_rate_filter_tau: float = 0.0, hi: float = 3.0
                             ) -> tuple[float | None, float]:
    """Fig 4.14a's experiment: the frequency [Hz] of the wheel-speed sinusoid 2.1 + 2 sin(2πft)
    rad/s at which ``law`` (roll regulator alone, the z-space poles of eq 4.104, on the LPV
    simulator of :mod:`.lpv_sim`) loses stability, by bisection over 0.3-``hi`` Hz (8 halvings).

    :returns: ``(limit, hi)``; ``limit`` is ``None`` when it is still stable at ``hi``
    """
    from .lpv_sim import growth_rate, simulate, sinusoid, thesis_robot
    trobot = thesis_robot(robot)
    c = LateralController(trobot, dataclasses.replace(
        lat, law=law, schedule_min_speed=0.05, schedule_max_speed=10.0,
        heading_servo=False, omega_rate_filter_tau=omega_rate_filter_tau,
        omega_rate_limit=1e4, z_design_source='lqr', z_design_speed=0.5))
    lo = 0.3
    if growth_rate(simulate(trobot, c, sinusoid(2.1, 2.0, hi), 20.0)) < 0:
        return None, hi
    for _ in range(8):
        mid = 0.5 * (lo + hi)
        if growth_rate(simulate(trobot, c, sinusoid(2.1, 2.0, mid), 20.0)) > 0:
            hi = mid
        else:
            lo = mid
    return lo, hi


def _table(rows: list[Row]) -> str:
    head = ('quantity', 'thesis', 'ours', 'diff', 'why')
    widths = [max(len(str(r[i])) for r in list(rows) + [head]) for i in range(4)]
    lines = ['  '.join(str(h).ljust(w) for h, w in zip(head[:4], widths)) + '  why',
             '  '.join('-' * w for w in widths) + '  ---']
    for r in rows:
        lines.append('  '.join(str(c).ljust(w) for c, w in zip(r[:4], widths)) + '  ' + r[4])
    return '\n'.join(lines)


def _figures(data: dict[str, Any], out: Path) -> list[Path]:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    model, svd, lat, robot = data['model'], data['svd'], data['lat'], data['robot']
    out.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []

    def save(fig: Any, name: str) -> None:
        path = out / name
        fig.savefig(path, dpi=72)
        plt.close(fig)
        files.append(path)

    def _locus(ax: Any, eig: np.ndarray, w: np.ndarray) -> None:
        ax.plot(eig.real, eig.imag, '.', ms=2, color='C0')
        ax.plot(eig[0].real, eig[0].imag, 'gs', ms=5, label=f'Omega = {w[0]:.2g}')
        ax.plot(eig[-1].real, eig[-1].imag, 'r^', ms=5, label=f'Omega = {w[-1]:.2g}')
        ax.legend(fontsize=7)

    speeds = np.linspace(0.01, 10.0, 100)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    eig = np.array([np.linalg.eigvals(model.a_matrix(w)) for w in speeds])
    _locus(ax, eig, speeds)
    ax.set(title='Open-loop lateral poles vs Omega (fig 2.3 / 4.7)', xlabel='Re [rad/s]',
           ylabel='Im [rad/s]')
    ax.grid(True)
    save(fig, 'fig2_3_4_7_open_loop_root_locus.png')

    sp = np.linspace(0.4, 10.0, 100)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    closed = []
    for w in sp:
        a, b = lateral_matrices(robot, w)
        closed.append(np.linalg.eigvals(a - b @ thesis_inner_gains(w)[None, :]))
    eig = np.array(closed)
    _locus(ax, eig, sp)
    ax.set(title='Closed loop, eq 2.6-2.8 gains, vs Omega (fig 2.6)', xlabel='Re [rad/s]',
           ylabel='Im [rad/s]')
    ax.grid(True)
    save(fig, 'fig2_6_thesis_schedule_root_locus.png')

    ctrl = LateralController(robot, dataclasses.replace(lat, law='lqr_schedule'))
    fit = np.array([ctrl.inner_law.static_gains(w) for w in svd.speeds])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5))
    names = ['G_phidot', 'G_phi', 'G_psidot']
    for i in range(3):
        a1.plot(svd.speeds, svd.gains[:, i], label=names[i] + ' LQR')
        a1.plot(svd.speeds, fit[:, i], '--', label=names[i] + ' fit')
    a1.set(title='lqr_schedule gains (fig 4.8a)', xlabel='Omega [rad/s]',
           ylabel='N m per unit state', yscale='log')
    a1.legend(fontsize=7)
    a1.grid(True)
    e = svd.eigenvalues
    _locus(a2, e, svd.speeds)
    a2.set(title='closed-loop eigenvalues vs Omega (fig 4.8a)', xlabel='Re', ylabel='Im')
    a2.grid(True)
    save(fig, 'fig4_8_lqr_schedule.png')

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for i in range(3):
        ax.plot(svd.speeds, svd.z_gains[:, i], label=f'K{i}')
    ax.set(title='z-space gains of the slowly-varying design (fig 4.8b / 4.10)',
           xlabel='Omega [rad/s]', ylabel='K_z')
    ax.legend()
    ax.grid(True)
    save(fig, 'fig4_10_z_gains.png')

    def nyq(name: str, title: str, g: np.ndarray, disk: CircleDisk) -> None:
        fig, ax = plt.subplots(figsize=(5.5, 5.5))
        g = g[::4]
        ax.plot(g.real, g.imag, label='g(jw)')
        ax.plot(g.real, -g.imag, ':', color='C0')
        th = np.linspace(0, 2 * np.pi, 400)
        ax.plot(disk.center + disk.radius * np.cos(th), disk.radius * np.sin(th), 'r',
                label=f'disk c={disk.center:.4f}, R={disk.radius:.4f}')
        ax.set_aspect('equal')
        ax.set(title=title, xlabel='Re', ylabel='Im')
        ax.legend(fontsize=8)
        ax.grid(True)
        save(fig, name)

    c = KZ_4_105 / KZ_4_105[0]
    g = nyquist(z_closed_loop(KZ_4_105), B_Z, c)
    nyq('fig4_9_nyquist_gain_margin.png', 'Gain margin, eq 4.106-4.108 (fig 4.9)', g,
        enclosing_disk(g, symmetric=True))
    for name, kz, title in (('fig4_11_nyquist_rate_sector.png', KZ_4_105,
                             'Omegadot/Omega sector, eq 4.117-4.119 (fig 4.11)'),
                            ('fig4_12_nyquist_rate_sector_fast.png', KZ_4_125,
                             'Omegadot/Omega sector, K_z of eq 4.125 (fig 4.12)')):
        a, b, cc = rate_sector_system(model, kz)
        g = nyquist(a, b, cc)
        nyq(name, title, g, enclosing_disk(g))
    return files


def floquet_figure(smap: StabilityMap, path: Path) -> Path:
    """The stability map as a PNG: log10 of the monodromy's spectral radius over (f, A),
    the stability boundary rho = 1, and the peak roll gain as labels."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7, 4.8))
    f, a = np.meshgrid(smap.frequencies, smap.amplitudes)
    lr = np.log10(np.asarray(smap.radius))
    pcm = ax.pcolormesh(f, a, np.clip(lr, -3, 3), cmap='RdYlGn_r', vmin=-3, vmax=3,
                        shading='nearest')
    if lr.min() < 0.0 < lr.max():
        ax.contour(f, a, lr, levels=[0.0], colors='k', linewidths=1.5)
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            g = float(smap.peak_roll_gain[i, j])
            ax.text(f[i, j], a[i, j], f'{g:.2g}', ha='center', va='center', fontsize=6)
    fig.colorbar(pcm, ax=ax, label='log10 spectral radius of the monodromy (> 0: unstable)')
    ax.set(xscale='log', xlabel='f [Hz]', ylabel='A [rad/s]',
           title=f'Floquet map, Omega = {smap.offset:g} + A sin(2 pi f t); '
                 'labels: peak roll gain')
    fig.savefig(path, dpi=72)
    plt.close(fig)
    return path


def _floats(text: str, name: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(','))
    except ValueError:
        raise argparse.ArgumentTypeError(f'{name}: {text!r} is not a comma-separated list of '
                                         'numbers') from None
    if not values or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f'{name}: {text!r} must be finite numbers')
    return values


def floquet_main(argv: list[str], cfg: Path | None) -> int:
    """``design floquet``: the Floquet stability map (table and figure)."""
    ap = argparse.ArgumentParser(prog='design floquet',
                                 description='Floquet stability map of the lateral loop '
                                 'along Omega = offset + A sin(2 pi f t)')
    ap.add_argument('--out', default='design_out', help='directory for the PNG figure')
    ap.add_argument('--robot', default=str(cfg / 'robot.yaml') if cfg else None)
    ap.add_argument('--control', default=str(cfg / 'control.yaml') if cfg else None)
    ap.add_argument('--amplitudes', type=lambda t: _floats(t, '--amplitudes'),
                    default=DEFAULT_AMPLITUDES, help='A [rad/s], comma-separated, 0..5.7')
    ap.add_argument('--frequencies', type=lambda t: _floats(t, '--frequencies'),
                    default=DEFAULT_FREQUENCIES, help='f [Hz], comma-separated, > 0')
    ap.add_argument('--offset', type=float, default=0.0, help='mean wheel speed [rad/s]')
    ap.add_argument('--law', default=None, help='lateral.law (default: the params file\'s)')
    ap.add_argument('--no-figures', action='store_true', help='table only')
    args = ap.parse_args(argv)
    if args.robot is None or args.control is None:
        print('design floquet: no config directory; give --robot and --control',
              file=sys.stderr)
        return 2
    bad = [a for a in args.amplitudes if not 0.0 <= a <= 5.7]
    bad_f = [f for f in args.frequencies if not f > 0.0]
    if bad or bad_f or not math.isfinite(args.offset):
        print(f'design floquet: amplitudes must lie in [0, 5.7] rad/s (got {bad}), '
              f'frequencies > 0 Hz (got {bad_f}), offset finite (got {args.offset})',
              file=sys.stderr)
        return 2
    try:
        robot = load_robot_params([args.robot])
        lat = load_lateral_params([args.control])
        if args.law is not None:
            lat = dataclasses.replace(lat, law=args.law)      # validated on construction
        smap = stability_map(robot, lat, np.array(args.amplitudes), np.array(args.frequencies),
                             args.offset)
    except Exception as err:  # ConfigError / ParameterError / ValueError: name it, exit 2
        print(f'design floquet: {err}', file=sys.stderr)
        return 2
    print(f'Floquet map, law {lat.law}, Omega = {args.offset:g} + A sin(2 pi f t): '
          'rho (spectral radius of the monodromy, < 1 stable) / peak roll gain')
    print(format_stability_table(smap))
    if not args.no_figures:
        print(f'\nfigure:\n  {floquet_figure(smap, Path(args.out) / "floquet_stability_map.png")}')
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``design`` command."""
    try:
        cfg: Path | None = config_dir()        # the one config locator
    except ConfigError as err:
        cfg, missing = None, err
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ['floquet']:
        return floquet_main(argv[1:], cfg)
    ap = argparse.ArgumentParser(prog='design', description=(__doc__ or '').split('\n')[0],
                                 epilog='design floquet --help: the Floquet stability map')
    ap.add_argument('--out', default='design_out', help='directory for the PNG figures')
    ap.add_argument('--robot', default=str(cfg / 'robot.yaml') if cfg else None,
                    help='robot params file (default: robot.yaml of the config directory)')
    ap.add_argument('--control', default=str(cfg / 'control.yaml') if cfg else None,
                    help='control params file (default: control.yaml of the config directory)')
    ap.add_argument('--no-figures', action='store_true', help='table only')
    ap.add_argument('--sweep', action='store_true', help='add the fig 4.14 LPV sweeps (~3 s)')
    args = ap.parse_args(argv)
    if args.robot is None or args.control is None:
        print(f'design: {missing}; or give --robot and --control', file=sys.stderr)
        return 2
    try:
        robot = load_robot_params([args.robot])
        lat = load_lateral_params([args.control])
    except Exception as err:  # ConfigError / OSError: name the file, non-zero exit
        print(f'design: {err}', file=sys.stderr)
        return 2
    rows, data = analysis_rows(robot, lat, sweep=args.sweep)
    print(_table(rows))
    if not args.no_figures:
        files = _figures(data, Path(args.out))
        print('\nfigures:')
        for f in files:
            print(f'  {f}')
    return 0


if __name__ == '__main__':  # pragma: no cover
    sys.exit(main())
