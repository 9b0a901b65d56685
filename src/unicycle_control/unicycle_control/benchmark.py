"""Micro-benchmark of the lateral laws: one :meth:`LateralController.step` per law.

:func:`bench_lateral_laws` is called by the integrator's ``make bench``; it measures, it
does not assert (budget: one step <= 1 ms).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from unicycle_model.config import load_robot_params
from unicycle_model.signals import Measurement, Setpoint
from unicycle_scenario.locate import config_dir as find_config_dir

from .lateral import LateralController
from .params import LATERAL_LAWS, load_lateral_params

__all__ = ['bench_lateral_laws']


def bench_lateral_laws(steps: int = 2000, laws: Iterable[str] = LATERAL_LAWS,
                       config_dir: str | Path | None = None) -> list[tuple[str, float, float]]:
    """Time one control step of each lateral law.

    :param steps: timed steps per law (after 50 warm-up steps).
    :param laws: which ``lateral.law`` values.
    :param config_dir: directory with ``robot.yaml`` and ``control.yaml`` (default:
        :func:`unicycle_scenario.locate.config_dir`).
    :returns: ``[(law, median_ms, p99_ms), ...]``.
    """
    cfg = Path(config_dir) if config_dir is not None else find_config_dir()
    robot = load_robot_params([cfg / 'robot.yaml'])
    base = load_lateral_params([cfg / 'control.yaml'])
    rng = np.random.default_rng(0)
    n = steps + 50
    data = rng.normal(0.0, 0.02, size=(n, 3))
    speeds = 2.5 + 1.5 * np.sin(np.arange(n) * 0.05)
    meas = [Measurement(roll_rate=float(d[0]), pitch_rate=0.0, yaw_rate=float(d[2]),
                        roll=float(d[1]), pitch=0.0, wheel_speed=float(w), turntable_speed=0.0)
            for d, w in zip(data, speeds)]
    sps = [Setpoint(wheel_speed=float(w), heading=0.1) for w in speeds]
    out = []
    for law in laws:
        ctrl = LateralController(robot, dataclasses.replace(base, law=law))
        ctrl.reset()
        times = np.empty(steps)
        clock = time.perf_counter
        for k in range(n):
            t0 = clock()
            u = ctrl.step(meas[k], sps[k])
            dt = clock() - t0
            if k >= 50:
                times[k - 50] = dt
            if not math.isfinite(u):  # pragma: no cover - the cores never return NaN
                raise RuntimeError(f'{law}: non-finite torque')
        out.append((law, float(np.median(times) * 1e3), float(np.percentile(times, 99) * 1e3)))
    return out


if __name__ == '__main__':  # pragma: no cover
    for name, med, p99 in bench_lateral_laws():
        print(f'{name:22s} median {med:.4f} ms  p99 {p99:.4f} ms')
