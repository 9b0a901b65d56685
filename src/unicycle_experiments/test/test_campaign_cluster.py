"""The campaign engine on a real Dask cluster: a scheduler and two worker processes started
by the test (the ``dask`` command line), one worker killed mid-campaign -- every run still
completes exactly once, with the same results as on one worker; a campaign interrupted and
resumed completes the rest without running a finished run again.  Runs are 3 s long."""

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from unicycle_analysis.campaign_report import read_rows
from unicycle_experiments.campaign_cli import final_rows, main
from unicycle_sim.inprocess import run_inprocess

pytestmark = pytest.mark.graph     # starts processes (a Dask scheduler and workers)

BASE = """\
name: tiny
duration: 3.0
seed: 1
initial: {wheel_speed: 3.0, roll_deg: 2.0}
setpoints: []
criteria: {no_fall: true, max_abs_roll_deg: 4.0}
"""
CAMPAIGN = """\
name: tiny_campaign
base: tiny.yaml
seed: 3
runs: {runs}
metrics: [max_abs_roll_deg, end_time]
factors:
  - {{name: speed, target: initial.wheel_speed, uniform: [2.0, 4.0]}}
  - {{name: roll0_deg, target: initial.roll_deg, grid: [1.0, 12.0]}}
"""
METRIC_COLUMNS = ('outcome', 'failed', 'seed', 'speed', 'roll0_deg', 'max_abs_roll_deg',
                  'end_time', 'rms_roll_deg', 'max_abs_turntable_speed', 'distance')


def campaign_file(tmp_path: Path, runs: int) -> Path:
    (tmp_path / 'tiny.yaml').write_text(BASE)
    path = tmp_path / 'tiny_campaign.yaml'
    path.write_text(CAMPAIGN.format(runs=runs))
    return path


def wait_for(predicate, timeout: float, what: str) -> None:
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > end:
            raise AssertionError(f'timed out waiting for {what}')
        time.sleep(0.1)


def rows_of(out: Path) -> list[dict]:
    """The results rows, a NaN cell (e.g. the recovery time of a campaign without a
    recovered band) as the text 'nan' so that equal rows compare equal."""
    return [{k: 'nan' if isinstance(v, float) and math.isnan(v) else v for k, v in r.items()}
            for r in read_rows(out / 'results.csv')]


