"""Bench block: the plant period per fidelity and the in-process runner
pinned to one core.

* **Plant period** (``measure + truth + step``, the plant node's per-step core work) of each
  ``plant.fidelity``, replaying the commands of an in-process *closed-loop* run of the
  same scenario *with that fidelity*.  (Replaying the linear run's commands into the
  nonlinear plant, as the first version of this row did, let the open-loop nonlinear robot
  fall within ~2.6 s; a fallen plant is frozen, so ~93 % of the timed periods integrated
  nothing and the row read 0.037 ms.)  Median, p99 and the CPU time per period (user +
  system of this thread, robust to preemption on a shared machine), and the periods that
  were frozen by a fall (0 when the row measures what it names).
* **In-process runner, one core**: :func:`unicycle_sim.inprocess.run_inprocess` in a
  fresh process pinned to one CPU (``os.sched_setaffinity``), median real-time factor of
  ``repeat`` runs (the first run of the process is a warm-up, not counted) and the CPU
  time per simulated step.

``python -m unicycle_bench.bench_plant [--scenario NAME]`` prints the block alone.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ['plant_period_rows', 'inprocess_pinned', 'plant_lines']


def _pct(samples: list[float]) -> tuple[float, float]:
    ordered = sorted(samples)
    n = len(ordered)
    return 1e3 * ordered[n // 2], 1e3 * ordered[min(n - 1, int(0.99 * n))]


def plant_period_rows(files: Sequence[str | Path], scenario: Any,
                      repeat: int = 3) -> list[dict[str, Any]]:
    """Period cost of each fidelity on its own closed-loop commands.

    :param files: params files.
    :param scenario: the scenario (its duration, seed, initial condition).
    :param repeat: replays per fidelity (samples pooled).
    :returns: per fidelity ``{fidelity, substeps, median_ms, p99_ms, cpu_ms, frozen,
        periods}``.
    """
    from unicycle_model.params import RobotParams
    from unicycle_plant.dynamics import FIDELITIES
    from unicycle_plant.params import PlantParams
    from unicycle_plant.plant import InitialCondition, Plant
    from unicycle_scenario.run_params import scenario_plant_params
    from unicycle_sim.inprocess import node_paramset, run_inprocess

    robot = node_paramset(files, 'plant', RobotParams, 'robot')
    rows = []
    pc, tt = time.perf_counter, time.thread_time
    for fidelity in FIDELITIES:
        run = run_inprocess(files, scenario, plant_overrides={'plant.fidelity': fidelity})
        over = {f'plant.{k}': v for k, v in scenario_plant_params(scenario).items()}
        over['plant.fidelity'] = fidelity
        params = node_paramset(files, 'plant', PlantParams, 'plant', over)
        plant = Plant(robot, params, scenario.seed)
        commands = list(zip(run.wheel_torque, run.turntable_torque))
        samples: list[float] = []
        frozen = 0
        cpu = 0.0
        for _ in range(repeat):
            plant.reset(InitialCondition(params.initial_wheel_speed, params.initial_heading,
                                         params.initial_roll, params.initial_pitch))
            c0 = tt()
            for w, g in commands:
                frozen += plant.fallen
                t0 = pc()
                plant.measure()
                plant.truth()
                plant.step(w, g)
                samples.append(pc() - t0)
            cpu += tt() - c0
        median, p99 = _pct(samples)
        rows.append({'fidelity': fidelity, 'substeps': plant.substeps, 'median_ms': median,
                     'p99_ms': p99, 'cpu_ms': 1e3 * cpu / len(samples), 'frozen': frozen,
                     'periods': len(samples)})
    return rows


_PINNED = r'''
import json, os, sys, time
os.sched_setaffinity(0, {int(sys.argv[1])})      # before numpy starts any thread
from unicycle_sim.inprocess import run_inprocess
from unicycle_scenario.spec import resolve_scenario
from unicycle_scenario.locate import default_params_files
files = default_params_files()
scenario = resolve_scenario(sys.argv[2])
out = []
for i in range(int(sys.argv[3]) + 1):
    c0 = time.thread_time()
    run = run_inprocess(files, scenario)
    out.append((run.real_time_factor, time.thread_time() - c0, len(run.stamps_ns),
                run.sim_time))
print(json.dumps({'runs': out[1:], 'affinity': sorted(os.sched_getaffinity(0))}))
'''


def inprocess_pinned(scenario_name: str, repeat: int = 3,
                     cpu: int | None = None) -> dict[str, Any]:
    """The in-process runner in a fresh process pinned to one CPU.

    :param scenario_name: scenario name or file (``resolve_scenario``).
    :param repeat: timed runs after one warm-up run.
    :param cpu: the CPU; ``None``: the highest one this process may use.
    :returns: ``{cpu, rtf_runs, rtf_median, cpu_ms_per_step, rtf_cpu, load}``: wall-clock
        real-time factors (the runner's own, set-up excluded), CPU time per step and the
        simulated time per CPU second (both including the run's set-up: parameter loading
        and core construction), the 1-minute load average before.
    """
    cpu = max(os.sched_getaffinity(0)) if cpu is None else cpu
    load = os.getloadavg()[0]
    done = subprocess.run([sys.executable, '-c', _PINNED, str(cpu), scenario_name,
                           str(repeat)], check=True, capture_output=True, text=True)
    res = json.loads(done.stdout.strip().splitlines()[-1])
    if res['affinity'] != [cpu]:
        raise RuntimeError(f'in-process pinned: affinity {res["affinity"]}, wanted [{cpu}]')
    rtf = [r[0] for r in res['runs']]
    return {'cpu': cpu, 'rtf_runs': rtf, 'rtf_median': statistics.median(rtf),
            'cpu_ms_per_step': statistics.median(1e3 * r[1] / r[2] for r in res['runs']),
            'rtf_cpu': statistics.median(r[3] / r[1] for r in res['runs']), 'load': load}


def plant_lines(files: Sequence[str | Path], scenario: Any, scenario_name: str,
                results: dict[str, Any], quick: bool = False) -> list[str]:
    """The Markdown block (and ``results['plant_period']``, ``results['inprocess_pinned']``).

    :param quick: one replay per fidelity and two pinned runs.
    """
    rows = plant_period_rows(files, scenario, repeat=1 if quick else 3)
    pinned = inprocess_pinned(scenario_name, repeat=2 if quick else 3)
    results['plant_period'] = rows
    results['inprocess_pinned'] = pinned
    lines = ['## Plant period per fidelity, in-process runner on one core',
             '', f'`measure + truth + step`, replaying each fidelity\'s own closed-loop run of '
             f'{scenario.name!r}; CPU = user + system time per period (robust to preemption); '
             'frozen = periods after a fall (no integration).', '',
             '| fidelity | sub-steps | median [ms] | p99 [ms] | CPU [ms] | frozen periods |',
             '|---|---:|---:|---:|---:|---:|']
    lines += [f'| {r["fidelity"]} | {r["substeps"]} | {r["median_ms"]:.4f} | '
              f'{r["p99_ms"]:.4f} | {r["cpu_ms"]:.4f} | {r["frozen"]}/{r["periods"]} |'
              for r in rows]
    by = {r['fidelity']: r for r in rows}
    if 'linear' in by and 'nonlinear' in by:
        ratio = by['linear']['median_ms'] / by['nonlinear']['median_ms']
        results['plant_period_ratio'] = ratio
        lines += ['', f'linear / nonlinear period (medians): **{ratio:.2f}** (target: linear '
                      f'≤ 0.3 ms; {by["linear"]["median_ms"]:.3f} ms)']
    lines += ['', f'In-process runner pinned to CPU {pinned["cpu"]} '
                  f'(`os.sched_setaffinity`), {scenario.name!r}: real-time factor '
                  f'**{pinned["rtf_median"]:.1f}×** median of '
                  f'{", ".join(f"{v:.0f}" for v in pinned["rtf_runs"])} (target ≥ 100× on one '
                  f'core); CPU {pinned["cpu_ms_per_step"]:.3f} ms per step incl. set-up, '
                  f'i.e. {pinned["rtf_cpu"]:.0f}× per CPU second; load average '
                  f'{pinned["load"]:.1f}', '']
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or '').splitlines()[0])
    ap.add_argument('--scenario', default='default')
    ap.add_argument('--quick', action='store_true')
    args = ap.parse_args(argv)
    from unicycle_scenario.locate import default_params_files
    from unicycle_scenario.spec import resolve_scenario

    results: dict[str, Any] = {}
    print('\n'.join(plant_lines(default_params_files(), resolve_scenario(args.scenario),
                                args.scenario, results, args.quick)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
