"""Start-up checks of ``make run`` before any process starts: every node's parameters, the
run directory, the ROS domain, children that die with their runner.

A bad parameter of a node other than ``robot.*`` (truncated control.yaml, a string for
``plant.fall_angle``, 100.0, ``design_points: -5``, a misspelt key) used to exit 3 after
18-63 s with a run directory and a bag, saying only "lateral_controller (exit 2)"; a
misspelt name in a scenario's ``parameters:`` gave a traceback and exit 1.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from unicycle_bringup import run_cli
from unicycle_bringup.graph_runner import (
    DOMAIN_GAIN,
    PORT_BASE,
    DomainLock,
    _die_with_parent,
    domain_in_use,
    pick_domain,
)
from unicycle_bringup.param_check import NODE_PARAM_SETS, check_graph_params
from unicycle_scenario.graph import DEFAULT_GRAPH
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.run_params import new_run_dir

CONFIG = Path(__file__).resolve().parents[3] / 'config'


@pytest.fixture()
def config(tmp_path, monkeypatch):
    """A copy of config/ that run_cli reads (``UNICYCLE_CONFIG_DIR``); runs go to tmp."""
    copy = tmp_path / 'config'
    shutil.copytree(CONFIG, copy)
    monkeypatch.setenv('UNICYCLE_CONFIG_DIR', str(copy))
    monkeypatch.delenv('UNICYCLE_SCENARIO_DIR', raising=False)
    return copy


def _run(tmp_path, *args: str) -> int:
    return run_cli.main(['--runs-dir', str(tmp_path / 'runs'), '--domain-id', '231', *args])


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new, 1))


@pytest.mark.parametrize('file, old, new, expect', [
    ('plant.yaml', 'fall_angle: 0.35', 'fall_angle: "abc"',
     r"node plant: plant.fall_angle = 'abc': expected a number in [0.05, 1.5] rad"),
    ('plant.yaml', 'fall_angle: 0.35', 'fall_angle: 100.0',
     'node plant: plant.fall_angle = 100.0 is out of range [0.05, 1.5] rad'),
    ('control.yaml', 'design_points: 20', 'design_points: -5',
     'lateral.design_points = -5 is out of range [2, 200]'),
    ('control.yaml', 'design_points: 20', 'design_pionts: 20',
     'unknown parameter(s) lateral.design_pionts'),
])
def test_a_bad_parameter_of_any_node_stops_the_run_before_anything_starts(
        tmp_path, config, capsys, file, old, new, expect):
    _edit(config / file, old, new)
    assert _run(tmp_path) == 2
    err = capsys.readouterr().err
    assert str(config / file) in err and expect in err, err
    assert not (tmp_path / 'runs').exists() or not any((tmp_path / 'runs').iterdir())


def test_a_truncated_params_file_is_refused_naming_the_missing_parameter(
        tmp_path, config, capsys):
    text = (config / 'control.yaml').read_text()
    (config / 'control.yaml').write_text(text[:len(text) // 2].rsplit('\n', 1)[0] + '\n')
    assert _run(tmp_path) == 2
    err = capsys.readouterr().err
    assert 'missing' in err or 'expected' in err, err
    assert 'Traceback' not in err


def test_a_misspelt_scenario_parameter_is_a_clear_error_not_a_traceback(
        tmp_path, config, capsys):
    _edit(config / 'scenarios' / 'speed_changes.yaml', 'lateral.law:', 'lateral.lwa:')
    assert _run(tmp_path, '--scenario', 'speed_changes') == 2
    err = capsys.readouterr().err
    assert 'lateral.lwa' in err and 'speed_changes' in err and 'Traceback' not in err


def test_the_shipped_config_passes_and_every_graph_node_has_its_parameter_sets():
    files = default_params_files(CONFIG)
    check_graph_params(files)
    for node in DEFAULT_GRAPH.all_nodes:
        assert (node.package, node.executable) in NODE_PARAM_SETS, node.name


def test_two_runs_started_in_the_same_second_get_two_run_directories(tmp_path):
    dirs = {new_run_dir(tmp_path, 'default') for _ in range(5)}
    assert len(dirs) == 5 and all(d.is_dir() for d in dirs)


def test_a_domain_with_a_bound_rtps_port_or_a_lock_is_not_picked():
    first = pick_domain(range(40, 60))
    try:
        taken = first.domain
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.bind(('127.0.0.1', PORT_BASE + DOMAIN_GAIN * (taken + 1) + 11))
            assert domain_in_use(taken + 1)
            second = pick_domain(range(taken, taken + 5))   # taken: locked; +1: port bound
            try:
                assert second.domain not in (taken, taken + 1)
            finally:
                second.release()
        with pytest.raises(OSError):
            DomainLock(taken)
    finally:
        first.release()
    DomainLock(taken).release()                  # released: free again


def test_a_child_dies_with_its_runner_even_when_the_runner_is_killed(tmp_path):
    """Nodes outlived a SIGTERMed runner and corrupted later runs (PR_SET_PDEATHSIG)."""
    script = tmp_path / 'runner.py'
    script.write_text(
        'import os, subprocess, sys, time\n'
        'from unicycle_bringup.graph_runner import _die_with_parent\n'
        "p = subprocess.Popen(['sleep', '60'], start_new_session=True,\n"
        '                     preexec_fn=_die_with_parent(os.getpid()))\n'
        'print(p.pid, flush=True)\n'
        'time.sleep(60)\n')
    runner = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    child = int(runner.stdout.readline())
    runner.send_signal(signal.SIGKILL)
    runner.wait(10)
    deadline = time.monotonic() + 10
    while _alive(child):
        assert time.monotonic() < deadline, f'child {child} outlived its killed runner'
        time.sleep(0.05)
    assert callable(_die_with_parent(os.getpid()))


def _alive(pid: int) -> bool:
    try:
        state = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]
    except OSError:
        return False
    return state != 'Z'


def test_a_config_edit_makes_the_build_stale(tmp_path):
    """``make setup`` did not rebuild after a ``config/*.yaml`` edit (the freshness check
    did not follow the ``src/unicycle_bringup/config`` link): ``ros2 launch`` ran old values."""
    stale = Path(__file__).resolve().parents[3] / 'tools' / 'stale.sh'
    (tmp_path / 'config').mkdir()
    (tmp_path / 'src' / 'pkg').mkdir(parents=True)
    (tmp_path / 'src' / 'pkg' / 'config').symlink_to('../../config')
    (tmp_path / 'config' / 'graph.yaml').write_text('a: 1\n')
    stamp = tmp_path / 'stamp'
    stamp.write_text('')
    os.utime(tmp_path / 'config' / 'graph.yaml', (1, 1))
    os.utime(tmp_path / 'src' / 'pkg', (1, 1))
    os.utime(tmp_path / 'src', (1, 1))
    check = [str(stale), str(stamp)]
    assert subprocess.run(check, cwd=tmp_path, capture_output=True, text=True).stdout == ''
    (tmp_path / 'config' / 'graph.yaml').write_text('a: 2\n')           # the edit
    out = subprocess.run(check, cwd=tmp_path, capture_output=True, text=True).stdout
    assert out.strip() == 'src/pkg/config/graph.yaml'
