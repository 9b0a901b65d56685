"""Process life cycle over real DDS: signals to the runner and to the plant, a killed
realtime recorder, the graph's sockets on loopback, ``/diagnostics`` on a healthy graph.

Each test is one short run (a few seconds of lockstep or realtime).
"""

from __future__ import annotations

import dataclasses
import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml

from unicycle_bringup.graph_runner import DOMAIN_GAIN, PORT_BASE, run_graph
from unicycle_model.timebase import period_ns
from unicycle_scenario.graph import DEFAULT_GRAPH
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.report import read_run_report
from unicycle_scenario.run_params import graph_node_params
from unicycle_scenario.spec import resolve_scenario

from graph_helpers import REPO, ClockListener, graph_env, offset_domain

pytestmark = pytest.mark.graph
DOMAIN = 85
DEFAULT_PERIOD_NS = period_ns(18.2)       # the sensors' sample rate (config/robot.yaml)


def _wait_for_steps(run_dir: Path, steps: int, timeout: float = 60.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        report = read_run_report(run_dir) if (run_dir / 'run_report.yaml').exists() else None
        if report is not None and (report.finished or report.steps >= steps):
            return True
        time.sleep(0.05)
    return False


def _processes_mentioning(text: str) -> list[int]:
    """Live processes whose command line holds ``text`` (the run's params file)."""
    out = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmd = (entry / 'cmdline').read_bytes().replace(b'\0', b' ').decode(errors='replace')
            state = (entry / 'stat').read_text().rsplit(')', 1)[1].split()[0]
        except OSError:
            continue
        if text in cmd and state != 'Z':
            out.append(int(entry.name))
    return out


def _socket_addresses(pid: int) -> list[tuple[str, int]]:
    """(local address, port) of the UDP sockets of process ``pid``."""
    inodes = set()
    for fd in Path(f'/proc/{pid}/fd').iterdir():
        try:
            link = os.readlink(fd)
        except OSError:
            continue
        if link.startswith('socket:['):
            inodes.add(link[8:-1])
    out = []
    for line in Path('/proc/net/udp').read_text().splitlines()[1:]:
        f = line.split()
        if f[9] in inodes:
            addr, port = f[1].split(':')
            octets = [str(int(addr[i:i + 2], 16)) for i in (6, 4, 2, 0)]
            out.append(('.'.join(octets), int(port, 16)))
    return out


def test_sigterm_to_the_runner_stops_every_node_closes_the_bag_and_keeps_dds_on_loopback(
        tmp_path):
    """SIGTERM to the runner exited 143 in 0.05 s and left all the nodes running; the
    graph's DDS sockets were bound to 0.0.0.0."""
    domain = offset_domain(DOMAIN)
    env = {k: v for k, v in os.environ.items()
           if k not in ('FASTRTPS_DEFAULT_PROFILES_FILE', 'UNICYCLE_DDS_PROFILE')}
    runs = tmp_path / 'runs'
    runner = subprocess.Popen(
        [sys.executable, '-m', 'unicycle_bringup.run_cli', '--scenario', 'default',
         '--runs-dir', str(runs), '--domain-id', str(domain), '--pace', '1.0'],
        env={**env, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}, cwd=REPO,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 30
        while not runs.exists() or not any(runs.iterdir()):
            assert time.monotonic() < deadline and runner.poll() is None, 'no run directory'
            time.sleep(0.05)
        (run_dir,) = runs.iterdir()
        assert _wait_for_steps(run_dir, 20), 'the graph never stepped'
        nodes = _processes_mentioning(str(run_dir / 'run_params.yaml'))
        assert len(nodes) == len(DEFAULT_GRAPH.all_nodes) == 7, nodes
        # every socket of the domain's RTPS ports is on loopback (config/dds profile)
        low = PORT_BASE + DOMAIN_GAIN * domain
        rtps = [(a, p) for pid in nodes for a, p in _socket_addresses(pid)
                if low <= p < low + DOMAIN_GAIN]
        assert rtps and all(a.startswith('127.') for a, _ in rtps), rtps
        runner.send_signal(signal.SIGTERM)
        out, _ = runner.communicate(timeout=60)
    finally:
        if runner.poll() is None:
            runner.kill()
    # after its clean stop the runner ends by the signal (the shell shows 143)
    assert runner.returncode == -signal.SIGTERM, out
    assert 'exit status 143' in out
    assert 'interrupted by SIGTERM' in out and 'Traceback' not in out, out
    assert _processes_mentioning(str(run_dir / 'run_params.yaml')) == []
    info = yaml.safe_load((run_dir / 'bag' / 'metadata.yaml').read_text())
    assert info['rosbag2_bagfile_information']['custom_data']['unicycle.bag_state'] == 'closed'
    assert read_run_report(run_dir).status == 'interrupted'
    for log in (run_dir / 'logs').iterdir():
        assert 'Traceback' not in log.read_text(errors='replace'), log.name


def _run(tmp_path: Path, mode: str, duration: float, on_started) -> object:
    """One run of ``straight``; a lockstep one paced at real time, so that ``on_started``'s
    action lands mid-run on any machine (unpaced, the whole run can end first)."""
    scenario = dataclasses.replace(resolve_scenario('straight'), duration=duration)
    params = graph_node_params(scenario, tmp_path, mode=mode)
    if mode == 'lockstep':
        params['_all']['graph']['pace'] = 1.0
    return run_graph(default_params_files(), tmp_path, params, env=graph_env(DOMAIN + 1),
                     timeout=120, on_started=on_started)


def _after_steps(run_dir: Path, steps: int, action) -> object:
    def on_started(procs):
        def later():
            if _wait_for_steps(run_dir, steps):
                action(procs)
        threading.Thread(target=later, daemon=True).start()
    return on_started


def test_sigterm_to_the_plant_is_a_dead_time_source_without_traceback(tmp_path):
    """SIGTERM to the plant gave "publisher's context is invalid" tracebacks and exit 0,
    read as "Verdict FAIL: run ended early" (1) instead of a dead node (3)."""
    result = _run(tmp_path, 'lockstep', 40.0, _after_steps(
        tmp_path, 40, lambda procs: procs['plant'].send_signal(signal.SIGTERM)))
    assert result.plant_exit == 143, result.message            # not 0: the run was cut
    assert result.report is not None and result.report.status == 'interrupted'
    log = (tmp_path / 'logs' / 'plant.log').read_text(errors='replace')
    assert 'Traceback' not in log and 'context is invalid' not in log, log[-2000:]
    from unicycle_bringup.run_cli import describe_exit
    assert describe_exit(result.plant_exit) == 'exit 143 (SIGTERM)'


def test_a_descheduled_robot_view_is_still_recorded_at_its_stamps(tmp_path):
    """The robot view is off the step path: a lockstep run goes on without it.  Lagging
    more than the recorder's 1 s reorder window (tens of milliseconds of wall time in a
    fast lockstep run), its ``/tf`` was written at its receipt position instead of its
    stamp.  Stopped (SIGSTOP) for 40 steps, 2.2 s of log time, and resumed, every one of
    its messages is in the bag at its stamp.  Paced at 10x real time: the stop lasts
    about 0.2 s of wall time, well inside the DDS lease (1.5 s) that names a node gone;
    the steps are counted on ``/clock`` by a bystander, who stops the view at the first
    step it hears (its DDS discovery of the plant takes its own time: the run lasts 6 s
    of wall time so that it has most of them)."""
    scenario = dataclasses.replace(resolve_scenario('straight'), duration=60.0)
    params = graph_node_params(scenario, tmp_path)
    params['_all']['graph']['pace'] = 10.0
    period = DEFAULT_PERIOD_NS
    marks: dict[str, int] = {}
    listener = ClockListener(offset_domain(DOMAIN + 1))
    done = threading.Event()

    def on_started(procs):
        def later():
            view = procs['robot_state']
            if not listener.wait_for_stamp(0, done.is_set):
                return
            view.send_signal(signal.SIGSTOP)
            try:
                marks['stopped'] = listener.stamps[-1] // period
                if listener.wait_for_stamp((marks['stopped'] + 40) * period, done.is_set):
                    marks['resumed'] = listener.stamps[-1] // period
            finally:
                view.send_signal(signal.SIGCONT)
        threading.Thread(target=later, daemon=True).start()

    try:
        result = run_graph(default_params_files(), tmp_path, params,
                           env=graph_env(DOMAIN + 1), timeout=120, on_started=on_started)
    finally:
        done.set()
        listener.close()
    assert result.plant_exit == 0, (result.message, result.logs)
    assert 'stopped' in marks, 'the bystander heard no /clock before the run ended'
    assert marks.get('resumed', 0) - marks['stopped'] >= 40, marks
    from rosbags.highlevel import AnyReader

    from unicycle_lockstep.cdr import first_element_stamp_ns
    logged: dict[str, list[tuple[int, int | None]]] = {'/tf': [], '/unicycle/markers': []}
    with AnyReader([tmp_path / 'bag']) as reader:
        for conn, log_ns, raw in reader.messages():
            if conn.topic in logged:
                logged[conn.topic].append((log_ns, first_element_stamp_ns(raw)))
    steps = math.ceil(scenario.duration * 1e9 / period) + 1
    for topic, pairs in logged.items():
        assert [stamp for _, stamp in pairs] == [k * period for k in range(steps)], topic
        assert [log for log, _ in pairs] == [stamp for _, stamp in pairs], topic
    recorder_log = (tmp_path / 'logs' / 'recorder.log').read_text(errors='replace')
    assert ' 0 late messages' in recorder_log, recorder_log[-1500:]


def test_a_killed_realtime_recorder_leaves_a_bag_both_readers_read_as_it_is(tmp_path):
    """kill -9 of the realtime recorder left a bag rosbags refused ("Unindexed MCAP
    messages are not in timestamp order") until bag_recover ran."""
    result = _run(tmp_path, 'realtime', 8.0, _after_steps(
        tmp_path, 90, lambda procs: procs['recorder'].send_signal(signal.SIGKILL)))
    assert 'recorder' in result.died
    bag = tmp_path / 'bag'
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['custom_data']['unicycle.bag_state'] == 'recording'     # never closed
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.highlevel import AnyReader
    with AnyReader([bag]) as reader:
        n_rosbags = sum(1 for _ in reader.messages())
        truth = sum(1 for c, _t, _r in reader.messages() if c.topic == '/unicycle/truth')
    with open(next(bag.glob('*.mcap')), 'rb') as f:
        n_mcap = sum(1 for _ in make_reader(f, decoder_factories=[DecoderFactory()])
                     .iter_decoded_messages())
    assert n_rosbags == n_mcap > 0
    assert truth >= 30, truth          # ~5 s of 18.2 Hz minus the last chunk and window


def test_diagnostics_echo_once_returns_on_a_healthy_node():
    """``ros2 topic echo /diagnostics --once`` hung on a healthy graph (on change only,
    volatile): a late subscriber now gets the 1 Hz repeat of the last status, unchanged."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.serialization import serialize_message

    from unicycle_ros.node import OK, GraphNode
    from unicycle_ros.qos import DIAGNOSTICS_QOS

    from graph_helpers import CONFIG
    rclpy.init(args=['--ros-args', '--params-file', str(CONFIG / 'graph.yaml')],
               domain_id=offset_domain(DOMAIN + 2))
    try:
        node = GraphNode('healthy')
        node.diagnose(OK, 'running', 123)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        end = time.monotonic() + 1.2                 # the status went out before anyone
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        got = []
        late = rclpy.create_node('late_echo')
        late.create_subscription(DiagnosticArray, '/diagnostics', got.append, DIAGNOSTICS_QOS)
        executor.add_node(late)
        end = time.monotonic() + 3.0
        while not got and time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        assert got, 'no /diagnostics within 3 s on a healthy node'
        first = got[0]
        assert first.status[0].message == 'running'
        assert first.header.stamp.nanosec == 123     # the status as it was: same stamp
        assert serialize_message(first) == serialize_message(node._last_diag_msg)
    finally:
        rclpy.try_shutdown()


# ---------------------------------------------------------------------------- exit status
#: run with discovery off (:data:`NO_DISCOVERY`), so that no node ever sees another, the
#: graph cannot start on any machine: the plant gives up after 0.1 s, exit 3 (the timeout
#: alone was a race -- a fast machine started the whole graph within it)
NO_START = """name: nostart
description: the plant gives up at once (run.startup_timeout 0.1 s), a quick exit 3
duration: 5.0
seed: 1
initial: {wheel_speed: 3.3, heading_deg: 0.0, roll_deg: 0.0}
setpoints: []
parameters:
  plant:
    run.startup_timeout: 0.1
criteria:
  no_fall: true
"""


NO_DISCOVERY = {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'OFF'}


def _shell(cmd: list[str], env: dict[str, str], **kw) -> subprocess.Popen:
    return subprocess.Popen(cmd, cwd=REPO, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, **kw)


def test_exit_status_of_the_runner_tools_run_sh_and_make_run(tmp_path):
    """The README's exit statuses (README.md#the-two-commands) for what users type: the runner and
    ``tools/run.sh`` return the run's status (3 here: the graph could not start); GNU make
    exits 2 for any failing recipe, so ``make run`` returns 2 and says the runner's status
    (``run: exit status 3 …`` and make's ``Error 3``)."""
    scen = tmp_path / 'nostart.yaml'
    scen.write_text(NO_START)
    env = {**os.environ, **graph_env(DOMAIN + 3), **NO_DISCOVERY}
    runs = tmp_path / 'runs'
    cases = {
        'runner': ([sys.executable, '-m', 'unicycle_bringup.run_cli', '--scenario', str(scen),
                    '--runs-dir', str(runs)], 3),
        'tools/run.sh': (['tools/run.sh', '--scenario', str(scen), '--runs-dir', str(runs)], 3),
        'make run': (['make', '--no-print-directory', 'run', f'SCENARIO={scen}',
                      f'RUNS_DIR={runs}'], 2),
    }
    for what, (cmd, want) in cases.items():
        proc = _shell(cmd, env)
        out, _ = proc.communicate(timeout=180)
        assert proc.returncode == want, (what, out[-3000:])
        assert 'run: exit status 3 (graph stalled or a node died)' in out, (what, out[-3000:])
    assert 'Error 3' in out                                   # make's own line


def test_two_make_runs_started_in_the_same_second_get_two_run_directories(tmp_path):
    """Two ``make run`` started in the same second get two run directories (a name of
    ``runs/<scenario>-<seconds>`` alone would clash); each runner picks its own free domain."""
    scen = tmp_path / 'nostart.yaml'
    scen.write_text(NO_START)
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    env.update(NO_DISCOVERY)
    runs = tmp_path / 'runs'
    cmd = ['make', '--no-print-directory', 'run', f'SCENARIO={scen}', f'RUNS_DIR={runs}']
    procs = [_shell(cmd, env) for _ in range(2)]
    outs = [p.communicate(timeout=180)[0] for p in procs]
    assert [p.returncode for p in procs] == [2, 2], outs
    dirs = sorted(d.name for d in runs.iterdir())
    assert len(dirs) == 2 and all(d.startswith('nostart-') for d in dirs), dirs
    assert all((runs / d / 'run_params.yaml').is_file() for d in dirs)


def test_ctrl_c_stops_a_lockstep_run_with_130_and_no_traceback_or_spurious_warning(tmp_path):
    """Ctrl-C (SIGINT to the whole foreground process group, as a terminal sends it): the
    runner stops the nodes, closes the bag, ends by SIGINT (130), and neither its output
    nor any node's log holds a traceback (KeyboardInterrupt, node shutdown) or the warning
    "graph.mode is lockstep but use_sim_time is false"."""
    runs = tmp_path / 'runs'
    runner = subprocess.Popen(
        [sys.executable, '-m', 'unicycle_bringup.run_cli', '--scenario', 'default',
         '--runs-dir', str(runs), '--pace', '1.0'],
        env={**os.environ, **graph_env(DOMAIN + 4)}, cwd=REPO, start_new_session=True,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 60
        while not runs.exists() or not any(runs.iterdir()):
            assert time.monotonic() < deadline and runner.poll() is None, 'no run directory'
            time.sleep(0.05)
        (run_dir,) = runs.iterdir()
        assert _wait_for_steps(run_dir, 30), 'the graph never stepped'
        os.killpg(runner.pid, signal.SIGINT)                  # Ctrl-C
        out, _ = runner.communicate(timeout=60)
    finally:
        if runner.poll() is None:
            os.killpg(runner.pid, signal.SIGKILL)
    assert runner.returncode == -signal.SIGINT, out           # the shell shows 130
    assert 'exit status 130' in out, out
    assert 'Traceback' not in out and 'KeyboardInterrupt' not in out, out
    assert _processes_mentioning(str(run_dir / 'run_params.yaml')) == []
    info = yaml.safe_load((run_dir / 'bag' / 'metadata.yaml').read_text())
    assert info['rosbag2_bagfile_information']['custom_data']['unicycle.bag_state'] == 'closed'
    logs = {p.name: p.read_text(errors='replace') for p in (run_dir / 'logs').iterdir()}
    assert len(logs) == len(DEFAULT_GRAPH.all_nodes), sorted(logs)
    for name, text in logs.items():
        assert 'Traceback' not in text, (name, text[-2000:])
        assert 'use_sim_time is false' not in text, name
