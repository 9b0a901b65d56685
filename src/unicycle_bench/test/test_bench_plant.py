"""The plant-period bench block measures what it names: no timing asserted."""

from __future__ import annotations

import dataclasses
import os

from unicycle_bench.bench_plant import inprocess_pinned, plant_period_rows
from unicycle_plant.dynamics import FIDELITIES
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import resolve_scenario


def test_each_fidelity_is_timed_on_a_plant_that_keeps_integrating():
    # the first version replayed the linear run's commands into the nonlinear plant, which
    # fell open loop after ~2.6 s and was timed frozen; each fidelity now replays its own
    # closed-loop run, so no timed period is a frozen one
    scenario = dataclasses.replace(resolve_scenario('default'), duration=8.0)
    rows = plant_period_rows(default_params_files(), scenario, repeat=1)
    assert [r['fidelity'] for r in rows] == list(FIDELITIES)
    for r in rows:
        assert r['frozen'] == 0, r
        assert r['periods'] >= 8.0 * 18.2          # every step of the run
        assert r['substeps'] >= 10
        assert 0.0 < r['median_ms'] <= r['p99_ms']


def test_inprocess_runner_row_runs_on_one_cpu():
    cpu = min(os.sched_getaffinity(0))
    res = inprocess_pinned('straight', repeat=1, cpu=cpu)
    assert res['cpu'] == cpu and len(res['rtf_runs']) == 1
    # a measurement, not a speed bound (how fast it runs is the bench's table, not a test)
    assert res['rtf_median'] > 0.0 and res['cpu_ms_per_step'] > 0.0