#: runs that start before the gate closes (campaign_gate.py)
GATE_FREE = 3


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two workers (no nanny: a killed worker stays dead), each run on
    them behind the gate of ``campaign_gate.py`` in ``tmp_path / 'gate'``."""
    sched_file = tmp_path / 'scheduler.json'
    gate = tmp_path / 'gate'
    gate.mkdir()
    env = dict(os.environ, PYTHONUNBUFFERED='1', CAMPAIGN_GATE_DIR=str(gate),
               CAMPAIGN_GATE_FREE=str(GATE_FREE),
               CAMPAIGN_GATE_MODULES=f'{run_inprocess.__module__},{main.__module__}')
    procs = {'scheduler': subprocess.Popen(
        [sys.executable, '-m', 'distributed.cli.dask_scheduler', '--host', '127.0.0.1',
         '--port', '0', '--dashboard-address', ':0', '--scheduler-file', str(sched_file)],
        env=env, stdout=subprocess.DEVNULL, stderr=(tmp_path / 'scheduler.log').open('w'))}
    wait_for(sched_file.exists, 60, 'the scheduler file')
    for name in ('w1', 'w2'):
        procs[name] = subprocess.Popen(
            [sys.executable, '-m', 'distributed.cli.dask_worker', '--scheduler-file',
             str(sched_file), '--nthreads', '1', '--no-nanny', '--name', name,
             '--no-dashboard', '--host', '127.0.0.1',
             '--preload', str(Path(__file__).with_name('campaign_gate.py'))],
            env=env, stdout=subprocess.DEVNULL, stderr=(tmp_path / f'{name}.log').open('w'))
    import json
    address = json.loads(sched_file.read_text())['address']
    from distributed import Client
    with Client(address, timeout='30s') as c:
        c.wait_for_workers(2, timeout=60)
    yield address, procs
    for p in procs.values():
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
    for p in procs.values():
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def test_two_worker_cluster_with_a_worker_killed_runs_every_run_exactly_once(tmp_path,
                                                                             cluster):
    address, procs = cluster
    path = campaign_file(tmp_path, 16)
    out = tmp_path / 'out'
    child = subprocess.Popen([sys.executable, '-m', 'unicycle_experiments.campaign_cli',
                              str(path), '--out', str(out), '--scheduler', address,
                              '--no-plots'], stdout=subprocess.DEVNULL,
                             stderr=(tmp_path / 'campaign.log').open('w'))
    gate = tmp_path / 'gate'
    try:
        # the first runs are written and both workers hold a run at the closed gate: w1 is
        # killed mid-run, and nothing can finish between the kill and the count
        wait_for(lambda: len(rows_of(out)) >= GATE_FREE, 240, 'the runs before the gate')
        wait_for(lambda: {p.name.split('-')[1] for p in gate.glob('waiting-*')} >= {'w1', 'w2'},
                 240, 'both workers at the gate')
        procs['w1'].send_signal(signal.SIGKILL)
        procs['w1'].wait()
        killed_after = len(rows_of(out))
        (gate / 'go').touch()
        assert child.wait(timeout=300) == 0, (tmp_path / 'campaign.log').read_text()
    finally:
        if child.poll() is None:
            child.kill()
    rows = rows_of(out)
    assert sorted(r['index'] for r in rows) == list(range(16))      # each exactly once
    assert killed_after < 16
    workers = {r['worker'] for r in rows}
    assert 'w2' in workers
    assert {r['worker'] for r in rows[killed_after:]} <= {'w2'}, 'w1 is dead'
    outcomes = {r['outcome'] for r in rows}
    assert outcomes == {'pass', 'criteria'}    # 1 deg stays under 4 deg of roll, 12 deg not
    # the same campaign on a one-worker LocalCluster gives the same rows, bit for bit
    alone = tmp_path / 'alone'
    assert main([str(path), '--out', str(alone), '--workers', '1', '--no-plots']) == 0
    again = {r['index']: r for r in rows_of(alone)}
    for r in rows:
        for col in METRIC_COLUMNS:
            assert r[col] == again[r['index']][col], (r['index'], col)
    assert (out / 'report.md').read_text().count('| criteria miss | 8 |') == 1


def test_an_interrupted_campaign_resumes_without_running_a_finished_run_again(tmp_path):
    path = campaign_file(tmp_path, 8)
    out = tmp_path / 'out'
    assert main([str(path), '--out', str(out), '--workers', '2', '--limit', '3',
                 '--no-plots']) == 3                                # runs left
    first = rows_of(out)
    assert sorted(r['index'] for r in first) == [0, 1, 2]
    # a kill mid-row leaves half a line: dropped on resume
    with (out / 'results.csv').open('a') as fh:
        fh.write('7,123,pa')
    assert main([str(path), '--out', str(out), '--no-plots']) == 2   # exists: needs --resume
    assert main([str(path), '--out', str(out), '--resume', '--workers', '2',
                 '--no-plots']) == 0
    rows = rows_of(out)
    assert sorted(r['index'] for r in rows) == list(range(8))
    assert rows[:3] == first                                        # untouched
    assert len(final_rows(rows)) == 8
    # another campaign in the same directory is refused
    path.write_text(CAMPAIGN.format(runs=8).replace('seed: 3', 'seed: 4'))
    assert main([str(path), '--out', str(out), '--resume', '--no-plots']) == 2


def test_ctrl_c_keeps_every_finished_run_and_resume_completes_the_rest(tmp_path):
    path = campaign_file(tmp_path, 12)
    out = tmp_path / 'out'
    cmd = [sys.executable, '-m', 'unicycle_experiments.campaign_cli', str(path), '--out',
           str(out), '--workers', '1', '--no-plots']
    child = subprocess.Popen(cmd, stdout=subprocess.DEVNULL,
                             stderr=(tmp_path / 'campaign.log').open('w'))
    try:
        wait_for(lambda: len(rows_of(out)) >= 2, 240, 'two finished runs')
        child.send_signal(signal.SIGINT)                 # Ctrl-C
        assert child.wait(timeout=60) == 130, (tmp_path / 'campaign.log').read_text()
    finally:
        if child.poll() is None:
            child.kill()
    kept = rows_of(out)
    assert 2 <= len(kept) < 12
    assert 'resume' in (tmp_path / 'campaign.log').read_text()
    assert main([str(path), '--out', str(out), '--resume', '--workers', '1',
                 '--no-plots']) == 0
    rows = rows_of(out)
    assert rows[:len(kept)] == kept
    assert sorted(r['index'] for r in rows) == list(range(12))
