"""Graph runner helpers: run params files resolve as rcl would, executables are found."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from unicycle_bringup.graph_runner import (GRAPH, find_executable, process_cpu_time,
                                           write_run_params)
from unicycle_model.config import node_parameters

CONFIG = Path(__file__).resolve().parents[3] / 'config'


def test_run_params_override_the_config_for_the_right_nodes(tmp_path):
    run = write_run_params(tmp_path / 'run.yaml', {
        'plant': {'run': {'duration': 5.0}},
        '_all': {'graph': {'mode': 'realtime'}, 'use_sim_time': False}})
    assert list(yaml.safe_load(run.read_text())) == ['/**', '/**/plant']  # '/**' first
    files = [CONFIG / 'graph.yaml', run]
    plant = node_parameters(files, '/unicycle/plant')
    assert plant['run.duration'] == 5.0 and plant['graph.mode'] == 'realtime'
    lateral = node_parameters(files, '/unicycle/lateral_controller')
    assert 'run.duration' not in lateral
    assert lateral['graph.mode'] == 'realtime' and lateral['use_sim_time'] is False


def test_every_graph_executable_is_installed():
    for spec in GRAPH:
        assert find_executable(spec.package, spec.executable).is_file()
    with pytest.raises(FileNotFoundError, match='no_such_exe'):
        find_executable('unicycle_plant', 'no_such_exe')


@pytest.mark.graph
def test_process_cpu_time_counts_a_child_s_work_and_not_its_sleep():
    busy = subprocess.Popen([sys.executable, '-c',
                             'import time\nt = time.process_time()\n'
                             'while time.process_time() - t < 0.5: pass\n'
                             'print("done", flush=True)\ntime.sleep(30)'],
                            stdout=subprocess.PIPE, text=True)
    try:
        assert busy.stdout.readline().strip() == 'done'
        used = process_cpu_time(busy.pid)
        assert used is not None and 0.5 <= used < 5.0, used
    finally:
        busy.kill()
        busy.wait()
    assert process_cpu_time(busy.pid) is None     # reaped: gone from /proc
    assert process_cpu_time(os.getpid()) > 0.0
