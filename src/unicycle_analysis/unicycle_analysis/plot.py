"""One PNG of a run's key time histories (matplotlib, Agg canvas; no display needed).

Panels, sharing the time axis: roll rate, roll, yaw rate, heading vs setpoint, wheel speed
vs setpoint, pitch-motor torque, yaw-motor torque (command and the linear Gamma_gs).
Setpoint changes are marked with dotted vertical lines, a fall with a red one.
Angles are shown in degrees.  No ROS dependency.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from .metrics import setpoint_change_intervals
from .run_series import RunSeries

__all__ = ['plot_run']

_DEG = 180.0 / math.pi


def plot_run(run: RunSeries, path: str | Path, title: str = '',
             change_times: Sequence[float] | None = None, dpi: int = 100) -> Path:
    """Write the plot of ``run`` to ``path`` (PNG).

    :param run: the run
    :param path: output file (parent directories are created)
    :param title: figure title (e.g. scenario name and verdict)
    :param change_times: setpoint change times to mark [s]; default: found in the run
    :returns: ``path``
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    t = run.t
    tr = run.truth
    if change_times is None:
        change_times = [a for a, _ in setpoint_change_intervals(run)]
    fig = Figure(figsize=(10, 13), dpi=dpi, layout='constrained')
    FigureCanvasAgg(fig)
    axes = fig.subplots(7, 1, sharex=True)
    panels = [
        ('roll rate [deg/s]', [(tr['roll_rate'] * _DEG, 'true', '-'),
                               (run.imu['roll_rate'] * _DEG, 'gyro', ':')]),
        ('roll [deg]', [(tr['roll'] * _DEG, 'true', '-')]),
        ('yaw rate [deg/s]', [(tr['yaw_rate'] * _DEG, 'true', '-'),
                              (run.imu['yaw_rate'] * _DEG, 'gyro', ':')]),
        ('heading [deg]', [(tr['heading'] * _DEG, 'true', '-'),
                           (run.setpoint_heading * _DEG, 'setpoint', '--')]),
        ('wheel speed [rad/s]', [(tr['wheel_speed'], 'true', '-'),
                                 (run.setpoint_wheel_speed, 'setpoint', '--')]),
        ('pitch motor [N m]', [(run.wheel_torque_cmd, 'command', '-'),
                               (tr['wheel_torque'], 'delivered', ':')]),
        ('yaw motor [N m]', [(run.turntable_torque_cmd, 'command', '-'),
                             (run.lateral_torque_gs, 'Gamma_gs', ':')]),
    ]
    fall_t = float(t[np.argmax(tr['fallen'])]) if np.any(tr['fallen']) else None
    for ax, (ylabel, lines) in zip(axes, panels):
        drawn = 0
        for values, label, style in lines:
            if np.any(np.isfinite(values)):
                ax.plot(t, values, style, label=label, linewidth=1.0)
                drawn += 1
        for tc in change_times:
            ax.axvline(tc, color='0.5', linestyle=':', linewidth=0.8)
        if fall_t is not None:
            ax.axvline(fall_t, color='red', linewidth=1.0)
        ax.set_ylabel(ylabel)
        ax.grid(True, linewidth=0.3)
        if drawn > 1:
            ax.legend(loc='upper right', fontsize='small')
    axes[-1].set_xlabel('time [s]')
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=dpi)
    return path
