"""``make bench`` block: campaign throughput on a LocalCluster of 1 and of 2 workers.

A campaign of ``runs`` in-process runs of the ``straight`` scenario shortened to
``duration`` seconds, the wheel speed drawn from 2.5-4.0 rad/s (the ``campaign`` command's
task, :func:`unicycle_experiments.campaign_cli.run_task`).  Each worker first runs one warm-up
task (imports, first core designs), not counted; the clock runs from the first submit to
the last result.  Figures: runs per minute and scenario-seconds per wall-second, and the
speed-up of 2 workers over 1 (goal: >= 1.8x on a 2-core machine).
"""

from __future__ import annotations

import time
from typing import Any

from unicycle_experiments.campaign_cli import _params_texts, make_client, run_task
from unicycle_scenario.campaign import parse_campaign, run_spec
from unicycle_scenario.locate import default_params_files, find_scenario

__all__ = ['bench_campaign', 'campaign_lines']

_CAMPAIGN = """\
name: bench_campaign
base: {base}
seed: 1
runs: {runs}
factors:
  - {{name: speed, target: initial.wheel_speed, uniform: [2.5, 4.0]}}
  - {{name: duration, target: duration, value: {duration}}}
"""


def bench_campaign(workers: int, runs: int = 24, duration: float = 10.0) -> dict[str, Any]:
    """Throughput of ``runs`` campaign runs on a LocalCluster of ``workers`` processes.

    :returns: ``{'workers', 'runs', 'wall_s', 'runs_per_min', 'sim_per_wall'}``
    """
    campaign = parse_campaign(_CAMPAIGN.format(base=find_scenario('straight'), runs=runs,
                                               duration=duration), 'bench campaign')
    params = _params_texts(default_params_files())
    settings = {'stop_on_spinup': False, 'failure': ('fall',)}
    specs = [run_spec(campaign, i) for i in range(runs)]
    client = make_client(None, workers)
    try:
        names = list(client.scheduler_info()['workers'])
        warm = [client.submit(run_task, specs[0], settings, params, workers=[w], pure=False,
                              key=f'bench-warm-{w}') for w in names]
        client.gather(warm)
        start = time.perf_counter()
        rows = client.gather([client.submit(run_task, s, settings, params, pure=False,
                                            key=f'bench-{workers}-{s.index}') for s in specs])
        wall = time.perf_counter() - start
    finally:
        cluster = client.cluster
        client.close()
        cluster.close()
    bad = [r for r in rows if r['outcome'] == 'error']
    if bad:
        raise RuntimeError(f'bench campaign: run {bad[0]["index"]}: {bad[0]["error"]}')
    sim = sum(float(r['end_time']) for r in rows)
    return {'workers': workers, 'runs': runs, 'wall_s': wall, 'runs_per_min': 60 * runs / wall,
            'sim_per_wall': sim / wall}


def campaign_lines(results: dict[str, Any], runs: int = 24, duration: float = 10.0
                   ) -> list[str]:
    """Measure 1 and 2 workers; the bench.md block (``results['campaign']`` filled)."""
    import os
    load0 = os.getloadavg()[0]
    one, two = bench_campaign(1, runs, duration), bench_campaign(2, runs, duration)
    load = max(load0, os.getloadavg()[0])
    speedup = two['runs_per_min'] / one['runs_per_min']
    results['campaign'] = {'one_worker': one, 'two_workers': two, 'speedup': speedup,
                           'load_average': load}
    return ['## Campaign throughput (`campaign`, Dask LocalCluster)', '',
            f'{runs} in-process runs of {duration:g} s (`straight`, speed 2.5-4 rad/s), '
            'one warm-up task per worker not counted', '',
            '| workers | wall [s] | runs/min | scenario-s per wall-s |', '|---:|---:|---:|---:|',
            *(f'| {r["workers"]} | {r["wall_s"]:.1f} | {r["runs_per_min"]:.1f} | '
              f'{r["sim_per_wall"]:.1f} |' for r in (one, two)), '',
            f'2 workers / 1 worker: **{speedup:.2f}×** (target ≥ 1.8× on 2 cores; load '
            f'average {load:.1f} on {os.cpu_count()} cores while measured: a second worker '
            'only helps on an idle core)', '']
