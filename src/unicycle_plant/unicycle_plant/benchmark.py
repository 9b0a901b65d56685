"""Wall-clock cost of one plant period (budget: <= 1 ms at full fidelity).

``python -m unicycle_plant.benchmark [config_dir] [steps]`` prints the median and 99th
percentile of :meth:`Plant.step` over a run with every part on (friction, filters,
noise), torques that cross the turntable dead band and the tire break-away (stick-slip
events), and a reset whenever the open-loop robot falls (so no cheap frozen steps are
timed).  Not a test: timings belong to benchmarks, which measure and do not assert.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from unicycle_model.config import load_robot_params
from unicycle_model.params import RobotParams

from .params import PlantParams, load_plant_params
from .plant import InitialCondition, Plant

__all__ = ['period_times']


def period_times(robot: RobotParams, params: PlantParams, steps: int = 2000,
                 seed: int = 0) -> tuple[float, float, int]:
    """Time ``steps`` plant periods.

    :returns: ``(median [s], p99 [s], stick events located)``.
    """
    plant = Plant(robot, params, seed)
    initial = InitialCondition(wheel_speed=3.0, roll=0.005)
    plant.reset(initial)
    times: list[float] = []
    events = 0
    clock = time.perf_counter
    for k in range(steps):
        wheel = 0.05 * math.sin(0.21 * k)
        yaw = 0.2 * math.sin(0.37 * k) + 0.05 * math.sin(1.3 * k)
        start = clock()
        plant.step(wheel, yaw)
        times.append(clock() - start)
        if plant.fallen:
            events += plant.stick_events
            plant.reset(initial)
    events += plant.stick_events
    times.sort()
    return times[len(times) // 2], times[min(len(times) - 1, int(0.99 * len(times)))], events


def main(argv: list[str] | None = None) -> int:
    """Print the period time with ``config/robot.yaml`` and ``config/plant.yaml``."""
    argv = sys.argv[1:] if argv is None else argv
    config = Path(argv[0]) if argv else Path('config')
    steps = int(argv[1]) if len(argv) > 1 else 2000
    robot = load_robot_params([config / 'robot.yaml'])
    params = load_plant_params([config / 'plant.yaml'])
    median, p99, events = period_times(robot, params, steps)
    print(f'plant period ({params.fidelity}, substep {params.substep} s): median '
          f'{median * 1e3:.3f} ms, p99 {p99 * 1e3:.3f} ms over {steps} periods, '
          f'{events} stick events')
    return 0


if __name__ == '__main__':  # pragma: no cover
    raise SystemExit(main())
