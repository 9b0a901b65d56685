"""Thesis-style figure sets from any run, chosen by name (``analyze <bag> --figure fig3_16``).

One code path for a verdict's plot and a user's plot: a figure is a list of panels
(:class:`PanelSpec`), each a list of series computed from the run (:data:`SERIES`), drawn
by :func:`plot_figure`.  The sets follow the thesis's figures (the OCR has the captions,
not the plots; the panels are those the captions and the text name):

* chapter 3, friction compensation (figs 3.10, 3.12-3.16, 3.18): roll rate, roll, yaw
  rate (true and gyro, with the compensator's reference-model yaw rate, eq 3.11), the
  friction estimate (``friction/state``, eq 3.12; beside the plant's true tire-floor yaw
  friction), the yaw-rate tracking error (measured minus reference, eq 3.97), and the
  law's adapted parameters (``friction/state.parameters``, e.g. ĉ of eq 3.107: figs
  3.13-3.14 are about its sign);
* chapter 4, gain scheduling by feedback LTI'zation (figs 4.13-4.16): wheel speed Ω
  (true, tachometer, setpoint), Ω̇/Ω [1/s] (the quantity the circle-criterion bounds of
  eq 4.116-4.126 limit; Ω̇ by differences of the true and of the tachometer speed), roll,
  and the scheduled gains G(Ω, Ω̇) of eq 4.101-4.102 -- the gains are not in the bag: they
  come from re-driving the lateral controller core (``redrive <bag> --node
  lateral_controller --figure fig4_15``), passed in as ``extra`` series; without them the
  panel says so.

Every figure of the same chapter shows the same panels; the name picks the caption (what
the thesis figure shows, for comparison).  No ROS dependency.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from unicycle_bag.run_series import RunSeries

__all__ = ['PanelSpec', 'FigureSpec', 'FIGURES', 'SERIES', 'plot_figure', 'figure_names',
           'GAIN_NAMES']

_DEG = 180.0 / math.pi
#: names of the scheduled lateral gains as ``extra`` series (``gain.<name>``), eq 2.15
GAIN_NAMES = ('K_roll_rate', 'K_roll', 'K_yaw_rate', 'K_heading', 'K_integrator')


def _rate_of(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Backward difference dx/dt (first sample 0), as the controller's Ω̇ with tau = 0."""
    out = np.zeros_like(x, dtype=float)
    if len(x) > 1:
        out[1:] = np.diff(x) / np.diff(t)
    return out


def _over_omega(run: RunSeries, speed: np.ndarray) -> np.ndarray:
    with np.errstate(divide='ignore', invalid='ignore'):
        out: np.ndarray = _rate_of(run.t, speed) / speed
    return out


#: series by key: ``run -> values`` (SI units, angles in degrees for display)
SERIES: dict[str, tuple[str, Callable[[RunSeries], np.ndarray]]] = {
    'roll_rate': ('true', lambda r: r.truth['roll_rate'] * _DEG),
    'roll_rate_gyro': ('gyro', lambda r: r.imu['roll_rate'] * _DEG),
    'roll': ('true', lambda r: r.truth['roll'] * _DEG),
    'yaw_rate': ('true', lambda r: r.truth['yaw_rate'] * _DEG),
    'yaw_rate_gyro': ('gyro', lambda r: r.imu['yaw_rate'] * _DEG),
    'reference_yaw_rate': ('reference model (eq 3.11)',
                           lambda r: r.friction['reference_yaw_rate'] * _DEG),
    'friction_estimate': ('estimate (eq 3.12)', lambda r: r.friction['friction_estimate']),
    'true_friction': ('true tire-floor (acting on the robot)',
                      lambda r: r.truth['yaw_friction_torque']),
    'tracking_error': ('measured - reference',
                       lambda r: r.friction['tracking_error'] * _DEG),
    'wheel_speed': ('true', lambda r: r.truth['wheel_speed']),
    'wheel_speed_tach': ('tachometer', lambda r: r.joints['wheel_speed']),
    'wheel_speed_setpoint': ('setpoint', lambda r: r.setpoint_wheel_speed),
    'omega_rate_over_omega': ('true', lambda r: _over_omega(r, r.truth['wheel_speed'])),
    'omega_rate_over_omega_tach': ('tachometer',
                                   lambda r: _over_omega(r, r.joints['wheel_speed'])),
    'turntable_cmd': ('command', lambda r: r.turntable_torque_cmd),
    'gamma_gs': ('Gamma_gs', lambda r: r.lateral_torque_gs),
}


@dataclass(frozen=True)
class PanelSpec:
    """One panel: its y label and the series keys (:data:`SERIES`, or ``extra`` keys;
    a key ending in ``*`` takes every extra series with that prefix)."""

    ylabel: str
    series: tuple[str, ...]
    missing_note: str = ''


@dataclass(frozen=True)
class FigureSpec:
    """A figure set: the thesis figure it follows and its panels."""

    name: str
    thesis: str
    panels: tuple[PanelSpec, ...]


