"""Graph runner helpers: run params files resolve as rcl would, executables are found."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from unicycle_bringup.graph_runner import GRAPH, find_executable, process_cpu_time
from unicycle_model.config import node_parameters
from unicycle_scenario.run_params import write_run_params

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


_FAKE_TIME_SOURCE = '''#!{python}
"""Stand-in time source: reads its run.report_file from the last params file, reports
stepping, then a complete run, and exits 0 (what the plant node does, without DDS).
The stepping report is a named pipe: it is written once the runner reads it, so the
complete report cannot come before the runner has seen the stepping one."""
import os, sys
import yaml
from unicycle_scenario.report import RunReport, write_run_report
params = yaml.safe_load(open(sys.argv[-1]))['/**/plant']['ros__parameters']['run']
assert isinstance(params['participants'], list), params['participants']
os.mkfifo(params['report_file'])
with open(params['report_file'], 'w') as fifo:        # opens when the runner reads
    fifo.write(RunReport('stepping', participants=tuple(params['participants'])).to_yaml())
os.remove(params['report_file'])
write_run_report(params['report_file'], RunReport('complete', exit_code=0, steps=10,
                 sim_time=0.5, wall_time=0.25, real_time_factor=2.0,
                 participants=tuple(params['participants'])))
'''

_FAKE_PARTICIPANT = '''#!{python}
import signal, sys, time
signal.signal(signal.SIGINT, lambda *a: sys.exit(0))
while True:
    time.sleep(0.05)
'''


def test_run_graph_starts_the_graph_s_processes_and_reads_the_time_source_s_report(
        tmp_path, monkeypatch):
    """The runner starts ``graph.start_order``, learns that stepping started and the
    result from ``run_dir/run_report.yaml`` (no log scraping), and hands the report back."""
    from unicycle_bringup.graph_runner import run_graph
    from unicycle_scenario.graph import build_graph
    from unicycle_scenario.locate import find_scenario
    from unicycle_scenario.run_params import graph_node_params
    from unicycle_scenario.spec import load_scenario

    graph = build_graph(record=False)
    prefix = tmp_path / 'prefix'
    for spec in graph.start_order:
        exe = prefix / 'lib' / spec.package / spec.executable
        exe.parent.mkdir(parents=True, exist_ok=True)
        body = _FAKE_TIME_SOURCE if spec is graph.time_source else _FAKE_PARTICIPANT
        exe.write_text(body.replace('{python}', sys.executable))
        exe.chmod(0o755)
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(prefix))
    run_dir = tmp_path / 'run'
    scenario = load_scenario(find_scenario('default'))
    params = graph_node_params(scenario, run_dir, record=False, graph=graph)
    started = {}
    result = run_graph([], run_dir, params, graph=graph, timeout=60.0,
                       on_started=lambda procs: started.update(procs))
    assert list(started) == [s.name for s in graph.start_order]
    assert result.plant_exit == 0 and not result.died, result.message
    assert result.report is not None and result.report.status == 'complete'
    assert result.real_time_factor == 2.0
    assert list(result.report.participants) == graph.participants()
    assert result.cpu_time_started               # sampled once the report said stepping


def test_with_sros2_on_each_node_runs_in_its_own_enclave():
    """``ROS_SECURITY_ENABLE=true``: ``--enclave /unicycle/<node>`` (the contexts of the
    generated policy); off: no argument (a run without security is unchanged)."""
    from unicycle_bringup.graph_runner import security_args
    from unicycle_scenario.graph import DEFAULT_GRAPH
    from unicycle_scenario.security import policy_xml
    policy = policy_xml()
    for spec in DEFAULT_GRAPH.all_nodes:
        assert security_args(spec, {}) == []
        assert security_args(spec, {'ROS_SECURITY_ENABLE': 'false'}) == []
        args = security_args(spec, {'ROS_SECURITY_ENABLE': 'true'})
        assert args == ['--enclave', f'/unicycle/{spec.name}']
        assert f'<context path="{args[1]}">' in policy


_HOLDER = '''
import os, subprocess, sys
from unicycle_bringup.graph_runner import DOMAIN_HANDED_DOWN_ENV, hold_domain
lock = hold_domain(230)
print('held', flush=True)
probe = ('from unicycle_bringup.graph_runner import DomainBusy, hold_domain\\n'
         'try:\\n    print(hold_domain(230))\\nexcept DomainBusy:\\n    print("busy")')
for handed in (False, True):
    env = dict(os.environ, **({DOMAIN_HANDED_DOWN_ENV: '230'} if handed else {}))
    out = subprocess.run([sys.executable, '-c', probe], env=env, capture_output=True,
                         text=True).stdout.strip()
    print(out, flush=True)
sys.stdin.readline()
'''


def test_a_domain_another_run_holds_is_refused_unless_its_holder_hands_it_down(
        tmp_path, monkeypatch):
    """Runs never share a domain: a run given a domain another run holds refuses
    (:class:`DomainBusy`, naming the holder's PID); a child of the holder that was handed
    the domain (``make teleop``'s runner) runs in it; a child not handed it refuses too."""
    from unicycle_bringup import graph_runner as gr
    monkeypatch.setattr(gr, '_LOCK_DIR', tmp_path)
    env = {**os.environ, 'TMPDIR': str(tmp_path)}
    holder = subprocess.Popen([sys.executable, '-c', _HOLDER], env=env, text=True,
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE)
    try:
        lines = [holder.stdout.readline().strip() for _ in range(3)]
        assert lines == ['held', 'busy', 'None']
        with pytest.raises(gr.DomainBusy, match=f'ROS_DOMAIN_ID 230 is in use by another '
                                                f'run on this host \\(runner PID {holder.pid}\\)'):
            gr.hold_domain(230)
    finally:
        holder.communicate('\n', timeout=30)
    lock = gr.hold_domain(230)                 # free again once its holder is gone
    assert lock is not None and gr.hold_domain(230) is None   # held here: reused
    lock.release()


@pytest.mark.parametrize(('profile', 'asked', 'nodes_get'), [
    (None, 'LOCALHOST', 'SYSTEM_DEFAULT'),     # the shipped profile: its transports only
    (None, '', 'SYSTEM_DEFAULT'),
    (None, 'SUBNET', 'SUBNET'),
    ('none', 'LOCALHOST', 'LOCALHOST'),        # no profile: rmw's localhost mode
    ('none', 'SUBNET', 'SUBNET'),
])
def test_the_graph_s_nodes_run_on_the_profile_s_transports_alone(monkeypatch, profile, asked,
                                                                 nodes_get):
    """With a profile of ours, the nodes' discovery range is ``SYSTEM_DEFAULT``:
    rmw_fastrtps's ``LOCALHOST`` would add a shared-memory transport to the profile's UDP
    on 127.0.0.1 (a tool's process holding a shared-memory port's lock stalled the
    realtime plant's publish); the shipped profile has no shared memory."""
    import xml.etree.ElementTree as ET

    from unicycle_scenario.locate import dds_environment

    monkeypatch.delenv('FASTRTPS_DEFAULT_PROFILES_FILE', raising=False)
    env = dds_environment(profile, discovery_range=asked)
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == nodes_get
    if profile is None:
        root = ET.parse(env['FASTRTPS_DEFAULT_PROFILES_FILE']).getroot()
        assert [e.text for e in root.iter() if e.tag.endswith('}type')] == ['UDPv4']
    else:
        assert 'FASTRTPS_DEFAULT_PROFILES_FILE' not in env
