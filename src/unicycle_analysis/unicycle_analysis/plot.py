"""The key time histories of a run, or of several runs overlaid (matplotlib, Agg canvas).

Panels, sharing the time axis (:func:`time_history_panels`): roll rate, roll, yaw rate,
heading vs setpoint (and the robot's own estimate, :func:`unicycle_analysis.drift.
own_heading`), wheel speed vs setpoint, pitch-motor torque, yaw-motor torque (command and
the linear Gamma_gs).  Setpoint changes are marked with dotted vertical
lines, a fall with a red one.  Angles are shown in degrees.  :func:`plot_run` writes one
run's ``time_histories.png``; :func:`plot_runs` overlays several runs on the same panels
(``compare``).  No ROS dependency.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from unicycle_bag.run_series import RunSeries

from .drift import own_heading
from .metrics import setpoint_change_intervals

__all__ = ['plot_run', 'plot_runs', 'time_history_panels', 'Panel']

_DEG = 180.0 / math.pi

#: ``(y label, [(values, label, line style), ...])``
Panel = tuple[str, list[tuple[np.ndarray, str, str]]]


def time_history_panels(run: RunSeries) -> list[Panel]:
    """The panels of ``time_histories.png`` for ``run`` (degrees for angles)."""
    tr = run.truth
    return [
        ('roll rate [deg/s]', [(tr['roll_rate'] * _DEG, 'true', '-'),
                               (run.imu['roll_rate'] * _DEG, 'gyro', ':')]),
        ('roll [deg]', [(tr['roll'] * _DEG, 'true', '-')]),
        ('yaw rate [deg/s]', [(tr['yaw_rate'] * _DEG, 'true', '-'),
                              (run.imu['yaw_rate'] * _DEG, 'gyro', ':')]),
        ('heading [deg]', [(tr['heading'] * _DEG, 'true', '-'),
                           (run.setpoint_heading * _DEG, 'setpoint', '--'),
                           (own_heading(run) * _DEG, 'own estimate', ':')]),
        ('wheel speed [rad/s]', [(tr['wheel_speed'], 'true', '-'),
                                 (run.setpoint_wheel_speed, 'setpoint', '--')]),
        ('pitch motor [N m]', [(run.wheel_torque_cmd, 'command', '-'),
                               (tr['wheel_torque'], 'delivered', ':')]),
        ('yaw motor [N m]', [(run.turntable_torque_cmd, 'command', '-'),
                             (run.lateral_torque_gs, 'Gamma_gs', ':')]),
    ]


def _fall_time(run: RunSeries) -> float | None:
    fallen = run.truth['fallen']
    return float(run.t[np.argmax(fallen)]) if np.any(fallen) else None


def plot_run(run: RunSeries, path: str | Path, title: str = '',
             change_times: Sequence[float] | None = None, dpi: int = 100) -> Path:
    """Write the plot of ``run`` to ``path`` (PNG).

    :param run: the run
    :param path: output file (parent directories are created)
    :param title: figure title (e.g. scenario name and verdict)
    :param change_times: setpoint change times to mark [s]; default: found in the run
    :returns: ``path``
    """
    if change_times is None:
        change_times = [a for a, _ in setpoint_change_intervals(run)]
    return _plot([run], [''], path, title, change_times, dpi)


def plot_runs(runs: Sequence[RunSeries], path: str | Path, labels: Sequence[str] = (),
              title: str = '', dpi: int = 100) -> Path:
    """The panels of :func:`plot_run` with every run overlaid (one colour per run; the
    first run's setpoint changes marked).

    :param labels: one legend label per run (default ``[0]``, ``[1]`` ...)
    """
    labels = list(labels) or [f'[{i}]' for i in range(len(runs))]
    change = [a for a, _ in setpoint_change_intervals(runs[0])] if runs else []
    return _plot(list(runs), labels, path, title, change, dpi)


def _plot(runs: list[RunSeries], labels: list[str], path: str | Path, title: str,
          change_times: Sequence[float], dpi: int) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(10, 13), dpi=dpi, layout='constrained')
    FigureCanvasAgg(fig)
    axes = fig.subplots(7, 1, sharex=True)
    overlay = len(runs) > 1
    drawn = [0] * len(axes)
    for r, (run, run_label) in enumerate(zip(runs, labels)):
        fall_t = _fall_time(run)
        for i, (ax, (ylabel, lines)) in enumerate(zip(axes, time_history_panels(run))):
            for values, label, style in lines:
                if np.any(np.isfinite(values)):
                    kw = {'color': f'C{r}'} if overlay else {}
                    ax.plot(run.t, values, style, linewidth=1.0,
                            label=f'{run_label} {label}' if overlay else label, **kw)
                    drawn[i] += 1
            if fall_t is not None:
                ax.axvline(fall_t, color='red', linewidth=1.0)
            ax.set_ylabel(ylabel)
    for i, ax in enumerate(axes):
        for tc in change_times:
            ax.axvline(tc, color='0.5', linestyle=':', linewidth=0.8)
        ax.grid(True, linewidth=0.3)
        if drawn[i] > 1:
            ax.legend(loc='upper right', fontsize='small')
    axes[-1].set_xlabel('time [s]')
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=dpi)
    return path