_CH3 = (
    PanelSpec('roll rate [deg/s]', ('roll_rate', 'roll_rate_gyro')),
    PanelSpec('roll [deg]', ('roll',)),
    PanelSpec('yaw rate [deg/s]', ('yaw_rate', 'yaw_rate_gyro', 'reference_yaw_rate')),
    PanelSpec('friction [N m]', ('friction_estimate', 'true_friction')),
    PanelSpec('tracking error [deg/s]', ('tracking_error',),
              'the law has no reference model (e.g. baseline, eq 2.14): no tracking error'),
    PanelSpec('adapted parameters', ('param.*',), 'the law adapts no parameter'),
)
_CH4 = (
    PanelSpec('wheel speed [rad/s]', ('wheel_speed', 'wheel_speed_tach',
                                      'wheel_speed_setpoint')),
    PanelSpec('Omegadot/Omega [1/s]', ('omega_rate_over_omega', 'omega_rate_over_omega_tach')),
    PanelSpec('roll [deg]', ('roll',)),
    PanelSpec('scheduled gains', ('gain.*',),
              'gains not recorded in the bag: redrive <bag> --node lateral_controller '
              '--figure NAME draws them'),
)
_CAPTIONS = {
    'fig3_10': 'fig 3.10: neural-network compensator, training signal and estimate',
    'fig3_12': 'fig 3.12: MRAC, continuous error propagation vs error reset (eq 3.97)',
    'fig3_13': 'fig 3.13: MRAC, friction parameter allowed to go negative (unstable ~12 s)',
    'fig3_14': 'fig 3.14: MRAC with the bound c_hat > 0 (stable)',
    'fig3_15a': 'fig 3.15a: MRAC, Coulomb friction model (eq 3.107)',
    'fig3_15b': 'fig 3.15b: MRAC, Papadopoulos friction model',
    'fig3_16': 'fig 3.16: MRAC with the adaptive switching (dither) law (eq 3.114)',
    'fig3_18a': 'fig 3.18a: fast operating-condition change, update law eq 3.112',
    'fig3_18b': 'fig 3.18b: fast operating-condition change, update law eq 3.123',
    'fig4_13': 'fig 4.13: first-order wheel-speed changes (stable for any time constant)',
    'fig4_14a': 'fig 4.14a: Omega = 2.1 + 2 sin(wt); feedback-linearized law unstable ~0.8 Hz',
    'fig4_14b': 'fig 4.14b: the same with the slowly-varying gain-scheduled design',
    'fig4_15': 'fig 4.15: LTI\'d LQG, Omega = 2.1 + 2 sin(0.5*2pi t)',
    'fig4_16': 'fig 4.16: LTI\'d LQG on the robot',
}
#: the figure sets by name
FIGURES: dict[str, FigureSpec] = {
    name: FigureSpec(name, caption, _CH3 if name.startswith('fig3') else _CH4)
    for name, caption in _CAPTIONS.items()}


def figure_names() -> list[str]:
    """The names :func:`plot_figure` accepts."""
    return sorted(FIGURES)


def _lines(key: str, run: RunSeries, extra: Mapping[str, np.ndarray]
           ) -> list[tuple[str, np.ndarray]]:
    if key.endswith('*'):
        return [(k.split('.', 1)[-1], v) for k, v in extra.items() if k.startswith(key[:-1])]
    if key in extra:
        return [(key, extra[key])]
    label, get = SERIES[key]
    return [(label, get(run))]


def plot_figure(run: RunSeries, name: str, path: str | Path, title: str = '',
                extra: Mapping[str, np.ndarray] | None = None, dpi: int = 100) -> Path:
    """Draw figure set ``name`` of ``run`` to ``path`` (PNG).

    :param extra: further series on ``run.t`` (``gain.<name>``: scheduled gains,
        ``param.<name>``: adapted parameters)
    :raises KeyError: for an unknown name, listing the known ones
    """
    if name not in FIGURES:
        raise KeyError(f'unknown figure {name!r}; figures: {", ".join(figure_names())}')
    spec = FIGURES[name]
    extra = dict(extra or {})
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(10, 2.0 * len(spec.panels) + 1.0), dpi=dpi, layout='constrained')
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(spec.panels), 1, sharex=True)
    for ax, panel in zip(axes, spec.panels):
        drawn = 0
        for key in panel.series:
            for label, values in _lines(key, run, extra):
                values = np.asarray(values, dtype=float)
                if len(values) == len(run.t) and np.any(np.isfinite(values)):
                    ax.plot(run.t, values, linewidth=1.0, label=label,
                            linestyle='-' if drawn == 0 else (':' if drawn == 1 else '--'))
                    drawn += 1
        if drawn == 0 and panel.missing_note:
            ax.text(0.5, 0.5, panel.missing_note, transform=ax.transAxes, ha='center',
                    va='center', fontsize='small', color='0.4')
        ax.set_ylabel(panel.ylabel)
        ax.grid(True, linewidth=0.3)
        if drawn > 1 or (drawn and any(k.endswith('*') for k in panel.series)):
            ax.legend(loc='upper right', fontsize='small')
    axes[-1].set_xlabel('time [s]')
    fig.suptitle(f'{title + " -- " if title else ""}{spec.thesis}')
    fig.savefig(path, dpi=dpi)
    return path


def friction_parameters(messages: Sequence[tuple[int, object]], stamps_ns: np.ndarray
                        ) -> dict[str, np.ndarray]:
    """``param.<name>`` series of ``friction/state`` messages (``(log ns, msg)``), held
    at the run's stamps (NaN before the first)."""
    rows: dict[int, dict[str, float]] = {}
    names: list[str] = []
    for stamp, msg in messages:
        pn = list(getattr(msg, 'parameter_names', []))
        pv = [float(v) for v in getattr(msg, 'parameters', [])]
        rows[int(stamp)] = dict(zip(pn, pv))
        names += [n for n in pn if n not in names]
    keys = sorted(rows)
    out: dict[str, np.ndarray] = {}
    for n in names:
        src = np.array([rows[k].get(n, math.nan) for k in keys])
        idx = np.searchsorted(np.array(keys, dtype=np.int64), stamps_ns, side='right') - 1
        vals = np.where(idx >= 0, src[np.clip(idx, 0, None)], math.nan)
        out[f'param.{n}'] = vals
    return out
